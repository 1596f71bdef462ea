"""The full rebuild of two commits, built in turn (A B A B ...): wall and CPU side by side.

    python benchmarks/rebuild_ab.py --base 2f1206a [--head HEAD] [--rounds 2] [--out results/benchmarks/rebuild.csv]

Each commit is cloned from this repository into a temporary directory; its numba kernels are
compiled by one short run of every scheme first (a fresh clone's first build would otherwise
include the compilation); then ``snakemake -j2 --forceall -q`` runs in each clone in turn,
``--rounds`` times, with ``PYTHONPATH`` set to the clone's ``src``. Wall is measured around the
snakemake process; CPU is its ``getrusage`` children time (user + system of snakemake and
every job it started). This machine's speed drifts by up to 25 % between builds minutes apart,
so only the alternating order compares: the table holds every build, in the order run.
About 3-4 min per build on a 2-core machine.
"""

from __future__ import annotations

import argparse
import os
import resource
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "benchmarks"))
from benchtable import write_table  # noqa: E402

WARM = [["--scheme", "bdf2"], ["--scheme", "rattle"], ["--scheme", "trapezoidal"],
        ["--rtol", "1e-2", "--save-dt", "0.01"], ["--rtol", "1e-2", "--dense", "--dt-max", "0.002"]]


def _env(clone: Path) -> dict:
    env = dict(os.environ, PYTHONPATH=str(clone / "src"), OPENBLAS_NUM_THREADS="1", MPLBACKEND="Agg")
    return env


def prepare(commit: str, where: Path) -> tuple[Path, str]:
    """A clone of ``commit`` in ``where``, its kernels compiled; returns (path, full sha)."""
    clone = where / commit.replace("/", "_")
    subprocess.run(["git", "clone", "-q", str(ROOT), str(clone)], check=True)
    subprocess.run(["git", "-C", str(clone), "checkout", "-q", commit], check=True)
    sha = subprocess.run(["git", "-C", str(clone), "rev-parse", "HEAD"], check=True, capture_output=True,
                         text=True).stdout.strip()
    for extra in WARM:      # the trapezoidal rule's noise run fails (status 1) early: compiled all the same
        done = subprocess.run([sys.executable, "-m", "ringbuckle", "simulate", "--pressure", "8", "--t-end", "0.05",
                               "--quiet", "--out", str(where / "warm.npz"), *extra], env=_env(clone),
                              capture_output=True, text=True)
        if extra[-3:] == ["--dense", "--dt-max", "0.002"] and done.returncode == 2 and "--dense" in done.stderr:
            continue        # a commit from before dense output (session 8): nothing to compile
        if done.returncode not in (0, 1):
            raise SystemExit(f"rebuild_ab: warm-up run failed in {clone}: {done.stderr.strip()[-300:]}")
    return clone, sha


def build(clone: Path) -> tuple[float, float]:
    """(wall s, CPU s) of one forced full build in ``clone``."""
    before = resource.getrusage(resource.RUSAGE_CHILDREN)
    t0 = time.perf_counter()
    subprocess.run(["snakemake", "-j2", "--forceall", "-q"], cwd=clone, env=_env(clone), check=True,
                   stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    wall = time.perf_counter() - t0
    after = resource.getrusage(resource.RUSAGE_CHILDREN)
    cpu = (after.ru_utime - before.ru_utime) + (after.ru_stime - before.ru_stime)
    return wall, cpu


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--base", required=True, help="the commit to compare against (A)")
    ap.add_argument("--head", default="HEAD", help="the commit measured (B; default HEAD)")
    ap.add_argument("--rounds", type=int, default=2, help="builds of each commit, alternating (default 2)")
    ap.add_argument("--out", default=str(ROOT / "results" / "benchmarks" / "rebuild.csv"))
    args = ap.parse_args(argv)
    if args.rounds < 1:
        ap.error("--rounds must be >= 1")
    rows = []
    with tempfile.TemporaryDirectory(prefix="rebuild_ab_") as tmp:
        clones = {label: prepare(commit, Path(tmp)) for label, commit in (("base", args.base), ("head", args.head))}
        for r in range(args.rounds):
            for label in ("base", "head"):
                clone, sha = clones[label]
                wall, cpu = build(clone)
                rows.append({"order": len(rows) + 1, "round": r + 1, "code": label, "commit": sha[:12],
                             "wall_s": wall, "cpu_s": cpu})
                print(f"{label} {sha[:12]} round {r + 1}: {wall:.1f} s wall, {cpu:.1f} s CPU", flush=True)
    mean = {c: [sum(x[k] for x in rows if x["code"] == c) / args.rounds for k in ("wall_s", "cpu_s")]
            for c in ("base", "head")}
    for k, name in ((0, "wall"), (1, "CPU")):
        print(f"{name}: head/base = {mean['head'][k] / mean['base'][k]:.3f}")
    write_table(args.out, rows, ["order", "round", "code", "commit", "wall_s", "cpu_s"],
                note=f"snakemake -j2 --forceall, alternating; head/base wall {mean['head'][0] / mean['base'][0]:.3f}, "
                     f"CPU {mean['head'][1] / mean['base'][1]:.3f}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
