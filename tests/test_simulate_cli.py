"""``pads simulate`` as users run it: the JSON contract, the stored tables and time series,
reproducibility across workers, and bad input."""

import hashlib
import json

import numpy as np
import pyarrow.parquet as pq
import pytest

from pads_models.units import ARCSEC_PER_RAD

from .conftest import ROOT
from .test_study_errors import assert_user_error

BASELINE = ROOT / "studies" / "simulate" / "geo_baseline.yaml"


def test_json_contract_and_stored_results(pads):
    doc = pads.json("simulate", "--runs", "6", "--duration", "1h")
    assert doc["runs"] == 6
    m = doc["metrics"]
    for key in (
        "rss_after_update_arcsec",
        "steady_state_rss_arcsec",
        "time_to_threshold_s",
        "final_bias_error_deg_per_hr",
        "nees_mean",
        "cumulative_measure_arcsec",
    ):
        assert key in m
    assert len(m["rss_after_update_arcsec"]) == 12
    assert m["rss_after_update_arcsec"][-1] < 10
    [run] = pads.runs()
    assert run.name == doc["run_id"]
    manifest = json.loads((run / "manifest.json").read_text())
    assert manifest["kind"] == "simulation" and manifest["seed"] == 1
    assert manifest["overrides"] == ["run.runs=6", "run.duration=1h"]
    files = {f["name"] for f in manifest["files"]}
    assert files == {
        "updates.parquet",
        "runs.parquet",
        "timeseries.mcap",
        "result.json",
        "study.json",
    }
    updates = pq.read_table(run / "updates.parquet").to_pandas()
    assert len(updates) == 6 * 12
    assert {
        "error_rss_arcsec",
        "sqrt_trace_arcsec",
        "bias_error_x_deg_per_hr",
        "residual_1_arcsec",
        "star_id",
        "nis",
    } <= set(updates.columns)
    runs = pq.read_table(run / "runs.parquet").to_pandas()
    assert runs["spawn_key"].tolist() == list(range(6))
    assert (runs["status"] == "ok").all()
    assert {
        "gyro1_bias_deg_per_hr",
        "sensor_bias_x1_arcsec",
        "initial_attitude_error_x_arcsec",
    } <= set(runs.columns)
    assert np.allclose(np.abs(runs["gyro1_bias_deg_per_hr"]), 0.05)
    assert not (run / "figure_3_2.png").exists()  # drawn on request: pads plot, pads report


def test_mcap_is_readable_with_protobuf_schemas(pads):
    from mcap.reader import make_reader

    from pads_models.kinds.timeseries import decode

    doc = pads.json(
        "simulate", "--runs", "3", "--duration", "30 min", "--set", "run.timeseries_runs=2"
    )
    with open(pads.db / "runs" / doc["run_id"] / "timeseries.mcap", "rb") as fh:
        reader = make_reader(fh)
        summary = reader.get_summary()
        topics = {c.topic for c in summary.channels.values()}
        assert topics == {
            f"/run_000{i}/{k}"
            for i in range(2)
            for k in ("tf", "line_of_sight", "attitude", "rates", "gimbals", "updates")
        }
        assert all(s.encoding == "protobuf" for s in summary.schemas.values())
        assert {s.name for s in summary.schemas.values()} >= {
            "foxglove.FrameTransforms",
            "foxglove.PoseInFrame",
        }
        messages = [
            decode(s, c, m.data) for s, c, m in reader.iter_messages(topics=["/run_0000/updates"])
        ]
    assert [m["t_s"] for m in messages] == [300.0 * k for k in range(1, 7)]
    assert all({"sigma_x_arcsec", "sigma_y_arcsec", "sigma_z_arcsec"} <= set(m) for m in messages)


def _table_digest(pads, run_id, name):
    table = pq.read_table(pads.db / "runs" / run_id / f"{name}.parquet")
    return hashlib.sha256(table.to_pandas().to_csv().encode()).hexdigest()


