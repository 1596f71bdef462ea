"""The geometric integrator (integrate.rattle) against theory, convergence rates and BDF2."""

import math
import subprocess
import sys

import numpy as np
import pytest

import ringbuckle

from ringbuckle.analysis import measure
from ringbuckle.integrate import _rattle_kernels as kernels
from ringbuckle.integrate import rattle
from ringbuckle.integrate.run import SCHEMES, RunParams, simulate
from ringbuckle.model.initial import initial_state
from ringbuckle.model.physics import DiscreteRing
from ringbuckle.theory import linear, wna


def stepper(n, pressure, nodes, h, every=1, alpha0=1e-4, init="mode", **kw):
    """A RattleStepper whose macro step is ``every`` inner steps of exactly ``h``."""
    ring = DiscreteRing(nodes, pressure)
    z0 = initial_state(ring, init, mode=n, alpha0=alpha0, pressure=pressure, **kw)
    st = rattle.RattleStepper(ring, z0, h * every, courant=h / ring.ds ** 2 * (1 + 1e-9))
    assert st.substeps == every
    return st


def rate(n, pressure, nodes, h, t_end, every=1, alpha0=1e-4):
    r"""ω (or −σ) of mode n from the samples a_k of its amplitude at macro steps H.

    A linear one-step map restricted to one Fourier mode (each wavenumber has one
    mode on the cyclic chain) gives :math:`a_{k+1} + a_{k-1} = 2\cos(\tilde\omega H)\,a_k`
    exactly; the least-squares cosine gives :math:`\tilde\omega` (cosh: :math:`\tilde\sigma`).
    """
    st = stepper(n, pressure, nodes, h, every, alpha0)
    X, Y = [st.z[0].copy()], [st.z[1].copy()]
    for _ in range(int(round(t_end / st.dt))):
        st.step()
        X.append(st.z[0].copy())
        Y.append(st.z[1].copy())
    a = measure.signed_amplitude(np.array(X), np.array(Y), st.ring.s, n)
    c = np.sum(a[1:-1] * (a[2:] + a[:-2])) / (2.0 * np.sum(a[1:-1] ** 2))
    return (math.acos(c) if c < 1 else -math.acosh(c)) / st.dt


def slope(x, y):
    return np.polyfit(np.log(x), np.log(y), 1)[0]


# -- the discrete Lagrangian ----------------------------------------------------------------

def test_gradient_is_the_derivative_of_the_potential(rng):
    # central differences of U = B_h + P A_h: error O(eps^2) ~ 1e-12 relative at eps = 1e-6
    ring = DiscreteRing(24, 0.0)
    q = initial_state(ring, "noise", eps=5e-2, seed=3, start="paper")[:2]
    for pressure in (0.0, 7.5):
        g = rattle.gradient(q, pressure, ring.ds)
        for _ in range(3):
            d = rng.standard_normal(q.shape) * 1e-6
            fd = (rattle.potential(q + d, pressure, ring.ds) - rattle.potential(q - d, pressure, ring.ds)) / 2
            assert abs(fd - np.sum(g * d)) <= 1e-8 * abs(fd)
        gc = np.empty_like(q)
        kernels.gradient(q, pressure, ring.ds, gc)
        assert np.allclose(gc, g, rtol=0, atol=1e-12 * np.abs(g).max())


def test_cyclic_solver_against_dense(rng):
    n = 17
    a, b, c = rng.standard_normal(n), 4.0 + rng.random(n), rng.standard_normal(n)
    A = np.diag(b) + np.diag(a[1:], -1) + np.diag(c[:-1], 1)
    A[0, -1], A[-1, 0] = a[0], c[-1]
    d = rng.standard_normal(n)
    ref = np.linalg.solve(A, d)
    x = np.empty(n)
    kernels.solve_cyclic(a, b, c, d, x)
    # a well-conditioned (diagonally dominant) system: both agree with LAPACK to rounding
    assert np.allclose(rattle.solve_cyclic(a, b, c, d), ref, rtol=1e-12, atol=1e-12)
    assert np.allclose(x, ref, rtol=1e-12, atol=1e-12)


