"""Section 3.3.1: gain rules, Tables 3-8/3-9 (formula and nonlinear simulation), the
limit-cycle pattern, and what the linear loop forces (report-reading.md Sec. 10.1 to 10.6)."""

import math

import numpy as np
import pytest

from pads_models.analyses.servo import loop as servo
from pads_models.analyses.servo.friction import FrictionCase, simulate
from pads_models.units import ARCSEC_PER_RAD, FT_LB_IN_N_M

FT = FT_LB_IN_N_M
I_TABLES = 0.16 * FT  # ft-lb-s^2 -> kg m^2
TC = 0.2 * FT
WD = math.radians(0.04)
WN = [1.0, 10.0, 20.0, 40.0, 80.0]
# The report's printed columns (Tables 3-8 and 3-9).
REPORT = {
    10: {
        "KR": 1 / 61,
        "K": [10, 100, 200, 400, 800],
        "KKI": [10, 1000, 4000, 16000, 64000],
        "emax": [1540, 154, 78, 40, 20],
        "lc": ["none", "none", "none", 29, "unstable"],
    },
    50: {
        "KR": 1 / 312,
        "K": [50, 500, 1000, 2000, 4000],
        "KKI": [50, 5000, 20000, 80000, 320000],
        "emax": [690, 69, 35, 18, 9],
        "lc": ["none", "none", "none", "none", "unstable"],
    },
}


@pytest.fixture(scope="module")
def tables():
    return servo.friction_tables(
        I_TABLES, [(kt * FT, REPORT[kt]["KR"]) for kt in REPORT], WN, TC, WD
    )


def test_gain_rules_with_rate_feedback():
    g = servo.gains_with_rate_feedback(I_TABLES, 10 * FT, 20.0)
    assert g.integral_gain_per_s == 20.0  # KI = wn
    assert g.position_gain_N_m_per_rad == pytest.approx(200 * FT)  # K = wn KT
    assert g.lead_time_constant_s == pytest.approx(0.16 / 10)  # KR = I/KT
    assert g.torque_gain_N_m_per_rad_per_s == pytest.approx(10 * FT * 20.0**2)


def test_gain_rules_without_rate_feedback_fix_k_ki_by_wn():
    for wn in WN:
        g = servo.gains_without_rate_feedback(I_TABLES, wn)
        assert g.integral_gain_per_s == pytest.approx(wn / 10)
        assert g.position_gain_N_m_per_rad == pytest.approx(I_TABLES * wn**2)
        assert g.lead_time_constant_s == pytest.approx(1 / wn)  # zeta = 0.5
        assert g.torque_gain_N_m_per_rad_per_s == pytest.approx(I_TABLES * wn**3 / 10)
        assert g.rate_gain_N_m_s == 0.0
    # report-reading.md Sec. 10.2: 1219 arcsec at wn = 10 (I = 0.16), 8x the rate-feedback design's
    no_rf = servo.gains_without_rate_feedback(I_TABLES, 10.0)
    assert servo.friction_transient_rad(no_rf, TC, WD) * ARCSEC_PER_RAD == pytest.approx(
        1218.6, abs=0.5
    )


@pytest.mark.parametrize("kt", [10, 50])
def test_table_gains_match_the_report_exactly(tables, kt):
    table = tables[list(REPORT).index(kt)]
    for row, k, kki in zip(table.rows, REPORT[kt]["K"], REPORT[kt]["KKI"], strict=True):
        assert row.gains.position_gain_N_m_per_rad / FT == pytest.approx(k, rel=1e-12)
        assert row.gains.torque_gain_N_m_per_rad_per_s / FT == pytest.approx(kki, rel=1e-12)


@pytest.mark.parametrize("kt", [10, 50])
def test_transient_formula_within_5_percent_of_the_report(tables, kt):
    table = tables[list(REPORT).index(kt)]
    for row, printed in zip(table.rows, REPORT[kt]["emax"], strict=True):
        formula = row.transient_formula_rad * ARCSEC_PER_RAD
        assert formula == pytest.approx(printed, rel=0.05)
        # the closed form itself: (1/wn) sqrt(4 Tc wD / KT)
        assert formula == pytest.approx(
            math.sqrt(4 * TC * WD / (kt * FT)) / row.natural_frequency_rad_per_s * ARCSEC_PER_RAD
        )


@pytest.mark.parametrize("kt", [10, 50])
def test_simulated_transient_beside_the_formula(tables, kt):
    """The simulation includes the proportional path (helps) and the relative-rate feedback
    and the lags (hurt): within 15 % of the formula, and within 13 % of the quasi-static
    refinement, for every row that does not diverge."""
    table = tables[list(REPORT).index(kt)]
    for row in table.rows:
        if row.limit_cycle.kind == "unstable":
            continue
        sim, formula = row.transient_sim_rad, row.transient_formula_rad
        assert sim == pytest.approx(formula, rel=0.15)
        assert sim == pytest.approx(row.transient_refined_rad, rel=0.13)
    low = table.rows[0]  # wn = 1: the P path keeps it below the formula
    assert low.transient_sim_rad < 0.95 * low.transient_formula_rad


