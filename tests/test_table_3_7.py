"""The Section 3.2 claims on the Table 3-7 variation cases: directions and orderings.

The report's percentages come from single runs and an undefined "cumulative error measure"
(report-reading.md Sec. 6.7), so they are not reproducible; the tests check what the text asserts,
on a Monte Carlo batch with common random numbers (the same seed in every case), using the
steady-state RSS error (mean over the last hour), the measure of report-reading.md 6.7 for these
comparisons.  Each case: 30 runs of 2 hours.
"""

import json
from pathlib import Path

import pytest

from .conftest import ROOT

CASES = ROOT / "studies" / "simulate" / "table_3_7"
RUNS = "30"


@pytest.fixture(scope="module")
def steady(tmp_path_factory):
    from click.testing import CliRunner

    from pads_cli.main import cli

    runner = CliRunner()
    cache = {}

    def get(name: str) -> dict:
        if name not in cache:
            path = (
                ROOT / "studies" / "simulate" / "geo_baseline.yaml"
                if name == "baseline"
                else CASES / f"{name}.yaml"
            )
            out = runner.invoke(
                cli,
                ["simulate", str(path), "--runs", RUNS, "--no-save", "--format", "json"],
                catch_exceptions=False,
            )
            assert out.exit_code == 0, out.stderr
            cache[name] = json.loads(out.stdout)["metrics"]
        return cache[name]

    return get


def ratio(steady, name):
    return steady(name)["steady_state_rss_arcsec"] / steady("baseline")["steady_state_rss_arcsec"]


def test_every_table_3_7_case_has_a_study():
    names = {p.stem for p in CASES.glob("*.yaml")}
    assert names == {
        "sensor_noise_5_r_matched",
        "sensor_noise_5_r_nominal",
        "sensor_bias_3",
        "orthogonality_2",
        "orthogonality_5",
        "gyro_noise_0_05",
        "gyro_noise_0_1",
        "gyro_noise_0_2",
        "gyro_misalignment_10",
        "gyro_misalignment_100",
        "scale_factor_100",
        "scale_factor_1000",
        "update_2min",
        "update_10min",
    }


def test_matched_measurement_covariance_beats_the_optimistic_one(steady):
    """C5/C6: 5 arcsec sensor noise costs less with R matched (+25 %) than with R kept at
    1 arcsec (+62 %), and the optimistic filter is overconfident."""
    matched, nominal = (
        ratio(steady, "sensor_noise_5_r_matched"),
        ratio(steady, "sensor_noise_5_r_nominal"),
    )
    assert 1.0 < matched < nominal
    assert (
        steady("sensor_noise_5_r_nominal")["nees_mean"]
        > 3 * steady("sensor_noise_5_r_matched")["nees_mean"]
    )


def test_a_doubled_sensor_bias_passes_straight_through(steady):
    """C7: the error grows by about the bias increase (1.4 -> 3 arcsec per axis)."""
    increase = (
        steady("sensor_bias_3")["steady_state_rss_arcsec"]
        - steady("baseline")["steady_state_rss_arcsec"]
    )
    assert 1.0 < increase < (3.0 - 1.4) * 2**0.5 * 1.2


@pytest.mark.parametrize("case", ["orthogonality_2", "orthogonality_5"])
def test_gimbal_orthogonality_up_to_5_arcsec_has_no_visible_effect(steady, case):
    """C8."""
    assert ratio(steady, case) == pytest.approx(1.0, abs=0.05)


def test_gyro_random_drift_degrades_monotonically(steady):
    """C9: an order of magnitude of random drift (0.02 -> 0.2 deg/hr, Q unchanged) adds a
    large fraction to the system error (+50 % in the report)."""
    r = [ratio(steady, c) for c in ("gyro_noise_0_05", "gyro_noise_0_1", "gyro_noise_0_2")]
    assert 1.0 < r[0] < r[1] < r[2]
    assert r[2] > 1.4


def test_update_period_changes_are_not_severe(steady):
    """C11/C12: a 10-minute period costs about +25 % ("not severe"), a 2-minute period gains
    only about 10 %.  This model gives about +17 % and -17 % (200 runs, two seeds: +17/-17 %,
    +15/-17 %): the cost and the gain are both moderate, but the report's asymmetry (the cost
    larger than the gain) is not reproduced, so only the moderate sizes are tested
    (docs/simulation.md)."""
    cost = ratio(steady, "update_10min") - 1.0
    gain = 1.0 - ratio(steady, "update_2min")
    assert 0.05 < cost < 0.4
    assert 0.05 < gain < 0.3


@pytest.mark.parametrize("case", ["gyro_misalignment_10", "scale_factor_100"])
def test_expected_gyro_misalignment_and_scale_factor_are_benign(steady, case):
    assert ratio(steady, case) == pytest.approx(1.0, abs=0.05)


@pytest.mark.parametrize("case", ["gyro_misalignment_100", "scale_factor_1000"])
def test_large_constant_gyro_errors_are_absorbed_by_the_bias_estimate(steady, case):
    """10x the expected errors (the report makes no claim; report-reading.md 6.6 allows 5 %): at
    the orbit rate they are a constant rate error, which the filter estimates with its bias,
    so the attitude is unaffected and the error against the effective bias stays near the
    baseline's (against the drift alone it would be 0.015 deg/hr at 1000 ppm)."""
    assert ratio(steady, case) == pytest.approx(1.0, abs=0.05)
    base = steady("baseline")["final_bias_error_deg_per_hr"]
    assert steady(case)["final_bias_error_deg_per_hr"] < 1.3 * base


def test_case_files_only_state_their_change():
    for path in CASES.glob("*.yaml"):
        assert "base: ../geo_baseline.yaml" in Path(path).read_text()