def test_same_seed_same_bits_with_any_number_of_workers(pads):
    args = ["--runs", "8", "--duration", "30 min", "--set", "run.chunk_runs=3"]
    one = pads.json("simulate", *args, "--workers", "1")
    two = pads.json("simulate", *args, "--workers", "2")
    for table in ("updates", "runs"):
        assert _table_digest(pads, one["run_id"], table) == _table_digest(
            pads, two["run_id"], table
        )
    mcap = [(pads.db / "runs" / r["run_id"] / "timeseries.mcap").read_bytes() for r in (one, two)]
    assert mcap[0] == mcap[1]
    other = pads.json("simulate", *args, "--seed", "2")
    assert _table_digest(pads, one["run_id"], "updates") != _table_digest(
        pads, other["run_id"], "updates"
    )


def test_table_output(pads):
    result = pads("simulate", "--runs", "2", "--duration", "30 min", "--no-save")
    assert result.exit_code == 0, result.stderr
    assert "Steady-state RSS error" in result.stdout and "NEES" in result.stdout
    assert "requirement 0.001 deg per axis = 6.24 arcsec RSS" in result.stdout


def test_a_threshold_no_run_reaches_is_said_so(pads):
    """Was 'Time to reach 10 arcsec: n/a s (mean over the 0 of 2 runs that reach it)'."""
    result = pads("simulate", "--runs", "2", "--duration", "5 min", "--no-save")
    assert result.exit_code == 0, result.stderr
    line = next(ln for ln in result.stdout.splitlines() if ln.startswith("Time to reach"))
    assert line.split(":", 1)[1].strip() == "not reached by any of the 2 runs"


def test_requirements_are_study_keys(pads):
    """A mission's own requirements judge the results (Sec. 2.2's by default)."""
    base = pads.json("simulate", "--runs", "4", "--no-save")
    assert base["requirements"]["attitude_rss_arcsec"] == pytest.approx(3.6 * 3**0.5, rel=1e-3)
    assert base["requirements"]["attitude_met"] and base["requirements"]["bias_met"]
    tight = pads.json(
        "simulate",
        "--runs",
        "4",
        "--no-save",
        "--set",
        "metrics.attitude_requirement=0.5 arcsec",
        "--set",
        "metrics.bias_requirement=0.0001 deg/hr",
        "--set",
        "metrics.threshold=5 arcsec",
    )
    assert tight["requirements"]["attitude_met"] is False
    assert tight["requirements"]["bias_met"] is False
    assert tight["metrics"]["threshold_arcsec"] == pytest.approx(5)
    assert tight["metrics"]["steady_state_rss_arcsec"] == base["metrics"]["steady_state_rss_arcsec"]


def test_inductosyn_harmonics_read_as_sigma_are_sqrt2_larger():
    from pads_models.study.schemas.hardware import InductosynSpec

    amp = InductosynSpec().amplitudes_rad()
    sig = InductosynSpec(harmonics_are="sigma").amplitudes_rad()
    assert sig == pytest.approx(tuple(a * 2**0.5 for a in amp))
    assert amp[0] * ARCSEC_PER_RAD == pytest.approx(0.7)


