"""``ringbuckle compare``: two result folders agree iff every cell is within |a-b| <= atol + rtol|b|.

The references are the perturbations the tests make themselves: a value moved by a known
relative amount k * rtol must fail for k > 1 and pass for k < 1 (factors 10 and 0.1 leave a
margin of 10 on either side of the boundary, far above the round-off of printing 10-17
significant digits); a deleted row or file must be named.
"""

import csv
import json
import shutil
import subprocess
import sys
from pathlib import Path

import pytest

from ringbuckle import columns
from ringbuckle.tools import compare
from ringbuckle.cli import main

RESULTS = Path(__file__).resolve().parents[1] / "results"
RTOL, ATOL = compare.DEFAULT_RTOL, compare.DEFAULT_ATOL


def _write_csv(path, header, rows, comment=None):
    path.parent.mkdir(parents=True, exist_ok=True)
    with open(path, "w", newline="") as fh:
        if comment:
            fh.write(f"# {comment}\n")
        w = csv.writer(fh, lineterminator="\n")
        w.writerow(header)
        w.writerows(rows)


def _folder(root, sigma=2.2345, lam=-9.677, wall=3.1, newton=26131, comment="commit abc on x86_64",
            drop_row=False, nan_cell="nan"):
    """A small results folder: a per-run table, a time series, a benchmark table and provenance.json."""
    _write_csv(root / "growth_rates.csv", ["n", "P", "sigma_measured", "N", "run", "status", "contact_time"],
               [[3, 8.7, sigma, 256, "mode_P8.7_N256", "completed", nan_cell],
                [2, 3.5, 1.0942, 256, "mode_P3.5_N256", "completed", ""]])
    series = [[3, 8.7, t, s, lam + (0 if (t, s) == (0.5, 0.0) else t + s), "mode_P8.7_N256"]
              for t in (0.5, 1.0) for s in (0.0, 0.5)]
    if drop_row:
        del series[2]
    _write_csv(root / "lambda.csv", ["n", "P", "t", "s", "lam_num", "run"], series)
    _write_csv(root / "runs.csv", ["run", "steps", "newton_iterations", "factorizations"],
               [["mode_P8.7_N256", 6000, newton, 743]])
    _write_csv(root / "benchmarks" / "solver.csv", ["method", "N", "median_ms", "max_diff"],
               [["banded-newton", 256, 1.3, 0.0]], comment=comment)
    (root / "provenance.json").write_text(json.dumps(
        {"config_hash": "26f0", "runs": {"mode_P8.7_N256": {"wall_time": wall, "params": {"pressure": 8.7}}},
         "platform": "Linux-x86_64"}))
    return root


def _compare(capsys, a, b, *extra):
    code = main(["compare", str(a), str(b), *extra])
    return code, capsys.readouterr().out


def test_identical_folders_agree(tmp_path, capsys):
    a, b = _folder(tmp_path / "a"), _folder(tmp_path / "b")
    code, out = _compare(capsys, a, b)
    assert code == 0, out
    assert "AGREE: 5 of 5 files agree" in out  # 4 tables (one in a sub-folder) + 1 JSON


def test_perturbation_beyond_tolerance_fails_and_is_named(tmp_path, capsys):
    sigma = 2.2345
    b = _folder(tmp_path / "b", sigma=sigma)
    a = _folder(tmp_path / "a", sigma=sigma * (1 + 10 * RTOL))  # 10x the tolerance
    code, out = _compare(capsys, a, b)
    assert code == 1
    line = next(ln for ln in out.splitlines() if "differs:" in ln)
    assert "FAIL growth_rates.csv" in out and "sigma_measured" in line and "run=mode_P8.7_N256" in line
    rel = float(line.split("rel ")[1].split()[0])
    assert rel == pytest.approx(10 * RTOL, rel=1e-3)  # the reported relative difference is the one made


def test_perturbation_within_tolerance_passes(tmp_path, capsys):
    sigma = 2.2345
    b = _folder(tmp_path / "b", sigma=sigma)
    a = _folder(tmp_path / "a", sigma=sigma * (1 + 0.1 * RTOL))
    code, out = _compare(capsys, a, b)
    assert code == 0, out
    assert "worst sigma_measured" in out  # reported as the table's worst difference, not a failure
    # ... and a tighter tolerance turns the same difference into a failure
    assert _compare(capsys, a, b, "--rtol", str(0.01 * RTOL))[0] == 1