def test_circle_tension_is_minus_pressure():
    # the pressurised circle at rest: lambda = -P - ... ; F.t = lambda + kappa^2 = -P R for R = 1
    # (eq:Force), the discrete chain's exactly -P R_N with R_N the N-gon's circumradius to O(ds^2)
    ring = DiscreteRing(64, 10.0)
    z0 = initial_state(ring, "noise", eps=0.0, pressure=10.0)
    z = rattle.chain_fields(z0[:2], np.zeros((2, 64)), 10.0, ring.ds, z0[2])
    lam = DiscreteRing.tension(z)
    assert np.allclose(lam, -10.0 - 1.0, atol=10 * ring.ds ** 2)       # lambda = -P R - kappa^2
    assert np.allclose(z[3], 1.0, atol=ring.ds ** 2)                   # kappa = phi/ds ~ 1


def test_compiled_steps_match_the_numpy_reference():
    # same arithmetic, different order: rounding differences grow at most like the
    # noisy start's local Lyapunov rate over 40 steps; 1e-9 is far above 1e-15 and far below O(h^2)
    ring = DiscreteRing(48, 64.0)
    z0 = initial_state(ring, "noise", eps=5e-3, seed=1, pressure=64.0)
    out = []
    for compiled in (False, True):
        st = rattle.RattleStepper(ring, z0, 2e-3, compiled=compiled)
        for _ in range(20):
            st.step()
        out.append((st.z.copy(), st.v.copy()))
    assert np.abs(out[0][0] - out[1][0]).max() < 1e-9
    assert np.abs(out[0][1] - out[1][1]).max() < 1e-7


# -- 1. convergence -------------------------------------------------------------------------

@pytest.mark.parametrize("n, pressure", [(2, 0.0), (2, 5.0)])
def test_second_order_in_time(n, pressure):
    # Stormer-Verlet's frequency error is +(omega h)^2/24: slope 2, measured 2.00;
    # margin 0.1 for the reference's own (h_ref/h)^2 <= 1/16 share
    nodes, H = 32, 0.05
    ds2 = (2 * math.pi / nodes) ** 2
    t_end = 3.0 if pressure == 0 else 1.5
    hs = [H / m for m in (4, 8, 16)]
    assert hs[0] < 0.5 * ds2                                          # inside the stability limit
    ref = rate(n, pressure, nodes, H / 64, t_end, every=64)
    err = [abs(rate(n, pressure, nodes, h, t_end, every=round(H / h)) - ref) for h in hs]
    assert abs(slope(hs, err) - 2.0) < 0.1, err


@pytest.mark.parametrize("n, pressure", [(2, 0.0), (3, 0.0), (2, 5.0), (3, 12.0)])
def test_second_order_in_space_against_theory(n, pressure):
    # omega against Hoppe (P = 0) or sigma against eq:Sigma; the chain's error is
    # c n^2 ds^2 (measured -0.93 % for n = 2 at N = 32); slope 2 within 0.1
    # (the next term is O((n ds)^4): at N = 16 it bends n = 3's slope to 1.76, so N >= 32);
    # time error (omega h)^2/24 < 1e-5
    theory = linear.frequency(n, pressure) if pressure < n * n - 1 else -linear.growth_rate(n, pressure)
    nodes = [32, 64, 128]
    t_end = min(1.5, 3.0 / abs(theory))      # growth: alpha0 e^3 = 2e-3, still linear
    err = []
    for N in nodes:
        ds = 2 * math.pi / N
        err.append(abs(rate(n, pressure, N, 0.1 * ds ** 2, t_end, every=10) / theory - 1.0))
    assert abs(slope(nodes, err) + 2.0) < 0.1, err
    assert err[1] < 0.01                       # N = 64 within 1 % for n <= 3


def test_constraints_exact_on_the_noisy_start():
    # the chords (eq:a-eq:b: every chord of length ds) and the hidden constraint G v = 0
    # to rounding (SHAKE_TOL = 1e-14 on |e|^2/ds^2 - 1) at every level, up to self-contact
    ring = DiscreteRing(64, 128.0)
    z0 = initial_state(ring, "noise", eps=5e-3, seed=0, pressure=128.0)
    st = rattle.RattleStepper(ring, z0, 2e-3)
    worst, hidden = 0.0, 0.0
    for _ in range(80):
        st.step()
        e = rattle.chords(st.z[:2])
        worst = max(worst, np.abs(np.hypot(*e) / ring.ds - 1.0).max())
        hidden = max(hidden, np.abs(rattle.hidden(st.z[:2], st.v)).max() / (ring.ds * np.abs(st.v).max()))
    assert worst <= 1e-12 and hidden <= 1e-12, (worst, hidden)
    r = simulate(RunParams(pressure=128.0, nodes=64, dt=2e-3, t_end=0.5, scheme="rattle"), progress=False)
    assert r.meta["status"] == "contact"
    chords = np.hypot(np.roll(r.x, -1, axis=1) - r.x, np.roll(r.y, -1, axis=1) - r.y) / ring.ds
    assert np.abs(chords - 1.0).max() <= 1e-12


