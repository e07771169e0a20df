"""Hostile and careless input to the simulation, the covariance analysis and the flight
software (issue 18): a custom map that loses or repeats chunks, a round-off update interval
longer than the run, filter values past their physical range, and long runs, whose memory
and time are estimated up front and whose history is streamed in time segments, the same
bits as unsplit.  Each error: exit status 2 (or a PadsError from the library), one line,
no traceback, nothing written."""

from __future__ import annotations

import numpy as np
import pytest

import pads_models as pads
from pads_models.errors import PadsError

from .conftest import ROOT, Pads, one_line_error, tree_digest

QUICK = ["run.runs=4", "run.duration=20 min", "run.chunk_runs=2", "run.timeseries_runs=0"]


# --------------------------------------------------------------------------- a custom map


def _dropping(fn, chunks):
    return [fn(c) for c in chunks[:-1]]


def _repeating(fn, chunks):
    out = [fn(c) for c in chunks]
    return [out[0], out[0], *out[2:]]


def _reordering(fn, chunks):
    return [fn(c) for c in reversed(chunks)]


def _extra(fn, chunks):
    return [fn(c) for c in chunks] + [fn(chunks[0])]


def _not_results(fn, chunks):
    return [None for _ in chunks]


@pytest.mark.parametrize(
    "bad_map, message",
    [
        (_dropping, "map: returned 1 results for 2 chunks"),
        (_repeating, "map: returned chunk 0's result again where chunk 1's was due, of 2"),
        (_reordering, "map: returned chunk 1's result where chunk 0's was due, of 2"),
        (_extra, "map: returned more results than the 2 chunks"),
        (_not_results, "map: returned something that is not fn(chunk) where chunk 0's was due"),
    ],
)
def test_a_map_that_loses_repeats_or_reorders_chunks_is_an_error(tmp_path, bad_map, message):
    study = pads.load_study("builtin:simulate/geo_baseline", overrides=QUICK)
    db, outside = tmp_path / "db", tmp_path / "outside"
    outside.mkdir()
    (outside / "precious.txt").write_text("do not touch\n")
    before = tree_digest(outside)
    with pytest.raises(PadsError) as caught:
        pads.run(study, db=db, map=bad_map)
    text = str(caught.value)
    assert text.startswith(message) and "once, in order" in text and "\n" not in text
    assert not (db / "runs").exists() or not any((db / "runs").iterdir())
    assert not (db / ".tmp").exists() or not any((db / ".tmp").iterdir())
    assert tree_digest(outside) == before


def test_a_map_that_returns_every_chunk_once_in_order_gives_the_same_bits():
    study = pads.load_study("builtin:simulate/geo_baseline", overrides=QUICK)
    here = pads.run(study)
    mapped = pads.run(study, map=map)
    assert mapped.to_dict() == here.to_dict()


# --------------------------------------------------------------------------- round-off


@pytest.mark.parametrize(
    "args, fragment",
    [
        (
            ["--set", "roundoff.duration=10 min", "--set", "roundoff.update_interval=20 min"],
            "roundoff: update_interval (1200 s) is longer than duration (600 s): no full update "
            "interval",
        ),
        (
            [
                "--set",
                "sizing.level1_period=10 s",
                "--set",
                "roundoff.update_interval=5 s",
                "--set",
                "roundoff.duration=1 min",
            ],
            "roundoff.update_interval: 5 s is shorter than one Level-1 period "
            "(sizing.level1_period",
        ),
    ],
)
def test_roundoff_without_a_full_update_interval_is_refused(tmp_path, args, fragment):
    pads_ = Pads(tmp_path / "db")
    one_line_error(pads_("flight-software", "--analysis", "roundoff", *args), 2, fragment)
    assert not pads_.runs()


def test_roundoff_with_one_interval_as_long_as_the_run_gives_its_value():
    """One interval: what it adds is about the final error (less the start's rounding)."""
    study = pads.load_study(
        "builtin:flight_software/roundoff",
        overrides=[
            "roundoff.duration=10 min",
            "roundoff.update_interval=10 min",
            "roundoff.word_bits=32",
            "roundoff.arithmetic=fixed",
            "roundoff.renormalize_every=1",
            "roundoff.rounding=round",
        ],
    )
    result = pads.run(study, analysis="roundoff")
    (case,) = result.cases
    assert case.error_per_update_arcsec == pytest.approx(case.error_final_arcsec, rel=0.01)


# --------------------------------------------------------------------------- physical ranges


