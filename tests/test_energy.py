"""Energy of the discrete ring (model.energy): closed forms, the run file, conservation, load work."""

import math

import numpy as np
import pytest

from ringbuckle.integrate.run import RunParams, simulate
from ringbuckle.integrate.trapezoidal import TrapezoidalStepper
from ringbuckle.io import ENERGY_FIELDS, RunResult, load_run
from ringbuckle.model import energy
from ringbuckle.model.initial import initial_state
from ringbuckle.model.loads import RampPressure
from ringbuckle.model.physics import DiscreteRing

# -- closed forms -------------------------------------------------------------------------

@pytest.mark.parametrize("nodes", [8, 33, 256])
def test_polygon_area_of_regular_and_affine_polygons(nodes):
    s = 2 * np.pi * np.arange(nodes) / nodes
    R, a, b = 1.3, 2.0, 0.5
    # regular N-gon of circumradius R: N/2 R^2 sin(2 pi/N); an affine map scales it by a*b
    assert energy.polygon_area(R * np.sin(s), -R * np.cos(s)) == pytest.approx(
        0.5 * nodes * R**2 * np.sin(2 * np.pi / nodes), rel=1e-13)
    assert energy.polygon_area(a * np.sin(s), -b * np.cos(s)) == pytest.approx(
        0.5 * nodes * a * b * np.sin(2 * np.pi / nodes), rel=1e-13)
    # clockwise traversal flips the sign
    assert energy.polygon_area(-a * np.sin(s), -b * np.cos(s)) < 0


def test_discrete_circle_has_bending_pi_and_the_regular_polygon_area():
    # the consistent start of a noiseless ring is the discrete circle: every chord is ds (eq:a-eq:b)
    ring = DiscreteRing(64, 0.0)
    z = initial_state(ring, "noise", eps=0.0, seed=0)
    chords = np.hypot(np.diff(np.r_[z[0], z[0][:1]]), np.diff(np.r_[z[1], z[1][:1]]))
    assert np.allclose(chords, ring.ds, atol=1e-14)
    assert energy.bending(z[3]) == pytest.approx(math.pi, abs=1e-12)      # kappa_i = 1 exactly
    R = ring.ds / (2 * math.sin(ring.ds / 2))
    assert energy.regular_polygon_area(64) == pytest.approx(0.5 * 64 * R**2 * math.sin(ring.ds), rel=1e-15)
    assert energy.polygon_area(z[0], z[1]) == pytest.approx(energy.regular_polygon_area(64), rel=1e-13)
    # ... which tends to pi R^2 -> pi as N -> infinity, with the O(N^-2) error of the inscribed polygon
    assert abs(energy.regular_polygon_area(64) - math.pi) < 2 * math.pi**3 / (3 * 64**2)