@pytest.mark.parametrize(
    "args, fragments",
    [
        (["--duration", "0 s"], ["--duration 0 s", "expected a positive time"]),
        (["--duration", "-2h"], ["--duration -2h", "positive"]),
        (["--runs", "0"], ["--runs 0", "greater than or equal to 1"]),
        (["--set", "run.update_interval=0.1 s"], ["shorter than the Level-1 cycle"]),
        (["--set", "run.update_interval=0.3 s"], ["whole number of Level-1 cycles"]),
        (["--set", "run.duration=1 min"], ["shorter than one update interval"]),
        (["--set", "tracker.inner_limit=120 deg"], ["tracker.inner_limit", "gimbal limit"]),
        (["--set", "tracker.sensor_noise=5 deg/s"], ["tracker.sensor_noise", "expected an angle"]),
        (["--set", "filter.q_attitude=-1"], ["filter.q_attitude"]),
        (["--set", "gyro.axes=[[1,0,0],[0,1,0],[1,1,0]]"], ["span three dimensions"]),
        (
            [
                "--set",
                "tracker.outer_limit=0.5 deg",
                "--set",
                "tracker.inner_limit=0.5 deg",
                "--set",
                "tracker.selection_margin=0.1 deg",
            ],
            [
                "no star is available to select at t = 4.5 min",
                "update at 5 min",
                "0 are inside the gimbal field",
            ],
        ),
        (["--runs", "10000000", "--duration", "24 h"], ["the batch needs about", "GiB"]),
        (["--runs", "100000000"], ["--runs 100000000: expected less than or equal to 10000000"]),
        (["--set", "environment.orbit.type=mars"], ["unknown orbit type 'mars'"]),
        (["--set", "filter.estimate=[star_bias]"], ["filter", "unknown state 'star_bias'"]),
        (["--set", "filter.estimate=[tracker_bias]"], ["states.tracker_bias.p0", "needs its p0"]),
        (["--set", "filter.consider=[gyro_noise]"], ["'gyro_noise' is not a constant source"]),
        (
            [
                "--set",
                "filter.consider=[sensor_bias]",
                "--set",
                "filter.estimate=[tracker_bias]",
                "--set",
                "filter.states={tracker_bias: {p0: 2 arcsec}}",
            ],
            ["sensor_bias is both considered and estimated"],
        ),
        (
            ["--set", "filter.consider=[runout]", "--set", "tracker.runout=0 arcsec"],
            ["runout is off in the truth", "filter.states.runout.p0"],
        ),
        (
            [
                "--set",
                "filter.consider=[runout]",
                "--set",
                "filter.states={runout: {q: 1 arcsec/sqrt(hr)}}",
            ],
            ["only estimated states take a q"],
        ),
        (
            ["--set", "filter.states={tracker_bias: {p0: 2 arcsec}}"],
            ["not in estimate or consider"],
        ),
        (
            [
                "--set",
                "filter.estimate=[tracker_bias]",
                "--set",
                "filter.states={tracker_bias: {p0: 2 s}}",
            ],
            ["states.tracker_bias.p0", "expected an angle"],
        ),
        (
            ["--set", "tracker.acquisition_time=5 s"],
            ["tracker: acquisition_time is no longer a key", "tracker.search"],
        ),
        (["--set", "tracker.search.scan=fast"], ["tracker.search.scan", "unknown key 'scan'"]),
        (["--set", "tracker.search.dwell=-1 ms"], ["tracker.search.dwell", "positive time"]),
        (["--set", "tracker.search.dwell=1 deg"], ["tracker.search.dwell", "expected a time"]),
        (
            ["--set", "tracker.search.threshold_magnitude=30"],
            ["tracker.search.threshold_magnitude", "between -2 and 12, got 30"],
        ),
        (["--set", "tracker.search.raster_steps=0"], ["raster_steps", "from 1 to 1024"]),
        (["--set", "tracker.search.retries=11"], ["tracker.search.retries", "from 0 to 10"]),
        (
            ["--set", "tracker.search.gimbal_search=sometimes"],
            ["tracker.search.gimbal_search", "'auto', 'always' or 'never'"],
        ),
        (["--set", "tracker.search.pattern_overlap=0.9"], ["pattern_overlap", "between 0 and 0.5"]),
        (["--set", "tracker.search.field_half_width=10 deg"], ["at most 5 deg"]),
        (["--set", "filter.residual_gate=2"], ["filter.residual_gate", "between 0 and 1"]),
        (["--set", "filter.residual_gate=maybe"], ["filter.residual_gate", "or none"]),
        (["--set", "filter.reset_after=-1"], ["filter.reset_after", "from 0 to 1000"]),
        (["--set", "filter.iterate_above=0 deg"], ["filter.iterate_above", "positive angle"]),
        (
            ["--set", "environment.sky.source=nosuch.csv"],
            ["no such catalog file", "environment.sky.source = 'nosuch.csv'"],
        ),
        (
            ["--set", "environment.sky.mag_limit=bright"],
            ["environment.sky.mag_limit", "expected a stellar magnitude"],
        ),
        (["--set", "environment.sky=everything"], ["environment.sky", "or none, got 'everything'"]),
    ],
)
def test_bad_input(pads, args, fragments):
    assert_user_error(pads, pads("simulate", *args), *fragments)


def test_wrong_kind_of_study(pads):
    assert_user_error(
        pads,
        pads("simulate", str(ROOT / "studies" / "budget" / "pads_baseline.yaml")),
        "pads-budget/1 study",
        "pads budget",
    )


