"""The Level-1 attitude algorithm (report Sec. 5.1, Figure 5-3) in a selectable arithmetic:
``float64``, ``float32``, or fixed point of N-bit two's-complement words (N = 8 to 64) with
rounding or truncation, and renormalisation of the Euler symmetric parameters every K
cycles or never: what the report's Figure 5-4 ("Effects of Roundoff Error") is about.  The
report's DPA is a 16-bit machine computing the attitude in double precision, i.e. 32-bit
fixed point (Sec. 2.3.5, 5.0).

Each step is the closed form of ``gyro_reference``: theta = w dT; s0 = sin(a/2)/a and
c0 = cos(a/2) of a = |theta|; dq = (s0 theta, c0); p <- dq (x) p; every K steps
p <- p / |p|.  Here s0 and c0 are their series to a^6 (exact to 1e-20 below the largest
step, 2^-7 rad, i.e. to the 64-bit word), as a fixed-point program evaluates them, in every
arithmetic, so that the comparison with float64 is one of arithmetic alone.

Fixed-point scaling (a value is an integer times its least significant bit, LSB; an N-bit
word holds -2^(N-1) .. 2^(N-1) - 1):

=================  ==============  ==================  ===================================
quantity           full scale      LSB                 why
=================  ==============  ==================  ===================================
p, dq's c0, s0,    [-2, 2)         2^-(N-2)            |p_i| <= 1, and 1 itself and a norm
|p|^2, 1/|p|                                           a little above 1 must fit: a sign
                                                       bit and one integer bit
theta_i = w_i dT   [-2^-7, 2^-7)   2^-(N+6)            a power of two just above the
                                                       largest step, 1.5 deg/s x 0.2 s =
                                                       5.2e-3 rad (Sec. 2.3.3): a product
                                                       with p is a shift, not a multiply
s0 theta_i         [-2^-8, 2^-8)   2^-(N+7)            s0 <= 1/2
a^2 = |theta|^2    [-2^-12, 2^-12) 2^-(N+11)           3 x 2^-14 fits
=================  ==============  ==================  ===================================

The angle increment is scaled to a power of two rather than to the pulse weight
(0.1 arcsec): the rate w^ = G q dN / dT - b^ is not a whole number of pulses once the
geometry matrix and the bias are applied, and a power-of-two scale makes every product in
the transition a shift of the double-length product.  Every multiply forms the exact
double-length product and rounds (or truncates) it once into its destination's scale;
adds are exact.  Rounding is round-half-up (add half an LSB, then shift: the hardware
rounding); truncation drops the bits (toward minus infinity, two's complement).  Constants
(1/8, 1/48, ...) are rounded to the word.  The reciprocal square root of the
renormalisation is three Newton steps y <- y + y (1 - |p|^2 y^2) / 2 from y = 1, the
routine a fixed-point machine would run.  The rate input (float64) enters by one
rounding or truncation into theta's scale: the gyro processing's output word.

The fixed-point kernel emulates N-bit words in int64 with a 128-bit product built from
32-bit limbs (numba, compiled); ``reference_fixed`` is an independent pure-Python version
(Python integers) that the tests compare bit for bit.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from pads_models.flight.word import (  # noqa: F401  (re-exported: the arithmetic's API)
    ARITHMETICS,
    MAX_WORD_BITS,
    MIN_WORD_BITS,
    ROUNDINGS,
    Arithmetic,
)
from pads_models.jit import njit

THETA_FULL_SCALE_EXP = -7  # theta_i in [-2^-7, 2^-7) rad
LARGEST_STEP_RAD = 2.0**THETA_FULL_SCALE_EXP
NEWTON_STEPS = 3

# series of s0 = sin(a/2)/a and c0 = cos(a/2) in a2 = a^2
S0_SERIES = (0.5, -1.0 / 48.0, 1.0 / 3840.0, -1.0 / 645120.0)
C0_SERIES = (1.0, -1.0 / 8.0, 1.0 / 384.0, -1.0 / 46080.0)


@dataclass(frozen=True)
class FixedFormat:
    """Fraction bits (LSB = 2^-bits) of each quantity in an N-bit word (the module's
    table)."""

    word_bits: int

    @property
    def p(self) -> int:
        return self.word_bits - 2

    @property
    def theta(self) -> int:
        return self.word_bits - 1 - THETA_FULL_SCALE_EXP

    @property
    def q(self) -> int:
        return self.theta + 1

    @property
    def a2(self) -> int:
        return self.word_bits - 1 - 2 * THETA_FULL_SCALE_EXP - 2


# --------------------------------------------------------------------------- fixed point
# Values are int64 holding N-bit words.  A product is formed exactly on 128 bits (from
# 32-bit limbs, as unsigned magnitudes) and shifted right by s bits with round-half-up
# (floor(x / 2^s + 1/2)) or truncation (floor(x / 2^s)), then wrapped to N bits.

_M32 = np.uint64(0xFFFFFFFF)
_ONES = np.uint64(0xFFFFFFFFFFFFFFFF)
_U0 = np.uint64(0)
_U1 = np.uint64(1)
_U32 = np.uint64(32)
_U64 = np.uint64(64)


@njit(inline="always")
def _magnitude(a):
    """|a| of an int64 as uint64 (2^63 for the most negative)."""
    if a >= 0:
        return np.uint64(a)
    return np.uint64(-(a + 1)) + _U1


@njit(inline="always")
def _bit(hi, lo, k):
    """Bit k (0 to 127) of the 128-bit (hi, lo)."""
    if k < 64:
        return (lo >> np.uint64(k)) & _U1
    return (hi >> np.uint64(k - 64)) & _U1


@njit(inline="always")
def _any_below(hi, lo, k):
    """Any of the bits 0 .. k-1 set."""
    if k <= 0:
        return False
    if k < 64:
        return (lo & ((_U1 << np.uint64(k)) - _U1)) != _U0
    if k == 64:
        return lo != _U0
    return lo != _U0 or (hi & ((_U1 << np.uint64(k - 64)) - _U1)) != _U0


@njit(inline="always")
def _shifted(hi, lo, s):
    """(hi, lo) >> s, the low 64 bits."""
    if s == 0:
        return lo
    if s < 64:
        return (lo >> np.uint64(s)) | (hi << np.uint64(64 - s))
    if s == 64:
        return hi
    return hi >> np.uint64(s - 64)


@njit(inline="always")
def _wrap(x, bits):
    """x as an N-bit two's-complement word (overflow wraps, as the hardware's)."""
    if bits >= 64:
        return x
    half = np.int64(1) << np.int64(bits - 1)
    mask = (np.int64(1) << np.int64(bits)) - np.int64(1)
    return ((x + half) & mask) - half


@njit
def fixed_multiply(a, b, s, truncate, bits):
    """a b / 2^s rounded (or truncated) to an integer, wrapped to an N-bit word."""
    ma, mb = _magnitude(a), _magnitude(b)
    negative = (a < 0) != (b < 0)
    a_lo, a_hi = ma & _M32, ma >> _U32
    b_lo, b_hi = mb & _M32, mb >> _U32
    p0, p1, p2, p3 = a_lo * b_lo, a_lo * b_hi, a_hi * b_lo, a_hi * b_hi
    mid = (p0 >> _U32) + (p1 & _M32) + (p2 & _M32)
    lo = (p0 & _M32) | (mid << _U32)
    hi = p3 + (p1 >> _U32) + (p2 >> _U32) + (mid >> _U32)
    q = _shifted(hi, lo, s)
    if s > 0:
        if truncate:
            if negative and _any_below(hi, lo, s):
                q += _U1
        else:
            half = _bit(hi, lo, s - 1) == _U1
            if negative:
                if half and _any_below(hi, lo, s - 1):
                    q += _U1
            elif half:
                q += _U1
    value = np.int64(q & (_ONES >> _U1))
    if negative:
        value = -value
    return _wrap(value, bits)


@njit(inline="always")
def _quantize(x, frac, truncate, bits):
    """A float64 as an N-bit word with ``frac`` fraction bits (x 2^frac is exact)."""
    scaled = x * 2.0**frac
    v = np.floor(scaled) if truncate else np.floor(scaled + 0.5)
    return _wrap(np.int64(v), bits)


@njit(signature="f8[:], f8[:,:], f8, i8, b1, i8, out i8[:,:], out f8[:]")
def _fixed_kernel(p0, omega, dt, bits, truncate, every, p_out, norm2_out):
    """The Level-1 steps in N-bit fixed point; p_out (n + 1, 4) int64 words (LSB
    2^-(N-2)), norm2_out (n + 1,) float64 |p|^2 before any renormalisation of the step."""
    fp = bits - 2
    ft = bits - 1 - THETA_FULL_SCALE_EXP
    fq = ft + 1
    fa = bits - 1 - 2 * THETA_FULL_SCALE_EXP - 2
    s0c = np.empty(4, np.int64)
    c0c = np.empty(4, np.int64)
    for i in range(4):
        s0c[i] = _quantize(S0_SERIES[i], fp, False, bits)
        c0c[i] = _quantize(C0_SERIES[i], fp, False, bits)
    one = np.int64(1) << np.int64(fp)
    x = _quantize(p0[0], fp, False, bits)
    y = _quantize(p0[1], fp, False, bits)
    z = _quantize(p0[2], fp, False, bits)
    w = _quantize(p0[3], fp, False, bits)
    p_out[0, 0], p_out[0, 1], p_out[0, 2], p_out[0, 3] = x, y, z, w
    norm2_out[0] = (float(x) ** 2 + float(y) ** 2 + float(z) ** 2 + float(w) ** 2) * 2.0 ** (
        -2 * fp
    )
    n = omega.shape[0]
    for k in range(n):
        t1 = _quantize(omega[k, 0] * dt, ft, truncate, bits)
        t2 = _quantize(omega[k, 1] * dt, ft, truncate, bits)
        t3 = _quantize(omega[k, 2] * dt, ft, truncate, bits)
        # a2 = |theta|^2 (scale fa), a4 = a2^2, a6 = a2^3 (scale fa)
        a2 = _wrap(
            fixed_multiply(t1, t1, 2 * ft - fa, truncate, bits)
            + fixed_multiply(t2, t2, 2 * ft - fa, truncate, bits)
            + fixed_multiply(t3, t3, 2 * ft - fa, truncate, bits),
            bits,
        )
        a4 = fixed_multiply(a2, a2, fa, truncate, bits)
        a6 = fixed_multiply(a4, a2, fa, truncate, bits)
        s0 = s0c[0]
        c0 = c0c[0]
        s0 += fixed_multiply(a2, s0c[1], fa, truncate, bits)
        c0 += fixed_multiply(a2, c0c[1], fa, truncate, bits)
        s0 += fixed_multiply(a4, s0c[2], fa, truncate, bits)
        c0 += fixed_multiply(a4, c0c[2], fa, truncate, bits)
        s0 = _wrap(s0 + fixed_multiply(a6, s0c[3], fa, truncate, bits), bits)
        c0 = _wrap(c0 + fixed_multiply(a6, c0c[3], fa, truncate, bits), bits)
        # dq's vector part s0 theta (scale fq)
        qx = fixed_multiply(s0, t1, fp + ft - fq, truncate, bits)
        qy = fixed_multiply(s0, t2, fp + ft - fq, truncate, bits)
        qz = fixed_multiply(s0, t3, fp + ft - fq, truncate, bits)
        # p <- dq (x) p, each product into p's scale
        nx = (
            fixed_multiply(c0, x, fp, truncate, bits)
            + fixed_multiply(qz, y, fq, truncate, bits)
            - fixed_multiply(qy, z, fq, truncate, bits)
            + fixed_multiply(qx, w, fq, truncate, bits)
        )
        ny = (
            -fixed_multiply(qz, x, fq, truncate, bits)
            + fixed_multiply(c0, y, fp, truncate, bits)
            + fixed_multiply(qx, z, fq, truncate, bits)
            + fixed_multiply(qy, w, fq, truncate, bits)
        )
        nz = (
            fixed_multiply(qy, x, fq, truncate, bits)
            - fixed_multiply(qx, y, fq, truncate, bits)
            + fixed_multiply(c0, z, fp, truncate, bits)
            + fixed_multiply(qz, w, fq, truncate, bits)
        )
        nw = (
            -fixed_multiply(qx, x, fq, truncate, bits)
            - fixed_multiply(qy, y, fq, truncate, bits)
            - fixed_multiply(qz, z, fq, truncate, bits)
            + fixed_multiply(c0, w, fp, truncate, bits)
        )
        x, y, z, w = _wrap(nx, bits), _wrap(ny, bits), _wrap(nz, bits), _wrap(nw, bits)
        norm2_out[k + 1] = (
            float(x) ** 2 + float(y) ** 2 + float(z) ** 2 + float(w) ** 2
        ) * 2.0 ** (-2 * fp)
        if every > 0 and (k + 1) % every == 0:
            s = _wrap(
                fixed_multiply(x, x, fp, truncate, bits)
                + fixed_multiply(y, y, fp, truncate, bits)
                + fixed_multiply(z, z, fp, truncate, bits)
                + fixed_multiply(w, w, fp, truncate, bits),
                bits,
            )
            r = one
            for _ in range(NEWTON_STEPS):
                yy = fixed_multiply(r, r, fp, truncate, bits)
                e = _wrap(one - fixed_multiply(s, yy, fp, truncate, bits), bits)
                r = _wrap(r + fixed_multiply(r, e, fp + 1, truncate, bits), bits)
            x = fixed_multiply(x, r, fp, truncate, bits)
            y = fixed_multiply(y, r, fp, truncate, bits)
            z = fixed_multiply(z, r, fp, truncate, bits)
            w = fixed_multiply(w, r, fp, truncate, bits)
        p_out[k + 1, 0], p_out[k + 1, 1], p_out[k + 1, 2], p_out[k + 1, 3] = x, y, z, w


# --------------------------------------------------------------------------- floats


@njit(signature="f8[:], f8[:,:], f8, i8, out f8[:,:], out f8[:]")
def _float64_kernel(p0, omega, dt, every, p_out, norm2_out):
    x, y, z, w = p0[0], p0[1], p0[2], p0[3]
    p_out[0, 0], p_out[0, 1], p_out[0, 2], p_out[0, 3] = x, y, z, w
    norm2_out[0] = x * x + y * y + z * z + w * w
    for k in range(omega.shape[0]):
        t1, t2, t3 = omega[k, 0] * dt, omega[k, 1] * dt, omega[k, 2] * dt
        a2 = t1 * t1 + t2 * t2 + t3 * t3
        a4 = a2 * a2
        a6 = a4 * a2
        s0 = S0_SERIES[0] + a2 * S0_SERIES[1] + a4 * S0_SERIES[2] + a6 * S0_SERIES[3]
        c0 = C0_SERIES[0] + a2 * C0_SERIES[1] + a4 * C0_SERIES[2] + a6 * C0_SERIES[3]
        qx, qy, qz = s0 * t1, s0 * t2, s0 * t3
        nx = c0 * x + qz * y - qy * z + qx * w
        ny = -qz * x + c0 * y + qx * z + qy * w
        nz = qy * x - qx * y + c0 * z + qz * w
        nw = -qx * x - qy * y - qz * z + c0 * w
        x, y, z, w = nx, ny, nz, nw
        norm2_out[k + 1] = x * x + y * y + z * z + w * w
        if every > 0 and (k + 1) % every == 0:
            r = 1.0 / np.sqrt(norm2_out[k + 1])
            x, y, z, w = x * r, y * r, z * r, w * r
        p_out[k + 1, 0], p_out[k + 1, 1], p_out[k + 1, 2], p_out[k + 1, 3] = x, y, z, w


@njit(signature="f8[:], f8[:,:], f8, i8, out f8[:,:], out f8[:]")
def _float32_kernel(p0, omega, dt, every, p_out, norm2_out):
    one = np.float32(1.0)
    s0c = np.array(S0_SERIES, dtype=np.float32)
    c0c = np.array(C0_SERIES, dtype=np.float32)
    dt32 = np.float32(dt)
    x, y, z, w = np.float32(p0[0]), np.float32(p0[1]), np.float32(p0[2]), np.float32(p0[3])
    p_out[0, 0], p_out[0, 1], p_out[0, 2], p_out[0, 3] = x, y, z, w
    norm2_out[0] = float(x * x + y * y + z * z + w * w)
    for k in range(omega.shape[0]):
        t1 = np.float32(omega[k, 0]) * dt32
        t2 = np.float32(omega[k, 1]) * dt32
        t3 = np.float32(omega[k, 2]) * dt32
        a2 = t1 * t1 + t2 * t2 + t3 * t3
        a4 = a2 * a2
        a6 = a4 * a2
        s0 = s0c[0] + a2 * s0c[1] + a4 * s0c[2] + a6 * s0c[3]
        c0 = c0c[0] + a2 * c0c[1] + a4 * c0c[2] + a6 * c0c[3]
        qx, qy, qz = s0 * t1, s0 * t2, s0 * t3
        nx = c0 * x + qz * y - qy * z + qx * w
        ny = -qz * x + c0 * y + qx * z + qy * w
        nz = qy * x - qx * y + c0 * z + qz * w
        nw = -qx * x - qy * y - qz * z + c0 * w
        x, y, z, w = nx, ny, nz, nw
        n2 = x * x + y * y + z * z + w * w
        norm2_out[k + 1] = float(n2)
        if every > 0 and (k + 1) % every == 0:
            r = one / np.sqrt(n2)
            x, y, z, w = x * r, y * r, z * r, w * r
        p_out[k + 1, 0], p_out[k + 1, 1] = float(x), float(y)
        p_out[k + 1, 2], p_out[k + 1, 3] = float(z), float(w)


# --------------------------------------------------------------------------- the calls


@dataclass(frozen=True)
class Propagation:
    """The attitude of every Level-1 step in one arithmetic: ``p`` (n + 1, 4) as the
    words' values (not normalised when renormalisation is off), ``norm2`` (n + 1,) |p|^2
    before each step's renormalisation, ``words`` (n + 1, 4) the fixed-point integers
    (None for the floats)."""

    arithmetic: Arithmetic
    p: np.ndarray
    norm2: np.ndarray
    words: np.ndarray | None


def check_motion(omega_rad_per_s: np.ndarray, dt_s: float) -> None:
    largest = float(np.max(np.abs(omega_rad_per_s))) * dt_s if omega_rad_per_s.size else 0.0
    if largest >= LARGEST_STEP_RAD:
        raise ValueError(
            f"motion: a Level-1 step of {largest:.3g} rad exceeds the "
            f"fixed-point scale of theta (2^-7 rad per axis)"
        )


def propagate(
    p0: np.ndarray, omega_rad_per_s: np.ndarray, dt_s: float, arithmetic: Arithmetic
) -> Propagation:
    """The Level-1 attitude recursion from p0 (4,) under the rates omega (n, 3) held
    over each step of dT = dt_s, in ``arithmetic``."""
    omega = np.ascontiguousarray(omega_rad_per_s, dtype=float)
    check_motion(omega, dt_s)
    p0 = np.ascontiguousarray(p0, dtype=float)
    n = omega.shape[0]
    norm2 = np.empty(n + 1)
    every = arithmetic.renormalize_every
    if arithmetic.kind == "fixed":
        words = np.empty((n + 1, 4), np.int64)
        _fixed_kernel(
            p0,
            omega,
            float(dt_s),
            arithmetic.word_bits,
            arithmetic.rounding == "truncate",
            every,
            words,
            norm2,
        )
        p = words.astype(float) * 2.0 ** -FixedFormat(arithmetic.word_bits).p
        return Propagation(arithmetic, p, norm2, words)
    p = np.empty((n + 1, 4))
    kernel = _float64_kernel if arithmetic.kind == "float64" else _float32_kernel
    kernel(p0, omega, float(dt_s), every, p, norm2)
    return Propagation(arithmetic, p, norm2, None)


def kernels() -> tuple:
    return (_fixed_kernel, _float64_kernel, _float32_kernel, fixed_multiply)


# --------------------------------------------------------------------------- reference


def reference_fixed(p0, omega_rad_per_s, dt_s: float, arithmetic: Arithmetic) -> np.ndarray:
    """The fixed-point recursion in pure Python integers (no limbs, no numba): the words
    (n + 1, 4) the kernel must reproduce bit for bit.  Slow; for tests."""
    bits, truncate = arithmetic.word_bits, arithmetic.rounding == "truncate"
    fmt = FixedFormat(bits)
    fp, ft, fq, fa = fmt.p, fmt.theta, fmt.q, fmt.a2
    half, size = 1 << (bits - 1), 1 << bits

    def wrap(v: int) -> int:
        return ((v + half) % size) - half

    def quant(x: float, frac: int, trunc: bool) -> int:
        scaled = x * 2.0**frac
        return wrap(math.floor(scaled) if trunc else math.floor(scaled + 0.5))

    def mul(a: int, b: int, s: int) -> int:
        v = a * b
        if s > 0:
            v = v >> s if truncate else (v + (1 << (s - 1))) >> s
        return wrap(v)

    s0c = [quant(c, fp, False) for c in S0_SERIES]
    c0c = [quant(c, fp, False) for c in C0_SERIES]
    one = 1 << fp
    x, y, z, w = (quant(float(v), fp, False) for v in p0)
    out = [(x, y, z, w)]
    for k, (o1, o2, o3) in enumerate(np.asarray(omega_rad_per_s, dtype=float)):
        t1, t2, t3 = (quant(float(o) * dt_s, ft, truncate) for o in (o1, o2, o3))
        a2 = wrap(mul(t1, t1, 2 * ft - fa) + mul(t2, t2, 2 * ft - fa) + mul(t3, t3, 2 * ft - fa))
        a4 = mul(a2, a2, fa)
        a6 = mul(a4, a2, fa)
        s0 = wrap(s0c[0] + mul(a2, s0c[1], fa) + mul(a4, s0c[2], fa) + mul(a6, s0c[3], fa))
        c0 = wrap(c0c[0] + mul(a2, c0c[1], fa) + mul(a4, c0c[2], fa) + mul(a6, c0c[3], fa))
        qx, qy, qz = (mul(s0, t, fp + ft - fq) for t in (t1, t2, t3))
        nx = mul(c0, x, fp) + mul(qz, y, fq) - mul(qy, z, fq) + mul(qx, w, fq)
        ny = -mul(qz, x, fq) + mul(c0, y, fp) + mul(qx, z, fq) + mul(qy, w, fq)
        nz = mul(qy, x, fq) - mul(qx, y, fq) + mul(c0, z, fp) + mul(qz, w, fq)
        nw = -mul(qx, x, fq) - mul(qy, y, fq) - mul(qz, z, fq) + mul(c0, w, fp)
        x, y, z, w = wrap(nx), wrap(ny), wrap(nz), wrap(nw)
        every = arithmetic.renormalize_every
        if every > 0 and (k + 1) % every == 0:
            s = wrap(mul(x, x, fp) + mul(y, y, fp) + mul(z, z, fp) + mul(w, w, fp))
            r = one
            for _ in range(NEWTON_STEPS):
                e = wrap(one - mul(s, mul(r, r, fp), fp))
                r = wrap(r + mul(r, e, fp + 1))
            x, y, z, w = mul(x, r, fp), mul(y, r, fp), mul(z, r, fp), mul(w, r, fp)
        out.append((x, y, z, w))
    return np.array(out, dtype=np.int64)


# --------------------------------------------------------------------------- errors


def rotation_error_rad(p: np.ndarray, p_reference: np.ndarray) -> np.ndarray:
    """The angle (rad) of the rotation between p and p_reference, both normalised here,
    shapes (..., 4) -> (...): 4 arcsin(|u - v| / 2) of the unit vectors u, v (v's sign
    taken so that u . v >= 0), exactly zero for equal inputs and accurate for small
    angles (differences, not products); pi where p is zero (the attitude was lost)."""
    norm = np.linalg.norm(p, axis=-1, keepdims=True)
    unit = p / np.where(norm > 0, norm, 1.0)
    ref = p_reference / np.linalg.norm(p_reference, axis=-1, keepdims=True)
    ref = np.where(np.sum(unit * ref, axis=-1, keepdims=True) < 0, -ref, ref)
    chord = np.linalg.norm(unit - ref, axis=-1)
    angle = 4.0 * np.arcsin(np.minimum(0.5 * chord, 1.0))
    return np.where(norm[..., 0] > 0, np.minimum(angle, np.pi), np.pi)