def test_kinetic_and_bending_of_trigonometric_fields():
    # midpoint averages: (cos ks_i + cos ks_i+1)/2 = cos(k ds/2) cos(k s_i+1/2); then the midpoint
    # rule is exact for trigonometric polynomials of degree < N
    N = 40
    s = 2 * np.pi * np.arange(N) / N
    c1 = math.cos(math.pi / N)                            # cos(ds/2)
    w = 0.7                                               # rigid rotation: v = w (cos s, sin s), |v| = w
    assert energy.kinetic(w * np.cos(s), w * np.sin(s)) == pytest.approx(math.pi * w**2 * c1**2, rel=1e-14)
    eps, k = 0.1, 5                                       # (1/2) int (1 + eps ck cos ks)^2 = pi (1 + eps^2 ck^2 / 2)
    ck = math.cos(k * math.pi / N)
    assert energy.bending(1 + eps * np.cos(k * s)) == pytest.approx(math.pi * (1 + (eps * ck) ** 2 / 2),
                                                                    rel=1e-14)
    # and (kappa_i + kappa_i+1)/2 = (theta_i+1 - theta_i)/ds (eq:c): the same B from the angles
    theta = s + 0.3 * np.sin(2 * s)
    kappa_mid = (np.roll(theta, -1) - theta + np.r_[np.zeros(N - 1), 2 * np.pi]) / (2 * np.pi / N)
    # nodal kappa whose midpoint averages are kappa_mid (N odd would be needed for uniqueness;
    # here the alternating part is set to zero, as the consistent start does)
    kh = np.fft.fft(kappa_mid) / np.exp(1j * np.pi * np.fft.fftfreq(N, 1 / N) / N) / np.cos(
        np.pi * np.fft.fftfreq(N, 1 / N) / N)
    kh[N // 2] = 0.0
    kappa = np.fft.ifft(kh).real
    assert energy.bending(kappa) == pytest.approx(0.5 * (2 * np.pi / N) * np.sum(kappa_mid**2), rel=1e-13)


# -- the run file -------------------------------------------------------------------------

def test_run_file_carries_the_energy_of_every_saved_step(tmp_path):
    p = RunParams(pressure=1.5, nodes=32, dt=0.01, t_end=0.5, init="mode", mode=2, alpha0=0.02,
                  save_every=5, scheme="nondissipative")
    simulate(p, out=tmp_path / "r.npz", progress=False)
    r = load_run(tmp_path / "r.npz")
    for k in ENERGY_FIELDS:
        assert getattr(r, k).shape == r.t.shape
    assert r.kinetic[0] == 0.0                            # released from rest
    np.testing.assert_allclose(r.bending, [energy.bending(k) for k in r.kappa], rtol=1e-14)
    np.testing.assert_allclose(r.area, energy.polygon_area(r.x, r.y), rtol=1e-14)
    np.testing.assert_allclose(r.energy, r.kinetic + r.bending + 1.5 * r.area, rtol=1e-14)
    assert r.kinetic[-1] > 0
    assert "energy" in r.meta and r.meta["scheme"] == "nondissipative"


def test_energy_fields_agree_between_model_and_io():
    assert ENERGY_FIELDS is energy.ENERGY_FIELDS     # one tuple: io imports the model's


def test_old_run_files_without_energy_still_load(tmp_path):
    T, N = 3, 8
    z = np.zeros((T, N))
    RunResult(t=np.arange(T, dtype=float), s=np.arange(N, dtype=float), x=z, y=z, theta=z, kappa=z,
              Fx=z, Fy=z, lam=z, meta={"status": "completed"}).save(tmp_path / "old.npz")
    r = load_run(tmp_path / "old.npz")
    assert all(getattr(r, k) is None for k in ENERGY_FIELDS)


# -- conservation -------------------------------------------------------------------------

def test_pressure_potential_is_needed_for_conservation():
    # P = 1.5 < p_2 = 3: a stable oscillation in which the area changes; K + B alone is not
    # conserved (the load does work -P dA), K + B + P A is (the non-dissipative scheme, 5 periods)
    p = RunParams(pressure=1.5, nodes=32, dt=0.01, t_end=8.0, init="mode", mode=2, alpha0=0.05,
                  scheme="nondissipative")
    r = simulate(p, progress=False)
    e_osc = r.energy[0] - energy.circle_energy(32, 1.5)
    dev_e = np.max(np.abs(r.energy - r.energy[0]))
    dev_kb = np.max(np.abs(r.kinetic + r.bending - r.kinetic[0] - r.bending[0]))
    # the midpoint quadratures are the box scheme's own energy: the trapezoidal rule keeps it to
    # O((omega dt)^2) of the nonlinear part, here 1e-5 of E_osc would already be a failure of
    # the definitions (the nodal quadratures oscillate by 5 % of E_osc at N = 32)
    assert dev_e < 1e-5 * e_osc, (dev_e, e_osc)
    assert dev_kb > 100 * dev_e


def _ramp_balance(dt):
    """max |K + B + W - E(0)| and max |K + B + P(t) A - E(0)| over a ramp P = 1.5 min(t/2, 1), t <= 4."""
    ring = DiscreteRing(32, 1.5)
    z0 = initial_state(ring, "mode", mode=2, alpha0=0.05)
    load = RampPressure(1.5, 2.0)
    st = TrapezoidalStepper(ring, z0, dt, load=load)
    work = energy.LoadWork(load, 0.0, energy.polygon_area(z0[0], z0[1]))
    assert not work.constant and work.work == 0.0         # P(0) = 0
    e_work, e_naive = [], []
    for _ in range(int(round(4.0 / dt))):
        st.step()
        work.advance(st.t, st.z[0], st.z[1])
        w = work.value(st.t, st.z[0], st.z[1])
        kb = energy.kinetic(*st.v) + energy.bending(st.z[3])
        e_work.append(kb + w)
        e_naive.append(kb + load(st.t) * energy.polygon_area(st.z[0], st.z[1]))
    e0 = energy.bending(z0[3])
    return np.max(np.abs(np.array(e_work) - e0)), np.max(np.abs(np.array(e_naive) - e0))


def test_load_work_of_a_ramp_closes_the_energy_balance():
    # K + B + W is conserved up to the O(dt^2) error of the trapezoid sums in time (the scheme's
    # and W's): halving dt must divide the imbalance by 4 (3 to 5 allows for the O(dt^3) terms);
    # P(t) A instead misses the whole P A(0) ~ 4.7 of potential the ramp puts in
    coarse, naive = _ramp_balance(0.02)
    fine, _ = _ramp_balance(0.01)
    assert 3.0 < coarse / fine < 5.0, (coarse, fine)
    e_osc = 0.5 * 0.05**2 * 9 * math.pi                   # (1/2) alpha^2 (n^2-1)^2 pi, mode 2
    assert fine < 1e-3 * e_osc
    assert naive > 1.0


def test_recorded_energies_are_the_per_level_formulas():
    # the recorder computes the box scheme's energies of all saved levels at once (trackers._Recorder);
    # reference: model.energy's formulas on each saved level alone, which must give the same bits
    # (the sums run along each contiguous row either way); E - K - B is the work P A_h (constant load)
    import ringbuckle
    from ringbuckle.model import energy
    r = ringbuckle.simulate(pressure=32.0, nodes=64, dt=1e-3, t_end=0.05, save_every=5, seed=1)
    for i in range(r.t.size):
        assert r.bending[i] == energy.bending(r.kappa[i])
        assert r.area[i] == energy.polygon_area(r.x[i], r.y[i])
        assert r.energy[i] - r.kinetic[i] - r.bending[i] == pytest.approx(32.0 * r.area[i], rel=1e-14)
    assert r.kinetic[0] == 0.0 and np.all(r.kinetic[1:] > 0.0)       # released from rest
