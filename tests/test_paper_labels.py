"""Every equation label the code and docs cite exists in the paper's LaTeX source.

The paper labels some equations ``eq:`` and others ``eqn:`` (e.g. ``eqn:AlphaNum``,
``eqn:WNA_IC``); a citation with the wrong prefix points at nothing. The paper
is not part of the repository: set ``RINGBUCKLE_PAPER`` to its path, or keep it
at ``../shared/paper/`` beside the checkout (the test is skipped otherwise).
"""

import os
import re
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
PAPER = Path(os.environ.get("RINGBUCKLE_PAPER",
                            ROOT.parent / "shared" / "paper" / "000_96e9b8f77bd4110d.txt"))
CITE = re.compile(r"\beqn?:[A-Za-z_0-9]+(?:-(?!eqn?:)[A-Za-z][A-Za-z_0-9]*)*")
SOURCES = ["src", "workflow", "notes", "docs", "benchmarks", "tests", "README.md"]


def _cited():
    found = {}
    for top in SOURCES:
        base = ROOT / top
        files = [base] if base.is_file() else [p for p in base.rglob("*")
                                                 if p.suffix in {".py", ".md", ".rst", ".smk", ".yaml"}]
        for path in files:
            for m in CITE.finditer(path.read_text(errors="replace")):
                found.setdefault(m.group(0), path.relative_to(ROOT))
    return found


@pytest.mark.skipif(not PAPER.is_file(), reason=f"paper source not found at {PAPER}")
def test_every_cited_label_exists_in_the_paper():
    labels = set(re.findall(r"\\label\{([^}]*)\}", PAPER.read_text()))
    # a range "eq:a-eq:c" is two citations (CITE stops before "-eq"); "eq:X" is the notes' placeholder
    missing = {cite: str(where) for cite, where in _cited().items()
               if cite not in labels and cite != "eq:X"}
    assert not missing, f"labels not in the paper: {missing}"
