"""The figures draw the data they say they draw.

Each test builds a small table by hand (the independent reference: the rows it wrote),
draws the figure, and reads back what was drawn: which run a curve comes from, its status
label, the data selection (by run id, not by parameters two runs share).
"""

import numpy as np
import pandas as pd
import pytest

from ringbuckle.plotting import style

style.style()


# ------------------------------------------------------------------ Fig. 10
def _length_rows(run, P, N, dt, t, err, status, panel, contact=np.nan):
    return pd.DataFrame({"P": P, "N": N, "dt": dt, "panel": panel, "t": t, "rel_length_error": err,
                         "run": run, "status": status, "contact_time": contact, "t_last": t[-1]})


LENGTH_CONFIG = {"resolution": {"nodes": 256, "dt": 1e-3},
                 "length": {"pressures": [8, 128], "resolution_pressure": 128,
                            "resolutions": [{"nodes": 128, "dt": 5e-3}, {"nodes": 256, "dt": 1e-3}]}}


def _length_table():
    t1, t2, t3 = np.linspace(0, 0.63, 8), np.linspace(0, 0.189, 5), np.linspace(0, 0.19, 4)
    # the P = 128 run of panel (a) (to contact) and the one of panel (b) share (P, N, dt):
    # the completed one sorts first, as in the committed table that joined them
    return pd.concat([
        _length_rows("r128_T0.189", 128, 256, 1e-3, t2, np.full(5, 2e-16), "completed", "b"),
        _length_rows("r128_T0.63", 128, 256, 1e-3, t1, np.zeros(8), "contact", "a", contact=0.193),
        _length_rows("r8", 8, 256, 1e-3, t1 * 4, np.zeros(8), "contact", "a", contact=2.63),
        _length_rows("r128_N128", 128, 128, 5e-3, t3, np.zeros(4), "completed", "b"),
    ], ignore_index=True)


def test_fig10_selects_each_run_by_id():
    from ringbuckle.plotting.length import length_series

    series = length_series(_length_table(), LENGTH_CONFIG)
    a = {lab: g["run"].unique().tolist() for lab, g in series["a"]}
    b = {lab: g["run"].unique().tolist() for lab, g in series["b"]}
    # one run per curve, and each label carries that run's own status
    assert a == {"P = 8: contact at t = 2.63": ["r8"], "P = 128: contact at t = 0.193": ["r128_T0.63"]}
    assert b == {"N = 128, Δt = 0.005: completed, $t_{end}$ = 0.19": ["r128_N128"],
                 "N = 256, Δt = 0.001: completed, $t_{end}$ = 0.189": ["r128_T0.189"]}
    assert [len(g) for _, g in series["a"]] == [8, 8]


def test_fig10_draws_every_run_with_its_own_zero_row():
    from ringbuckle.plotting.length import FLOOR, fig10

    fig = fig10({"length_error": _length_table()}, LENGTH_CONFIG)
    ax_b = fig.axes[1]
    lines = {ln.get_label(): ln for ln in ax_b.get_lines() if not ln.get_label().startswith("_")}
    zeros = lines["N = 128, Δt = 0.005: completed, $t_{end}$ = 0.19"]
    other = lines["N = 256, Δt = 0.001: completed, $t_{end}$ = 0.189"]
    # x is t itself (not t/t_end): the table's times, unscaled
    np.testing.assert_array_equal(zeros.get_xdata(), np.linspace(0, 0.19, 4))
    # the all-zero N = 128 run sits on a row no other run uses, so it is not hidden
    ydata = np.asarray(zeros.get_ydata())
    assert np.all(ydata == ydata[0]) and ydata[0] <= FLOOR
    assert ydata[0] not in np.asarray(other.get_ydata())


def test_fig10_without_panel_column_says_so():
    from ringbuckle.plotting.length import fig10

    with pytest.raises(ValueError, match="panel"):
        fig10({"length_error": _length_table().drop(columns="panel")}, LENGTH_CONFIG)


class _FakeRun:
    """A run as tabulate_length sees it: an id, a spec and a result (a circle of 16 nodes)."""

    def __init__(self, rid, P, N):
        s = np.linspace(0, 2 * np.pi, N, endpoint=False)
        self.rid, self.spec = rid, {"pressure": P, "nodes": N, "dt": 1e-3}
        x, y = np.sin(s)[None], -np.cos(s)[None]
        self.result = type("R", (), {"x": x, "y": y, "t": np.array([0.0])})()

    def base(self):
        return {"run": self.rid, "status": "completed", "contact_time": np.nan, "t_last": 0.0}


