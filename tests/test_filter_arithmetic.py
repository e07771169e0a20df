"""The Kalman filter in the flight computer's arithmetic (report Sec. 5.3; Sec. 2.3.5, 5.0:
the DPA's double precision on 16-bit words)."""

import numpy as np
import pytest

from pads_models.flight import kalman
from pads_models.flight.filter_arithmetic import FilterArithmetic
from pads_models.flight.word import Arithmetic
from pads_models.units import RAD_PER_ARCSEC, RAD_PER_DEG, RAD_PER_S_PER_DEG_PER_HR

P0_SIGMA = np.array([0.114 * RAD_PER_DEG] * 3 + [0.05 * RAD_PER_S_PER_DEG_PER_HR] * 3)
R_SIGMA = 1.0 * RAD_PER_ARCSEC


def arith(kind, bits=None, rounding="round"):
    return FilterArithmetic.of(Arithmetic.of(kind, bits, rounding), P0_SIGMA, R_SIGMA)


def run_filter(arithmetic, n_updates=48, interval_s=300.0):
    """The covariance recursion of the PADS filter (Table 3-6 Q, R, P0) over a fixed sequence
    of star geometries, with the rate error held at zero: P (n_updates, 6, 6)."""
    rng = np.random.default_rng(7)
    phi = kalman.transition(np.eye(3)[None], -interval_s * np.eye(3)[None])
    Q = np.diag([6e-12] * 3 + [1e-16] * 3)
    R = np.eye(2)[None] * R_SIGMA**2
    P = np.diag(P0_SIGMA**2)[None]
    if arithmetic is not None:
        P = arithmetic.covariance(P)
    out = []
    for _ in range(n_updates):
        u = rng.normal(size=3)
        u = (u / np.linalg.norm(u))[None]
        u[:, 1] = np.abs(u[:, 1])
        H = kalman.measurement_matrix(u / np.linalg.norm(u), np.eye(3)[None])
        P = kalman.propagate_covariance(P, phi, Q, arithmetic)
        P = kalman.update(P, H, R, np.zeros((1, 2)), True, arithmetic=arithmetic).P
        out.append(P[0])
    return np.array(out)


def test_float64_is_the_plain_filter_bit_for_bit():
    assert np.array_equal(run_filter(None), run_filter(arith("float64")))


def test_fixed_words_hold_multiples_of_their_lsb_and_saturate():
    a = arith("fixed", 16)
    s = np.array(a.state_scale)
    P = np.diag(P0_SIGMA**2)[None] * 1.37
    stored = a.covariance(P)
    lsb = np.multiply.outer(s, s) * 2.0**-15
    words = stored[0] / lsb
    assert np.array_equal(words, np.round(words))
    assert np.all(np.abs(stored[0] - P[0]) <= lsb / 2 * (1 + 1e-12))
    big = a.correction(np.array([[1.0] * 6]))  # far beyond every full scale
    assert np.allclose(big[0], s * (1 - 2.0**-15))
    t = arith("fixed", 16, "truncate").covariance(P)
    assert np.all(t[0] <= P[0]) and np.all(P[0] - t[0] < lsb)


def test_the_scales_are_powers_of_two_with_room_for_four_sigma():
    a = arith("fixed", 32)
    for s, sigma in zip(a.state_scale, P0_SIGMA, strict=True):
        assert np.log2(s) == np.round(np.log2(s)) and 4 * sigma <= s < 8 * sigma


def test_32_bit_fixed_and_float32_keep_the_covariance_16_bit_does_not():
    """Double precision on the DPA's 16-bit words (32-bit fixed point) holds the converged
    covariance to a part in a thousand; single precision words cannot represent it (the
    report's reason for double precision): the attitude variance rounds to nothing."""
    exact = run_filter(None)
    sigma = np.sqrt(np.diagonal(exact, 0, -2, -1))
    assert sigma[-1, 0] / RAD_PER_ARCSEC < 5  # converged to arcseconds
    for kind, bits, tol in (("fixed", 32, 2e-3), ("float32", None, 2e-3)):
        P = run_filter(arith(kind, bits))
        s = np.sqrt(np.abs(np.diagonal(P, 0, -2, -1)))
        assert np.all(kalman.positive_definite(P)), kind
        assert np.max(np.abs(s[-12:] / sigma[-12:] - 1)) < tol, kind
    P16 = run_filter(arith("fixed", 16))
    assert not np.all(kalman.positive_definite(P16))


def test_longer_words_than_float64_can_hold_are_refused():
    with pytest.raises(ValueError, match="word_bits.*53"):
        arith("fixed", 54)
    with pytest.raises(ValueError, match="positive initial sigma"):
        FilterArithmetic.of(Arithmetic.of("fixed", 32), np.zeros(6), R_SIGMA)