def test_limit_cycle_pattern(tables):
    """The report's column: a limit cycle only at KT = 10, wn = 40; unstable at wn = 80 for
    both KT; none elsewhere.  The amplitude depends on the assumed lead ratio, so only its
    order of magnitude is checked (10-60 arcsec; the report prints 29)."""
    for kt, table in zip(REPORT, tables, strict=True):
        kinds = [row.limit_cycle.kind for row in table.rows]
        expected = ["limit_cycle" if isinstance(x, int) else x for x in REPORT[kt]["lc"]]
        assert kinds == expected, (kt, kinds)
    lc = tables[0].rows[3].limit_cycle
    assert 10 < lc.amplitude_rad * ARCSEC_PER_RAD < 60
    assert 0.2 < lc.period_s < 1.0  # a stick-slip sawtooth (~0.5 s)


def test_linear_loop_agrees_with_the_pattern(tables):
    """Linear analysis: the limit-cycle case is a linearly unstable mode bounded by friction,
    the wn = 80 cases are unstable, the rest stable."""
    for table in tables:
        for row in table.rows:
            unstable = row.limit_cycle.kind != "none"
            assert row.linear.closed_loop_stable is not unstable


def test_pattern_needs_the_second_lag_and_the_finite_lead():
    """One 157 rad/s lag and an ideal lead (M0, report-reading.md Sec. 10.6) give no instability at
    wn = 80; two lags make wn = 80 unstable (Re ~ +7/s) for both KT."""
    m0 = servo.LoopModel(sensor_lags=1, lead_ratio=math.inf, rate_filter_rad_per_s=1e7)
    m1 = servo.LoopModel(sensor_lags=2, lead_ratio=math.inf, rate_filter_rad_per_s=1e7)
    for kt in (10 * FT, 50 * FT):
        g80 = servo.gains_with_rate_feedback(I_TABLES, kt, 80.0)
        assert servo.margins(servo.loop_transfer(g80, I_TABLES, m0)).closed_loop_stable
        worst = servo.margins(servo.loop_transfer(g80, I_TABLES, m1)).max_pole_real_per_s
        assert worst == pytest.approx(7.0, abs=1.0)
        g40 = servo.gains_with_rate_feedback(I_TABLES, kt, 40.0)
        assert servo.margins(servo.loop_transfer(g40, I_TABLES, m1)).closed_loop_stable
    # M0 phase margins of report-reading.md Sec. 10.6: 42, 34, 19 deg at wn = 20, 40, 80
    for wn, pm in [(20.0, 42.0), (40.0, 34.0), (80.0, 19.0)]:
        g = servo.gains_with_rate_feedback(I_TABLES, 10 * FT, wn)
        assert servo.margins(
            servo.loop_transfer(g, I_TABLES, m0)
        ).phase_margin_deg == pytest.approx(pm, abs=1.0)


def test_lead_ratio_moves_the_amplitude_not_the_pattern():
    """Larger lead ratio: smaller limit cycle at KT = 10, wn = 40 (1.5 -> 1.8)."""
    sim = servo.Simulation()
    amplitude = {}
    for ratio in (1.5, 1.8):
        model = servo.LoopModel(lead_ratio=ratio)
        g = servo.gains_with_rate_feedback(I_TABLES, 10 * FT, 40.0, lead_time_constant_s=1 / 61)
        run = simulate(
            [servo.reversal_case(g, I_TABLES, TC, WD, model, sim)],
            sim.time_step_s,
            sim.sample_s,
            sim.divergence_rad,
        )
        lc = servo.classify(run, 0, sim)
        assert lc.kind == "limit_cycle"
        amplitude[ratio] = lc.amplitude_rad
    assert amplitude[1.8] < 0.6 * amplitude[1.5]


def test_stuck_gimbal_moves_with_the_spacecraft():
    """Without a controller the gimbal locks to the spacecraft (friction holds it) and the
    inertial error ramps at the spacecraft rate; a torque above Ts breaks it free."""
    case = FrictionCase(
        I_TABLES,
        TC,
        0.0,
        0.0,
        0.0,
        base_rate_rad_per_s=WD,
        duration_s=1.0,
        relative_command_rad=None,
    )
    run = simulate([case], 1e-4, 1e-2)
    assert run.stuck[0][1:].all()
    assert run.error_rad[0][-1] == pytest.approx(WD * 1.0, rel=1e-3)


def test_time_step_convergence():
    """The limit-cycle amplitude changes by < 2 % from 2e-5 s to 1e-5 s."""
    g = servo.gains_with_rate_feedback(I_TABLES, 10 * FT, 40.0, lead_time_constant_s=1 / 61)
    out = []
    for dt in (2e-5, 1e-5):
        sim = servo.Simulation(time_step_s=dt, min_duration_s=5.0)
        run = simulate(
            [servo.reversal_case(g, I_TABLES, TC, WD, servo.LoopModel(), sim)],
            dt,
            sim.sample_s,
            sim.divergence_rad,
        )
        out.append(servo.classify(run, 0, sim).amplitude_rad)
    assert out[0] == pytest.approx(out[1], rel=0.02)


def test_first_peak_ignores_later_swings():
    e = np.array([0.0, 1.0, 3.0, 2.0, 1.0, -0.5, 4.0])
    assert servo.first_peak_rad(e) == 3.0
