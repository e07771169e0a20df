"""Star Sensor Unit search mode: raster, detection, which star it locks on (report Sec. 2.3.1,
4.1.1 "Mode Control Logic", 5.2.1 "Acquisition"), and the gimbal search pattern of initial
acquisition (Sec. 2.1: "a star search algorithm may be used to control the gimbal pointing").

Search: "the total optical FOV (0.5 x 0.5 deg) is scanned in a 32 x 32 step raster by a
smaller instantaneous field of view (IFOV).  Video pulses are processed by mode control
circuits to terminate the search scan on the brightest star present"; the video processor's
"automatic gain and threshold control circuits select only the largest video pulse present".
So a search dwells ``dwell_s`` on each of the 32 x 32 steps (1,024 dwells), the largest pulse
above the threshold wins, and the tracking loop then pulls in (``settle_s``).  A raster takes
1,024 x dwell_s (0.853 s at the 1/1200 s sample of Sec. 4.1.1, the assumption [L] here: the
report gives no raster rate).

Detection: a star of instrument magnitude m gives, in one dwell, a Poisson number of
photoelectrons of mean ``star_sensor.nea_chain(m).electron_rate_per_s * dwell_s`` (850 at
+3.5 in 1/1200 s); the threshold is the mean count of a star of ``threshold_magnitude``
(assumption [L], +4.5: one magnitude below the catalogue's +3.5 limit).  The raster step
(0.5 deg / 32 = 56 arcsec) is smaller than the 84-88.6 arcsec IFOV, so a star in the field
falls wholly inside at least one dwell: no partial-IFOV loss is modelled.

The field: a direction u (tracker axes) is in the field of a search pointed at the boresight
c when its direction cosines on the SSU axes at c's gimbal angles, d1 (along x1') and d3
(along n), are both within ``field_half_width_rad`` (a square field that turns with the
gimbals, ``tracker_geometry.sensor_axes``).  Neighbours beyond the field's half-diagonal
(0.354 deg) can never be in it.

Wrong-star lock: when a star other than the target has the larger pulse.  With counts
N_i ~ Poisson(mu_i), approximated as normal (mu >= ~100 here), the chance that neighbour i
beats the target is Phi((mu_i - mu_t) / sqrt(mu_i + mu_t)); neighbours are taken as
independent given nothing (``wrong_lock_probability``), which overstates the chance slightly
when several neighbours compete (they share the target's count).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from pads_models import checks
from pads_models.ground.tracker_geometry import gimbal_angles, sensor_axes
from pads_models.hardware import star_sensor
from pads_models.units import RAD_PER_DEG

PHOTOMETRY = star_sensor.Photometry()  # the Sec. 4.1.1 constants
GIMBAL_SEARCH = ("auto", "always", "never")
BLOCK = 256  # targets per block of the neighbour search


@dataclass(frozen=True)
class SearchConfig:
    """The SSU search mode and the gimbal search pattern (SI units)."""

    field_half_width_rad: float = 0.25 * RAD_PER_DEG  # 0.5 x 0.5 deg optical FOV
    raster_steps: int = 32  # 32 x 32 step raster
    dwell_s: float = 1.0 / 1200.0  # [L] per raster step
    settle_s: float = 0.5  # [L] tracking-loop pull-in
    threshold_magnitude: float = 4.5  # [L] detection threshold
    retries: int = 1  # [L] rasters again after a miss
    pattern_overlap: float = 0.1  # [L] overlap of gimbal-search fields
    pattern_sigmas: float = 3.0  # [L] gimbal search out to n sigma
    gimbal_search: str = "auto"  # [L] auto | always | never

    def __post_init__(self):
        checks.between("field_half_width_rad", self.field_half_width_rad, 1e-6, 0.1)
        checks.whole("raster_steps", self.raster_steps, 1, 1024)
        checks.fields(self, checks.positive, "dwell_s")
        checks.between("pattern_sigmas", self.pattern_sigmas, 0.1, 10.0)
        checks.non_negative("settle_s", self.settle_s)
        checks.between("threshold_magnitude", self.threshold_magnitude, -2.0, 12.0)
        checks.whole("retries", self.retries, 0, 10)
        checks.between("pattern_overlap", self.pattern_overlap, 0.0, 0.5)
        checks.choice("gimbal_search", self.gimbal_search, GIMBAL_SEARCH)

    @property
    def raster_s(self) -> float:
        """Time of one full raster, raster_steps^2 x dwell_s (0.853 s by default)."""
        return self.raster_steps**2 * self.dwell_s

    @property
    def acquisition_s(self) -> float:
        """A successful first search: one raster and the pull-in into track."""
        return self.raster_s + self.settle_s

    @property
    def raster_step_rad(self) -> float:
        """One raster step, 2 field_half_width / raster_steps (56 arcsec): stars closer than
        this share a dwell and give one pulse."""
        return 2.0 * self.field_half_width_rad / self.raster_steps

    @property
    def field_half_diagonal_rad(self) -> float:
        """Farthest a star in the field can be from its centre."""
        return math.asin(min(1.0, math.sqrt(2.0) * math.sin(self.field_half_width_rad)))


def mean_counts(
    magnitude, search: SearchConfig = SearchConfig(), phot: star_sensor.Photometry = PHOTOMETRY
) -> np.ndarray:
    """Mean photoelectrons of a star of instrument ``magnitude`` in one dwell (Sec. 4.1.1)."""
    rate = star_sensor.nea_chain(phot.ref_magnitude, phot).electron_rate_per_s
    m = np.asarray(magnitude, dtype=float)
    return rate * search.dwell_s * 10.0 ** (-0.4 * (m - phot.ref_magnitude))


def threshold_counts(
    search: SearchConfig = SearchConfig(), phot: star_sensor.Photometry = PHOTOMETRY
) -> float:
    """The detection threshold: the mean count of a star of ``threshold_magnitude``."""
    return float(mean_counts(search.threshold_magnitude, search, phot))


def detection_probability(
    magnitude, search: SearchConfig = SearchConfig(), phot: star_sensor.Photometry = PHOTOMETRY
) -> np.ndarray:
    """P(a dwell's Poisson count reaches the threshold) for a star of ``magnitude``."""
    from scipy.stats import poisson

    mu = mean_counts(magnitude, search, phot)
    return poisson.sf(math.ceil(threshold_counts(search, phot)) - 1, mu)


_ERFC = np.frompyfunc(math.erfc, 1, 1)  # scipy.special would cost 0.25-0.5 s to import


def beats_probability(mu_other, mu_target) -> np.ndarray:
    """P(a star of mean count mu_other gives the larger pulse than one of mu_target):
    Phi(z) = erfc(-z / sqrt 2) / 2 with z = (mu_other - mu_target) / sqrt(mu_other + mu_target)."""
    mu_other, mu_target = np.asarray(mu_other, float), np.asarray(mu_target, float)
    z = (mu_other - mu_target) / np.sqrt(np.maximum(2.0 * (mu_other + mu_target), 1e-300))
    return 0.5 * np.asarray(_ERFC(-z), dtype=float)


def wrong_lock_probability(mu_target, mu_neighbours, present) -> np.ndarray:
    """P(the search locks on some neighbour): 1 - prod(1 - P(neighbour beats target)) over the
    neighbours ``present`` in the field; mu_neighbours and present (..., k), mu_target (...)."""
    p = beats_probability(mu_neighbours, np.asarray(mu_target, float)[..., None])
    return 1.0 - np.prod(np.where(present, 1.0 - p, 1.0), axis=-1)


def field_offsets(boresight: np.ndarray, u: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Direction cosines (d1, d3) of directions u (..., k, 3) on the SSU axes x1' and n at
    the gimbal angles that point the boresight at ``boresight`` (..., 3); all in tracker
    axes."""
    axes = sensor_axes(*gimbal_angles(boresight))  # (..., 3, 3): rows x1', b, n
    d = np.einsum("...ki,...ji->...kj", u, axes)
    return d[..., 0], d[..., 2]


def in_field(d1: np.ndarray, d3: np.ndarray, search: SearchConfig = SearchConfig()) -> np.ndarray:
    """True where the offsets fall inside the square field (and in front of it)."""
    w = math.sin(search.field_half_width_rad)
    return (np.abs(d1) <= w) & (np.abs(d3) <= w)


def lock(counts: np.ndarray, present: np.ndarray, threshold: float) -> np.ndarray:
    """Index (along the last axis) of the largest count among those present and at or above
    the threshold, or -1 when none is: what the mode control logic terminates on."""
    c = np.where(present & (counts >= threshold), counts, -np.inf)
    best = np.argmax(c, axis=-1)
    found = np.take_along_axis(c, best[..., None], -1)[..., 0] > -np.inf
    return np.where(found, best, -1)


def sky_neighbours(
    targets_eci: np.ndarray,
    sky_eci: np.ndarray,
    radius_rad: float,
    same_star_rad: float = 1e-5,
    exclude: np.ndarray | None = None,
) -> np.ndarray:
    """For each target, the indices of the sky stars within ``radius_rad`` of it other than
    itself (a sky star within ``same_star_rad``, 2 arcsec, or its entry ``exclude[i]``, -1
    none), padded with -1: shape (n_targets, k_max), k_max >= 1.  By dot products in blocks
    of targets (no scipy.spatial: its import costs more than the search)."""
    sky = np.asarray(sky_eci, float).reshape(-1, 3)
    targets = np.asarray(targets_eci, float).reshape(-1, 3)
    own = np.full(len(targets), -1) if exclude is None else np.asarray(exclude, dtype=int)
    near, same = math.cos(radius_rad), math.cos(same_star_rad)
    rows = []
    for start in range(0, len(targets), BLOCK):
        dots = targets[start : start + BLOCK] @ sky.T
        for d, self_index in zip(dots, own[start : start + BLOCK], strict=True):
            idx = np.flatnonzero((d >= near) & (d < same))
            rows.append(idx[idx != self_index])
    k = max([1] + [len(r) for r in rows])
    out = np.full((len(rows), k), -1, dtype=int)
    for i, r in enumerate(rows):
        out[i, : len(r)] = r
    return out


def field_centre(boresight: np.ndarray, offset: np.ndarray) -> np.ndarray:
    """The direction (tracker axes) whose direction cosines on the SSU axes at the gimbal
    angles of ``boresight`` (3,) are sin(offset) (n, 2) along (x1', n): the centres of the
    gimbal search's fields."""
    x1, b, n = sensor_axes(*gimbal_angles(boresight))
    s1, s3 = np.sin(offset[..., 0]), np.sin(offset[..., 1])
    return s1[..., None] * x1 + np.sqrt(1.0 - s1**2 - s3**2)[..., None] * b + s3[..., None] * n


def spiral_offsets(radius_rad: float, search: SearchConfig = SearchConfig()) -> np.ndarray:
    """Field-centre offsets (n, 2) of the gimbal search pattern, in field axes (x1', n): a
    square spiral out from (0, 0) in steps of the field less the overlap, covering the square
    of half-width ``radius_rad``; nearest rings first, so the likeliest fields come first."""
    step = 2.0 * search.field_half_width_rad * (1.0 - search.pattern_overlap)
    rings = max(0, math.ceil((radius_rad - search.field_half_width_rad) / step))
    out = [(0, 0)]
    for r in range(1, rings + 1):
        ring = (
            [(i, -r) for i in range(-r, r + 1)]
            + [(r, j) for j in range(-r + 1, r + 1)]
            + [(i, r) for i in range(r - 1, -r - 1, -1)]
            + [(-r, j) for j in range(r - 1, -r, -1)]
        )
        out.extend(ring)
    return np.asarray(out, dtype=float) * step