def test_a_diverging_run_is_recorded_and_the_batch_goes_on(pads):
    """An absurd NIS limit marks every run failed at its first update, as data."""
    doc = pads.json(
        "simulate", "--runs", "3", "--duration", "15 min", "--set", "filter.nis_limit=1e-9"
    )
    assert doc["failed"] == 3
    assert all("innovation far outside its covariance" in f["reason"] for f in doc["failures"])
    assert all(f["t_s"] == 300 for f in doc["failures"])
    runs = pq.read_table(pads.db / "runs" / doc["run_id"] / "runs.parquet").to_pandas()
    assert (runs["status"] == "failed").all()


def test_photon_noise_model_uses_the_star_magnitude(pads):
    """Table 3-5 stars are brighter than +3.5, so their photon NEA (0.34 to 1.2 arcsec,
    Sec. 4.1.1) is below the fixed 1.3 arcsec: smaller innovations for the same R."""
    fixed = pads.json("simulate", "--runs", "10", "--no-save")
    photon = pads.json(
        "simulate", "--runs", "10", "--no-save", "--set", "tracker.noise_model=photon"
    )
    assert photon["metrics"]["nis_mean"] < 0.85 * fixed["metrics"]["nis_mean"]
    steady = "steady_state_rss_arcsec"
    assert photon["metrics"][steady] < fixed["metrics"][steady]


def test_a_sun_synchronous_orbit_with_the_bright_catalog(pads):
    doc = pads.json(
        "simulate",
        "--runs",
        "3",
        "--duration",
        "1h",
        "--no-save",
        "--set",
        "environment.orbit={type: leo-sso, altitude: 800 km}",
        "--set",
        "environment.catalog.source=bright",
    )
    assert doc["orbit"] == "leo-sso" and doc["failed"] == 0
    assert doc["metrics"]["rss_after_update_arcsec"][-1] < 15


def test_gyro_noise_given_twice_is_refused(pads):
    assert_user_error(
        pads, pads("simulate", "--set", "gyro.arw=0.001 deg/sqrt(hr)"), "gyro", "not both"
    )


def test_workers_do_not_change_the_study_or_its_sha(pads):
    one = pads.json("simulate", "--runs", "2", "--duration", "15 min", "--workers", "1")
    two = pads.json("simulate", "--runs", "2", "--duration", "15 min", "--workers", "2")
    m1, m2 = (
        json.loads((pads.db / "runs" / d["run_id"] / "manifest.json").read_text())
        for d in (one, two)
    )
    assert m1["study_sha256"] == m2["study_sha256"]
    assert (m1["execution"]["workers"], m2["execution"]["workers"]) == (1, 2)


def test_estimated_calibration_states_are_summarised(pads):
    """A study with estimated states reports each column's RMS error and mean sigma after
    the last update; the 6-state filter's result has no such key."""
    doc = pads.json(
        "simulate",
        "--runs",
        "4",
        "--duration",
        "30 min",
        "--no-save",
        "--set",
        "filter.estimate=[tracker_bias, gyro_scale_factor]",
        "--set",
        "filter.states={tracker_bias: {p0: 1.4 arcsec}, gyro_scale_factor: {p0: 100 ppm}}",
    )
    cal = {(c["source"], c["component"]): c for c in doc["calibration"]}
    assert set(cal) == {
        ("sensor_bias", "sb[0]"),
        ("sensor_bias", "sb[1]"),
        ("gyro_scale_factor", "gyro 1"),
        ("gyro_scale_factor", "gyro 2"),
        ("gyro_scale_factor", "gyro 3"),
    }
    assert cal["gyro_scale_factor", "gyro 1"]["unit"] == "ppm"
    assert 0 < cal["sensor_bias", "sb[0]"]["mean_sigma_in_unit"] <= 1.4 + 1e-9
    assert 90 < cal["gyro_scale_factor", "gyro 2"]["mean_sigma_in_unit"] <= 100 + 1e-9
    assert "calibration" not in pads.json(
        "simulate", "--runs", "2", "--duration", "10 min", "--no-save"
    )
