"""The Level-1 attitude algorithm in a selectable arithmetic (pads_models.flight.arithmetic,
issue 13 section 2): the fixed-point emulation bit for bit against pure-Python integers,
float64 against itself and against the simulation's kernel, word length, rounding and
renormalisation, speed."""

from __future__ import annotations

import random

import numpy as np
import pytest

from pads_models.flight import arithmetic as ar
from pads_models.flight.arithmetic import Arithmetic
from pads_models.units import RAD_PER_ARCSEC

DT = 0.2
FLOAT64 = Arithmetic.of("float64")


def random_inputs(n: int, seed: int, largest_step_rad: float = 2e-3):
    """Rates of random sign and size (uncorrelated steps) and a random unit p0."""
    rng = np.random.default_rng(seed)
    omega = rng.uniform(-1, 1, (n, 3)) * largest_step_rad / DT
    p0 = rng.standard_normal(4)
    return p0 / np.linalg.norm(p0), omega


def slow_inputs(n: int):
    """An earth-pointing-like motion: the orbit rate about -y and a slow wobble."""
    t = np.arange(n) * DT
    omega = np.stack(
        [1e-4 * np.sin(t / 100), -7.29e-5 + 1e-4 * np.cos(t / 70), 8e-5 * np.sin(t / 50)], -1
    )
    p0 = np.array([0.1, 0.2, 0.3, np.sqrt(1 - 0.14)])
    return p0, omega


def error_arcsec(arith: Arithmetic, p0, omega) -> np.ndarray:
    ref = ar.propagate(p0, omega, DT, Arithmetic("float64", 64, "round", arith.renormalize_every)).p
    return ar.rotation_error_rad(ar.propagate(p0, omega, DT, arith).p, ref) / RAD_PER_ARCSEC


