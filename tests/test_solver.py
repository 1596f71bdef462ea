"""The nonlinear solver against independent references (eq:Sigma, Hoppe 1871, App. A).

At the paper's resolution (N = 256, dt = 1e-3) each of these takes 0.2-2.5 s with the
compiled kernels, so they run in the default suite.
"""

import numpy as np
import pytest

from ringbuckle.analysis import measure as ms
from ringbuckle.theory import linear
from ringbuckle.integrate.run import RunParams, simulate


def run(**kw):
    return simulate(RunParams(**kw), progress=False)


def fitted_growth(P, n, N, t_end=2.0, alpha0=1e-4):
    r = run(pressure=P, nodes=N, dt=1e-3, t_end=t_end, init="mode", mode=n, alpha0=alpha0)
    a = ms.alpha_num(r.x, r.y, r.s, n)
    return ms.growth_rate_fit(r.t, a, window=(0.0, t_end))


def oscillation_frequency(P, N, dt=1e-3, t_end=6.0, n=2):
    r = run(pressure=P, nodes=N, dt=dt, t_end=t_end, init="mode", mode=n, alpha0=1e-3)
    return ms.frequency(r.t, ms.signed_amplitude(r.x, r.y, r.s, n))   # the package's one estimator


# -- inextensibility (Appendix A: |l - 2 pi| / 2 pi < 1e-12 throughout) ------------------

def test_length_is_conserved_fast():
    r = run(pressure=32.0, nodes=64, dt=1e-3, t_end=0.3, eps=5e-3, seed=1)
    assert np.max(ms.length_error(r.x, r.y)) <= 1e-12


@pytest.mark.parametrize("P,t_end", [(8.0, 1.5), (32.0, 0.6), (128.0, 0.3)])
def test_length_error_below_paper_bound(P, t_end):
    r = run(pressure=P, nodes=256, dt=1e-3, t_end=t_end, eps=5e-3, seed=0)
    # the paper's claim (Fig. 10): below 1e-12 at N = 256, dt = 1e-3
    assert np.max(ms.length_error(r.x, r.y)) <= 1e-12


# -- linear growth rate (eq:Sigma) and its N^-2 convergence ----------------------------

def test_growth_rate_converges_as_N_minus_2_fast():
    # n = 2 at P = 3.5: sigma = 1.0954 (eq:Sigma); errors at N = 32, 64 fall 4x per doubling
    th = linear.growth_rate(2, 3.5)
    e32 = abs(fitted_growth(3.5, 2, 32) / th - 1)
    e64 = abs(fitted_growth(3.5, 2, 64) / th - 1)
    # second-order central differences: ratio 4 up to O(N^-2) corrections (3.5-4.5)
    assert 3.5 < e32 / e64 < 4.5


@pytest.mark.parametrize("P,n,tol", [(3.5, 2, 5e-3), (8.7, 3, 2e-2)])
def test_growth_rate_matches_dispersion_relation(P, n, tol):
    th = linear.growth_rate(n, P)                        # 1.0954 and 2.2450
    errs = [abs(fitted_growth(P, n, N) / th - 1) for N in (64, 128, 256)]
    # 0.5 % and 2 %: the O(N^-2) error measured at N = 256 (1.1e-3, 4.9e-3) with a margin of ~4
    assert errs[-1] < tol
    ratios = np.array(errs[:-1]) / np.array(errs[1:])
    assert np.all((ratios > 3.6) & (ratios < 4.4)), ratios   # N^-2


# -- below threshold: Hoppe's frequencies ---------------------------------------------

def test_hoppe_frequency_at_zero_pressure():
    w = oscillation_frequency(0.0, 256)
    # omega = n(n^2-1)/sqrt(n^2+1) (Hoppe 1871); 0.1 % is 3x the O(N^-2) spatial error at
    # N = 256 (~3e-4), and the BDF2 phase error (omega dt)^2 ~ 7e-6 is far below it
    assert abs(w / 2.6833 - 1) < 1e-3


def test_frequency_below_threshold_matches_sqrt_minus_sigma2():
    P = 2.0
    w = oscillation_frequency(P, 256)
    # same bound as at P = 0; the spatial error grows with the tension P + 1 (~7e-4 here)
    assert abs(w / np.sqrt(-linear.sigma2(2, P)) - 1) < 1e-3


def test_hoppe_frequency_coarse_grid_fast():
    # at N = 64 the O(N^-2) spatial error is ~0.5 %; 1 % bounds it with margin
    w = oscillation_frequency(0.0, 64, t_end=3.0)
    assert abs(w / (2 * 3 / np.sqrt(5)) - 1) < 1e-2


# -- BDF2 is second order in time -----------------------------------------------------

