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


# -- the column metadata (ringbuckle/columns.yaml) and the declared tolerances --------------

REFERENCE = Path(__file__).resolve().parent / "reference" / "smoke"


def _declared_folders():
    return [d for d in (RESULTS, REFERENCE) if (d / "runs.csv").is_file()]


def test_metadata_declares_every_table_of_the_pipeline():
    from ringbuckle import pipeline

    meta = columns.default()
    assert set(meta.tables()) == set(pipeline.TABLES) | set(pipeline.OPT_IN_TABLES)  # no table missing, none stale


@pytest.mark.parametrize("folder", _declared_folders(), ids=lambda p: p.parent.name + "/" + p.name)
def test_metadata_declares_every_column_and_nothing_else(folder):
    # the tables as a build wrote them (results/: the paper build; tests/reference/smoke: the
    # smoke build, same builders): a column added by a builder and not declared fails here
    assert columns.check_folder(folder) == []


@pytest.mark.parametrize("folder", _declared_folders(), ids=lambda p: p.parent.name + "/" + p.name)
def test_rows_are_matched_on_declared_keys_only(folder):
    # compare matches the rows of a declared table on declared keys only (judged exactly, never
    # with a tolerance), and every table has at least one (else rows pair by position alone)
    meta = columns.default()
    for table in meta.tables():
        if table in meta.opt_in_tables and not (folder / table).is_file():
            continue                  # built by its named target only (snakemake geometric)
        header, rows = compare.read_table(folder / table)
        cols = compare.match_columns(header, meta.columns(table), header)
        assert cols, f"{table}: no key column to match rows on"
        for c in cols:
            assert meta.get(table, c).kind == "key", f"{table}: rows matched on {c}, declared {meta.get(table, c)}"


def test_metadata_rejects_bad_declarations(tmp_path):
    good = {"tables": {"a.csv": {"columns": {"x": {"kind": "float", "tol": "run", "digits": 3}}}}}
    assert columns.Metadata(good).get("a.csv", "x").tol == "run"
    bad = [({"kind": "number"}, "needs a kind"), ({"kind": "float"}, "needs tol"),
           ({"kind": "count", "tol": 1e-3}, "only float columns"), ({"kind": "float", "tol": "loose"}, "tol must"),
           ({"kind": "float", "tol": "run", "digits": 0}, "digits"), ({"kind": "key", "tolerance": 1}, "unknown field"),
           (None, "not in common")]
    for spec, message in bad:
        with pytest.raises(ValueError, match=message):
            columns.Metadata({"tables": {"a.csv": {"columns": {"x": spec}}}})


def test_format_value_rounds_to_the_declared_digits():
    # t_visible: 3 digits (moves by up to 1.2 % between fixed and adaptive steps at rtol 1e-2)
    assert columns.format_value("experiment.csv", "t_visible", 0.07223607349) == "0.0722"
    assert columns.format_value("experiment.csv", "t_visible", "0.07223607349") == "0.0722"
    assert columns.format_value("runs.csv", "contact_time", 2.6324) == "2.63"
    assert columns.format_value("runs.csv", "pressure", 104.6674286) == "104.6674286"  # an input: as given
    assert columns.format_value("claims.csv", "tolerance", "1.12345e-03") == "0.00112"
    assert columns.format_value("claims.csv", "tolerance", "1.12e-03") == "1.12e-03"  # 3 digits: as written
    assert [columns.significant_digits(t) for t in ("1.12e-03", "0.00064", "120", "0.50", "0")] == [3, 2, 2, 2, 1]
    assert columns.format_value("claims.csv", "tolerance", "same sign (rise > 0)") == "same sign (rise > 0)"
    assert columns.format_value("nope.csv", "x", 1.23456789) == "1.23456789"


