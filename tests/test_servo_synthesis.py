"""Section 3.3.3: the eight constraint equations solved by IPOPT for both gimbals, the
selectable objectives, infeasibility, and the design verified in the friction simulation."""

import math

import control
import numpy as np
import pytest

from pads_models.analyses.servo.bending import FilterSection
from pads_models.analyses.servo.loop import LoopModel, Simulation
from pads_models.analyses.servo.synthesis import (
    Constants,
    InfeasibleDesign,
    Limits,
    Scenarios,
    loop_at,
    loop_transfer,
    synthesize,
    verify,
)
from pads_models.units import ARCSEC_PER_RAD, FT_LB_IN_N_M

FT = FT_LB_IN_N_M
INERTIA = {"inner": 0.039, "outer": 0.098}  # ft-lb-s^2 (Sec. 3.3.3)
FILTERS = (
    FilterSection("second_order", 400.0, damping_ratio=0.5, count=3),
    FilterSection("second_order", 8000.0, damping_ratio=0.5),
)
IDEAL = LoopModel(lead_ratio=math.inf)


def _control(loop):
    """The product's transfer function as python-control's."""
    return control.tf(loop.num, loop.den)


@pytest.fixture(scope="module", params=list(INERTIA))
def design(request):
    c = Constants(INERTIA[request.param] * FT)
    return synthesize(c, Limits(), "dynamic_range", IDEAL, FILTERS)


def test_constants_are_the_listed_ones():
    c = Constants(0.039 * FT)
    assert c.amplifier_gain == 4.0
    assert c.motor_constant_N_m_per_V / FT == pytest.approx(0.0312)
    assert (
        c.rate_loop_bandwidth_rad_per_s,
        c.sensor_scale_V_per_rad,
        c.natural_frequency_rad_per_s,
    ) == (60.0, 1375.0, 20.0)
    assert math.degrees(c.track_rate_limit_rad_per_s) == pytest.approx(1.0)
    assert math.degrees(c.slew_rate_limit_rad_per_s) == pytest.approx(4.0)
    assert c.coulomb_N_m / FT == pytest.approx(0.2)


def test_every_equation_holds(design):
    assert design.status == "Solve_Succeeded"
    assert set(design.residuals) == set(range(1, 9))
    assert max(abs(r) for r in design.residuals.values()) < 1e-8


def test_design_against_the_closed_form_family(design):
    """On the equations: KR = 1/BWT, the rate gain KT KpA2 KA Km = BWT I, L1/L2 =
    1.1 Tc/(BWT I RL1), L3/KT = RL2 + Tc/(BWT I), and the dynamic-range optimum is the vertex
    L1 = L3 = limiter_max."""
    c, v = design.constants, design.values
    bwt_i = 60.0 * c.inertia_kg_m2
    assert v["KR"] == pytest.approx(1 / 60, rel=1e-10)
    assert design.rate_gain_N_m_s == pytest.approx(bwt_i, rel=1e-10)
    assert v["L1"] / v["L2"] == pytest.approx(
        1.1 * c.coulomb_N_m / (bwt_i * c.track_rate_limit_rad_per_s), rel=1e-9
    )
    assert v["L3"] / v["KT"] == pytest.approx(
        c.slew_rate_limit_rad_per_s + c.coulomb_N_m / bwt_i, rel=1e-9
    )
    assert set(design.active) == {"L1 <= limiter_max", "L3 <= limiter_max"}
    assert v["L1"] == pytest.approx(10.0, rel=1e-9) and v["L3"] == pytest.approx(10.0, rel=1e-9)
    assert design.position_gain_N_m_per_rad / design.rate_gain_N_m_s == pytest.approx(20.0)


@pytest.mark.parametrize(
    "gimbal, kt, l2, e_max", [("inner", 64.398, 1.8564, 159.3), ("outer", 96.314, 4.6648, 100.5)]
)
def test_numbers(gimbal, kt, l2, e_max):
    """Inner and outer gimbal: tach scale, smallest limiter and friction transient
    (sqrt(4 Tc wD / (BWT I wn^2)))."""
    d = synthesize(Constants(INERTIA[gimbal] * FT), Limits(), "dynamic_range", IDEAL, FILTERS)
    assert d.values["KT"] == pytest.approx(kt, rel=1e-4)
    assert d.values["L2"] == pytest.approx(l2, rel=1e-4)
    assert d.transient_rad * ARCSEC_PER_RAD == pytest.approx(e_max, abs=0.05)


def test_margins_by_python_control(design):
    """The report's design point (wn 20, BWT 60) with two 157 rad/s lags and the 400 rad/s
    rate filters: crossover ~26 rad/s, PM ~44 deg (python-control, an independent check);
    the NLP's loop and the transfer function agree."""
    loop = loop_transfer(20.0, 60.0, IDEAL, FILTERS)
    gm, pm, _, _, wgc, _ = control.stability_margins(_control(loop))
    assert pm == pytest.approx(43.7, abs=0.5) and wgc == pytest.approx(26.3, abs=0.3)
    assert gm > 2.0
    for w in (3.0, 26.0, 150.0, 900.0):
        re, im = loop_at(w, 20.0, 60.0, IDEAL, FILTERS)
        assert complex(re, im) == pytest.approx(complex(loop(1j * w)), rel=1e-9)