def test_bdf2_is_second_order_in_time():
    # N = 32 fixes the spatial error; self-convergence in dt isolates the time error.
    def alpha_end(dt):
        r = run(pressure=8.7, nodes=32, dt=dt, t_end=1.0, init="mode", mode=3, alpha0=1e-2, save_every=1)
        return ms.alpha_num(r.x[-1], r.y[-1], r.s, 3)

    dts = [0.02, 0.01, 0.005, 0.0025]
    a = np.array([alpha_end(dt) for dt in dts])
    errs = np.abs(a[:-1] - a[-1])
    slope = np.polyfit(np.log(dts[:-1]), np.log(errs), 1)[0]
    # a second-order error difference e(dt) - e(dt_ref) has slope 2 up to (dt_ref/dt)^2 terms
    assert 1.8 < slope < 2.3, slope


# -- consistent start: no force spike ---------------------------------------------------

def test_consistent_start_has_no_force_spike():
    kw = dict(pressure=8.0, nodes=256, dt=1e-3, t_end=0.005, init="mode", mode=3, alpha0=1e-3)
    good = run(**kw, start="consistent")
    F = np.hypot(good.Fx, good.Fy)[1:]
    # near a circle |F| = P R (1 + O(alpha0 n^2)) with R = 1 + ds^2/24: within 1 % of P
    assert np.all(np.abs(F / 8.0 - 1) < 1e-2)
    # the paper's literal start snaps the sampled chords 2 sin(ds/2) to ds in one step:
    # forces of O(ds^3 / dt^2) appear, several times P (the check above can fail)
    bad = run(**kw, start="paper")
    assert np.max(np.hypot(bad.Fx, bad.Fy)[1:]) > 2 * 8.0


def test_consistent_start_satisfies_discrete_constraints():
    from ringbuckle.model.physics import DiscreteRing
    from ringbuckle.model.initial import initial_state

    ring = DiscreteRing(128, 10.0)
    z = initial_state(ring, "noise", eps=5e-3, seed=3)
    res = ring.residual(z, 1.0, np.zeros(128), np.zeros(128))
    assert np.max(np.abs(res[:3])) < 1e-11          # eq:a-eq:c to rounding (entries ~1/ds)
    assert abs(ms.length(z[0], z[1]) - 2 * np.pi) < 1e-12


# -- mode selection from noise ---------------------------------------------------------

def test_noise_at_P32_selects_most_unstable_mode():
    # sigma(3), sigma(4), sigma(5) at P = 32 are 13.1, 15.5, 13.6 (eq:Sigma): close, so a single
    # random start can show 3 or 5 lobes. The claim is tested as in results/claims.csv: a strict
    # majority of seeds shows n* = 4; ten seeds (0-9), the visible-instant lobe count.
    n_star, _ = linear.most_unstable_mode(32.0)
    assert n_star == 4
    counts = []
    for seed in range(10):
        r = run(pressure=32.0, nodes=256, dt=1e-3, t_end=0.6, eps=5e-3, seed=seed, save_every=5)
        t_vis, n_obs = ms.visible_time(r.t, r.x, r.y)
        assert np.isfinite(t_vis)
        counts.append(n_obs)
    from ringbuckle.analysis.claims import majority

    assert majority(counts)[0] == 4, counts


# -- contact --------------------------------------------------------------------------

def test_self_contact_stops_the_run_at_high_pressure():
    r = run(pressure=128.0, nodes=128, dt=1e-3, t_end=1.0, eps=5e-3, seed=0, save_every=10)
    assert r.status == "contact"
    assert 0.1 < r.meta["contact_time"] < 0.35           # Fig. 3 and 10a: the P = 128 run ends near t = 0.2
    assert r.t[-1] == pytest.approx(r.meta["contact_time"])


def test_contact_detector_finds_crossing_and_ignores_circle():
    from ringbuckle.model.contact import in_contact

    s = np.linspace(0, 2 * np.pi, 200, endpoint=False)
    assert not in_contact(np.sin(s), -np.cos(s))
    # a figure of eight (lemniscate of Gerono) crosses itself at the origin
    assert in_contact(np.sin(s), np.sin(s) * np.cos(s), distance=0.0)
    # two nearly touching lobes: a peanut pinched to a 0.004 gap (< 0.01)
    r = 1 - 0.998 * np.cos(s) ** 2
    assert in_contact(r * np.cos(s), r * np.sin(s) * 0.8, distance=0.01)


# -- failure --------------------------------------------------------------------------

def test_newton_failure_is_reported_not_raised():
    r = run(pressure=8.0, nodes=64, dt=1e-3, t_end=0.05, max_newton_iter=1)
    assert r.status == "failed"
    assert "Newton" in r.meta["message"] or "converge" in r.meta["message"]
    assert r.t.size >= 1 and r.t[0] == 0.0                # the trajectory so far is kept


def test_same_parameters_give_bit_identical_runs():
    kw = dict(pressure=20.0, nodes=64, dt=2e-3, t_end=0.2, eps=5e-3, seed=7)
    a, b = run(**kw), run(**kw)
    for k in ("x", "y", "theta", "kappa", "Fx", "Fy", "lam"):
        assert np.array_equal(getattr(a, k), getattr(b, k))
    c = run(**{**kw, "seed": 8})
    assert not np.array_equal(a.x, c.x)
