"""The Sensor Gimbal Unit's rows of Table 3-2 and the Reference Block's row of Table 3-1
from the hardware (pads_models.hardware.gimbal_unit, reference_block): each model against a
brute-force computation of its geometry (ball centres, axis lines, a quantised adjustment, a
section's thermal equilibrium), the report's figures it starts from, what-ifs on its physical
inputs, and bad input refused."""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest

from pads_models.hardware import gimbal_unit as gu
from pads_models.hardware import reference_block as rb
from pads_models.hardware.derivation import Thermal, inputs_of, yaml_key
from pads_models.units import ARCSEC_PER_RAD, RAD_PER_ARCSEC

IN = 0.0254
ARCMIN = math.radians(1 / 60)
BEARING = gu.GimbalBearing()
STRUCTURE = gu.GimbalStructure()
BLOCK = rb.ReferenceBlock()
THERMAL = Thermal()


def arcsec(derivation) -> float:
    return derivation.sigma_rad * ARCSEC_PER_RAD


def tilt_x(p_low: np.ndarray, p_high: np.ndarray) -> np.ndarray:
    """The tilt, along x, of the line through two ball centres (..., 3)."""
    u = p_high - p_low
    return np.arctan2(u[..., 0], u[..., 2])


# --------------------------------------------------------------------------- runout


def simulated_runout(bearing, span_m, draws=3000, steps=360, seed=1):
    """Ball centres moved by the three errors over a turn of the gimbal, at random phases
    and independently at the two ends: the eccentricity once per turn, the cup's three lobes,
    the ball's diameter spread twice per turn; the rms tilt of the line through them."""
    rng = np.random.default_rng(seed)
    eps = np.linspace(0, 2 * np.pi, steps, endpoint=False)
    terms = [
        (bearing.centering_residual_m, 1),
        (bearing.cup_roundness_m / 2, 3),
        (bearing.sphericity * bearing.ball_diameter_m / 4, 2),
    ]
    ends = []
    for z in (-span_m / 2, span_m / 2):
        radial = np.zeros((draws, steps, 3))
        for amplitude, order in terms:
            phase = rng.uniform(0, 2 * np.pi, (draws, 1))
            angle = order * eps + phase
            radial[..., 0] += amplitude * np.cos(angle)
            radial[..., 1] += amplitude * np.sin(angle)
        radial[..., 2] = z
        ends.append(radial)
    return float(np.sqrt(np.mean(tilt_x(*ends) ** 2)))


def test_runout_is_the_rms_tilt_of_the_line_through_the_moving_ball_centres():
    inner = simulated_runout(BEARING, STRUCTURE.inner_bearing_span_m)
    outer = simulated_runout(BEARING, STRUCTURE.outer_bearing_span_m, seed=2)
    assert gu.runout(BEARING, STRUCTURE).sigma_rad == pytest.approx(
        gu.per_axis(inner, outer), rel=0.04
    )


def test_runout_per_end_amplitude_and_its_what_ifs():
    # RSS(0.25, 2.5, 10) uin = 10.31 uin; over 8 in and 12 in: 0.266 and 0.177 arcsec
    assert gu.end_amplitude_m(BEARING) / (1e-6 * IN) == pytest.approx(10.31, abs=0.01)
    d = gu.runout(BEARING, STRUCTURE)
    assert arcsec(d) == pytest.approx(0.226, abs=0.001)
    assert "10.3 uin" in d.basis and "0.226 arcsec" in d.basis
    longer = dataclasses.replace(
        STRUCTURE, inner_bearing_span_m=16 * IN, outer_bearing_span_m=24 * IN
    )
    assert gu.runout(BEARING, longer).sigma_rad == pytest.approx(d.sigma_rad / 2)
    perfect = dataclasses.replace(
        BEARING, centering_residual_m=0.0, cup_roundness_m=0.0, sphericity=0.0
    )
    assert gu.runout(perfect, STRUCTURE).sigma_rad == 0.0
    # the 2 ppm ball alone: 0.25 uin, under 0.006 arcsec: the adjustment dominates
    ball_only = dataclasses.replace(perfect, sphericity=2e-6)
    assert arcsec(gu.runout(ball_only, STRUCTURE)) < 0.006


