"""The SSU rows of Table 3-2 from the hardware: electronic bias (Sec. 4.1.1 null shift),
thermo-mechanical stability (the bent Cassegrain) and the NEA (Sec. 4.1.1 photometry)."""

import dataclasses
import math

import numpy as np
import pytest

from pads_models.hardware import ssu_thermal, star_sensor
from pads_models.hardware.derivation import Derivation, Thermal, inputs_of, yaml_key
from pads_models.units import ARCSEC_PER_RAD

AS = 1.0 / ARCSEC_PER_RAD
DESIGNS = (star_sensor.Photometry(), star_sensor.NullShift(), ssu_thermal.SsuStructure())


@pytest.mark.parametrize("design", DESIGNS, ids=lambda d: type(d).__name__)
def test_inputs_are_declared_physical_fields(design):
    fields = inputs_of(design)
    assert {f.name for f in dataclasses.fields(design)} - {f.name for f in fields} <= {
        "electron_charge_C"
    }
    for f in fields:
        yaml_key(f)  # the name ends in its kind's SI suffix
        assert f.metadata["doc"].startswith(("Sec. ", "assumption:")), f.name


# --- Electronic bias (null shift) ---------------------------------------------------------


def test_null_shift_reproduces_the_reports_numbers():
    """Sec. 4.1.1: dV_d1 0.31 mV (LM101A 0.076 (+) detector 0.3), dV_d3 0.117 mV,
    dV_0 0.48 mV, 0.072 arcsec at 6.67 mV/arcsec."""
    null = star_sensor.NullShift()
    d1, d2, d3 = star_sensor.null_offsets_V(null, Thermal())
    assert d1 == pytest.approx(0.31e-3, abs=0.005e-3)
    assert math.sqrt(d1**2 - null.error_detector_V**2) == pytest.approx(0.076e-3, abs=0.001e-3)
    assert d3 == pytest.approx(0.117e-3, abs=0.0005e-3)
    d = star_sensor.electronic_bias(null, Thermal())
    assert isinstance(d, Derivation)
    assert d.sigma_rad / AS == pytest.approx(0.072, abs=0.0005)
    assert "0.48 mV / 6.67 mV/arcsec" in d.basis
    # Table 3-2 carries 0.14, about twice the derivation
    assert 0.14 / (d.sigma_rad / AS) == pytest.approx(2.0, abs=0.1)


def _loop_output(null, theta_ifov, d1, d2, d3, driver_A_per_V=1e-3):
    """The tracking loop's dc state solved as a linear system (Figure 4-6 as read): the error
    detector sees the star's offset from the deflected aperture, the integrator (finite dc
    gain) drives the coil driver, the coil current's sampled voltage is amplified."""
    # unknowns: offset e (IFOV), detector v_e, integrator v_i, coil current i, output V0
    a = np.array(
        [
            [1.0, 0.0, 0.0, null.deflection_ifov_per_A, 0.0],  # e = theta - K_D i
            [-null.detector_V_per_ifov, 1.0, 0.0, 0.0, 0.0],  # v_e = K_ED e + dV_d1
            [0.0, -null.integrator_gain, 1.0, 0.0, 0.0],  # v_i = K_I v_e
            [0.0, 0.0, -driver_A_per_V, 1.0, 0.0],  # i = G (v_i + dV_d2)
            [0.0, 0.0, 0.0, -null.error_amplifier_gain * null.sense_resistor_ohm, 1.0],
        ]
    )
    rhs = np.array([theta_ifov, d1, 0.0, driver_A_per_V * d2, null.error_amplifier_gain * d3])
    return np.linalg.solve(a, rhs)[4]


def test_null_shift_agrees_with_the_loop_solved_numerically():
    """Independent: the loop's dc equations solved with a finite loop gain; the scale factor
    measured by offsetting the star 1 arcsec; each offset source alone, then RSS."""
    null = star_sensor.NullShift()
    offsets = star_sensor.null_offsets_V(null, Thermal())
    per_rad = _loop_output(null, AS / null.ifov_rad, 0, 0, 0) / AS
    assert per_rad * AS * 1e3 == pytest.approx(6.67, abs=0.01)
    parts = [_loop_output(null, 0.0, *np.eye(3)[k] * offsets) / per_rad for k in range(3)]
    sigma = star_sensor.electronic_bias(null, Thermal()).sigma_rad
    assert math.hypot(*parts) == pytest.approx(sigma, rel=1e-4)
    assert abs(parts[1]) < 1e-4 * sigma  # "the effects of dV_d2 are shown to be negligible"


