"""The Kalman filter (report Sec. 5.3) in a selectable arithmetic: float64, float32, or
fixed point of N-bit words (8 to 53) with rounding or truncation; the DPA computed it in
double precision on 16-bit words, 32-bit fixed point (Sec. 2.3.5, 5.0).

The model: every quantity the filter stores (P- after propagation, the innovation covariance
S, the gain K, P+ after the update, the correction dx, the attitude after it) is rounded once
into its word as it is stored, the products and sums that form it being exact (a
double-length accumulator, as ``flight.arithmetic``'s fixed-point kernel assumes).  float32
rounds to single precision; fixed point rounds to the LSB of the quantity's scale and
saturates at its full scale (flight code guards its overflows; a two's-complement wrap would
be a failure of scaling, not of word length).

Fixed-point scaling: a full scale is a power of two, and an N-bit word's LSB is
full scale x 2^-(N-1).  With s_i = 2^ceil(log2(4 sigma0_i)) the scale of state i (sigma0_i
from the initial covariance P0: room for four times the initial 1-sigma) and
r = 2^ceil(log2(4 sigma_r)) that of a measurement (sigma_r the measurement noise):

=================  =============================  =====================================
quantity           full scale                     why
=================  =============================  =====================================
P_ij (P-, P+)      s_i s_j                        |P_ij| <= sigma_i sigma_j <= s_i s_j / 16
S (2 x 2)          4 (s_1^2 + r^2)                H P H^T + R, |H_theta| <~ 1.2 rad/rad
K_ij               s_i / r x 2                    |K| <~ sigma_i / sigma_r
dx_i               s_i                            a correction of up to 4 sigma0
p (attitude)       2 (LSB 2^-(N-2))               as ``flight.arithmetic``
=================  =============================  =====================================

A word longer than 53 bits is refused: float64 holds an integer of 53 bits exactly, so the
emulation is exact up to there (and a 53-bit filter is float64's precision anyway).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from pads_models.flight.word import Arithmetic

MAX_FILTER_WORD_BITS = 53


@dataclass(frozen=True)
class FilterArithmetic:
    """How the filter stores its quantities: ``arithmetic`` (its renormalisation setting is
    the gyro reference's, unused here) and the per-state scales of the fixed-point words."""

    arithmetic: Arithmetic
    state_scale: tuple[float, ...]  # s_i, powers of two
    measurement_scale: float  # r, a power of two

    def __post_init__(self):
        a = self.arithmetic
        if a.kind == "fixed" and a.word_bits > MAX_FILTER_WORD_BITS:
            raise ValueError(
                f"word_bits: the filter's fixed-point words are emulated exactly "
                f"up to {MAX_FILTER_WORD_BITS} bits, got {a.word_bits}"
            )

    @classmethod
    def of(
        cls, arithmetic: Arithmetic, p0_sigma: np.ndarray, measurement_sigma: float
    ) -> FilterArithmetic:
        """The scales from the initial 1-sigma of each state and the measurement noise."""
        sigma = np.asarray(p0_sigma, dtype=float)
        if not (np.all(np.isfinite(sigma)) and np.all(sigma > 0) and measurement_sigma > 0):
            raise ValueError(
                "the filter's fixed-point scales need a positive initial sigma "
                "for every state and a positive measurement noise"
            )
        return cls(
            arithmetic,
            tuple(_power_of_two(4.0 * s) for s in sigma),
            _power_of_two(4.0 * measurement_sigma),
        )

    @property
    def exact(self) -> bool:
        return self.arithmetic.kind == "float64"

    def _store(self, x: np.ndarray, full_scale) -> np.ndarray:
        a = self.arithmetic
        if a.kind == "float64":
            return x
        if a.kind == "float32":
            return x.astype(np.float32).astype(np.float64)
        lsb = np.asarray(full_scale, dtype=float) * 2.0 ** -(a.word_bits - 1)
        scaled = x / lsb
        words = np.floor(scaled) if a.rounding == "truncate" else np.floor(scaled + 0.5)
        top = 2.0 ** (a.word_bits - 1)
        return np.clip(words, -top, top - 1.0) * lsb

    def covariance(self, P: np.ndarray) -> np.ndarray:
        s = np.asarray(self.state_scale)
        return self._store(P, np.multiply.outer(s, s)[: P.shape[-2], : P.shape[-1]])

    def innovation(self, S: np.ndarray) -> np.ndarray:
        s1, r = self.state_scale[0], self.measurement_scale
        return self._store(S, 4.0 * (s1 * s1 + r * r))

    def gain(self, K: np.ndarray) -> np.ndarray:
        s = np.asarray(self.state_scale[: K.shape[-2]])
        return self._store(K, (2.0 * s / self.measurement_scale)[:, None])

    def correction(self, dx: np.ndarray) -> np.ndarray:
        return self._store(dx, np.asarray(self.state_scale[: dx.shape[-1]]))

    def attitude(self, p: np.ndarray) -> np.ndarray:
        return self._store(p, 2.0)


def _power_of_two(x: float) -> float:
    return 2.0 ** math.ceil(math.log2(x))