# --------------------------------------------------------------------------- perpendicularity


def simulated_perpendicularity(bearing, units=20000, seed=3):
    """Each unit built off square by up to 30 arcsec; turning the inclined retainer by phi
    adds i cos(phi); the fitter turns it in steps (a random grid), reads the error as the
    difference of two noisy autocollimator readings, and keeps the step that reads nearest
    zero.  The rms of what is truly left."""
    rng = np.random.default_rng(seed)
    i, step = bearing.retainer_inclination_rad, bearing.retainer_setting_rad
    built = rng.uniform(-30, 30, units) * RAD_PER_ARCSEC
    k = np.arange(-100, 101)
    phi = np.pi / 2 + rng.uniform(0, step, (units, 1)) + k * step  # steps near the crossing
    error = built[:, None] + i * np.cos(phi)
    noise = bearing.autocollimator_sigma_rad * (
        rng.standard_normal(units) - rng.standard_normal(units)
    )
    chosen = np.argmin(np.abs(error + noise[:, None]), axis=1)
    left = error[np.arange(units), chosen]
    return float(np.sqrt(np.mean(left**2)))


def test_perpendicularity_is_what_a_quantised_adjustment_with_noisy_readings_leaves():
    assert gu.perpendicularity(BEARING).sigma_rad == pytest.approx(
        simulated_perpendicularity(BEARING), rel=0.03
    )
    coarse = dataclasses.replace(BEARING, retainer_setting_rad=5 * ARCMIN)
    assert gu.perpendicularity(coarse).sigma_rad == pytest.approx(
        simulated_perpendicularity(coarse, seed=4), rel=0.03
    )


def test_perpendicularity_numbers_and_what_ifs():
    # 40 arcmin x 1 arcmin = 0.698 arcsec / sqrt(12) = 0.202; sqrt(2) x 0.2 = 0.283
    d = gu.perpendicularity(BEARING)
    assert arcsec(d) == pytest.approx(0.347, abs=0.001)
    assert "0.698 arcsec" in d.basis and "0.347 arcsec" in d.basis
    exact = dataclasses.replace(BEARING, retainer_setting_rad=0.0)
    assert arcsec(gu.perpendicularity(exact)) == pytest.approx(0.2 * math.sqrt(2))
    blind = dataclasses.replace(BEARING, autocollimator_sigma_rad=0.0)
    shallow = dataclasses.replace(blind, retainer_inclination_rad=20 * ARCMIN)
    assert gu.perpendicularity(shallow).sigma_rad == pytest.approx(
        gu.perpendicularity(blind).sigma_rad / 2
    )


# --------------------------------------------------------------------------- stress, thermal


def simulated_height_tilts(structure, lift_low, lift_high):
    """The tilt of each gimbal's axis when its two housings hold their balls at the height
    H plus a lift (arrays, one per unit), over the spans of both gimbals."""
    tilts = []
    for span in structure.spans_m:
        h = structure.support_height_m
        zeros = np.zeros_like(lift_low)
        low = np.stack([h + lift_low, zeros, zeros - span / 2], -1)
        high = np.stack([h + lift_high, zeros, zeros + span / 2], -1)
        tilts.append(float(np.sqrt(np.mean(tilt_x(low, high) ** 2))))
    return gu.per_axis(*tilts)


def test_stress_relaxation_is_the_tilt_of_independently_creeping_housings():
    rng = np.random.default_rng(5)
    h, eps = STRUCTURE.support_height_m, STRUCTURE.instability
    creep = rng.normal(0.0, eps, (2, 200000)) * h
    assert gu.stress_relaxation(STRUCTURE).sigma_rad == pytest.approx(
        simulated_height_tilts(STRUCTURE, *creep), rel=0.01
    )


