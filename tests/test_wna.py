"""Tests of ringbuckle.wna against independent references."""

import numpy as np
import pytest

from ringbuckle import wna


def _grid(N):
    return 2 * np.pi * np.arange(N) / N


@pytest.mark.parametrize("n", [2, 3, 5])
def test_initial_shape_matches_displacement_reconstruction(n):
    # eq:WNA_IC is printed separately from eq:U1/eq:U2 + eq:WNA_ShapeX/Y; the two
    # must agree identically (round-off only, hence 1e-14).
    s = _grid(64)
    x0, y0 = wna.initial_shape(s, n, 0.03)
    x1, y1 = wna.shape(s, 0.03, n)
    assert np.max(np.abs(x0 - x1)) < 1e-14
    assert np.max(np.abs(y0 - y1)) < 1e-14


@pytest.mark.parametrize("n", [2, 4])
def test_initial_shape_is_inextensible_to_third_order(n):
    # |r'|^2 = 1 + O(alpha^3): halving alpha must divide max| |r'| - 1 | by ~8.
    # r' computed spectrally (exact for this trigonometric polynomial).
    N = 256
    s = _grid(N)
    k = np.fft.fftfreq(N, 1.0 / N)

    def stretch(a):
        x, y = wna.initial_shape(s, n, a)
        xs = np.real(np.fft.ifft(1j * k * np.fft.fft(x)))
        ys = np.real(np.fft.ifft(1j * k * np.fft.fft(y)))
        return np.max(np.abs(np.hypot(xs, ys) - 1.0))

    e1, e2 = stretch(0.01), stretch(0.005)
    assert 7.0 < e1 / e2 < 9.0
    # the circle itself, alpha0 = 0 (independent closed form x=sin s, y=-cos s)
    x, y = wna.initial_shape(s, n, 0.0)
    assert np.allclose(x, np.sin(s), atol=1e-15) and np.allclose(y, -np.cos(s), atol=1e-15)


def test_initial_shape_rejects_bad_mode():
    with pytest.raises(ValueError):
        wna.initial_shape(_grid(8), 1, 0.01)
    with pytest.raises(ValueError):
        wna.initial_shape(_grid(8), 2.5, 0.01)
