"""Regenerate the generated sections of the docs pages (and the README, if it has any) from the committed tables.

Replaces the text between ``<!-- BEGIN name -->`` and ``<!-- END name -->``
markers in docs/*.md (PAGES) with a Markdown rendering of

* ``claims``: ``results/claims.csv`` (every quantitative claim of the paper),
* ``verification``: ``results/verification.csv`` (``benchmarks/verification.py``),
* ``speed``: ``results/benchmarks/solver.csv`` (``benchmarks/solver.py``),
* ``timing``: per-rule job time of the last full rebuild, from the benchmark
  files in ``logs/benchmarks/`` (:func:`ringbuckle.pipeline.timing`), if present.

Numbers of the pipeline's tables are printed to the digits declared for their column in
``ringbuckle/columns.yaml`` (:func:`ringbuckle.columns.display_frame`); the CSVs keep full
precision.

Run after the pipeline: ``python workflow/scripts/docs_tables.py``. The
README is never edited by hand between the markers.
"""

from __future__ import annotations

import re
import sys
from pathlib import Path

import pandas as pd

from ringbuckle import columns

ROOT = Path(__file__).resolve().parents[2]


def md_table(df: pd.DataFrame, table: str | None = None) -> str:
    """A Markdown table; with ``table`` (a name in ``ringbuckle/columns.yaml``), numbers are
    printed to the digits their column is declared to be trusted to (the CSV keeps them all)."""
    if table is not None:
        df = columns.display_frame(table, df)
    cols = list(df.columns)
    out = ["| " + " | ".join(cols) + " |", "|" + "---|" * len(cols)]
    for _, row in df.iterrows():
        cells = [str(row[c]).replace("|", "\\|").replace("\n", " ") for c in cols]
        out.append("| " + " | ".join(cells) + " |")
    return "\n".join(out)


#: the pages whose generated sections this script rewrites (the docs site, and the README if it has markers)
PAGES = [ROOT / "README.md", *sorted(p for p in (ROOT / "docs").rglob("*.md")
                                     if not {"_build", "_generated"} & set(p.parts))]


class _Pages:
    """The marker sections of every page: ``replace(name, body)`` rewrites each page that has them."""

    def __init__(self):
        self.texts = {p: p.read_text() for p in PAGES if p.is_file()}
        self.found = set()

    def __contains__(self, marker):
        return any(marker in t for t in self.texts.values())

    def replace(self, name: str, body: str) -> None:
        pat = re.compile(rf"(<!-- BEGIN {name} -->\n).*?(<!-- END {name} -->)", re.S)
        hit = False
        for path, text in self.texts.items():
            if pat.search(text):
                self.texts[path] = pat.sub(lambda m: m.group(1) + body + "\n" + m.group(2), text)
                hit = True
        if not hit:
            raise SystemExit(f"no page of README.md or docs/ has the {name} markers")

    def write(self) -> None:
        for path, text in self.texts.items():
            if text != path.read_text():
                tmp = path.with_suffix(".md.tmp")
                tmp.write_text(text)
                tmp.replace(path)


def main() -> int:
    text = _Pages()
    claims = pd.read_csv(ROOT / "results" / "claims.csv")
    # a measurement row has no verdict (empty holds): shown as such, left out of the count
    measured = claims["holds"].isna()
    claims["holds"] = claims["holds"].map({True: "yes", False: "**no**"}).where(~measured, "n/a (measurement)")
    n_ok = int((claims["holds"] == "yes").sum())
    body = (f"{n_ok} of {int((~measured).sum())} claims hold at the paper's resolution"
            + (f" ({int(measured.sum())} measurements without a verdict not counted)" if measured.any() else "")
            + " (generated from `results/claims.csv`).\n\n" + md_table(claims, "claims.csv"))
    text.replace("claims", body)
    ver = ROOT / "results" / "verification.csv"
    if ver.exists():
        text.replace("verification", md_table(pd.read_csv(ver, comment="#"), "verification.csv"))
    bench = ROOT / "results" / "benchmarks" / "solver.csv"
    if bench.exists():
        b = pd.read_csv(bench, comment="#")
        ours = b[b["method"] == "banded-newton"]
        wide = ours.pivot(index="P", columns="N", values="median_ms")
        lines = ["| P \\ N | " + " | ".join(str(int(n)) for n in wide.columns) + " |",
                 "|---|" + "---|" * len(wide.columns)]
        for P, row in wide.iterrows():
            lines.append(f"| P = {P:g}, ms/step | " + " | ".join(f"{v:.3g}" for v in row) + " |")
        fs = b[b["method"] != "banded-newton"]
        lines.append("")
        lines.append("fsolve (finite-difference Jacobian) for one step: " + "; ".join(
            f"N = {int(r.N)}: {r.median_ms:.0f} ms, {r.speedup_vs_ours:.0f}x slower than ours, "
            f"max |difference| {r.max_diff_vs_ours:.1e}" for r in fs.itertuples()) + ".")
        text.replace("speed", "\n".join(lines))
    adaptive = ROOT / "results" / "benchmarks" / "adaptive.csv"
    if adaptive.exists() and "<!-- BEGIN adaptive -->" in text:
        a = pd.read_csv(adaptive, comment="#")
        cols = ["case", "rtol", "answer", "vs_fixed", "equal", "cpu_per_unit_t", "steps", "rejected", "h_max"]
        a = a[cols].copy()
        a["cpu_per_unit_t"] = a["cpu_per_unit_t"].map(lambda v: f"{v:.3g}")
        text.replace("adaptive", md_table(a))
    peer = ROOT / "results" / "benchmarks" / "peer.csv"
    if peer.exists() and "<!-- BEGIN peer -->" in text:
        q = pd.read_csv(peer, comment="#")
        cols = ["code", "version", "N", "dt", "rtol", "sigma_measured", "rel_error", "max_length_error",
                "wall_per_t", "cpu_per_t", "warm_wall_per_t", "pyelastica_over_this",
                "pyelastica_over_this_cpu", "pyelastica_over_this_warm"]
        q = q[[c for c in cols if c in q]].copy()    # older tables lack the CPU and warm columns
        for c in ("rel_error", "max_length_error"):
            q[c] = q[c].map(lambda v: f"{v:.2e}")
        for c in cols[8:]:
            if c in q:
                q[c] = q[c].map(lambda v: f"{v:.3g}")
        if "rtol" in q:
            q["rtol"] = q["rtol"].map(lambda v: "" if pd.isna(v) else f"{v:g}")
        text.replace("peer", md_table(q))
    if (ROOT / "logs" / "benchmarks").is_dir() and "<!-- BEGIN timing -->" in text:
        from ringbuckle.pipeline import timing

        df = timing(str(ROOT))
        df["total_s"] = df["total_s"].round(1)
        df["max_s"] = df["max_s"].round(1)
        text.replace("timing", md_table(df))
    text.write()
    print(f"docs: {len(claims)} claims, {n_ok} hold")
    return 0


if __name__ == "__main__":
    sys.exit(main())