def test_thermal_shifts_are_the_tilt_of_housings_at_different_temperatures():
    """A common temperature anywhere in the band lifts both balls alike (no tilt); the
    housings' difference, uniform over a tenth of the band, tilts the axis."""
    rng = np.random.default_rng(6)
    n = 200000
    common = rng.uniform(0, THERMAL.steady_band_K, n)
    span_K = STRUCTURE.gradient_fraction * THERMAL.steady_band_K
    difference = rng.uniform(-span_K / 2, span_K / 2, n)
    alpha_h = STRUCTURE.expansion_per_K * STRUCTURE.support_height_m
    lifts = alpha_h * (common - difference / 2), alpha_h * (common + difference / 2)
    assert gu.thermal_shifts(STRUCTURE, THERMAL).sigma_rad == pytest.approx(
        simulated_height_tilts(STRUCTURE, *lifts), rel=0.01
    )


def test_stress_and_thermal_numbers_and_what_ifs():
    stress = gu.stress_relaxation(STRUCTURE)
    shift = gu.thermal_shifts(STRUCTURE, THERMAL)
    assert arcsec(stress) == pytest.approx(0.186, abs=0.001)
    assert arcsec(shift) == pytest.approx(0.203, abs=0.001)
    assert "0.144 K" in shift.basis and "21.4 ppm/K" in shift.basis
    wide = Thermal(operating_low_C=10.0, operating_high_C=40.0, steady_band_K=10.0)
    assert gu.thermal_shifts(STRUCTURE, wide).sigma_rad == pytest.approx(2 * shift.sigma_rad)
    unstable = dataclasses.replace(STRUCTURE, instability=4e-6)
    assert gu.stress_relaxation(unstable).sigma_rad == pytest.approx(2 * stress.sigma_rad)
    invar = dataclasses.replace(STRUCTURE, expansion_per_K=1.2e-6)  # Invar's 1.2 ppm/K
    assert gu.thermal_shifts(invar, THERMAL).sigma_rad == pytest.approx(
        shift.sigma_rad * 1.2 / 21.4
    )


# --------------------------------------------------------------------------- reference block


def free_curvature(z, width, modulus, strain):
    """The curvature of a free beam whose fibres at heights ``z`` (of ``width``, ``modulus``)
    would take the free ``strain``: force and moment equilibrium of E (e0 + k z - strain)."""
    dz = z[1] - z[0]
    w = width * modulus * dz
    a = np.array([[w.sum(), (w * z).sum()], [(w * z).sum(), (w * z * z).sum()]])
    b = np.array([(w * strain).sum(), (w * strain * z).sum()])
    return float(np.linalg.solve(a, b)[1])


def test_free_curvature_integration_against_timoshenko_bimetal():
    """Timoshenko (1925): a strip of layers m = t1/t2, n = E1/E2, total depth h, strain
    mismatch d bends by 6 d (1+m)^2 / (h (3 (1+m)^2 + (1+m n)(m^2 + 1/(m n))))."""
    h, m, n, mismatch = 0.01, 0.5, 1.5, 1e-4
    t1 = h * m / (1 + m)
    z = (np.arange(200000) + 0.5) * h / 200000
    lower = z < t1
    curvature = free_curvature(z, np.ones_like(z), np.where(lower, n, 1.0), lower * mismatch)
    closed = (
        6 * mismatch * (1 + m) ** 2 / (h * (3 * (1 + m) ** 2 + (1 + m * n) * (m**2 + 1 / (m * n))))
    )
    assert abs(curvature) == pytest.approx(closed, rel=1e-4)


def box_section(block, z):
    """The block's section per unit width, from Sec. 2.3.4: the 0.1 in mounting surface on
    top, a 0.07 in shear plate below, 0.07 in gussets across it every 4 in (an assumption of
    this test: a linear gradient bends any section alike)."""
    t, face, wall = block.thickness_m, block.mounting_surface_m, block.wall_thickness_m
    web = wall / (4 * IN)
    return np.where((z > t - face) | (z < wall), 1.0, web)


def test_block_bending_against_the_integrated_box_section():
    z = (np.arange(100000) + 0.5) * BLOCK.thickness_m / 100000
    delta_K = BLOCK.gradient_fraction * THERMAL.steady_band_K / BLOCK.band_divisor
    strain = BLOCK.expansion_per_K * delta_K * z / BLOCK.thickness_m
    curvature = free_curvature(z, box_section(BLOCK, z), np.ones_like(z), strain)
    x = np.linspace(0, BLOCK.pad_span_m, 1001)
    slope = np.concatenate([[0.0], np.cumsum(np.diff(x) * curvature)])  # d(theta)/dx = k
    assert rb.stability(BLOCK, THERMAL).sigma_rad == pytest.approx(slope[-1], rel=1e-4)


