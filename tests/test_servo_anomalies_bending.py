"""Section 3.3.2: differentiator leakage, carrier ripple, quadrant spikes, bending and the
rate-loop filter options (report-reading.md Sec. 10.7 and 10.8)."""

import math

import control
import numpy as np
import pytest

from pads_models.analyses.servo import loop as servo
from pads_models.analyses.servo.anomalies import carrier_ripple, leakage_study, quadrant_spikes
from pads_models.analyses.servo.bending import (
    BendingCase,
    BendingModel,
    FilterSection,
    analyse,
    bending_factor,
    rate_loop,
)
from pads_models.units import ARCSEC_PER_RAD, FT_LB_IN_N_M

FT = FT_LB_IN_N_M
INERTIA = 0.16 * FT
BENDING = BendingModel(0.065 * FT, 0.1 * FT, 45000 * FT, 0.003)
REPORT_FILTERS = (
    FilterSection("butterworth", 3000.0, order=3),
    FilterSection("second_order", 3000.0, damping_ratio=0.5),
)
CUTOFF_400 = (
    FilterSection("second_order", 400.0, damping_ratio=0.5, count=3),
    FilterSection("second_order", 8000.0, damping_ratio=0.5),
)


def _at(filters, factor):
    return tuple(
        FilterSection(f.kind, f.frequency_rad_per_s * factor, f.order, f.damping_ratio, f.count)
        for f in filters
    )


def test_leakage_is_negligible():
    """KL/KT = 0.0002 rad/s at KT = 50 is KL = 0.01 ft-lb/rad; even 1 ft-lb/rad (100x)
    changes the friction transient by under 0.5 % of its peak ("noticeable but
    insignificant"), and the change grows with KL."""
    kt = 50 * FT
    assert 0.0002 * kt / FT == pytest.approx(0.01)
    gains = servo.gains_with_rate_feedback(INERTIA, kt, 20.0)
    study = leakage_study(
        gains,
        INERTIA,
        0.2 * FT,
        math.radians(0.04),
        [0.01 * FT, 0.1 * FT, FT],
        3.0,
        servo.LoopModel(),
        servo.Simulation(),
    )
    assert study.corner_rad_per_s == pytest.approx((0.0002, 0.002, 0.02))
    reference = study.run.peak_error_rad[0]
    assert max(study.max_difference_rad) < 0.005 * reference
    assert study.max_difference_rad[0] < study.max_difference_rad[1] < study.max_difference_rad[2]
    assert all(c < 20.0 / 100 for c in study.corner_rad_per_s)  # KL/KT << wn


def test_carrier_ripple():
    """-160 dB at ~120,000 rad/s and a jitter under 1e-5 arcsec; the second-order roll-off
    would not reach it."""
    r = carrier_ripple(math.radians(0.35), 120000.0)
    assert r.fundamental_rad * ARCSEC_PER_RAD == pytest.approx(4 / math.pi * 0.175 * 3600)
    assert r.attenuation_db == pytest.approx(-160.0, abs=5.0)
    assert r.jitter_rad * ARCSEC_PER_RAD < 1e-5
    second = carrier_ripple(math.radians(0.35), 120000.0, filter_order=2)
    assert second.jitter_rad * ARCSEC_PER_RAD > 1e-5


def test_quadrant_spikes_match_the_report():
    s = quadrant_spikes(math.radians(1.0), math.radians(0.04), 50 * FT, INERTIA, 0.2 * FT)
    assert s.velocity_kick_ratio == pytest.approx(4 * 50 / (3000 * 0.16))
    assert s.displacement_rad * ARCSEC_PER_RAD == pytest.approx(4.8, abs=0.05)
    assert s.max_velocity_kick_rad_per_s == pytest.approx(1.67e-3, abs=0.005e-3)
    assert s.max_displacement_rad * ARCSEC_PER_RAD == pytest.approx(1.1, abs=0.05)
    assert s.steady_displacement_rad * ARCSEC_PER_RAD == pytest.approx(0.19, abs=0.005)


def test_spike_displacement_by_simulation():
    """The linear rate loop I theta'' = -KT r with the rectifier pulse 2 theta_r' through two
    1/3000 s lags: the gimbal ends displaced by the pulse area 4 theta_r'/wf."""
    kt, wf, rate = 50 * FT, 3000.0, math.radians(1.0)
    s = control.tf("s")
    lag2 = 1 / (s / wf + 1) ** 2
    # After the transition the rectified rate is in error by -2 rate (1 - h(t)), h the lags'
    # step response; the gimbal obeys I s^2 theta = -KT (s theta + error).
    theta_per_step = 2 * rate * kt * (1 - lag2) / (INERTIA * s**2 + kt * s)
    t = np.linspace(0, 0.1, 20001)
    _, y = control.step_response(control.minreal(theta_per_step, verbose=False), t)
    assert abs(y[-1]) * ARCSEC_PER_RAD == pytest.approx(4 * rate / wf * ARCSEC_PER_RAD, rel=1e-3)


