"""servo.lti.expm, the zero-order hold's matrix exponential: exact on the matrices the servo
study discretises (against a Taylor series summed in rationals), scipy.linalg.expm's results
on random matrices of norms 1e-6 to 10 and the closed forms (that a servo-design run imports
no scipy: tests/test_startup.py)."""

import math
from fractions import Fraction

import numpy as np
import pytest
import scipy.linalg

import pads_models as pads
from pads_models.analyses.servo import friction
from pads_models.analyses.servo.lti import expm


def exact_expm(a: np.ndarray) -> np.ndarray:
    """exp(a) rounded once: the Taylor series of the float entries summed in exact rationals,
    past twice the spectral radius and until three terms in a row are below 2^-60 of the
    smallest nonzero entry of the sum."""
    n = len(a)
    x = [[Fraction(float(v)) for v in row] for row in a]
    term = [[Fraction(int(i == j)) for j in range(n)] for i in range(n)]
    total = [row[:] for row in term]
    radius, small = np.abs(np.linalg.eigvals(a)).max(), 0
    for k in range(1, 2000):
        term = [
            [sum(term[i][q] * x[q][j] for q in range(n)) / k for j in range(n)] for i in range(n)
        ]
        for i in range(n):
            for j in range(n):
                total[i][j] += term[i][j]
        smallest = min((abs(v) for row in total for v in row if v), default=Fraction(1))
        largest_term = max(abs(v) for row in term for v in row)
        small = small + 1 if largest_term < smallest / 2**60 else 0
        if k > 2 * radius and small == 3:
            return np.array([[float(v) for v in row] for row in total])
    raise AssertionError("the series did not converge")


def norm_difference(x, reference):
    """||x - reference||_1 / ||reference||_1."""
    return np.abs(x - reference).sum(axis=0).max() / np.abs(reference).sum(axis=0).max()


@pytest.fixture(scope="module")
def servo_matrices():
    """Every distinct block [[A dt, B dt], [0, 0]] the servo study exponentiates."""
    seen = {}

    def recording(block):
        seen.setdefault(block.tobytes() + bytes(block.shape), block.copy())
        return expm(block)

    with pytest.MonkeyPatch.context() as mp:
        mp.setattr(friction, "expm", recording)
        pads.run(pads.load_study("builtin:servo/pads_sta"))
    return list(seen.values())


def test_the_servo_study_discretises_small_and_badly_scaled_companion_blocks(servo_matrices):
    """What the servo matrices are: a few states each, the 8-state filter of the synthesis
    check with a 1-norm of 5e18 (its companion row) for a spectral radius of 0.16."""
    sizes = sorted(len(a) for a in servo_matrices)
    assert sizes[0] >= 2 and sizes[-1] == 9
    big = max(servo_matrices, key=len)
    assert np.abs(big).sum(axis=0).max() > 1e18
    assert np.abs(np.linalg.eigvals(big)).max() < 0.2


def test_expm_is_exact_on_the_servo_matrices(servo_matrices):
    """Each entry within 2e-15 of the correctly rounded exponential, down to the 1e-37 corner
    entries of the 8-state filter."""
    for a in servo_matrices:
        reference = exact_expm(a)
        ours = expm(a)
        assert np.array_equal(ours == 0.0, reference == 0.0)
        nonzero = reference != 0.0
        relative = np.abs(ours - reference)[nonzero] / np.abs(reference)[nonzero]
        assert relative.max() < 2e-15, len(a)


def test_expm_as_scipy_on_the_servo_matrices_but_the_companion_block_scipy_loses(servo_matrices):
    """scipy.linalg.expm solves (V - U) X = U by an LU of the transposed array (column
    pivoting): on the 8-state filter its 1-norm is off by 3.7e-10 (corner entries of 1e-25
    where the exact ones are below 1e-31, some of the wrong sign); the smaller blocks agree to
    1e-15 of the norm."""
    for a in servo_matrices:
        theirs = scipy.linalg.expm(a)
        tolerance = 1e-9 if len(a) == 9 else 1e-15
        assert norm_difference(expm(a), theirs) < tolerance, len(a)
    big = max(servo_matrices, key=len)
    assert norm_difference(scipy.linalg.expm(big), exact_expm(big)) > 1e-10  # scipy's error


@pytest.mark.parametrize("log_norm", range(-6, 2))
def test_expm_as_scipy_on_random_matrices(log_norm):
    """200 random matrices of 2 to 9 rows at each 1-norm 1e-6..10: within 1e-15 of scipy's
    1-norm up to norm 1, 1e-11 at norm 10 (the [13/13] approximant and squarings: up to 1.5e-12
    in 3000 matrices, where ours is within 1e-14 of the exact series, the next test)."""
    rng = np.random.default_rng(100 + log_norm)
    for _ in range(200):
        n = int(rng.integers(2, 10))
        a = rng.standard_normal((n, n))
        a *= 10.0**log_norm / np.abs(a).sum(axis=0).max()
        difference = norm_difference(expm(a), scipy.linalg.expm(a))
        assert difference < (1e-15 if log_norm <= 0 else 1e-11)


@pytest.mark.parametrize("norm", [1e-6, 1e-3, 0.1, 1.0, 10.0])
def test_expm_is_exact_on_random_matrices(norm):
    """Against the rational series: within 1e-14 of the 1-norm (the [3/3], [5/5] and [7/7]
    approximants, and at norm 10 the [13/13] with a squaring)."""
    rng = np.random.default_rng(7)
    for n in (2, 4, 6):
        a = rng.standard_normal((n, n))
        a *= norm / np.abs(a).sum(axis=0).max()
        assert norm_difference(expm(a), exact_expm(a)) < 1e-14


def test_expm_of_a_diagonal_matrix_is_the_exponential_of_its_diagonal():
    """Exact zeros off the diagonal; on it within 5e-14 (exp(-30) after three squarings:
    1.1e-14)."""
    d = np.array([-30.0, -1e-3, 0.0, 2e-8, 1.5, 7.0])
    np.testing.assert_allclose(expm(np.diag(d)), np.diag(np.exp(d)), rtol=5e-14, atol=0.0)


def test_expm_of_a_nilpotent_matrix_is_its_finite_series():
    """N^4 = 0: exp N = I + N + N^2/2 + N^3/6 (a strictly upper triangular 4x4)."""
    n = np.triu(np.arange(1.0, 17.0).reshape(4, 4), k=1) * 0.3
    series = np.eye(4) + n + n @ n / 2 + n @ n @ n / 6
    np.testing.assert_allclose(expm(n), series, rtol=1e-14, atol=0.0)
    np.testing.assert_array_equal(np.tril(expm(n), k=-1), 0.0)


@pytest.mark.parametrize("w", [1e-7, 0.01, 0.5, 2.0, 20.0])
def test_expm_of_a_rotation_generator_is_the_rotation(w):
    """[[0, -w], [w, 0]] -> [[cos w, -sin w], [sin w, cos w]]: every Pade order, and at w = 20
    three squarings."""
    c, s = math.cos(w), math.sin(w)
    np.testing.assert_allclose(
        expm(np.array([[0.0, -w], [w, 0.0]])), [[c, -s], [s, c]], rtol=0.0, atol=1e-14
    )


def test_expm_of_zero_is_the_identity():
    np.testing.assert_array_equal(expm(np.zeros((3, 3))), np.eye(3))