# -- 2. energy ------------------------------------------------------------------------------

def energy_run(n, pressure, nodes, h, periods, period, every, alpha0):
    st = stepper(n, pressure, nodes, h, every, alpha0)
    ds = st.ring.ds
    E = [rattle.energy(st._q, st.v, pressure, ds)]
    for _ in range(int(round(periods * period / st.dt))):
        st.step()
        E.append(rattle.energy(st._q, st.v, pressure, ds))
    return np.array(E) - E[0], st


def assert_bounded_second_order(runs):
    # bounded: the error's envelope over the last tenth is that of the first tenth
    # (a drift would raise it; 1.1 leaves room for where the sampling hits the peaks);
    # O(h^2): halving h divides it by 4 (measured 4.00; +-0.5)
    for dE in runs:
        m = dE.size // 10
        assert np.abs(dE[-m:]).max() <= 1.1 * np.abs(dE[:m]).max()
    ratio = np.abs(runs[0]).max() / np.abs(runs[1]).max()
    assert 3.5 < ratio < 4.5, ratio


def test_energy_bounded_mode2_100_periods():
    # mode-2 free vibration, P = 0, N = 32, alpha0 = 0.01 (oscillation energy 1.4e-3):
    # |dE| = 3.3e-7 at h = 0.3 ds^2, with no drift
    ds2 = (2 * math.pi / 32) ** 2
    T = 2 * math.pi / float(linear.frequency(2, 0.0))
    runs = [energy_run(2, 0.0, 32, c * ds2, 100, T, 10, 0.01)[0] for c in (0.3, 0.15)]
    assert_bounded_second_order(runs)
    assert np.abs(runs[0]).max() < 1e-3 * 1.378e-3           # 0.1 % of the oscillation energy


@pytest.mark.slow
def test_energy_bounded_mode2_10000_periods():
    # 10^4 periods (t = 2.3e4) on N = 16: a drift of even 1e-3 of the error per 100 periods would show
    ds2 = (2 * math.pi / 16) ** 2
    T = 2 * math.pi / linear.frequency(2, 0.0)
    dE, st = energy_run(2, 0.0, 16, 0.3 * ds2, 10_000, T, 40, 0.01)
    m = dE.size // 100
    assert np.abs(dE[-m:]).max() <= 1.1 * np.abs(dE[:m]).max()
    assert st.t > 10_000 * T * 0.999


def _wna_orbit(periods, h_factors, nodes=32):
    pressure, alpha0 = 3.1, 0.01                  # n = 2, Delta P = 0.1, the WNA seed (eqn:WNA_IC)
    sigma = linear.growth_rate(2, pressure)
    period = wna.period_rescaled(wna.mu_tilde(2, pressure, alpha0)) / sigma
    ds2 = (2 * math.pi / nodes) ** 2
    return [energy_run(2, pressure, nodes, c * ds2, periods, period, 20, alpha0)[0] for c in h_factors]


def test_energy_bounded_wna_orbit_10_periods():
    assert_bounded_second_order(_wna_orbit(10, (0.3, 0.15)))


@pytest.mark.slow
def test_energy_bounded_wna_orbit_100_periods():
    assert_bounded_second_order(_wna_orbit(100, (0.3, 0.15)))


def alternating_tension(periods, nodes=64, probes=10):
    r"""The step-alternating part of λ at ``probes`` times: max_i |Δ⁴λ|/16 over five consecutive inner steps.

    λ is the state tension (:func:`rattle.state_tension`) of mode-3 free vibration
    (P = 0, α₀ = 0.01). A part :math:`A(-1)^k` gives :math:`\Delta^4\lambda/16 = A`; the
    smooth motion only :math:`h^4\partial_t^4\lambda/16 \sim (2\omega h)^4|\lambda_1|/16`.
    """
    ds2 = (2 * math.pi / nodes) ** 2
    h = 0.3 * ds2
    T = 2 * math.pi / float(linear.frequency(3, 0.0))
    chunk = periods * T / probes
    st = stepper(3, 0.0, nodes, h, every=max(1, int(chunk / h / 40)), alpha0=0.01)
    out = []
    for _ in range(probes):
        t_goal = st.t + chunk
        while st.t < t_goal:
            st.step()
        q, v, lams = st._q, st.v, []
        for _ in range(5):
            lams.append(rattle.state_tension(q, v, 0.0, st.ring.ds))
            q, v, _, _ = st._rattle(q, v, h, st.t)
        lams = np.array(lams)
        d4 = lams[4] - 4 * lams[3] + 6 * lams[2] - 4 * lams[1] + lams[0]
        out.append(np.abs(d4).max() / 16)
    return np.array(out)