def test_length_table_says_which_panel_draws_each_run():
    from ringbuckle.analysis.tables import tabulate_length

    # the group order of the plan: the length.pressures runs (a), then the resolutions (b);
    # "shared" is listed in both, as the same spec would be
    runs = [_FakeRun("p8", 8, 16), _FakeRun("shared", 128, 16), _FakeRun("n128", 128, 8),
            _FakeRun("shared", 128, 16)]
    df = tabulate_length(runs, LENGTH_CONFIG)["length_error"]
    assert dict(zip(df["run"], df["panel"])) == {"p8": "a", "shared": "ab", "n128": "b"}


# ------------------------------------------------------------------ Fig. 11
LONG_CONFIG = {"long_time": {"nodes": 64, "dt": 5e-3, "alpha0": 0.01}}


def _series(mode2=True):
    t = np.linspace(0, 10, 51)
    rows = []
    for scheme in ("bdf2", "nondissipative"):
        for n, dp in ((2, 0.1), (3, 0.1)):
            g = {"run": f"{scheme}{n}", "status": "contact" if n == 3 else "completed", "scheme": scheme,
                 "n": n, "delta_pressure": dp, "nodes": 64, "t": t, "alpha": 0.01 + 0.01 * np.sin(t) ** 2,
                 "alpha_theory": 0.01 + 0.01 * np.sin(t) ** 2, "energy_change": -3e-7 * np.sin(t) ** 2}
            if mode2:
                g["mode2_amplitude"] = 1e-14 * np.exp(3.5 * t)
            rows.append(pd.DataFrame(g))
    return pd.concat(rows, ignore_index=True)


def test_fig11_draws_the_mode2_amplitude_and_states_scales_in_words():
    from ringbuckle.plotting.long_time import fig11

    fig = fig11({"series": _series()}, LONG_CONFIG)
    twins = [ax for ax in fig.axes if ax.get_yscale() == "log"]
    assert len(twins) == 1          # only the n = 3 case: for n = 2, mode 2 is the orbit itself
    drawn = [ln.get_ydata() for ln in twins[0].get_lines()]
    np.testing.assert_array_equal(drawn[0], 1e-14 * np.exp(3.5 * np.linspace(0, 10, 51)))
    # the growth reference e^{sigma_2 t} with sigma_2 of eq:Sigma at P = 8.1 (sqrt(12.95 ...) = 3.5)
    from ringbuckle.theory import linear
    assert f"{np.sqrt(linear.sigma2(2, 8.1)):.2g}" in twins[0].get_ylabel()
    labels = {t.get_text() for t in fig.legends[0].get_texts()}
    assert not labels & {"bdf2", "nondissipative"}        # no code names in the legend
    # the energy scale is in the axis label, not in Matplotlib's corner offset text
    fig.canvas.draw()
    energy_axes = [ax for ax in fig.axes if "E(t)" in ax.get_ylabel()]
    assert all("10^{-7}" in ax.get_ylabel() and ax.yaxis.get_offset_text().get_text() == "" for ax in energy_axes)
    text = " ".join(t.get_text() for t in fig.texts)
    assert "N = 64" in text and "Δt = 0.005" in text and "E = K + B + P A" in text


def test_fig11_without_mode2_column_draws_no_mode2_axis():
    from ringbuckle.plotting.long_time import fig11

    fig = fig11({"series": _series(mode2=False)}, LONG_CONFIG)
    assert not [ax for ax in fig.axes if ax.get_yscale() == "log"]


# ------------------------------------------------------------------ Fig. 13
def test_surviving_median_counts_runs_not_frames_and_stops_below_half():
    from ringbuckle.plotting.statistics import BIN, surviving_median

    # 4 runs, 10 frames per bin; run k ends (self-contact) after bin k + 1 and holds 6 + k crests;
    # the longest-lived run has the most crests, so a median over frames (or over the last
    # survivors) would rise at late times
    rows = []
    for k in range(4):
        for b in range(k + 2):
            t = b * BIN + np.linspace(-0.1, 0.1, 10) * BIN
            rows.append(pd.DataFrame({"run": f"r{k}", "sigma_t": t, "crests": 6 + k}))
    q = surviving_median(pd.concat(rows, ignore_index=True), runs=4)
    # bins 0, 1: all 4 runs; bin 2: runs 1-3 (3 >= 2 left); bin 3: runs 2, 3 (2 = half); bin 4: one run: stop
    assert q["left"].tolist() == [4, 4, 3, 2]
    np.testing.assert_allclose(q["median"], [7.5, 7.5, 8.0, 8.5])   # medians of {6,7,8,9}, {7,8,9}, {8,9}
    np.testing.assert_allclose(q.index, [0, BIN, 2 * BIN, 3 * BIN])


