"""Linear time-invariant SISO systems for the servo analyses: rational transfer functions,
stability margins, the controllable canonical state space, the analog Butterworth low-pass
and the matrix exponential of the zero-order-hold discretisation.

Why not python-control, scipy.signal and scipy.linalg: importing them costs ~1.4 s per process
(scipy.signal rewrites its docstrings at import; scipy.linalg 0.1-0.3 s, for one expm),
more than every linear computation of the servo study; and the tests check these results
against python-control and scipy, which are independent references only while the product
does not use them.  The conventions are python-control's and scipy's (cited per function),
and the arithmetic forms the same polynomials.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

Poly = tuple[float, ...]  # polynomial coefficients, highest power first

IMAG_TOL = 1e-6  # a root x with |Im x| <= IMAG_TOL |x| is real (a split double root)
NEWTON_STEPS = 3  # polishing steps on each real root


def _poly(coeffs) -> Poly:
    """Float coefficients without leading zeros (at least one)."""
    p = [float(c) for c in np.atleast_1d(coeffs)]
    while len(p) > 1 and p[0] == 0.0:
        p.pop(0)
    return tuple(p) or (0.0,)


@dataclass(frozen=True)
class TransferFunction:
    """num(s)/den(s), coefficients highest power first.  The arithmetic is
    control.TransferFunction's (a product multiplies numerators and denominators, a sum
    cross-multiplies, nothing cancels unless ``minreal`` is asked)."""

    num: Poly
    den: Poly = (1.0,)

    def __post_init__(self):
        object.__setattr__(self, "num", _poly(self.num))
        object.__setattr__(self, "den", _poly(self.den))
        if self.den == (0.0,):
            raise ZeroDivisionError("transfer function with a zero denominator")

    def __mul__(self, other) -> TransferFunction:
        o = _tf(other)
        return TransferFunction(np.polymul(self.num, o.num), np.polymul(self.den, o.den))

    def __rmul__(self, other) -> TransferFunction:
        return _tf(other) * self

    def __truediv__(self, other) -> TransferFunction:
        o = _tf(other)
        return TransferFunction(np.polymul(self.num, o.den), np.polymul(self.den, o.num))

    def __rtruediv__(self, other) -> TransferFunction:
        return _tf(other) / self

    def __add__(self, other) -> TransferFunction:
        o = _tf(other)
        return TransferFunction(
            np.polyadd(np.polymul(self.num, o.den), np.polymul(o.num, self.den)),
            np.polymul(self.den, o.den),
        )

    def __radd__(self, other) -> TransferFunction:
        return self + other

    def __neg__(self) -> TransferFunction:
        return TransferFunction(-np.asarray(self.num), self.den)

    def __sub__(self, other) -> TransferFunction:
        return self + (-_tf(other))

    def __rsub__(self, other) -> TransferFunction:
        return _tf(other) + (-self)

    def __pow__(self, n: int) -> TransferFunction:
        if not isinstance(n, int):
            raise TypeError(f"exponent: expected an integer, got {n!r}")
        base, out = (self if n >= 0 else 1 / self), TransferFunction((1.0,))
        for _ in range(abs(n)):
            out = out * base
        return out

    def __call__(self, s):
        """Value at the complex frequency s (scalar or array); inf or nan at a pole."""
        s = np.asarray(s, dtype=complex)
        with np.errstate(divide="ignore", invalid="ignore"):
            return np.polyval(self.num, s) / np.polyval(self.den, s)

    def frequency_response(self, omega_rad_per_s):
        """L(j omega)."""
        return self(1j * np.asarray(omega_rad_per_s, dtype=float))

    def poles(self) -> np.ndarray:
        """Roots of den (complex)."""
        return np.roots(self.den).astype(complex)

    def zeros(self) -> np.ndarray:
        """Roots of num (complex)."""
        return np.roots(self.num).astype(complex)

    def minreal(self, tol: float | None = None) -> TransferFunction:
        """Cancel each zero against a pole closer than ``tol`` (default
        1000 max(eps, |z| sqrt(eps))), as control.TransferFunction.minreal."""
        eps = np.finfo(float).eps
        zeros, poles = np.roots(self.num), np.roots(self.den)
        kept = []
        for z in zeros:
            near = tol or 1000.0 * max(eps, abs(z) * math.sqrt(eps))
            close = np.nonzero(np.abs(z - poles) < near)[0]
            if close.size:
                poles = np.delete(poles, close[0])
            else:
                kept.append(z)
        gain = self.num[0] / self.den[0]
        return TransferFunction(gain * np.real(np.poly(kept)), np.real(np.poly(poles)))


S = TransferFunction((1.0, 0.0))  # the Laplace variable s


def _tf(x) -> TransferFunction:
    return x if isinstance(x, TransferFunction) else TransferFunction((float(x),))


def feedback(forward, backward=1.0) -> TransferFunction:
    """Negative-feedback closed loop forward/(1 + forward backward), as control.feedback:
    num = n1 d2, den = d1 d2 + n1 n2."""
    f, b = _tf(forward), _tf(backward)
    return TransferFunction(
        np.polymul(f.num, b.den), np.polyadd(np.polymul(b.den, f.den), np.polymul(b.num, f.num))
    )


# --------------------------------------------------------------------------- margins


@dataclass(frozen=True)
class Crossings:
    """Every crossing of a loop's Nyquist plot, by increasing frequency (the
    ``returnall=True`` output of control.stability_margins)."""

    phase_crossover_rad_per_s: np.ndarray  # Im L = 0 with Re L <= 0 (w = 0 if L(0) <= 0)
    gain_margin: np.ndarray  # 1/|L| there (inf where L = 0)
    gain_crossover_rad_per_s: np.ndarray  # |L| = 1, w > 0
    phase_margin_deg: np.ndarray  # 180 deg + arg L there, in [-180, 180)


@dataclass(frozen=True)
class StabilityMargins:
    """The crossings closest to neutral stability (control.stability_margins)."""

    gain_margin: float  # inf when no phase crossover has L != 0
    phase_margin_deg: float  # inf when the gain never crosses 1
    phase_crossover_rad_per_s: float  # nan then
    gain_crossover_rad_per_s: float


def _even_odd(p: Poly) -> tuple[np.ndarray, np.ndarray]:
    """(E, O) with p(jw) = E(w^2) + j w O(w^2), both highest power first."""
    up = np.asarray(p[::-1])  # ascending powers of s
    even = up[0::2] * (-1.0) ** np.arange(len(up[0::2]))
    odd = up[1::2] * (-1.0) ** np.arange(len(up[1::2]))
    return even[::-1], (odd[::-1] if odd.size else np.zeros(1))


def _positive_real_roots(p: np.ndarray) -> np.ndarray:
    """The positive real roots of p, each polished by Newton steps that reduce |p|."""
    x = np.roots(p)
    x = x.real[(np.abs(x.imag) <= IMAG_TOL * np.abs(x)) & (x.real > 0.0)]
    dp = np.polyder(p)
    with np.errstate(all="ignore"):  # no step where p is flat (a double root)
        for _ in range(NEWTON_STEPS):
            trial = x - np.polyval(p, x) / np.polyval(dp, x)
            better = np.abs(np.polyval(p, trial)) < np.abs(np.polyval(p, x))
            x = np.where(better, trial, x)
    return np.sort(x)


def crossings(loop: TransferFunction) -> Crossings:
    """Phase and gain crossovers as roots of polynomials in x = w^2.  With
    N(jw) = Nr + j w Ni and D(jw) = Dr + j w Di: Im(N conj D) = w (Ni Dr - Nr Di) vanishes at
    the phase crossovers, |N|^2 - |D|^2 = Nr^2 + x Ni^2 - Dr^2 - x Di^2 at the gain
    crossovers.  Conventions of control.stability_margins: a phase crossover needs
    Re L <= 0 (and a finite L; w = 0 counts when L(0) is), the phase margin is
    (arg L mod 360 deg) - 180 deg."""
    nr, ni = _even_odd(loop.num)
    dr, di = _even_odd(loop.den)
    x = np.array([1.0, 0.0])  # the polynomial x
    phase = np.polysub(np.polymul(ni, dr), np.polymul(nr, di))
    gain = np.polysub(
        np.polyadd(np.polymul(nr, nr), np.polymul(x, np.polymul(ni, ni))),
        np.polyadd(np.polymul(dr, dr), np.polymul(x, np.polymul(di, di))),
    )
    w_pc = np.sqrt(_positive_real_roots(phase))
    if loop.den[-1] != 0.0:
        w_pc = np.r_[0.0, w_pc]
    l_pc = loop(1j * w_pc)
    keep = np.isfinite(l_pc) & (l_pc.real <= 0.0)
    w_pc, l_pc = w_pc[keep], l_pc[keep]
    w_gc = np.sqrt(_positive_real_roots(gain))
    with np.errstate(divide="ignore"):
        gm = 1.0 / np.abs(l_pc)
    pm = np.remainder(np.angle(loop(1j * w_gc), deg=True), 360.0) - 180.0
    return Crossings(w_pc, gm, w_gc, pm)


def stability_margins(loop: TransferFunction) -> StabilityMargins:
    """The gain margin of the phase crossover with the smallest |log GM| and the phase
    margin of the gain crossover with the smallest |PM| (the first at a tie), as
    control.stability_margins(loop)."""
    c = crossings(loop)
    gm, wpc = math.inf, math.nan
    if c.gain_margin.size and not np.isinf(c.gain_margin).all():
        i = int(np.argmin(np.abs(np.log(c.gain_margin))))
        gm, wpc = float(c.gain_margin[i]), float(c.phase_crossover_rad_per_s[i])
    pm, wgc = math.inf, math.nan
    if c.phase_margin_deg.size:
        i = int(np.argmin(np.abs(c.phase_margin_deg)))
        pm, wgc = float(c.phase_margin_deg[i]), float(c.gain_crossover_rad_per_s[i])
    return StabilityMargins(gm, pm, wpc, wgc)


# --------------------------------------------------------------------------- realisations


def tf2ss(num: Poly, den: Poly) -> tuple[np.ndarray, np.ndarray, np.ndarray, float]:
    """Controllable canonical form (A, B, C, D) of a proper num/den, laid out as
    scipy.signal.tf2ss: den made monic, A's first row -den[1:] over an identity shifted
    down, B = e1, C = num[1:] - D den[1:] with D = num[0] (num padded to den's length).
    A static gain has no state (empty A, B, C)."""
    num, den = np.asarray(_poly(num)), np.asarray(_poly(den))
    if len(num) > len(den):
        raise ValueError("improper transfer function: num is longer than den")
    num, den = num / den[0], den / den[0]
    num = np.r_[np.zeros(len(den) - len(num)), num]
    n = len(den) - 1
    if not n:
        return np.zeros((0, 0)), np.zeros(0), np.zeros(0), float(num[0])
    a = np.r_[-den[1:][None, :], np.eye(n - 1, n)]
    return a, np.eye(n)[:, 0], num[1:] - num[0] * den[1:], float(num[0])


def butterworth(order: int, cutoff_rad_per_s: float) -> TransferFunction:
    """Analog Butterworth low-pass, unit DC gain, as scipy.signal.butter(order, cutoff,
    analog=True): poles wc exp(j pi (2k + n + 1)/(2n)), k = 0..n-1 (scipy's buttap order)."""
    wc = float(cutoff_rad_per_s)
    poles = wc * -np.exp(1j * np.pi * np.arange(1 - order, order, 2) / (2 * order))
    return TransferFunction((wc**order,), np.real(np.poly(poles)))


# --------------------------------------------------------------------------- matrix exponential

# Al-Mohy & Higham (2009), Table 3.1: the [m/m] Pade approximant of exp reaches double
# precision for eta <= THETA[m], eta bounding the spectral radius by norms of powers.
EXPM_THETA = {
    3: 1.495585217958292e-2,
    5: 2.539398330063230e-1,
    7: 9.504178996162932e-1,
    9: 2.097847961257068,
    13: 4.25,
}


def _norm1(x: np.ndarray) -> float:
    return float(np.abs(x).sum(axis=0).max())


def _pade(m: int) -> list[float]:
    """Coefficients b_k = (2m-k)!/(k! (m-k)!) of p(x) = sum b_k x^k, exp x ~ p(x)/p(-x)."""
    f = math.factorial
    return [float(f(2 * m - k) // (f(k) * f(m - k))) for k in range(m + 1)]


def _extra_squarings(a: np.ndarray, m: int) -> int:
    """ell(a, m), eq. (5.1) of Al-Mohy & Higham (2009): the squarings that bring the [m/m]
    approximant's backward error bound |c_2m+1| || |a|^(2m+1) || / ||a|| below 2^-53."""
    f = math.factorial
    power = _norm1(np.linalg.matrix_power(np.abs(a), 2 * m + 1))
    if not power:
        return 0
    alpha = f(m) ** 2 / (f(2 * m) * f(2 * m + 1)) * power / _norm1(a)
    return max(0, math.ceil(math.log2(alpha / 2.0**-53) / (2 * m)))


def expm(a) -> np.ndarray:
    """exp(a) of a square real matrix by scaling and squaring: Al-Mohy & Higham, "A new
    scaling and squaring algorithm for the matrix exponential", SIAM J. Matrix Anal. Appl.
    31 (2009) 970-989, Algorithm 5.1 with exact 1-norms of the powers, as scipy.linalg.expm
    (which adds exact diagonals for triangular matrices).  The approximant
    r = (V - U)^-1 (V + U) is formed as I + 2 (V - U)^-1 U.  numpy solves with partial row
    pivoting of V - U; scipy's solve pivots its transpose, which on the badly scaled
    companion matrices of ``servo.friction`` loses digits: 3.7e-10 of the 1-norm on an
    8-state filter where this is exact to 2e-16 (tests/test_expm.py)."""
    a = np.asarray(a, dtype=float)
    eye = np.eye(len(a))
    a2 = a @ a
    a4 = a2 @ a2
    a6 = a2 @ a4
    powers = [eye, a2, a4, a6]
    d6 = _norm1(a6) ** (1 / 6)
    eta = max(_norm1(a4) ** (1 / 4), d6)
    m = next((m for m in (3, 5) if eta <= EXPM_THETA[m] and not _extra_squarings(a, m)), None)
    if m is None:
        powers.append(a4 @ a4)
        d8 = _norm1(powers[4]) ** (1 / 8)
        eta = max(d6, d8)
        m = next((m for m in (7, 9) if eta <= EXPM_THETA[m] and not _extra_squarings(a, m)), None)
    s = 0
    if m is not None:
        b = _pade(m)
        u = a @ sum(b[k] * powers[k // 2] for k in range(m, 0, -2))
        v = sum(b[k] * powers[k // 2] for k in range(m - 1, -1, -2))
    else:  # [13/13] of a / 2^s
        eta = min(eta, max(d8, _norm1(a4 @ a6) ** (1 / 10)))
        s = max(0, math.ceil(math.log2(eta / EXPM_THETA[13])))
        s += _extra_squarings(a * 2.0**-s, 13)
        a, a2, a4, a6 = (x * 2.0 ** (-k * s) for x, k in ((a, 1), (a2, 2), (a4, 4), (a6, 6)))
        b = _pade(13)
        u_low = b[7] * a6 + b[5] * a4 + b[3] * a2 + b[1] * eye
        u = a @ (a6 @ (b[13] * a6 + b[11] * a4 + b[9] * a2) + u_low)
        v_low = b[6] * a6 + b[4] * a4 + b[2] * a2 + b[0] * eye
        v = a6 @ (b[12] * a6 + b[10] * a4 + b[8] * a2) + v_low
    x = eye + 2.0 * np.linalg.solve(v - u, u)
    for _ in range(s):
        x = x @ x
    return x