def test_absolute_tolerance_next_to_zero(tmp_path, capsys):
    # the sample t = 0.5, s = 0 holds lam itself: next to zero it is judged by atol (rtol*|b| = 0)
    b = _folder(tmp_path / "b", lam=0.0)
    a = _folder(tmp_path / "a", lam=0.1 * ATOL)
    assert _compare(capsys, a, b)[0] == 0
    a2 = _folder(tmp_path / "a2", lam=10 * ATOL)
    code, out = _compare(capsys, a2, b)
    assert code == 1 and "lam_num at run=mode_P8.7_N256, t=0.5, s=0" in out


def test_nan_equals_nan_but_not_a_number(tmp_path, capsys):
    b = _folder(tmp_path / "b", nan_cell="nan")
    assert _compare(capsys, _folder(tmp_path / "a", nan_cell="nan"), b)[0] == 0
    code, out = _compare(capsys, _folder(tmp_path / "a2", nan_cell="2.5"), b)
    assert code == 1 and "contact_time" in out


def test_missing_row_and_table_are_named(tmp_path, capsys):
    b = _folder(tmp_path / "b")
    a = _folder(tmp_path / "a", drop_row=True)  # the sample t = 1, s = 0 is gone
    (a / "runs.csv").unlink()
    code, out = _compare(capsys, a, b)
    assert code == 1
    assert "1 row(s) only in B: run=mode_P8.7_N256, t=1, s=0" in out
    assert "FAIL runs.csv (missing)" in out and "only in B" in out
    # the remaining samples of the series are still matched to each other: no value differences
    assert "lam_num" not in out


def test_strip_run_id_pairs_runs_that_differ_only_in_a_suffix(tmp_path, capsys):
    # the adaptive build names its runs ..._rtol1e-05: without stripping, every row is unmatched
    b = _folder(tmp_path / "b")
    a = _folder(tmp_path / "a")
    for name in ("growth_rates.csv", "lambda.csv", "runs.csv"):
        path = a / name
        path.write_text(path.read_text().replace("mode_P8.7_N256", "mode_P8.7_N256_rtol1e-05"))
    code, out = _compare(capsys, a, b)
    assert code == 1 and "row(s) only in B: run=mode_P8.7_N256" in out
    code, out = _compare(capsys, a, b, "--strip-run-id", "_rtol[^_]*$")
    assert code == 0, out
    # a value difference is still found once rows are paired
    path = a / "growth_rates.csv"
    path.write_text(path.read_text().replace("2.2345", "2.3"))
    code, out = _compare(capsys, a, b, "--strip-run-id", "_rtol[^_]*$")
    assert code == 1 and "sigma_measured" in out


def test_extra_table_is_named(tmp_path, capsys):
    b = _folder(tmp_path / "b")
    a = _folder(tmp_path / "a")
    _write_csv(a / "new.csv", ["x"], [[1]])
    code, out = _compare(capsys, a, b)
    assert code == 1 and "FAIL new.csv (extra)" in out


def test_comment_lines_and_cost_columns_do_not_fail(tmp_path, capsys):
    # another machine: other provenance comment, 5 % more Newton iterations, other wall times
    b = _folder(tmp_path / "b")
    a = _folder(tmp_path / "a", comment="commit def on aarch64", newton=int(26131 * 1.05), wall=9.9)
    code, out = _compare(capsys, a, b)
    assert code == 0, out
    assert "(not failing) newton_iterations" in out and "(not failing) runs.mode_P8.7_N256.wall_time" in out
    code, out = _compare(capsys, a, b, "--strict-cost")
    assert code == 1 and "FAIL runs.csv" in out and "FAIL provenance.json" not in out  # wall_time: --ignore