def _noise_folder(root, t_visible=0.25, n_observed=4, status="completed", rtol=0.01, event_s=1.5,
                  holds="True", measured="1.0"):
    """A folder of declared tables: an adaptive noise run (rtol 1e-2) and a fixed-step one."""
    runs = {"noise_a": rtol, "noise_f": None}
    _write_csv(root / "loading_rate.csv", ["P_f", "tau", "seed", "n_observed", "t_visible", "status", "run"],
               [[32, 0.001, 0, n_observed, t_visible, status, "noise_a"], [32, 0.001, 1, 4, 0.25, "contact", "noise_f"]])
    _write_csv(root / "coarsening_events.csv", ["P", "seed", "kind", "t", "s", "run"],
               [[64, 0, "merge", 0.164, event_s, "noise_f"]])
    _write_csv(root / "claims.csv", ["claim", "measured", "holds"], [["a claim", measured, holds]])
    (root / "provenance.json").write_text(json.dumps(
        {"runs": {rid: {"params": {"rtol": r}} for rid, r in runs.items()}}))
    return root


def test_float_column_judged_at_the_rtol_of_its_run(tmp_path, capsys):
    # t_visible is declared tol: run, factor 2: the adaptive run (rtol 1e-2) at 2e-2, the
    # fixed-step run at 2 x 1e-6; changes of 0.1x and 10x those tolerances pass and fail
    b = _noise_folder(tmp_path / "b")
    assert _compare(capsys, _noise_folder(tmp_path / "a1", t_visible=0.25 * (1 + 0.1 * 2e-2)), b)[0] == 0
    code, out = _compare(capsys, _noise_folder(tmp_path / "a2", t_visible=0.25 * (1 + 10 * 2e-2)), b)
    assert code == 1 and "t_visible at run=noise_a" in out and "2 x rtol of the run" in out
    a3 = _noise_folder(tmp_path / "a3")
    path = a3 / "loading_rate.csv"
    path.write_text(path.read_text().replace("0.25,contact", f"{0.25 * (1 + 10 * 2e-6)!r},contact"))
    code, out = _compare(capsys, a3, b)  # the same relative change as a1's, 100x above a fixed run's tol
    assert _compare(capsys, a3, b)[0] == 1 and "t_visible at run=noise_f" in out
    a4 = _noise_folder(tmp_path / "a4")
    path = a4 / "loading_rate.csv"
    path.write_text(path.read_text().replace("0.25,contact", f"{0.25 * (1 + 0.1 * 2e-6)!r},contact"))
    assert _compare(capsys, a4, b)[0] == 0


def test_counts_statuses_verdicts_are_exact_at_any_tolerance(tmp_path, capsys):
    b = _noise_folder(tmp_path / "b")
    for kw, column in (({"n_observed": 5}, "n_observed"), ({"status": "contact"}, "status"),
                       ({"holds": "False"}, "holds")):
        a = _noise_folder(tmp_path / column, **kw)
        code, out = _compare(capsys, a, b, "--rtol", "0.5")  # a uniform 50 % leaves counts exact
        assert code == 1 and f"differs: {column}" in out and "[tol: exact]" in out


def test_chaotic_columns_are_marked_not_loosened(tmp_path, capsys):
    b = _noise_folder(tmp_path / "b")
    a = _noise_folder(tmp_path / "a", event_s=1.5 * (1 + 10 * 1e-6))  # a merger position, fixed-step run
    code, out = _compare(capsys, a, b)
    assert code == 1 and "FAIL coarsening_events.csv" in out
    assert "[chaotic by design]" in out and "(chaotic by design: coarsening_events.csv)" in out
    # a moved crest position is a value difference of the same event, not a row only in one side
    assert "differs: s at run=noise_f, t=0.164" in out and "only in" not in out


