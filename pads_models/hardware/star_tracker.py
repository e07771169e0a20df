"""Star Tracker Assembly and Sensor Electronics truth model (report Sec. 2.3.1, 2.3.2, 4.1.2,
4.2.1; simulation values of Table 3-6).

In track mode the gimbals hold the star near the SSU null; the computer reads the two
Inductosyn gimbal angles and the SSU star offsets.  The truth chain:

* actual gimbal angles = the angles that null the star, plus the servo tracking error;
* the SSU axes at those angles, through the real gimbal geometry: inner axis tilted by the
  perpendicularity error (LOS error ~ gamma tan eps_I on the outer channel) and once-per-turn
  runout of each gimbal (pointing the readout does not see);
* SSU offsets = the star's direction cosines on the real SSU axes, plus bias and noise;
* readout = actual angle + Inductosyn errors (1-, 256- and 512-speed harmonics with random
  phases, white noise) rounded to the encoder LSB (22-bit word, 0.309 arcsec; Sec. 4.2.1).

Angles in radians; arrays (n_runs, ...) batch-first.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from pads_models.ground.tracker_geometry import gimbal_angles
from pads_models.hardware import inductosyn

HARMONIC_SPEEDS = (1, 256, 512)


@dataclass(frozen=True)
class TrackerErrors:
    """Realised tracker errors of a batch of runs (n_runs first)."""

    sensor_bias_rad: np.ndarray  # (n_runs, 2): SSU bias on the x1' and n axes
    sensor_noise_rad: float  # 1 sigma per axis per measurement
    perpendicularity_rad: np.ndarray  # (n_runs,) inner-axis tilt from perpendicular
    runout_rad: np.ndarray  # (n_runs, 2): once-per-turn amplitude (outer, inner)
    runout_phase_rad: np.ndarray  # (n_runs, 2)
    harmonic_rad: np.ndarray  # (3,) amplitudes of the 1-, 256-, 512-speed terms
    harmonic_phase_rad: np.ndarray  # (n_runs, 2 gimbals, 3 harmonics)
    readout_noise_rad: float
    encoder_lsb_rad: float = inductosyn.word_lsb_rad(22)
    track_error_rad: float = 0.0  # 1 sigma of the servo tracking error per axis


def _rot1(a):
    c, s = np.cos(a), np.sin(a)
    o, z = np.ones_like(a), np.zeros_like(a)
    return np.stack(
        [np.stack([o, z, z], -1), np.stack([z, c, -s], -1), np.stack([z, s, c], -1)], -2
    )


def _rot_axis(axis, a):
    """Rotation matrices (active) by angle a about unit axes (..., 3)."""
    k = axis
    c, s = np.cos(a)[..., None, None], np.sin(a)[..., None, None]
    K = np.zeros(k.shape[:-1] + (3, 3))
    K[..., 0, 1], K[..., 0, 2], K[..., 1, 2] = -k[..., 2], k[..., 1], -k[..., 0]
    K = K - np.swapaxes(K, -1, -2)
    return np.eye(3) + s * K + (1 - c) * (K @ K)


def actual_sensor_frame(eps_o, eps_i, errors: TrackerErrors) -> np.ndarray:
    """Columns (x1', b, n) of the real SSU frame in tracker axes at the actual angles: outer
    rotation about x1, inner rotation about x3 tilted toward x1 by the perpendicularity
    error, each gimbal angle off by its runout (a once-per-revolution error about its own axis)."""
    ro = errors.runout_rad * np.sin(np.stack([eps_o, eps_i], -1) + errors.runout_phase_rad)
    gamma = errors.perpendicularity_rad
    inner_axis = np.stack([np.sin(gamma), np.zeros_like(gamma), np.cos(gamma)], -1)
    return _rot1(eps_o + ro[..., 0]) @ _rot_axis(inner_axis, eps_i + ro[..., 1])


def readout_error(eps: np.ndarray, gimbal: int, errors: TrackerErrors) -> np.ndarray:
    """Inductosyn harmonic error of one gimbal (0 outer, 1 inner) at angles eps (n_runs,)."""
    phase = errors.harmonic_phase_rad[:, gimbal]
    speeds = np.array(HARMONIC_SPEEDS)
    return np.sum(errors.harmonic_rad * np.sin(speeds * eps[:, None] + phase), axis=-1)


@dataclass(frozen=True)
class Observation:
    """What the computer reads at a measurement: gimbal angles and SSU offsets."""

    eps_o_read_rad: np.ndarray
    eps_i_read_rad: np.ndarray
    d1: np.ndarray
    d3: np.ndarray
    eps_o_rad: np.ndarray  # actual angles (truth, for the record)
    eps_i_rad: np.ndarray


def observe(u_true: np.ndarray, errors: TrackerErrors, normals: np.ndarray) -> Observation:
    """Track the star of true tracker-axis direction u_true (n_runs, 3).  ``normals``
    (n_runs, 6) are standard normal draws: 2 tracking, 2 sensor, 2 readout noise."""
    eps_o, eps_i = gimbal_angles(u_true)
    eps_o = eps_o + errors.track_error_rad * normals[:, 0]
    eps_i = eps_i + errors.track_error_rad * normals[:, 1]
    frame = actual_sensor_frame(eps_o, eps_i, errors)
    d1 = np.einsum("ri,ri->r", u_true, frame[..., 0])
    d3 = np.einsum("ri,ri->r", u_true, frame[..., 2])
    d1 = d1 + errors.sensor_bias_rad[:, 0] + errors.sensor_noise_rad * normals[:, 2]
    d3 = d3 + errors.sensor_bias_rad[:, 1] + errors.sensor_noise_rad * normals[:, 3]
    lsb = errors.encoder_lsb_rad
    read_o = eps_o + readout_error(eps_o, 0, errors) + errors.readout_noise_rad * normals[:, 4]
    read_i = eps_i + readout_error(eps_i, 1, errors) + errors.readout_noise_rad * normals[:, 5]
    if lsb > 0:
        read_o, read_i = np.round(read_o / lsb) * lsb, np.round(read_i / lsb) * lsb
    return Observation(read_o, read_i, d1, d3, eps_o, eps_i)