def test_tension_alternating_part_does_not_grow_100_periods():
    # the trapezoidal rule's alternating part grows like e^{0.24 t} here (N = 64, P = 0,
    # mode 3): from 1.2e-4 at t = 1 to 22 at t = 57. RATTLE's stays at the smooth floor
    # with no growth: the last probes within 2x the first
    alt = alternating_tension(100)
    assert alt.max() < 1e-6, alt
    assert alt[-3:].max() <= 2.0 * alt[:3].max(), alt


@pytest.mark.slow
def test_tension_alternating_part_does_not_grow_1000_periods():
    alt = alternating_tension(1000, probes=20)
    assert alt.max() < 1e-6, alt
    assert alt[-5:].max() <= 2.0 * alt[:5].max(), alt


# -- 3. the noisy start ----------------------------------------------------------------------

@pytest.mark.parametrize("pressure", [3.5, 32.0, 128.0, 300.0])
def test_noisy_start_survives_to_visibility_and_contact(pressure):
    # eq:Init_Conditions, eps = 5e-3, at Fig. 4 pressures (smoke size N = 64): visible (2 %),
    # then self-contact (P = 3.5 saturates on its weakly nonlinear orbit: visibility only)
    sm = linear.sigma_max(pressure)
    t_end = (8.0 if pressure < 4 else 30.0) / sm
    r = simulate(RunParams(pressure=pressure, nodes=64, dt=2e-3, t_end=t_end, scheme="rattle",
                           save_every=5), progress=False)
    tv, lobes = measure.visible_time(r.t, r.x, r.y)
    assert np.isfinite(tv) and lobes >= 2
    assert r.meta["status"] == ("completed" if pressure < 4 else "contact")
    assert np.all(np.isfinite(r.lam))


@pytest.mark.parametrize("pressure", [32.0, 128.0])
def test_noisy_start_lobes_as_bdf2(pressure):
    # same seed, same N: the lobe count at first visibility is BDF2's (measured equal for
    # seeds 0, 1 at P = 8 ... 300, N = 64); first visibility within 10 %: the two spatial
    # discretisations' growth rates differ by O(n^2 ds^2), about 4 % for n = 6-8 at N = 64
    # (measured 6.4 % at P = 128, 1.9 % at P = 32, seed 0)
    res = {}
    for scheme, dt in (("rattle", 2e-3), ("bdf2", 1e-3)):
        r = simulate(RunParams(pressure=pressure, nodes=64, dt=dt, t_end=20 / linear.sigma_max(pressure),
                               scheme=scheme, save_every=2 if scheme == "rattle" else 4), progress=False)
        res[scheme] = measure.visible_time(r.t, r.x, r.y)
    assert res["rattle"][1] == res["bdf2"][1]
    assert abs(res["rattle"][0] / res["bdf2"][0] - 1.0) < 0.10, res


# -- run control ----------------------------------------------------------------------------

def test_registered_and_state_round_trip():
    assert SCHEMES["rattle"] is rattle.RattleStepper
    st = stepper(2, 0.0, 32, 0.01, every=3, alpha0=0.01)
    for _ in range(5):
        st.step()
    saved = st.get_state()
    other = stepper(2, 0.0, 32, 0.01, every=3, alpha0=0.01)
    other.set_state(saved)
    for _ in range(5):
        st.step()
        other.step()
    assert np.array_equal(st.z, other.z) and np.array_equal(st.v, other.v) and st.t == other.t


def test_rtol_is_refused():
    with pytest.raises(ValueError, match="rtol"):
        RunParams(pressure=1.0, scheme="rattle", rtol=1e-3).validate()


def test_cli_rtol_with_rattle_is_one_line_exit_2(tmp_path):
    p = subprocess.run([sys.executable, "-m", "ringbuckle", "simulate", "--pressure", "1", "--t-end", "0.1",
                        "--scheme", "rattle", "--rtol", "1e-3", "--out", str(tmp_path / "r.npz")],
                       capture_output=True, text=True)
    assert p.returncode == 2 and len(p.stderr.strip().splitlines()) == 1, p.stderr
    assert "Traceback" not in p.stderr