def test_block_numbers_and_what_ifs():
    d = rb.stability(BLOCK, THERMAL)
    # 21.4 ppm/K x 0.0144 K x 10 in / 1.75 in = 1.765 urad
    assert arcsec(d) == pytest.approx(0.364, abs=0.001)
    assert "1.75 in" in d.basis and "0.0144 K" in d.basis
    wide = Thermal(steady_band_K=10.0)
    assert rb.stability(BLOCK, wide).sigma_rad == pytest.approx(2 * d.sigma_rad)
    deep = dataclasses.replace(BLOCK, thickness_m=3.5 * IN)
    assert rb.stability(deep, THERMAL).sigma_rad == pytest.approx(d.sigma_rad / 2)
    close = dataclasses.replace(BLOCK, pad_span_m=5 * IN)
    assert rb.stability(close, THERMAL).sigma_rad == pytest.approx(d.sigma_rad / 2)


# --------------------------------------------------------------------------- the report's figures


def test_defaults_are_the_reports_figures():
    assert BEARING.retainer_inclination_rad == pytest.approx(40 * ARCMIN)
    assert BEARING.sphericity == pytest.approx(2e-6)
    assert BLOCK.thickness_m == pytest.approx(1.75 * IN)
    assert BLOCK.wall_thickness_m == pytest.approx(0.07 * IN)
    assert BLOCK.mounting_surface_m == pytest.approx(0.1 * IN)
    assert BLOCK.envelope_m == pytest.approx(20 * IN)
    assert THERMAL.steady_band_K == 5.0


@pytest.mark.parametrize(
    ("derivation", "printed"),
    [
        (gu.runout(BEARING, STRUCTURE), 0.5),
        (gu.perpendicularity(BEARING), 0.5),
        (gu.stress_relaxation(STRUCTURE), 0.2),
        (gu.thermal_shifts(STRUCTURE, THERMAL), 0.2),
        (rb.stability(BLOCK, THERMAL), 0.5),
    ],
)
def test_derived_rows_within_the_reports_order(derivation, printed):
    """Tables 3-1 and 3-2 print 0.5, 0.5, 0.2, 0.2 and 0.5 arcsec; the models, from round
    assumptions, land within a factor of 2.5 below to 1.5 above."""
    assert 0.4 * printed < arcsec(derivation) < 1.5 * printed


@pytest.mark.parametrize("design", [BEARING, STRUCTURE, BLOCK])
def test_every_input_is_declared_with_its_source(design):
    for field in inputs_of(design):
        yaml_key(field)
        assert field.metadata["doc"].startswith(("Sec. ", "assumption:")), field.name


# --------------------------------------------------------------------------- bad input


@pytest.mark.parametrize(
    ("cls", "name", "value"),
    [
        (gu.GimbalBearing, "ball_diameter_m", 0.0),
        (gu.GimbalBearing, "retainer_inclination_rad", -1e-3),
        (gu.GimbalBearing, "cup_roundness_m", -1e-7),
        (gu.GimbalBearing, "sphericity", math.nan),
        (gu.GimbalBearing, "alignment_readings", 0),
        (gu.GimbalBearing, "alignment_readings", True),
        (gu.GimbalStructure, "inner_bearing_span_m", 0.0),
        (gu.GimbalStructure, "support_height_m", -0.1),
        (gu.GimbalStructure, "instability", -1e-6),
        (gu.GimbalStructure, "band_divisor", 0.0),
        (rb.ReferenceBlock, "thickness_m", 0.0),
        (rb.ReferenceBlock, "pad_span_m", math.inf),
        (rb.ReferenceBlock, "gradient_fraction", -0.01),
        (rb.ReferenceBlock, "mounting_surface_m", 2 * IN),
        (rb.ReferenceBlock, "pad_span_m", 30 * IN),
    ],
)
def test_bad_input_refused_naming_the_field(cls, name, value):
    with pytest.raises(ValueError, match=name):
        cls(**{name: value})