def test_null_shift_follows_the_temperature_band():
    no_detector = star_sensor.NullShift(error_detector_V=0.0)
    one, two = (
        star_sensor.electronic_bias(no_detector, Thermal(steady_band_K=k)).sigma_rad
        for k in (5.0, 10.0)
    )
    assert two == pytest.approx(2 * one, rel=1e-12)  # every drift is linear in the band
    # with the detector's fixed 0.3 mV the total grows less than the band
    base = star_sensor.electronic_bias(star_sensor.NullShift(), Thermal()).sigma_rad
    wide = star_sensor.electronic_bias(star_sensor.NullShift(), Thermal(steady_band_K=10.0))
    assert 1.5 * base < wide.sigma_rad < 2 * base
    # reading the band as a uniform half-span divides by sqrt(3)
    uniform = star_sensor.NullShift(sigma_divisor=math.sqrt(3))
    assert star_sensor.electronic_bias(uniform, Thermal()).sigma_rad == pytest.approx(
        base / math.sqrt(3)
    )


@pytest.mark.parametrize(
    "field, value",
    [
        ("sense_resistor_ohm", 0.0),
        ("integrator_gain", -1.0),
        ("offset_voltage_drift_V_per_K", -1e-6),
        ("ifov_rad", float("nan")),
        ("sigma_divisor", 0.0),
    ],
)
def test_null_shift_refuses_bad_input(field, value):
    with pytest.raises(ValueError, match=field):
        star_sensor.NullShift(**{field: value})


# --- Thermo-mechanical stability ----------------------------------------------------------


def _rot(angle):
    c, s = math.cos(angle), math.sin(angle)
    return np.array([[c, -s], [s, c]])


def _reflect(p, d, vertex, tilt, radius, conic):
    """Rays (y, z) meet the conic y^2 - 2 R z + (1 + K) z^2 = 0 of a mirror whose vertex is
    at ``vertex``, turned by ``tilt``; return the hit points and reflected directions."""
    q = _rot(tilt)
    pl, dl = (p - vertex) @ q, d @ q
    (py, pz), (dy, dz) = pl.T, dl.T
    a = dy**2 + (1 + conic) * dz**2
    b = 2 * (py * dy - radius * dz + (1 + conic) * pz * dz)
    c = py**2 - 2 * radius * pz + (1 + conic) * pz**2
    h = -(b + np.copysign(np.sqrt(b * b - 4 * a * c), b)) / 2
    roots = np.stack([c / h, np.divide(h, a, out=np.full_like(a, np.inf), where=a != 0)])
    t = np.take_along_axis(roots, np.argmin(np.abs(pz + roots * dz), axis=0)[None], 0)[0]
    hit = pl + t[:, None] * dl
    n = np.stack([2 * hit[:, 0], -2 * radius + 2 * (1 + conic) * hit[:, 1]], axis=1)
    n /= np.linalg.norm(n, axis=1)[:, None]
    out = dl - 2 * np.sum(dl * n, axis=1)[:, None] * n
    return hit @ q.T + vertex, out @ q.T


def _traced_spot_rad(st, curvature):
    """Independent: a real ray trace of the classical Cassegrain (paraboloid, hyperboloid)
    with its secondary and detector placed on the bent arc y = kappa z^2 / 2 (slope kappa z):
    where each ray of a star on the unbent boresight meets the detector, over the focal
    length."""
    d_p, k = st.primary_diameter_m, st.obscuration_diameter_m / st.primary_diameter_m
    s, b, m = st.secondary_spacing_m, st.back_focus_m, st.magnification
    y = np.concatenate(
        [np.linspace(-d_p / 2, -k * d_p / 2, 500), np.linspace(k * d_p, d_p, 500) / 2]
    )
    p = np.stack([y, np.ones_like(y)], axis=1)
    d = np.tile([0.0, -1.0], (len(y), 1))
    p, d = _reflect(p, d, np.zeros(2), 0.0, 2 * st.primary_focal_m, -1.0)
    secondary = np.array([curvature * s * s / 2, s])
    p, d = _reflect(
        p, d, secondary, -curvature * s, st.secondary_radius_m, -(((m + 1) / (m - 1)) ** 2)
    )
    centre = np.array([curvature * b * b / 2, -b])
    along, normal = _rot(curvature * b) @ [1.0, 0.0], _rot(curvature * b) @ [0.0, 1.0]
    t = ((centre - p) @ normal) / (d @ normal)
    return ((p + t[:, None] * d - centre) @ along) / st.focal_length_m


def _traced_boresight_rad(st, curvature):
    """The traced image's centroid as an angle."""
    return np.mean(_traced_spot_rad(st, curvature))


def test_unbent_cassegrain_focuses_on_the_detector():
    st = ssu_thermal.SsuStructure()
    assert np.abs(_traced_spot_rad(st, 0.0)).max() < 1e-12  # every ray on the null
    assert st.focal_length_m == pytest.approx(0.83, abs=0.005)  # Sec. 2.3.1.2: 83 cm


def test_bent_structure_agrees_with_the_ray_trace():
    st = ssu_thermal.SsuStructure()
    for curvature in (1e-5, 1e-4):
        closed = ssu_thermal.bend_image_shift_m(st, curvature) / st.focal_length_m
        # the sign: the image runs away from the detector; the conics differ by < 1 %
        assert -_traced_boresight_rad(st, curvature) == pytest.approx(closed, rel=0.01)