@pytest.mark.parametrize("command", ["covariance", "simulate"])
@pytest.mark.parametrize(
    "setting, fragment",
    [
        ("filter.r=1e300 arcsec", "filter.r: expected at most 1 deg (a measurement noise"),
        ("filter.p0_attitude=1e300 arcsec", "filter.p0_attitude: expected at most 180 deg"),
        ("filter.p0_bias=1e300 deg/hr", "filter.p0_bias: expected at most 1 deg/s (a gyro bias)"),
        ("filter.q_attitude=2", "filter.q_attitude: expected less than or equal to 1"),
        ("tracker.sensor_noise=1e300 arcsec", "tracker.sensor_noise: expected at most 1 deg"),
        (
            "tracker.track_error=2 deg",
            "tracker.track_error: expected at most 1 deg (an error angle)",
        ),
        ("tracker.inductosyn.noise=1e300 arcsec", "tracker.inductosyn.noise: expected at most"),
        (
            "tracker.misalignment=[-2 deg, 0 deg, 0 deg]",
            "tracker.misalignment[0]: expected at most 1 deg either way, got -2 deg",
        ),
        ("gyro.bias=1e300 deg/hr", "gyro.bias: expected at most 1 deg/s (a gyro error rate)"),
        ("gyro.scale_factor=1e300", "gyro.scale_factor: expected at most 10 %"),
        ("gyro.pulse_weight=1e300 arcsec", "gyro.pulse_weight: expected at most 1 deg"),
    ],
)
def test_values_past_their_physical_range_are_refused_at_load(tmp_path, command, setting, fragment):
    """They overflowed (OverflowError from r**2) or turned every run into NaN (an
    IndexError from a NaN slew time)."""
    pads_ = Pads(tmp_path / "db")
    one_line_error(pads_(command, "--set", setting), 2, fragment)
    assert not pads_.runs()


def test_the_range_limits_themselves_run():
    limits = [
        *QUICK,
        "filter.r=1 deg",
        "filter.p0_attitude=180 deg",
        "tracker.sensor_noise=1 deg",
        "gyro.bias=1 deg/s",
        "gyro.scale_factor=10 %",
    ]
    assert pads.run(pads.load_study("builtin:simulate/geo_baseline", overrides=limits)).runs == 4
    covariance = pads.load_study(
        "builtin:simulate/geo_baseline", overrides=limits, kind="covariance"
    )
    assert len(pads.run(covariance).times_s) == 4


# --------------------------------------------------------------------------- time segments


def _saved(tmp_path, name, overrides):
    import pyarrow.parquet as pq
    from mcap.reader import make_reader

    result = pads.run(
        pads.load_study("builtin:simulate/geo_baseline", overrides=overrides), db=tmp_path / name
    )
    folder = tmp_path / name / "runs" / result.run_id
    tables = {t: pq.read_table(folder / f"{t}.parquet") for t in ("updates", "runs")}
    messages = {}
    with open(folder / "timeseries.mcap", "rb") as fh:
        for _, channel, message in make_reader(fh).iter_messages(log_time_order=False):
            messages.setdefault(channel.topic, []).append((message.log_time, message.data))
    return result, tables, messages


def _rows(table, sort=False):
    if sort:
        table = table.sort_by([("run", "ascending"), ("update", "ascending")])
    return {name: repr(table.column(name).to_pylist()) for name in table.column_names}


def test_a_run_split_into_segments_gives_the_same_bits(tmp_path):
    """Ten-minute segments of a 40-minute batch (two chunks, series runs in both): the
    result, the runs table, the updates rows (ordered by segment, then run: sorted by run
    and update they are the unsplit rows), every series message and Figure 3-2's curves are
    those of the batch computed at once."""
    base = ["run.runs=5", "run.duration=40 min", "run.chunk_runs=3", "run.timeseries_runs=4"]
    whole, whole_tables, whole_messages = _saved(tmp_path, "whole", base)
    split, split_tables, split_messages = _saved(tmp_path, "split", [*base, "run.segment=10 min"])
    a, b = whole.to_dict(), split.to_dict()
    assert b.pop("overrides") == [*a.pop("overrides"), "run.segment=10 min"]
    assert a == b
    assert _rows(whole_tables["runs"]) == _rows(split_tables["runs"])
    assert _rows(whole_tables["updates"]) != _rows(split_tables["updates"])  # the order
    assert _rows(whole_tables["updates"], sort=True) == _rows(split_tables["updates"], sort=True)
    assert whole_messages == split_messages
    for field in ("t_s", "rss_arcsec", "cumulative_arcsec", "update_t_s", "sqrt_trace_arcsec"):
        assert np.array_equal(
            getattr(whole.curve, field), getattr(split.curve, field), equal_nan=True
        ), field