def test_friction_transient_objective_meets_the_phase_margin():
    lim = Limits(phase_margin_min_deg=40.0)
    d = synthesize(Constants(0.039 * FT), lim, "friction_transient", IDEAL, FILTERS)
    assert max(abs(r) for r in d.residuals.values()) < 1e-8
    assert "PM >= phase_margin_min" in d.active and "BWT <= bandwidth_max" in d.active
    assert d.rate_loop_bandwidth_rad_per_s == pytest.approx(60.0, rel=1e-8)
    _, pm, *_ = control.stability_margins(
        _control(loop_transfer(d.natural_frequency_rad_per_s, 60.0, IDEAL, FILTERS))
    )
    assert pm == pytest.approx(40.0, abs=0.01)
    assert d.natural_frequency_rad_per_s > 20.0  # less margin: higher wn
    assert d.transient_rad * ARCSEC_PER_RAD < 159.3


def test_phase_margin_objective_meets_the_transient():
    lim = Limits(transient_max_rad=160.0 / ARCSEC_PER_RAD)
    d = synthesize(Constants(0.039 * FT), lim, "phase_margin", IDEAL, FILTERS)
    assert "e_max <= transient_max" in d.active
    assert d.transient_rad * ARCSEC_PER_RAD == pytest.approx(160.0, rel=1e-6)
    _, pm, *_ = control.stability_margins(
        _control(
            loop_transfer(
                d.natural_frequency_rad_per_s, d.rate_loop_bandwidth_rad_per_s, IDEAL, FILTERS
            )
        )
    )
    assert pm > 43.7


def test_infeasible_limits_name_the_conflict():
    """A 0.1 V tach floor at 0.04 deg/s needs KT >= 143 V/(rad/s); equation (8) then puts
    L3 = KT (RL2 + Tc/(BWT I)) at 22 V, above the 10 V limiter."""
    with pytest.raises(InfeasibleDesign) as info:
        synthesize(Constants(0.039 * FT), Limits(tach_min_V=0.1), "dynamic_range", IDEAL, FILTERS)
    assert {c.name for c in info.value.conflicts} == {"KT*wD >= tach_min", "L3 <= limiter_max"}


def test_unknown_objective():
    with pytest.raises(ValueError, match="unknown objective"):
        synthesize(Constants(0.039 * FT), Limits(), "fastest")


def test_design_verified_in_the_friction_simulation(design):
    """Friction reversal at 0.04 deg/s: peak below the formula, within 10 %, no limit cycle;
    Inductosyn-mode slew at the 4 deg/s limit of equation (8); a track-mode error step
    limited near 1 deg/s (RL1 plus the 10 % friction margin of the saturated integrator)."""
    v = verify(design, IDEAL, FILTERS, Limits(), Scenarios(), Simulation())
    assert v.reversal_peak_rad < v.reversal_predicted_rad
    assert v.reversal_peak_rad == pytest.approx(v.reversal_predicted_rad, rel=0.10)
    assert v.reversal_steady == "none"
    assert math.degrees(v.slew_peak_rate_rad_per_s) == pytest.approx(4.0, rel=0.02)
    assert v.slew_final_error_rad == pytest.approx(v.slew_dead_band_rad, rel=0.02)
    assert v.track_peak_rate_rad_per_s == pytest.approx(v.track_predicted_rate_rad_per_s, rel=0.02)
    assert 1.0 < math.degrees(v.track_peak_rate_rad_per_s) < 1.6
    assert v.track_final_error_rad < 1e-3 / ARCSEC_PER_RAD


def test_residuals_are_relative_and_nonzero_off_the_equations(design):
    """The residual function sees a perturbation (a test that could fail)."""
    from pads_models.analyses.servo.synthesis import equation_residuals

    bad = dict(design.values, KT=design.values["KT"] * 1.01)
    res = equation_residuals(bad, design.constants, 20.0, 60.0)
    assert np.count_nonzero(np.abs(list(res.values())) > 1e-3) == 5  # (2), (3), (4), (7), (8)


def test_equation_4_read_as_a_limit_on_the_pi_output():
    """The alternative reading of (4): L2 limits the PI sum, so the track-mode rate limit at
    maximum friction is exactly RL1; the design still meets every equation."""
    for gimbal, inertia in INERTIA.items():
        c = Constants(inertia * FT, rate_limit_reading="pi_output")
        d = synthesize(c, Limits(), "dynamic_range", IDEAL, FILTERS)
        assert max(abs(r) for r in d.residuals.values()) < 1e-8, gimbal
        g = d.torque_per_volt_N_m
        assert (
            g * d.values["KpA1"] * d.values["L2"] - c.coulomb_N_m
        ) / d.rate_gain_N_m_s == pytest.approx(c.track_rate_limit_rad_per_s, rel=1e-9)
        v = verify(d, IDEAL, FILTERS, Limits(), Scenarios(), Simulation())
        assert v.track_predicted_rate_rad_per_s == pytest.approx(c.track_rate_limit_rad_per_s)
        assert v.track_peak_rate_rad_per_s == pytest.approx(c.track_rate_limit_rad_per_s, rel=0.02)