# ------------------------------------------------------------------ Fig. 2
def test_fig02_says_how_typical_the_shown_seed_is():
    from ringbuckle.plotting.modes import how_typical

    dist = pd.DataFrame({"P": 105.0, "n": [5, 6, 7, 8, 9], "observed_count": [2, 4, 6, 4, 0],
                         "predicted_fraction": [0.056, 0.201, 0.365, 0.321, 0.057], "prediction_seeds": 1000})
    text = how_typical(dist, 104.667, 5)
    # the row n = 5 of the hand-made table: 5.6 %, 2 of the 16 seeds; the most likely count 7
    assert "5.6 %" in text and "2 of 16" in text and "most likely 7" in text and "1000 seeds" in text
    assert how_typical(dist, 64.0, 5) == ""          # no ensemble near this P: no claim
    assert how_typical(None, 104.667, 5) == ""


# ------------------------------------------------------------------ Fig. 8
def test_fig08_marks_the_zero_crossing_of_the_area_error():
    from ringbuckle.plotting.area import dip

    # |c2 alpha^2 + c4 alpha^4| with c2 < 0 < c4 vanishes at alpha = sqrt(-c2/c4) = 0.03
    alpha = np.geomspace(0.01, 0.3, 400)
    c2, c4 = -9e-7, 1e-3
    a, e = dip(pd.DataFrame({"alpha": alpha, "abs_error": np.abs(c2 * alpha**2 + c4 * alpha**4)}))
    # the grid's spacing in log alpha is 0.85 %: the nearest sample to the root is within it
    assert a == pytest.approx(0.03, rel=0.0086)
    # a pure power law has no dip
    assert dip(pd.DataFrame({"alpha": alpha, "abs_error": c4 * alpha**4})) is None


# ------------------------------------------------------------------ Fig. 12
def test_fig12_keys_disc_size_and_keeps_the_largest_disc_inside():
    from matplotlib.colors import to_hex

    from ringbuckle.plotting.statistics import fig12
    from ringbuckle.plotting.style import BLUE

    dist = pd.DataFrame({"P": [4.0, 4.0, 300.0, 300.0], "n": [2, 3, 12, 15], "observed_count": [3, 1, 2, 2],
                         "observed_fraction": [0.75, 0.25, 0.5, 0.5], "predicted_fraction": [0.8, 0.2, 0.5, 0.5],
                         "prediction_seeds": 1000})
    main = {"variant": "main", "runs": 4}
    for key in ("agreement", "frac_n_star", "frac_within_1"):
        main.update({key: 0.5, f"{key}_lo": 0.2, f"{key}_hi": 0.8})
    summ = pd.DataFrame([{**main, "P": 4.0}, {**main, "P": 300.0}])
    fig = fig12({"distribution": dist, "summary": summ}, {})
    a, b = fig.axes[:2]
    texts = [t.get_text() for t in a.get_legend().get_texts()]
    assert sum(t.startswith("disc area") for t in texts) == 3
    # the top disc (n = 15 at P = 300) has room: y and P axes reach 20 % beyond it
    assert a.get_ylim()[1] >= 15 * 1.2 and a.get_xlim()[1] >= 300 * 1.2
    # blue means "simulations" in both panels
    sim_b = [c for c in b.containers if "simulations" in c.get_label()]
    assert sim_b and all(to_hex(c.lines[0].get_color()) == to_hex(BLUE) for c in sim_b)


# ------------------------------------------------------------------ step control, Figs 3, 4, 14
def test_step_control_reads_the_run_ids():
    from ringbuckle.plotting.style import step_control

    # ids as ringbuckle.pipeline.plan.run_id writes them: _rtol<r> only on adaptive runs
    df = pd.DataFrame({"P": [8.0, 32.0, 64.0, 64.0],
                       "run": ["noise_P8_N256_dt0.001_T3.46_eps0.005_seed0_k17_consistent_rtol0.01",
                               "noise_P32_N256_dt0.001_T1_eps0.005_seed0_k3_consistent_rtol0.01",
                               "noise_P64_N256_dt0.002_T1_eps0.005_seed0_k1_consistent",
                               "noise_P64_N256_dt0.002_T1_eps0.005_seed0_k1_consistent"]})
    assert step_control(df) == ("adaptive steps (error-controlled, rtol = 0.01) at P ≤ 32; "
                                "fixed steps Δt = 0.002 at P ≥ 64")
    assert step_control(df[df["P"] < 40]) == "adaptive steps (error-controlled, rtol = 0.01)"


