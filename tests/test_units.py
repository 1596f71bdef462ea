"""Tests of ringbuckle.theory.units against the paper's experiment and hand calculations."""

import math

import pytest

from ringbuckle.theory import units

# Fig. fig:ExptTimeSeries: E = 42 kPa, h = 1 mm (square), a = 24 mm, gamma = 26.5 mN/m, rho = 1000
EXPT = dict(youngs=42e3, density=1000.0, radius=24e-3, thickness=1e-3, tension=26.5e-3)


def test_paper_experiment_square_section():
    r = units.ring_parameters(section="square", **EXPT)
    # the caption's P ~ 105 and t* ~ 0.31 s are quoted to 2-3 digits: 1 % and 2 %
    assert r["P"] == pytest.approx(105, rel=0.01)
    assert r["t_star"] == pytest.approx(0.31, rel=0.02)
    # hand values: B = 42e3 * 1e-12/12 = 3.5e-9 N m^2; P = 0.0265 * 0.024^3 / 3.5e-9
    assert r["bending_stiffness"] == pytest.approx(3.5e-9, rel=1e-12)
    assert r["P"] == pytest.approx(0.0265 * 0.024**3 / 3.5e-9, rel=1e-12)
    assert r["t_star"] == pytest.approx(0.024**2 * math.sqrt(1e-3 / 3.5e-9), rel=1e-12)
    assert r["n_star"] == 7
    assert r["growth_time"] == pytest.approx(r["t_star"] / r["sigma_max"], rel=1e-14)
    # eqn:sigmaDim (large-P) vs exact: P/2 vs sigma_max within ~1/P + discreteness (3 %)
    assert r["sigma_asymptotic_per_s"] == pytest.approx(r["sigma_max_per_s"], rel=0.03)
    assert r["eta"] == pytest.approx(1e-6 / (12 * (2 * math.pi * 0.024) ** 2), rel=1e-12)
    assert r["eta"] < 1e-4  # the paper's "eta ~ 1e-4" is an upper-bound order of magnitude


def test_paper_circle_formula_gives_110():
    # Section II.A's I = A^2/(4 pi) with A = h^2 (a square's area) -> P ~ 110, t* ~ 0.315 s.
    r = units.ring_parameters(section="square", **EXPT)
    I_paper = (1e-3**2) ** 2 / (4 * math.pi)
    P_paper = r["P"] * r["second_moment"] / I_paper
    assert P_paper == pytest.approx(110, rel=0.01)
    # and a genuine circle of diameter h obeys I = A^2/(4 pi)
    A, I = units.section_properties("circle", 2e-3)
    assert I == pytest.approx(A**2 / (4 * math.pi), rel=1e-14)


def test_pressure_load_is_pressure_times_thickness():
    r1 = units.ring_parameters(section="square", **EXPT)
    kw = dict(EXPT)
    kw.pop("tension")
    r2 = units.ring_parameters(section="square", pressure_load=26.5, **kw)  # gamma/h in Pa
    assert r2["line_load"] == pytest.approx(26.5e-3, rel=1e-14)
    assert r2["P"] == pytest.approx(r1["P"], rel=1e-14)


@pytest.mark.parametrize("bad", [0.0, -1.0, float("nan"), float("inf"), "x"])
def test_bad_input_raises(bad):
    kw = dict(EXPT, section="square")
    for key in ("youngs", "density", "radius", "thickness", "tension"):
        with pytest.raises(ValueError, match=key):
            units.ring_parameters(**dict(kw, **{key: bad}))


def test_load_and_section_choice():
    kw = dict(EXPT, section="square")
    with pytest.raises(ValueError, match="exactly one"):
        units.ring_parameters(**kw, pressure_load=1.0)
    kw.pop("tension")
    with pytest.raises(ValueError, match="exactly one"):
        units.ring_parameters(**kw)
    with pytest.raises(ValueError, match="section"):
        units.ring_parameters(**dict(EXPT, section="hexagon"))