def test_energies_hook_is_the_conserved_energy():
    # RattleStepper.energies (for run control) is rattle.energy, the quantity the tests hold
    # bounded; the box scheme's quadrature (model.energy.energies) differs by O(ds^2)
    from ringbuckle.model import energy as energy_mod
    st = stepper(2, 3.1, 32, 0.01, every=2, alpha0=0.1)
    for _ in range(30):
        st.step()
    work = 3.1 * float(energy_mod.polygon_area(st.z[0], st.z[1]))
    e = st.energies(work)
    assert e["energy"] == pytest.approx(rattle.energy(st._q, st.v, 3.1, st.ring.ds), rel=1e-14)
    assert e["area"] * 3.1 == pytest.approx(work, rel=1e-14)


def test_paper_start_is_projected_onto_the_chords():
    # the printed eq:Init_Conditions violates the chords by O(eps/ds) (here 4 %): the stepper
    # starts from the nearest chain, chords exact to 1e-13, moved by O(eps) only
    ring = DiscreteRing(128, 32.0)
    z0 = initial_state(ring, "noise", eps=5e-3, seed=2, start="paper", pressure=32.0)
    assert np.abs(np.hypot(*rattle.chords(z0[:2])) / ring.ds - 1.0).max() > 1e-2
    st = rattle.RattleStepper(ring, z0, 1e-3)
    assert np.abs(np.hypot(*rattle.chords(st.z[:2])) / ring.ds - 1.0).max() < 1e-13
    assert np.abs(st.z[:2] - z0[:2]).max() < 2 * 5e-3
    st.step()
    assert np.abs(np.hypot(*rattle.chords(st.z[:2])) / ring.ds - 1.0).max() < 1e-12


@pytest.mark.slow
def test_trapezoidal_fails_the_alternating_check():
    # the check above can fail: the trapezoidal rule (integrate/trapezoidal.py) on the same case
    # (mode 3, P = 0, N = 64, dt = 5e-3), same measure |Delta^4 lambda|/16 on consecutive levels,
    # grows like e^{0.24 t}: x ~1e3 from t ~ 5 to t ~ 40 (measured 1.2e-4 at t = 1, 0.26 at t = 40)
    r = simulate(RunParams(pressure=0.0, nodes=64, dt=5e-3, t_end=40.0, init="mode", mode=3, alpha0=0.01,
                           scheme="nondissipative"), progress=False)
    lam = r.lam
    d4 = np.abs(lam[4:] - 4 * lam[3:-1] + 6 * lam[2:-2] - 4 * lam[1:-3] + lam[:-4]).max(axis=1) / 16
    t = r.t[2:-2]
    early, late = d4[(t > 4) & (t < 6)].max(), d4[(t > 38) & (t < 40)].max()
    assert late > 100 * early, (early, late)


def test_resume_is_bit_identical(tmp_path, monkeypatch):
    # as for the other schemes (test_scheme.py): interrupt after 101 macro steps, resume, compare
    from conftest import interrupt_and_resume

    p = RunParams(pressure=8.7, nodes=32, dt=5e-3, t_end=1.0, init="mode", mode=3, alpha0=0.01,
                  save_every=7, scheme="rattle", checkpoint_seconds=1e9)
    ref, cut, done = interrupt_and_resume(p, 101, tmp_path / "part.npz", monkeypatch)
    assert ref.status == "completed"
    assert cut.status == "interrupted" and cut.meta["steps_done"] == 101
    assert done.status == "completed"
    assert np.array_equal(done.t, ref.t)
    for k in ("x", "y", "theta", "kappa", "Fx", "Fy", "lam"):
        assert np.array_equal(getattr(done, k), getattr(ref, k)), k


def test_run_control_records_rattles_own_energy():
    """The energy column of a RATTLE run is the chain's conserved energy: its error is O(dt^2).

    Reference: a second-order symplectic scheme's energy error oscillates at O(dt^2) without drift,
    so halving dt divides the recorded E's spread by 4. Recorded with the box scheme's quadratures
    instead, the spread would be the O(ds^2) exchange between the two discrete energies, which does
    not change with dt (ratio ~1). Tolerance: 4 +- 0.2 (higher-order terms at h omega ~ 0.03).
    """
    spread = []
    for dt in (0.01, 0.005):
        r = ringbuckle.simulate(pressure=0.0, nodes=32, dt=dt, t_end=10, init="mode", mode=2, alpha0=0.01,
                                scheme="rattle")
        spread.append((r.energy.max() - r.energy.min()) / r.kinetic.max())
    assert abs(spread[0] / spread[1] - 4.0) < 0.2, spread