def test_segments_joined_are_the_batch_at_once():
    """The library's segments (one update interval each) joined are simulate_batch's arrays,
    the calibration states' history included, on an environment computed segment by segment
    from the orbit."""
    from pads_models.analyses import simulation as sim

    study = pads.load_study(
        "builtin:simulate/geo_baseline",
        overrides=[
            "run.runs=3",
            "run.duration=20 min",
            "filter.estimate=[tracker_bias]",
            "filter.states={tracker_bias: {p0: 3 arcsec}}",
        ],
    )
    setup = pads.simulation_setup(study)
    env = setup.environment
    assert env.t_s is None and env.orbit is not None
    whole = pads.simulation(setup.config, env, runs=setup.runs, seed=setup.seed)
    seeds = np.random.SeedSequence(setup.seed).spawn(setup.runs)
    parts = list(sim.simulate_segments(setup.config, env, seeds, 300.0))
    assert len(parts) == 4
    joined = sim.joined(parts)
    for name in ("updates", "steps"):
        a, b = getattr(whole, name), getattr(joined, name)
        assert a.keys() == b.keys()
        for key in a:
            assert a[key].tobytes() == b[key].tobytes(), (name, key)
    for key in ("error", "sigma"):
        assert whole.calibration[key].tobytes() == joined.calibration[key].tobytes()
    assert whole.failure == joined.failure


@pytest.mark.parametrize(
    "orbit", ["{type: geo, longitude: 0 deg}", "{type: leo-sso, altitude: 800 km}"]
)
def test_the_attitude_of_any_steps_is_the_same_bits(orbit):
    """A segment's attitude, or one step's (numpy's matmul takes another path for one row),
    is the bits of the whole span computed at once."""
    from pads_models.analyses import simulation as sim
    from pads_models.study import environment

    study = pads.load_study(
        "builtin:simulate/geo_baseline", overrides=[f"environment.orbit={orbit}"]
    )
    m, e = study.model, study.model.environment
    orbit_ = environment.sky(
        study, e.orbit, e.start, 7200.0, e.catalog, m.tracker, e.exclusions
    ).orbit
    t = np.arange(36001) * 0.2
    _, whole = sim.lvlh_attitude(orbit_, t)
    for k0, k1 in ((0, 0), (7, 7), (0, 1), (1500, 3000), (35999, 36000), (3, 20000)):
        _, part = sim.lvlh_attitude(orbit_, t[k0 : k1 + 1])
        assert part.tobytes() == whole[k0 : k1 + 1].tobytes(), (k0, k1)