def test_exact_is_bit_identical_cost_columns_included(tmp_path, capsys):
    import numpy as np

    b = _folder(tmp_path / "b")
    a = _folder(tmp_path / "a", sigma=float(np.nextafter(2.2345, 3.0)))  # one ulp: rel 2e-16
    assert _compare(capsys, a, b)[0] == 0
    code, out = _compare(capsys, a, b, "--exact")
    assert code == 1 and "differs: sigma_measured" in out and "[tol: exact]" in out
    a2 = _folder(tmp_path / "a2", newton=26132)  # one Newton iteration more: a cost, counted at --exact
    assert _compare(capsys, a2, b)[0] == 0
    code, out = _compare(capsys, a2, b, "--exact")
    assert code == 1 and "differs: newton_iterations" in out
    assert _compare(capsys, b, b, "--exact")[0] == 0  # a folder is bit-identical with itself


def test_table_without_run_column_takes_the_largest_run_rtol(tmp_path, capsys):
    # mode_statistics_summary's median_t_visible: no run column, so 2 x the largest rtol (1e-2)
    b, a = _noise_folder(tmp_path / "b"), _noise_folder(tmp_path / "a")
    _write_csv(b / "mode_statistics_summary.csv", ["variant", "P", "median_t_visible"], [["main", 32, 0.25]])
    _write_csv(a / "mode_statistics_summary.csv", ["variant", "P", "median_t_visible"], [["main", 32, 0.2505]])
    code, out = _compare(capsys, a, b)
    assert code == 0 and "largest run rtol = 0.02" in out
    _write_csv(a / "mode_statistics_summary.csv", ["variant", "P", "median_t_visible"], [["main", 32, 0.3]])
    assert _compare(capsys, a, b)[0] == 1


@pytest.mark.parametrize("make, message", [
    (lambda t: (t / "e1", t / "e2"), "nothing to compare"),
    (lambda t: (_folder(t / "a"), t / "src"), "no *.csv or *.json file in common"),
])
def test_empty_or_unrelated_folders_are_bad_input(tmp_path, make, message):
    a, b = make(tmp_path)
    for d in (a, b):
        d.mkdir(exist_ok=True)
    (tmp_path / "src" / "module.py").write_text("x = 1\n") if (tmp_path / "src").is_dir() else None
    r = subprocess.run([sys.executable, "-m", "ringbuckle", "compare", str(a), str(b)], capture_output=True,
                       text=True, timeout=60)
    assert r.returncode == 2 and message in r.stderr and len(r.stderr.strip().splitlines()) == 1
    assert "AGREE" not in r.stdout


def test_the_repository_figures_against_src_is_bad_input():
    # issue 23's case: two folders of the checkout that hold no table ("AGREE: 0 of 0" before)
    root = RESULTS.parent
    r = subprocess.run([sys.executable, "-m", "ringbuckle", "compare", str(root / "figures"), str(root / "src")],
                       capture_output=True, text=True, timeout=60)
    assert r.returncode == 2 and "nothing to compare" in r.stderr and r.stdout == ""


def test_exact_with_a_tolerance_and_bad_metadata_are_bad_input(tmp_path):
    a = _folder(tmp_path / "a")
    (tmp_path / "bad.yaml").write_text("tables: [1, 2]\n")
    for extra, message in ((["--exact", "--rtol", "1e-6"], "--exact is zero tolerance"),
                           (["--columns", str(tmp_path / "bad.yaml")], "no 'tables' mapping"),
                           (["--columns", str(tmp_path / "none.yaml")], "cannot read column metadata"),
                           (["--show", "-1"], "must be >= 0")):
        r = subprocess.run([sys.executable, "-m", "ringbuckle", "compare", str(a), str(a), *extra],
                           capture_output=True, text=True, timeout=60)
        assert r.returncode == 2 and message in r.stderr and len(r.stderr.strip().splitlines()) == 1, r.stderr


def test_text_restating_judged_numbers_is_reported_not_failing(tmp_path, capsys):
    # a claim's measured text restates numbers judged in their own tables; its verdict is exact
    b = _noise_folder(tmp_path / "b")
    a = _noise_folder(tmp_path / "a", measured="1.01")
    code, out = _compare(capsys, a, b)
    assert code == 0 and "(not failing) measured" in out
    assert _compare(capsys, a, b, "--exact")[0] == 1