def test_tube_curvature_from_a_side_to_side_difference():
    """Independent: a thin tube with T = T0 + (dT/2) cos(phi) around it bends, free of
    stress, with kappa = alpha int(T y dA) / int(y^2 dA) = alpha dT / w."""
    alpha, dT, r = 21.4e-6, 0.1, 0.0508
    phi = np.linspace(0, 2 * np.pi, 3601)[:-1]
    y, temp = r * np.cos(phi), 20.0 + dT / 2 * np.cos(phi)
    kappa = alpha * np.sum(temp * y) / np.sum(y * y)
    st = ssu_thermal.SsuStructure()
    d = ssu_thermal.thermo_mechanical(st, Thermal())
    expected = ssu_thermal.bend_image_shift_m(st, kappa) / st.focal_length_m / st.sigma_divisor
    assert d.sigma_rad == pytest.approx(expected, rel=1e-9)


def test_thermo_mechanical_value_and_what_ifs():
    st = ssu_thermal.SsuStructure()
    base = ssu_thermal.thermo_mechanical(st, Thermal())
    assert base.sigma_rad / AS == pytest.approx(0.52, abs=0.01)  # printed 0.46
    assert "0.905 arcsec / 1.73 = 0.523 arcsec" in base.basis
    wide = ssu_thermal.thermo_mechanical(st, Thermal(steady_band_K=10.0))
    assert wide.sigma_rad == pytest.approx(2 * base.sigma_rad, rel=1e-12)
    for cte in ("1.3 ppm/K", "11.5 ppm/K"):  # Invar, beryllium
        other = dataclasses.replace(st, expansion_per_K=float(cte.split()[0]) * 1e-6)
        ratio = ssu_thermal.thermo_mechanical(other, Thermal()).sigma_rad / base.sigma_rad
        assert ratio == pytest.approx(other.expansion_per_K / st.expansion_per_K)
    wider = dataclasses.replace(st, structure_width_m=2 * st.structure_width_m)
    assert ssu_thermal.thermo_mechanical(wider, Thermal()).sigma_rad == pytest.approx(
        base.sigma_rad / 2
    )
    longer = dataclasses.replace(st, secondary_spacing_m=6.5 * 0.0254)
    assert ssu_thermal.thermo_mechanical(longer, Thermal()).sigma_rad > base.sigma_rad


@pytest.mark.parametrize(
    "changes, field",
    [
        ({"focal_length_m": 0.0}, "focal_length_m"),
        ({"structure_width_m": -0.1}, "structure_width_m"),
        ({"expansion_per_K": float("inf")}, "expansion_per_K"),
        ({"obscuration_diameter_m": 0.2}, "obscuration_diameter_m"),
        ({"focal_length_m": 0.2}, "focal_length_m"),  # no focus behind the primary
        ({"lateral_fraction": -0.01}, "lateral_fraction"),
    ],
)
def test_structure_refuses_bad_input(changes, field):
    with pytest.raises(ValueError, match=field):
        ssu_thermal.SsuStructure(**changes)


# --- Noise Equivalent Angle ---------------------------------------------------------------


def test_nea_derivation_reproduces_section_4_1_1():
    d = star_sensor.nea(star_sensor.Photometry(), 3.5)
    assert d.sigma_rad / AS == pytest.approx(1.24, abs=0.005)  # printed 1.2 in Table 3-2
    assert "850 e- / sqrt(6) = 1.24 arcsec" in d.basis


def test_nea_against_a_closed_form_and_poisson_counts():
    """Independent: NEA = theta sqrt(8 B / Ndot) (t_s = 1 / 4 f_s) with Ndot = H A S T / q,
    and the spread of the mean of six Poisson-noise scans simulated."""
    ph = star_sensor.Photometry()
    rate = (
        ph.ref_irradiance_W_per_m2 * ph.aperture_m2 * ph.responsivity_A_per_W * ph.transmission
    ) / ph.electron_charge_C
    closed = ph.ifov_rad * math.sqrt(8 * ph.bandwidth_hz / rate)
    assert star_sensor.nea(ph, 3.5).sigma_rad == pytest.approx(closed, rel=1e-12)
    mean = rate * ph.sample_time_s
    counts = np.random.default_rng(21).poisson(mean, size=(40000, 6))
    scans = ph.ifov_rad * (counts - mean) / mean
    assert np.std(scans.mean(axis=1)) == pytest.approx(closed, rel=0.02)


def test_nea_what_ifs_and_bad_input():
    ph = star_sensor.Photometry()
    base = star_sensor.nea(ph, 3.5).sigma_rad
    assert star_sensor.nea(ph, 4.5).sigma_rad == pytest.approx(base * 10**0.2)
    big = dataclasses.replace(ph, aperture_m2=2 * ph.aperture_m2)
    assert star_sensor.nea(big, 3.5).sigma_rad == pytest.approx(base / math.sqrt(2))
    with pytest.raises(ValueError, match="magnitude"):
        star_sensor.nea(ph, float("nan"))
    with pytest.raises(ValueError, match="bandwidth_hz"):
        star_sensor.Photometry(bandwidth_hz=0.0)