def test_the_streamed_metrics_are_the_bits_of_the_whole_arrays():
    """The cumulative measure and the steady-state mean, a piece of time at a time."""
    from pads_models.analyses import performance

    rng = np.random.default_rng(5)
    for _ in range(50):
        n = int(rng.integers(2, 300))
        t = np.cumsum(rng.uniform(1, 20, n))
        e = rng.uniform(0, 1e-4, (4, n))
        e[1, n // 2 :] = np.nan
        config = performance.MetricsConfig(
            steady_state_window_s=float(rng.uniform(10, 3000)),
            cumulative_power=float(rng.choice([0.0, 1.0, 2.0])),
            cumulative_form=str(rng.choice(["mean", "rms"])),
            cumulative_start_s=float(t[n // 4]),
        )
        whole = performance.StepMetrics(t[-1], config)
        whole.add(t, e)
        pieces = performance.StepMetrics(t[-1], config)
        cuts = sorted(rng.choice(np.arange(1, n), size=min(n - 1, 4), replace=False))
        for a, b in zip([0, *cuts], [*cuts, n], strict=True):
            pieces.add(t[a:b], e[:, a:b])
        for key, value in whole.metrics().items():
            assert value.tobytes() == pieces.metrics()[key].tobytes(), key
        window = t >= t[-1] - config.steady_state_window_s
        with np.errstate(invalid="ignore"):
            assert (
                whole.metrics()["steady_state_rss_rad"].tobytes()
                == e[:, window].mean(axis=1).tobytes()
            )
        j = performance.cumulative_measure(
            t, e, config.cumulative_power, config.cumulative_start_s, config.cumulative_form
        )
        assert whole.metrics()["cumulative_measure_rad"].tobytes() == j[:, -1].tobytes()


# --------------------------------------------------------------------------- the estimates


def _config_run(*overrides):
    m = pads.load_study("builtin:simulate/geo_baseline", overrides=list(overrides)).model
    return m.simulation_config(), m.run


def test_the_memory_estimate_arithmetic(monkeypatch):
    from pads_models import jit
    from pads_models.kinds import simulation as ks

    monkeypatch.setattr(jit, "_n_processors", 1)  # one chunk at a time in this process
    config, run = _config_run("run.runs=1000", "run.duration=2 h")
    parts = ks.memory_parts(config, run, 1)
    assert ks.memory_needed_bytes(config, run, 1) == int(
        ks.BASE_BYTES + ks.MEMORY_SAFETY * sum(parts.values())
    )
    assert parts["runs"] == 1000 * (ks.RUN_BYTES + 24 * ks.UPDATE_BYTES)
    assert parts["tables"] == 0
    assert parts["figure"] == 1000 * 720 * 8  # 24 updates x 30 decimated steps
    in_memory = ks.memory_parts(config, run, 1, tables_in_memory=True)
    assert in_memory["tables"] == 1000 * (ks.RUN_ROW_BYTES + 24 * ks.UPDATE_ROW_BYTES)
    # the chunk being simulated: 50 runs, one 2-hour segment, later chunks over earlier pages
    working = (
        ks.REPEAT
        * (
            50
            * (1500 * ks.STEP_BYTES + 24 * ks.SEGMENT_UPDATE_BYTES + 24 * 30 * ks.DECIMATED_BYTES)
            + 24 * 1500 * ks.ENVIRONMENT_STEP_BYTES
        )
        + 50 * 24 * ks.KEPT_UPDATE_BYTES
    )
    assert parts["chunks"] == int(working)
    pooled = ks.memory_parts(config, run, 2)["chunks"]
    result = 50 * 24 * ks.UPDATE_ROW_BYTES
    assert pooled == int(2 * (ks.WORKER_BYTES + working + result) + 4 * result)
    # on two processors, two chunks at a time, the second's finished segments waiting
    monkeypatch.setattr(jit, "_n_processors", 2)
    assert ks.memory_parts(config, run, 1)["chunks"] == int(2 * working + 2 * result)


def test_a_long_run_is_estimated_by_its_segment_not_its_history():
    """Thirty days of one run hold a day's segment: the estimate grows by the kept updates
    only, and a shorter segment lowers it."""
    from pads_models.kinds import simulation as ks

    day = ks.memory_parts(*_config_run("run.runs=1", "run.duration=1 d"), 1)["chunks"]
    month = ks.memory_parts(*_config_run("run.runs=1", "run.duration=30 d"), 1)["chunks"]
    assert month < 2 * day
    hours = ks.memory_parts(*_config_run("run.runs=1", "run.duration=30 d", "run.segment=2 h"), 1)[
        "chunks"
    ]
    assert hours < month / 5


def test_the_time_estimate_is_run_hours_at_the_measured_cost(monkeypatch):
    from pads_models import jit
    from pads_models.kinds import simulation as ks

    monkeypatch.setattr(ks.os, "getloadavg", lambda: (0.0, 0.0, 0.0))
    monkeypatch.setattr(jit, "_n_processors", 1)
    config, run = _config_run("run.runs=1000", "run.duration=10 h")
    work = 1000 * 10 * ks.SECONDS_PER_RUN_HOUR + 20 * 10 * ks.SECONDS_PER_CHUNK_HOUR
    assert ks.seconds_needed(config, run, 1) == pytest.approx(ks.SECONDS_START + work)
    monkeypatch.setattr(jit, "_n_processors", 2)  # two chunks at a time in this process
    assert ks.seconds_needed(config, run, 1) == pytest.approx(ks.SECONDS_START + work / 2)
    assert ks.seconds_needed(config, run, 4) == pytest.approx(ks.SECONDS_START + work / 4)
    assert ks.seconds_needed(config, run, 40) == pytest.approx(ks.SECONDS_START + work / 20)
    monkeypatch.setattr(ks.os, "getloadavg", lambda: (3.0 * ks.os.cpu_count(), 0.0, 0.0))
    assert ks.seconds_needed(config, run, 4) == pytest.approx(ks.SECONDS_START + 3 * work / 4)
    assert [ks.span(s) for s in (40, 250, 18720, 2592000)] == ["40 s", "4.2 min", "5.2 h", "30 d"]


def test_a_long_batch_says_how_long_before_it_starts(monkeypatch):
    from pads_models import notices
    from pads_models.kinds import simulation as ks

    heard = []
    monkeypatch.setattr(notices, "handler", lambda text: heard.append(("notice", text)))
    monkeypatch.setattr(ks, "SECONDS_ANNOUNCED", 0.0)
    study = pads.load_study("builtin:simulate/geo_baseline", overrides=QUICK)
    pads.run(study, progress=lambda done, total: heard.append(("progress", done)))
    assert heard[0][0] == "notice" and [h[0] for h in heard[1:]] == ["progress"] * 2
    assert heard[0][1].startswith("simulating 4 runs of 20 min on 1 worker: about ")
    assert heard[0][1].endswith(" (estimate)")
    heard.clear()
    monkeypatch.setattr(ks, "SECONDS_ANNOUNCED", 1e9)
    pads.run(study)
    assert heard == []


def test_a_batch_over_the_memory_limit_is_refused_with_its_estimate(tmp_path, monkeypatch):
    from pads_models.kinds import simulation as ks

    monkeypatch.setattr(ks, "available_memory_bytes", lambda: 2**30)
    pads_ = Pads(tmp_path / "db")
    before = tree_digest(tmp_path)
    err = one_line_error(
        pads_("simulate", "--runs", "100000", "--duration", "1 d"),
        2,
        "run.runs = 100000, run.duration = 24 h: the batch needs about ",
        "GiB (estimate), more than 80% of the 1.0 GiB available now",
    )
    assert "run.segment" in err
    assert not pads_.runs()
    err = one_line_error(pads_("simulate", "--runs", "100000", "--no-save"), 2)
    assert "or a --db to keep the tables on disk" in err
    assert tree_digest(tmp_path) == before


def test_covariance_is_judged_by_its_own_estimate(tmp_path, monkeypatch):
    """Not by the Monte Carlo's it never runs: ten million runs in the study are nothing to
    it, a long span and --check-mc are."""
    from pads_models.kinds import covariance
    from pads_models.kinds import simulation as ks

    config, run = _config_run("run.duration=1 d")
    assert covariance.memory_needed_bytes(config, run) == int(
        ks.BASE_BYTES
        + ks.MEMORY_SAFETY
        * (432000 * covariance.COVARIANCE_STEP_BYTES + 288 * covariance.COVARIANCE_UPDATE_BYTES)
    )
    with_mc = covariance.memory_needed_bytes(config, run, 1000)
    assert with_mc > covariance.memory_needed_bytes(config, run) + 1000 * 288 * 56
    pads_ = Pads(tmp_path / "db")
    result = pads_("covariance", "--duration", "20 min", "--set", "run.runs=10000000", "--no-save")
    assert result.exit_code == 0, result.stderr
    monkeypatch.setattr(ks, "available_memory_bytes", lambda: 2**30)
    one_line_error(
        pads_("covariance", "--duration", "3 d"),
        2,
        "run.duration: the analysis of 3.0 d needs about ",
        "more than 80% of the 1.0 GiB available now (a shorter run.duration)",
    )
    one_line_error(
        pads_("covariance", "--duration", "1 d", "--check-mc", "100000"),
        2,
        "the analysis of 24 h with --check-mc 100000 needs about ",
        "(a shorter run.duration or fewer --check-mc runs)",
    )
    assert not pads_.runs()


def test_an_environment_with_a_tle_orbit_goes_to_workers():
    """The environment carries its orbit to the workers now: a TLE orbit (sgp4's Satrec
    cannot be pickled) is made again from its element set, the same bits."""
    import pickle

    from pads_models.study import environment

    study = pads.load_study(
        "builtin:simulate/geo_baseline",
        overrides=[
            f"environment.orbit={{type: tle, file: {ROOT}/studies/availability/iss_2008.tle, "
            "max_age: 30 d}",
            "environment.start=2008-09-20T12:00:00Z",
        ],
    )
    m, e = study.model, study.model.environment
    orbit = environment.sky(
        study, e.orbit, e.start, 3600.0, e.catalog, m.tracker, e.exclusions
    ).orbit
    again = pickle.loads(pickle.dumps(orbit))
    t = np.arange(100) * 36.0
    assert all(
        a.tobytes() == b.tobytes()
        for a, b in zip(orbit.state_eci(t), again.state_eci(t), strict=True)
    )


def test_an_ill_conditioned_covariance_prints_no_warning(tmp_path):
    """A huge initial bias uncertainty (within its range) makes some source's share round
    below zero: the tables carry 0, and numpy's RuntimeWarning never reaches the user."""
    from .conftest import run_process

    proc = run_process(
        "covariance", "--no-save", "--set", "filter.p0_bias=0.5 deg/s", "--db", str(tmp_path / "db")
    )
    assert proc.returncode == 0 and "Warning" not in proc.stderr, proc.stderr
