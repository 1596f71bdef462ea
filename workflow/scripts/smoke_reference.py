"""Write the CI reference: the smoke build's tables, copied to ``tests/reference/smoke/``.

``.ci/run`` rebuilds the smoke configuration and compares it with this reference at zero
tolerance (``ringbuckle compare --exact``): every table cell bit-identical. Refresh it after a
change that is meant to move the smoke tables, from a fresh smoke build of the committed code::

    snakemake -j2 --forceall --configfile workflow/config/smoke.yaml
    python workflow/scripts/smoke_reference.py

Copies every table of the pipeline (``pipeline.TABLES``) and ``provenance.json`` (the runs'
parameters, among them the rtol that the declared tolerances read) after checking that the
build is complete and that ``ringbuckle/columns.yaml`` declares every column of every table;
files of an earlier reference that the build no longer writes are removed. Never edit the
reference by hand.
"""

from __future__ import annotations

import argparse
import shutil
import sys
from pathlib import Path

import yaml

from ringbuckle import columns, pipeline

ROOT = Path(__file__).resolve().parents[2]
DEST = ROOT / "tests" / "reference" / "smoke"


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--config", default=str(ROOT / "workflow" / "config" / "smoke.yaml"),
                    help="the smoke configuration (its root holds the build)")
    ap.add_argument("--dest", default=str(DEST), help=f"reference folder (default {DEST.relative_to(ROOT)})")
    args = ap.parse_args(argv)
    cfg = yaml.safe_load(Path(args.config).read_text()) or {}
    layout = pipeline.Layout(str(ROOT / cfg.get("root", "smoke")))
    names = list(pipeline.TABLES) + ["provenance.json"]
    missing = [n for n in names if not Path(layout.result(n)).is_file()]
    if missing:
        print(f"the smoke build is incomplete (run snakemake first): missing {', '.join(missing)}", file=sys.stderr)
        return 2
    problems = columns.check_folder(Path(layout.result("")))
    if problems:
        print("columns.yaml does not match the smoke tables:\n  " + "\n  ".join(problems), file=sys.stderr)
        return 1
    dest = Path(args.dest)
    dest.mkdir(parents=True, exist_ok=True)
    for old in list(dest.glob("*.csv")) + list(dest.glob("*.json")):
        if old.name not in names:
            old.unlink()
    for name in names:
        shutil.copyfile(layout.result(name), dest / name)
    print(f"{dest}: {len(names)} files from {layout.result('')}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