def test_json_value_and_key_differences(tmp_path, capsys):
    b = _folder(tmp_path / "b")
    a = _folder(tmp_path / "a")
    d = json.loads((a / "provenance.json").read_text())
    d["runs"]["mode_P8.7_N256"]["params"]["pressure"] = 8.8
    del d["config_hash"]
    (a / "provenance.json").write_text(json.dumps(d))
    code, out = _compare(capsys, a, b)
    assert code == 1
    assert "runs.mode_P8.7_N256.params.pressure: A=8.8 B=8.7" in out
    assert "1 key(s) only in B: config_hash" in out


@pytest.mark.parametrize("args, message", [
    (["{a}", "{tmp}/nope"], "no such folder"),
    (["{a}", "{a}/growth_rates.csv"], "not a folder"),
    (["{a}", "{a}", "--rtol=-1e-6"], "must be finite and >= 0"),
    (["{a}", "{a}", "--atol", "nan"], "must be finite and >= 0"),
    (["{a}", "{a}", "--strip-run-id", "_rtol("], "not a regular expression"),
])
def test_bad_input_one_line_exit_2(tmp_path, args, message):
    a = _folder(tmp_path / "a")
    argv = [x.format(a=a, tmp=tmp_path) for x in args]
    r = subprocess.run([sys.executable, "-m", "ringbuckle", "compare", *argv], capture_output=True, text=True,
                       timeout=60)
    assert r.returncode == 2
    assert message in r.stderr and len(r.stderr.strip().splitlines()) == 1 and "Traceback" not in r.stderr


@pytest.fixture(scope="module")
def real_copy(tmp_path_factory):
    if not (RESULTS / "growth_rates.csv").exists():
        pytest.skip("no results/ in this checkout")
    root = tmp_path_factory.mktemp("real")
    return shutil.copytree(RESULTS, root / "results")


def _change_cell(path, row, column, factor):
    lines = path.read_text().splitlines(keepends=True)
    k = sum(1 for ln in lines if ln.startswith("#"))
    rows = list(csv.reader(lines[k:]))
    j = rows[0].index(column)
    old = float(rows[row + 1][j])
    rows[row + 1][j] = repr(old * factor)
    with open(path, "w", newline="") as fh:
        fh.writelines(lines[:k])
        csv.writer(fh, lineterminator="\n").writerows(rows)
    return dict(zip(rows[0], rows[row + 1])), len(rows) - 1


@pytest.mark.slow  # two comparisons of the whole 5 MB results/ folder
def test_real_results_copy(real_copy, tmp_path, capsys):
    code, out = _compare(capsys, real_copy, RESULTS)
    assert code == 0, out  # a copy agrees with its original, every table and provenance.json
    changed = shutil.copytree(real_copy, tmp_path / "changed")
    row, n_rows = _change_cell(changed / "amplitude.csv", 100, "alpha_num", 1 + 10 * RTOL)
    # the uniform tolerance of before the column metadata (--rtol 1e-6 for every float column)
    code, out = _compare(capsys, changed, RESULTS, "--rtol", str(RTOL))
    assert code == 1
    fails = [ln for ln in out.splitlines() if ln.startswith("FAIL")]
    assert fails == [f"FAIL amplitude.csv ({n_rows} rows)"]  # that table alone
    line = next(ln for ln in out.splitlines() if "differs:" in ln)
    assert "alpha_num" in line and f"run={row['run']}" in line and f"t={float(row['t']):.9g}" in line
    # the declared tolerance: alpha_num is judged at its run's rtol (1e-5 for this adaptive run),
    # so 10x that fails and 0.1x passes (the same margins of 10 as above)
    spec = columns.default().get("amplitude.csv", "alpha_num")
    rtol = spec.factor * (compare.run_rtols(RESULTS).get(row["run"]) or columns.default().fixed_step_rtol)
    for factor, expected in ((10, 1), (0.1, 0)):
        again = shutil.copytree(real_copy, tmp_path / f"declared{factor}")
        _change_cell(again / "amplitude.csv", 100, "alpha_num", 1 + factor * rtol)
        code, out = _compare(capsys, again, RESULTS)
        assert code == expected, out
    assert "FAIL amplitude.csv" in _compare(capsys, again, RESULTS, "--exact")[1]  # 0.1 x rtol: not bit-identical
