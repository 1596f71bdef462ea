"""The paper build with Newton at the rounding floor against the committed build: does the physics move?

Usage: ``python benchmarks/newton_build.py [--config workflow/config/paper.yaml] [--keep DIR]``.

Issue 25 asks that Newton's tolerance rule (``integrate/newton.py``: error-controlled runs stop
Newton at a fraction of their own error tolerance, then project onto the constraint) leave the
tables' physics where it was. This script answers with a whole build, not a sample of runs:

1. it clones the repository's HEAD (a clean commit) into a temporary folder;
2. it runs ``snakemake -j2 --forceall`` there with ``newton.TOLERANCE_RULE = False``, set in every
   job by a ``sitecustomize`` module on ``PYTHONPATH`` (Python imports it at start-up, so the
   Snakefile's process and each job's process get it, and nothing in the package changes): every
   Newton solve iterates to the rounding floor, the rule of before;
3. it compares that build's ``results/`` with this checkout's ``results/`` (built by the same
   commit with the rule on) by ``ringbuckle compare`` at the tolerances ``columns.yaml`` declares
   for each column (a run's rtol times a factor for σ, α(t) and times; counts, statuses and every
   ``holds`` exactly), and prints its verdict.

The floor build's run ids and hashes equal the committed ones (the switch is not a run
parameter), so its folder must never be mixed with a real build's: it lives in a temporary folder
and is deleted unless ``--keep`` is given. Cost: one full build (about 3.5 min on 2 cores).
"""

from __future__ import annotations

import argparse
import os
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
SITECUSTOMIZE = """\
# written by benchmarks/newton_build.py: Newton at the rounding floor in every process of this build
import ringbuckle.integrate.newton as _newton
_newton.TOLERANCE_RULE = False
"""


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--config", default="workflow/config/paper.yaml")
    ap.add_argument("--keep", type=Path, help="keep the floor build in this folder (default: a temporary one)")
    args = ap.parse_args(argv)
    head = subprocess.run(["git", "-C", str(ROOT), "rev-parse", "HEAD"], capture_output=True, text=True,
                          check=True).stdout.strip()
    work = args.keep or Path(tempfile.mkdtemp(prefix="newton_build_"))
    clone = work / "repo"
    subprocess.run(["git", "clone", "-q", str(ROOT), str(clone)], check=True)
    subprocess.run(["git", "-C", str(clone), "checkout", "-q", head], check=True)
    hook = work / "hook"
    hook.mkdir(exist_ok=True)
    (hook / "sitecustomize.py").write_text(SITECUSTOMIZE)
    env = dict(os.environ, PYTHONPATH=os.pathsep.join([str(hook), str(clone / "src")]))
    t0 = time.perf_counter()
    build = subprocess.run(["snakemake", "-j2", "--forceall", "--quiet", "--configfile", args.config],
                           cwd=clone, env=env)
    wall = time.perf_counter() - t0
    print(f"floor build of {head[:7]}: exit {build.returncode}, {wall:.0f} s wall")
    if build.returncode:
        return build.returncode
    cmp = subprocess.run([sys.executable, "-m", "ringbuckle", "compare", str(ROOT / "results"),
                          str(clone / "results")])
    print(f"compare (declared tolerances) committed vs floor build: exit {cmp.returncode}")
    return cmp.returncode


if __name__ == "__main__":
    sys.exit(main())