def test_bending_poles_and_zero():
    assert BENDING.inner_pole_rad_per_s == pytest.approx(835, rel=0.01)
    assert BENDING.outer_pole_rad_per_s == pytest.approx(1500, rel=0.01)
    assert BENDING.zero_rad_per_s == pytest.approx(410, rel=0.01)
    n = bending_factor(BENDING, "inner")
    assert abs(n(0)) == pytest.approx(1.0)
    ratio = BENDING.inner_pole_rad_per_s / BENDING.zero_rad_per_s
    assert abs(n(1e7j)) == pytest.approx(ratio**2, rel=1e-6)


def test_gain_at_the_bending_pole_closed_form():
    """|L(j wp)| = (wR/wp) |N(j wp)| |F(j wp)|, with |N(j wp)| = |1 - (wp/wz)^2 + 2j z wp/wz|
    / (2 z) for the collocated factor."""
    wp, wz, z = BENDING.inner_pole_rad_per_s, BENDING.zero_rad_per_s, BENDING.damping_ratio
    n_at_pole = abs(complex(1 - (wp / wz) ** 2, 2 * z * wp / wz)) / (2 * z)
    r = analyse(BENDING, BendingCase("nf", "inner", 314.0))
    assert r.gain_at_pole_db == pytest.approx(20 * math.log10(314.0 / wp * n_at_pole), abs=1e-6)
    assert r.gain_at_pole_db == pytest.approx(45.9, abs=0.5)


def test_unfiltered_loop_is_phase_stabilised():
    r = analyse(BENDING, BendingCase("nf", "inner", 314.0))
    assert r.closed_loop_stable and r.verdict == "phase-stabilised"
    assert abs(r.phase_margin_deg) >= 89.0  # every crossing ~90 deg from -180


def test_filters_at_3000_are_marginal_and_at_6000_give_6_db_40_deg():
    at3000 = analyse(BENDING, BendingCase("f3", "inner", 314.0, REPORT_FILTERS))
    assert at3000.verdict == "marginal (unstable)" and abs(at3000.gain_margin_db) < 3.0
    at6000 = analyse(BENDING, BendingCase("f6", "inner", 314.0, _at(REPORT_FILTERS, 2.0)))
    assert at6000.closed_loop_stable
    assert at6000.gain_margin_db == pytest.approx(6.0, abs=1.0)
    assert at6000.phase_margin_deg == pytest.approx(40.0, abs=3.0)


def test_final_rate_loop_is_gain_stabilised():
    """BW 60 and the 36 dB/octave 400 rad/s cut-off: about 50 dB below the BW-314 loop at
    835 rad/s, below 0 dB there, and stable; BW 120 is not gain-stabilised; the outer
    gimbal (pole 1500) has far more attenuation."""
    high = analyse(BENDING, BendingCase("nf", "inner", 314.0))
    final = analyse(BENDING, BendingCase("b60", "inner", 60.0, CUTOFF_400))
    assert final.verdict == "gain-stabilised" and final.closed_loop_stable
    assert high.gain_at_pole_db - final.gain_at_pole_db == pytest.approx(50.0, abs=1.0)
    assert 20 * math.log10(314 / 60) == pytest.approx(14.4, abs=0.05)  # "8 to 14 dB"
    assert 20 * math.log10(314 / 120) == pytest.approx(8.4, abs=0.05)
    assert final.phase_margin_deg == pytest.approx(63.0, abs=2.0)
    b120 = analyse(BENDING, BendingCase("b120", "inner", 120.0, CUTOFF_400))
    assert b120.gain_at_pole_db > 0 and b120.verdict != "gain-stabilised"
    outer = analyse(BENDING, BendingCase("o60", "outer", 60.0, CUTOFF_400))
    assert outer.gain_at_pole_db < final.gain_at_pole_db - 20
    # the 400 rad/s sections attenuate ~36 dB at 835 rad/s
    cut = rate_loop(BENDING, BendingCase("x", "inner", 1.0, CUTOFF_400[:1]))
    plain = rate_loop(BENDING, BendingCase("x", "inner", 1.0))
    drop = 20 * math.log10(abs(cut(835j)) / abs(plain(835j)))
    assert drop == pytest.approx(-35.8, abs=0.5)
