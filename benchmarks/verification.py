"""Write results/verification.csv outside the pipeline (the pipeline's rule is ``verify_solver``).

The checks live in :mod:`ringbuckle.analysis.verification`; this script only
writes them, stamped with the commit, for a quick look without Snakemake.

Usage: ``python benchmarks/verification.py [--out results/verification.csv]`` (about a minute).
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

import pandas as pd

from ringbuckle.analysis.verification import stamped_csv, verification_rows
from ringbuckle.io import write_text_atomic


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--out", default="results/verification.csv")
    args = ap.parse_args()
    out = Path(args.out)
    out.parent.mkdir(parents=True, exist_ok=True)
    df = pd.DataFrame(verification_rows(log=sys.stdout))
    write_text_atomic(out, stamped_csv(df, "python benchmarks/verification.py"))
    print(f"wrote {out}")


if __name__ == "__main__":
    main()
