"""Regenerate the README's generated sections from the committed tables.

Replaces the text between ``<!-- BEGIN name -->`` and ``<!-- END name -->``
markers in README.md with a Markdown rendering of

* ``claims``: ``results/claims.csv`` (every quantitative claim of the paper),
* ``verification``: ``results/verification.csv`` (``benchmarks/verification.py``),
* ``speed``: ``results/benchmarks/solver.csv`` (``benchmarks/solver.py``),
* ``timing``: per-rule job time of the last full rebuild, from the benchmark
  files in ``logs/benchmarks/`` (:func:`ringbuckle.pipeline.timing`), if present.

Run after the pipeline: ``python workflow/scripts/readme_tables.py``. The
README is never edited by hand between the markers.
"""

from __future__ import annotations

import re
import sys
from pathlib import Path

import pandas as pd

ROOT = Path(__file__).resolve().parents[2]


def md_table(df: pd.DataFrame) -> str:
    cols = list(df.columns)
    out = ["| " + " | ".join(cols) + " |", "|" + "---|" * len(cols)]
    for _, row in df.iterrows():
        cells = [str(row[c]).replace("|", "\\|").replace("\n", " ") for c in cols]
        out.append("| " + " | ".join(cells) + " |")
    return "\n".join(out)


def replace(text: str, name: str, body: str) -> str:
    pat = re.compile(rf"(<!-- BEGIN {name} -->\n).*?(<!-- END {name} -->)", re.S)
    if not pat.search(text):
        raise SystemExit(f"README.md has no {name} markers")
    return pat.sub(lambda m: m.group(1) + body + "\n" + m.group(2), text)


def main() -> int:
    readme = ROOT / "README.md"
    text = readme.read_text()
    claims = pd.read_csv(ROOT / "results" / "claims.csv")
    # a measurement row has no verdict (empty holds): shown as such, left out of the count
    measured = claims["holds"].isna()
    claims["holds"] = claims["holds"].map({True: "yes", False: "**no**"}).where(~measured, "n/a (measurement)")
    n_ok = int((claims["holds"] == "yes").sum())
    body = (f"{n_ok} of {int((~measured).sum())} claims hold at the paper's resolution"
            + (f" ({int(measured.sum())} measurements without a verdict not counted)" if measured.any() else "")
            + " (generated from `results/claims.csv`).\n\n" + md_table(claims))
    text = replace(text, "claims", body)
    ver = ROOT / "results" / "verification.csv"
    if ver.exists():
        text = replace(text, "verification", md_table(pd.read_csv(ver, comment="#")))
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
        text = replace(text, "speed", "\n".join(lines))
    adaptive = ROOT / "results" / "benchmarks" / "adaptive.csv"
    if adaptive.exists() and "<!-- BEGIN adaptive -->" in text:
        a = pd.read_csv(adaptive, comment="#")
        cols = ["case", "rtol", "answer", "vs_fixed", "equal", "cpu_per_unit_t", "steps", "rejected", "h_max"]
        a = a[cols].copy()
        a["cpu_per_unit_t"] = a["cpu_per_unit_t"].map(lambda v: f"{v:.3g}")
        text = replace(text, "adaptive", md_table(a))
    peer = ROOT / "results" / "benchmarks" / "peer.csv"
    if peer.exists() and "<!-- BEGIN peer -->" in text:
        q = pd.read_csv(peer, comment="#")
        q = q[["code", "version", "N", "dt", "sigma_measured", "rel_error", "max_length_error",
               "wall_per_t", "wall_ms_per_step", "wall_ratio"]].copy()
        for c in ("rel_error", "max_length_error"):
            q[c] = q[c].map(lambda v: f"{v:.2e}")
        for c in ("wall_per_t", "wall_ms_per_step", "wall_ratio"):
            q[c] = q[c].map(lambda v: f"{v:.3g}")
        text = replace(text, "peer", md_table(q))
    if (ROOT / "logs" / "benchmarks").is_dir() and "<!-- BEGIN timing -->" in text:
        from ringbuckle.pipeline import timing

        df = timing(str(ROOT))
        df["total_s"] = df["total_s"].round(1)
        df["max_s"] = df["max_s"].round(1)
        text = replace(text, "timing", md_table(df))
    tmp = readme.with_suffix(".md.tmp")
    tmp.write_text(text)
    tmp.replace(readme)
    print(f"README.md: {len(claims)} claims, {n_ok} hold")
    return 0


if __name__ == "__main__":
    sys.exit(main())
