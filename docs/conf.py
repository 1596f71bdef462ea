"""Sphinx configuration of the ringbuckle documentation site.

Sphinx with the pydata theme and numpydoc: the convention numpy's and scipy's
readers know, and the one whose autodoc reads the numpydoc docstrings the package
already has. MyST lets the pages be Markdown (the README and notes were), and
lets a page include the pipeline's generated Markdown (``results/claims.md``).

The replication report's page of figures and the tables it shows are written at
build time from the committed ``figures/`` and ``results/`` (``_generated/``,
not committed), so the site never holds a stale copy of a table.
"""

from __future__ import annotations

import re
import sys
from pathlib import Path

DOCS = Path(__file__).resolve().parent
ROOT = DOCS.parent
sys.path.insert(0, str(ROOT / "src"))

project = "ringbuckle"
author = "the ringbuckle authors"
copyright = "2026, the ringbuckle authors"
extensions = ["myst_parser", "sphinx.ext.autodoc", "sphinx.ext.mathjax", "numpydoc"]
source_suffix = {".md": "markdown", ".rst": "restructuredtext"}
exclude_patterns = ["_build"]
myst_enable_extensions = ["dollarmath"]
myst_heading_anchors = 3
suppress_warnings = ["myst.header"]
numpydoc_show_class_members = False
numpydoc_validation_checks = set()
autodoc_member_order = "bysource"
autodoc_mock_imports = []
html_theme = "pydata_sphinx_theme"
html_title = "ringbuckle"
html_static_path = []
html_theme_options = {"navigation_depth": 2, "show_toc_level": 2,
                      "footer_start": ["copyright"], "footer_end": []}


def what_differs(path: Path = DOCS / "what_differs.md") -> dict[str, str]:
    """The sections of ``what_differs.md``: figure stem -> its text (one paragraph)."""
    sections: dict[str, list[str]] = {}
    current = None
    for line in path.read_text().splitlines():
        if line.startswith("## "):
            current = line[3:].strip()
            sections[current] = []
        elif current is not None and line.strip():
            sections[current].append(line.strip())
    return {stem: " ".join(text) for stem, text in sections.items()}


def _figure_pages() -> None:
    """``_generated/figures.md``: each figure of the build, its caption and its claims rows."""
    import pandas as pd

    from ringbuckle import pipeline

    out_dir = DOCS / "_generated"
    out_dir.mkdir(exist_ok=True)
    claims_path = ROOT / "results" / "claims.csv"
    claims = pd.read_csv(claims_path, dtype=str).fillna("") if claims_path.is_file() else None
    differs = what_differs()
    lines = ["# Figures, one by one", "",
             "Each figure of the build (`figures/`), its caption (the report's, from `workflow/report/`), "
             "what differs from the paper ([all on one page](../what_differs.md)), "
             "and the rows of `results/claims.csv` whose source names it.", ""]
    for stem in pipeline.FIGURES:
        number = int(stem[3:5])
        lines += [f"## Fig. {number}: {stem[6:].replace('_', ' ')}", "",
                  f"![{stem}](../../figures/{stem}.png)", ""]
        caption = ROOT / "workflow" / "report" / f"{stem}.rst"
        if caption.is_file():   # its |n - n*| is an absolute value, not an RST substitution
            text = caption.read_text().replace("|", "\\|")
            lines += ["```{eval-rst}", text.rstrip(), "```", ""]
        if stem in differs:
            # its links are relative to docs/, this page sits in docs/_generated/
            text = re.sub(r"\]\((?!https?:|\.\./|#)", "](../", differs[stem])
            lines += ["**What differs from the paper.** " + text, ""]
        if claims is not None:
            rows = claims[claims["source"].str.contains(rf"Fig\. ?{number}(?![0-9])", regex=True)]
            if len(rows):
                lines += ["| claim | expected | measured | tolerance | holds |", "|---|---|---|---|---|"]
                for _, r in rows.iterrows():
                    cells = [str(r[c]).replace("|", "\\|").replace("\n", " ")
                             for c in ("claim", "expected", "measured", "tolerance", "holds")]
                    lines.append("| " + " | ".join(cells) + " |")
                lines.append("")
    (out_dir / "figures.md").write_text("\n".join(lines) + "\n")


_figure_pages()


#: a line of an RST grid table (its border, or a row that starts and ends with a bar)
_TABLE_LINE = re.compile(r"^\s*(\+[-=+]+\+|\|.*\|)\s*$")


def _escape_bars(app, what, name, obj, options, lines):
    """Docstrings write |x| for a norm or an absolute value; RST reads it as a substitution."""
    for i, line in enumerate(lines):
        if "|" in line and not _TABLE_LINE.match(line):
            lines[i] = line.replace("|", "\\|")


def setup(app):
    app.connect("autodoc-process-docstring", _escape_bars)

#: the layers, bottom first (the package docstring and docs/layout.md list them in this order)
LAYERS = ("theory", "model", "integrate", "analysis", "plotting", "cli", "pipeline")


def _reference_page() -> None:
    """``_generated/reference.md``: an automodule section per module of the package, by layer."""
    import pkgutil

    import ringbuckle

    names = [m.name for m in pkgutil.walk_packages(ringbuckle.__path__, "ringbuckle.")
             if not m.name.endswith("__main__")]

    def key(name):
        parts = name.split(".")
        return (LAYERS.index(parts[1]) if parts[1] in LAYERS else -1, name)

    lines = ["# API reference", "",
             "Generated from the docstrings. The public entry points are `ringbuckle.simulate` and "
             "`ringbuckle.load_run` (the Python API, [user guide](../user/api.md)); the modules are listed "
             "by layer, bottom first, as in the [layout](../layout.md).", ""]
    for name in ["ringbuckle", *sorted(names, key=key)]:
        lines += [f"## `{name}`", "", "```{eval-rst}", f".. automodule:: {name}", "   :members:", "   :ignore-module-all:", "```", ""]
    (DOCS / "_generated" / "reference.md").write_text("\n".join(lines))


_reference_page()