@pytest.mark.parametrize("bits", [8, 16, 24, 31, 32, 33, 48, 63, 64])
def test_the_double_length_product_matches_python_integers(bits):
    """a b / 2^s rounded half up or truncated (floor), wrapped to N bits: the 128-bit
    product from 32-bit limbs against Python's exact integers."""
    rnd = random.Random(bits)
    lim = 1 << (bits - 1)
    edges = [-lim, lim - 1, -1, 0, 1]
    for i in range(2000):
        a = edges[i % 5] if i < 25 else rnd.randrange(-lim, lim)
        b = edges[(i // 5) % 5] if i < 25 else rnd.randrange(-lim, lim)
        s = rnd.randrange(0, bits + 8) if i >= 25 else bits - 1
        for truncate in (False, True):
            v = a * b
            if s > 0:
                v = v >> s if truncate else (v + (1 << (s - 1))) >> s
            if not -(2**63) <= v < 2**63:
                continue  # a shift too small for the operands
            expected = ((v + lim) % (1 << bits)) - lim
            assert ar.fixed_multiply(np.int64(a), np.int64(b), s, truncate, bits) == expected, (
                a,
                b,
                s,
                truncate,
            )


@pytest.mark.parametrize("bits", [8, 16, 24, 32, 33, 48, 64])
@pytest.mark.parametrize("rounding", ["round", "truncate"])
@pytest.mark.parametrize("every", [0, 1, 7])
def test_the_fixed_point_kernel_is_the_pure_python_reference_bit_for_bit(bits, rounding, every):
    """300 steps of random rates: every word of p equal to the pure-Python recursion's."""
    p0, omega = random_inputs(300, seed=bits * 10 + every)
    arith = Arithmetic("fixed", bits, rounding, every)
    words = ar.propagate(p0, omega, DT, arith).words
    np.testing.assert_array_equal(words, ar.reference_fixed(p0, omega, DT, arith))


def test_float64_against_float64_is_exactly_zero():
    p0, omega = slow_inputs(5000)
    for every in (0, 1, 100):
        assert np.all(error_arcsec(Arithmetic("float64", 64, "round", every), p0, omega) == 0)


def test_float64_is_the_simulations_level1_kernel():
    """Renormalised every cycle, the float64 recursion is gyro_reference's (its series of
    sin/cos below 1e-3 rad per step), to rounding."""
    from pads_models.flight import gyro_reference

    p0, omega = slow_inputs(5000)
    p_sim, _ = gyro_reference.propagate(p0[None], omega[None], DT)
    np.testing.assert_allclose(ar.propagate(p0, omega, DT, FLOAT64).p, p_sim[0], atol=1e-14)


def test_64_bit_fixed_point_is_float64_to_its_rounding():
    p0, omega = slow_inputs(36_000)
    assert error_arcsec(Arithmetic("fixed", 64, "round", 1), p0, omega).max() < 1e-7


def test_the_error_falls_as_2_to_the_minus_n():
    """Truncation's drift is a bias of half an LSB per product: the 2-hour error halves
    with each bit (the fitted slope of log2(error) against N within 15 % of -1 from 24 to
    44 bits).  Rounding's error is smaller at every length and falls by more than 2^12
    from 24 to 40 bits, but not regularly: with pulse-quantised, slowly varying rates the
    rounding errors of successive steps are correlated (docs/flight_software.md)."""
    p0, omega = slow_inputs(36_000)
    bits = np.array([24, 28, 32, 36, 40, 44])
    trunc = np.array(
        [error_arcsec(Arithmetic("fixed", int(b), "truncate", 1), p0, omega)[-1] for b in bits]
    )
    slope = np.polyfit(bits, np.log2(trunc), 1)[0]
    assert -1.15 < slope < -0.85, slope
    rnd = np.array(
        [error_arcsec(Arithmetic("fixed", int(b), "round", 1), p0, omega)[-1] for b in bits]
    )
    assert np.all(rnd < trunc)
    assert rnd[0] / rnd[4] > 2**12


def test_truncation_drifts_and_rounding_random_walks():
    """Truncation: error(2 h) / error(1 h) = 2 (a drift).  Rounding, on uncorrelated
    random steps: the RMS over 8 runs of error(4T) / error(T) = 2 (a random walk: sqrt 4),
    well below truncation's 4."""
    p0, omega = slow_inputs(36_000)
    trunc = error_arcsec(Arithmetic("fixed", 32, "truncate", 1), p0, omega)
    assert trunc[-1] / trunc[18_000] == pytest.approx(2.0, rel=0.1)
    n = 8000
    ratio_round, ratio_trunc = [], []
    for rounding, out in (("round", ratio_round), ("truncate", ratio_trunc)):
        e = np.array(
            [
                error_arcsec(Arithmetic("fixed", 32, rounding, 1), *random_inputs(n, seed))
                for seed in range(8)
            ]
        )
        rms = np.sqrt(np.mean(e**2, axis=0))
        out.append(rms[n] / rms[n // 4])
    assert 1.5 < ratio_round[0] < 2.7, ratio_round
    assert ratio_trunc[0] > 3.2, ratio_trunc


def test_renormalisation_bounds_the_norm_error():
    """Renormalised every cycle |p| stays within a few LSBs of 1; every 100 cycles within
    what 100 steps add; never: it walks away (to 1e-3 of 1 at 24 bits, truncated)."""
    p0, omega = slow_inputs(36_000)
    for rounding in ("round", "truncate"):
        lsb = 2.0 ** -(24 - 2)
        norm = {
            every: np.abs(
                np.sqrt(ar.propagate(p0, omega, DT, Arithmetic("fixed", 24, rounding, every)).norm2)
                - 1
            ).max()
            for every in (1, 100, 0)
        }
        assert norm[1] < 8 * lsb
        assert norm[100] < 100 * 8 * lsb
        assert norm[0] > 100 * norm[1]
    f32 = ar.propagate(p0, omega, DT, Arithmetic.of("float32")).norm2
    assert np.abs(np.sqrt(f32) - 1).max() < 1e-6


def test_a_two_hour_case_runs_in_compiled_code():
    """36,000 Level-1 steps in 32-bit fixed point go through the compiled kernel, not a
    Python loop (its time is a benchmark: benchmarks/RESULTS-flight-software.md)."""
    p0, omega = slow_inputs(36_000)
    p = ar.propagate(p0, omega, DT, Arithmetic("fixed", 32, "round", 1))
    assert ar._fixed_kernel.compiled() or ar._fixed_kernel.signatures  # ahead of time or JIT
    assert p.p.shape == (36_001, 4) and np.all(np.isfinite(p.p))


@pytest.mark.parametrize(
    "args, message",
    [
        (("fixed", 4, "round", 1), "word_bits: expected a word length in bits from 8 to 64, got 4"),
        (("fixed", 65, "round", 1), "from 8 to 64, got 65"),
        (("fixed32", 32, "round", 1), "kind: unknown arithmetic 'fixed32'"),
        (("fixed", 32, "nearest", 1), "rounding: unknown rounding 'nearest'"),
        (("float32", 16, "round", 1), "float32 has 32-bit words"),
        (("fixed", 32, "round", -1), "renormalize_every: expected 0 (never)"),
    ],
)
def test_bad_arithmetic_is_refused(args, message):
    with pytest.raises(ValueError, match=message.replace("(", r"\(").replace(")", r"\)")):
        Arithmetic(*args)


def test_a_step_beyond_the_scale_of_theta_is_refused():
    p0, omega = slow_inputs(10)
    with pytest.raises(ValueError, match="exceeds the fixed-point scale"):
        ar.propagate(p0, omega * 1e4, DT, FLOAT64)


def test_an_interval_of_the_simulation_recomputed_in_an_arithmetic():
    """gyro_reference.in_arithmetic: the same start and rates, run by run; float64 agrees with
    the simulation's own kernel to rounding, 32-bit fixed point to a fraction of an arcsec."""
    from pads_models.flight import gyro_reference
    from pads_models.hardware.gyro import PULSE_WEIGHT_RAD

    rng = np.random.default_rng(2)
    pulses = rng.integers(-40, 40, size=(3, 1500, 3)).astype(float)
    p0 = np.tile([0.0, 0.0, 0.0, 1.0], (3, 1))
    interval = gyro_reference.propagate_interval(
        p0, np.zeros((3, 3)), pulses, np.eye(3), PULSE_WEIGHT_RAD, 0.2
    )
    for kind, bits, tol_arcsec in (("float64", 64, 1e-9), ("fixed", 32, 0.2)):
        again = gyro_reference.in_arithmetic(interval, Arithmetic.of(kind, bits), 0.2)
        assert again.p.shape == interval.p.shape and again.phi_tt is interval.phi_tt
        err = ar.rotation_error_rad(again.p.reshape(-1, 4), interval.p.reshape(-1, 4))
        assert err.max() / RAD_PER_ARCSEC < tol_arcsec, kind