def test_fig14_states_resolution_seeds_and_the_rise():
    from ringbuckle.plotting.loading_rate import run_note

    df = pd.DataFrame({"N": 128, "seed": [0, 1, 2, 0], "P_f": 32.0,
                       "run": [f"noise_P32_N128_dt0.001_T1_eps0.005_seed{s}_k1_consistent_rtol0.01_ramp1"
                               for s in (0, 1, 2, 0)]})
    note = run_note(df)
    assert "N = 128" in note and "same 3 noise seeds (0-2)" in note and "rtol = 0.01" in note
    assert "τσ ≈ 2" in note


# ------------------------------------------------------------------ the report's captions
REPORT = __import__("pathlib").Path(__file__).resolve().parents[1] / "workflow" / "report"
CAPTIONS = sorted(REPORT.glob("*.rst"))


@pytest.mark.parametrize("path", CAPTIONS, ids=lambda p: p.name)
def test_report_caption_renders_without_rst_errors(path):
    # Snakemake renders these with docutils: "|n - n*|" unescaped is a substitution reference
    # and renders as an error box; docutils reports it at level >= 2 (warning)
    docutils_core = pytest.importorskip("docutils.core")
    import io

    messages = io.StringIO()
    docutils_core.publish_doctree(path.read_text(), settings_overrides={"warning_stream": messages,
                                                                         "report_level": 2})
    assert messages.getvalue() == ""


@pytest.mark.parametrize("path", CAPTIONS, ids=lambda p: p.name)
def test_report_names_modules_that_exist(path):
    import importlib
    import re

    for name in set(re.findall(r"``(ringbuckle(?:\.[a-z_]+)+)``", path.read_text())):
        parts = name.split(".")
        for k in range(len(parts), 0, -1):      # the longest importable prefix, then attributes
            try:
                obj = importlib.import_module(".".join(parts[:k]))
            except ImportError:
                continue
            for attr in parts[k:]:
                obj = getattr(obj, attr, None)
            assert obj is not None, f"{path.name} names {name}, which does not exist"
            break
        else:
            pytest.fail(f"{path.name} names {name}, which does not import")


def test_fig12_states_its_grid_and_the_finer_grid_check():
    """Fig. 12 says on which N its runs were made and how often the finer grids agree seed by seed.

    Reference: the counts of the summary rows themselves (same, compared_main of the N=M variants).
    """
    import pandas as pd

    from ringbuckle.plotting.statistics import grid_check_note

    summ = pd.DataFrame({"variant": ["main", "N=512", "N=512", "N=128", "N=1024"], "P": [105, 105, 128, 32, 256],
                         "same": [0, 16, 15, 16, 8], "compared_main": [0, 16, 16, 16, 8]})
    note = grid_check_note(summ, 256)
    assert "N = 512: 31 of 32 seeds (P = 105-128)" in note and "N = 1024: 8 of 8 seeds" in note
    assert "N = 128" not in note                 # coarser checks are not convergence evidence
    assert grid_check_note(summ, None) == ""


def test_step_control_names_the_scheme_of_rattle_runs():
    """Figs 3 and 4 built with ``noise.scheme: rattle`` say so in their key; BDF2's keys do not change.

    The reference is the plan itself: the mode-selection run ids of the smoke config with the key
    at ``rattle`` and at its default (``pipeline.plan``), not hand-written ids.
    """
    from pathlib import Path

    import yaml

    from ringbuckle import pipeline
    from ringbuckle.plotting.style import step_control

    root = Path(__file__).resolve().parents[1]
    cfg = yaml.safe_load((root / "workflow/config/smoke.yaml").read_text())
    ids = {}
    for scheme in ("bdf2", "rattle"):
        cfg["noise"]["scheme"] = scheme
        ids[scheme] = [rid for rid, _ in pipeline.plan(cfg)["mode_selection"]]
    rattle = step_control(pd.DataFrame({"run": ids["rattle"], "P": range(len(ids["rattle"]))}))
    bdf2 = step_control(pd.DataFrame({"run": ids["bdf2"], "P": range(len(ids["bdf2"]))}))
    assert rattle.startswith("RATTLE, fixed steps"), rattle
    assert "RATTLE" not in bdf2, bdf2
