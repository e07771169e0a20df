"""The public API (docs/api.md): a study from a path, a built-in name, a mapping or YAML text;
pads.run gives the command's JSON; tables, figures and the study database from Python, with
no click imported."""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

import pytest
import yaml

import pads_models as pads
from pads_models.errors import PadsError, StudyError

ROOT = Path(__file__).resolve().parents[1]
STUDIES = ROOT / "studies"

# (study file, overrides, run options, command line): small but whole cases of every kind
CASES = {
    "budget": (
        "budget/pads_baseline.yaml",
        {"update_interval": "10 min"},
        {"sweep_spec": "limit_cycle_rate=0.001 deg/s:0.01 deg/s:4"},
        [
            "budget",
            "--set",
            "update_interval=10 min",
            "--sweep",
            "limit_cycle_rate=0.001 deg/s:0.01 deg/s:4",
        ],
    ),
    "availability": (
        "availability/geo_table_3_5.yaml",
        {"span.duration": "2 hr"},
        {"select": True},
        ["availability", "--set", "span.duration=2 hr", "--select-catalog"],
    ),
    "servo": (
        "servo/pads_sta.yaml",
        {},
        {"analyses": ["bending", "anomalies"]},
        ["servo-design", "--analysis", "bending", "--analysis", "anomalies"],
    ),
    "simulation": (
        "simulate/geo_baseline.yaml",
        {"run.runs": 3, "run.duration": "30 min"},
        {},
        ["simulate", "--runs", "3", "--duration", "30 min"],
    ),
    "flight-software": (
        "flight_software/pads_table_5_1.yaml",
        {"sizing.n_states": 9},
        {"analysis": "sizing"},
        ["flight-software", "--set", "sizing.n_states=9", "--analysis", "sizing"],
    ),
}


def plain(doc):
    """JSON as the command prints it (non-finite numbers are null)."""
    return json.loads(json.dumps(doc))


@pytest.fixture
def cli(tmp_path):
    from tests.conftest import Pads

    return Pads(tmp_path / "db")


@pytest.mark.parametrize("kind", CASES)
def test_run_to_dict_is_the_commands_json(cli, kind):
    file, overrides, options, argv = CASES[kind]
    printed = cli.json(argv[0], str(STUDIES / file), *argv[1:], "--no-save")
    assert printed.pop("run_id") is None
    study = pads.load_study(STUDIES / file, overrides)
    result = pads.run(study, **options)
    assert study.kind == kind and type(result).kind == kind
    assert plain(result.to_dict()) == printed


@pytest.mark.parametrize("kind", CASES)
def test_every_kind_gives_tables_a_figure_and_text(kind):
    file, overrides, options, _ = CASES[kind]
    result = pads.run(pads.load_study(STUDIES / file, overrides), **options)
    tables = result.tables()
    assert tables and all(len(df) for df in tables.values())
    assert type(result.figure()).__name__ == "Figure"
    assert result.text().strip()


def test_a_study_from_a_path_a_mapping_and_yaml_text_is_the_same_study():
    path = STUDIES / "budget" / "pads_baseline.yaml"
    text = path.read_text()
    from_path = pads.load_study(path)
    from_text = pads.load_study(text)
    from_dict = pads.load_study(yaml.safe_load(text))
    assert from_path.sha256 == from_text.sha256 == from_dict.sha256
    results = [pads.run(s).to_dict() for s in (from_path, from_text, from_dict)]
    for r in results:
        r.pop("study")
    assert results[0] == results[1] == results[2]
    assert pads.run(text).total.sigma_arcsec == pytest.approx(2.2100, abs=1e-4)  # derived
    # from the hardware (docs/budget.md); Table 3-1's 2.3225 from its printed rows: table_3_1.yaml


def test_built_in_studies_are_reachable_by_name_from_any_folder(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    study = pads.load_study("builtin:simulate/geo_baseline", {"run.runs": 2})
    assert study.kind == "simulation" and study.model.run.runs == 2
    assert "budget/pads_baseline" in pads.builtin_names()
    with pytest.raises(PadsError, match="no such built-in study.*builtin:budget/pads_baseline"):
        pads.load_study("builtin:pads_baseline")


def test_paths_inside_a_study_resolve_against_its_folder(tmp_path, monkeypatch):
    """The TLE study names iss_2008.tle beside it; from another folder it still finds it."""
    monkeypatch.chdir(tmp_path)
    result = pads.run(
        pads.load_study(
            STUDIES / "availability" / "tle_iss.yaml",
            {"span.duration": "1 hr", "span.step": "5 min"},
        )
    )
    assert result.orbit.type == "tle" and result.n_epochs == 12  # [0, 1 hr)


def test_overrides_are_typed_values_or_texts_and_refused_like_the_command():
    a = pads.load_study("builtin:budget/pads_baseline", {"update_interval": "10 min"})
    b = pads.load_study("builtin:budget/pads_baseline", ["update_interval=10 min"])
    assert a.sha256 == b.sha256 and a.overrides == ("update_interval=10 min",)
    with pytest.raises(
        StudyError,
        match=r"expected a time.*deg.*\(from overrides\['update_"
        r"interval'\]\)$",
    ):
        pads.load_study("builtin:budget/pads_baseline", {"update_interval": "5 deg"})
    with pytest.raises(StudyError, match="takes pads-budget/1"):
        pads.load_study("builtin:simulate/geo_baseline", kind="budget")
    with pytest.raises(PadsError, match="unknown option 'colour'"):
        pads.run("builtin:budget/pads_baseline", colour="red")


def test_a_sweep_returns_its_cases_and_saves_each(tmp_path):
    sweep = pads.run("builtin:budget/update_interval_sweep", db=tmp_path / "db")
    assert type(sweep).__name__ == "SweepResult" and sweep.ran == len(sweep.cases) == 6
    again = pads.run("builtin:budget/update_interval_sweep", db=tmp_path / "db")
    assert again.skipped == 6 and [c.run_id for c in again.cases] == [c.run_id for c in sweep.cases]


def test_the_study_database_from_python(tmp_path):
    db = tmp_path / "db"
    saved = pads.run(
        pads.load_study("builtin:simulate/geo_baseline", {"run.runs": 2, "run.duration": "20 min"}),
        db=db,
    )
    assert saved.run_id and (db / "runs" / saved.run_id / "manifest.json").exists()
    database = pads.open_database(db)
    runs = database.runs()
    assert list(runs["run_id"]) == [saved.run_id] and runs["kind"][0] == "simulation"
    assert runs["steady_state_rss_arcsec"][0] == pytest.approx(
        saved.metrics.steady_state_rss_arcsec
    )
    stored = database.run(saved.run_id[:20])
    tables = stored.tables()
    assert set(tables) == {"updates", "runs"}
    assert tables["updates"].equals(saved.tables()["updates"])
    assert stored.result() == plain(saved.to_dict())
    again = stored.recompute()
    assert plain(again.to_dict()) == stored.result()  # the same bits
    query = database.query("SELECT count(*) AS n FROM simulation_updates")
    assert int(query["n"][0]) == 2 * 4


def test_the_api_imports_no_click():
    code = (
        "import sys, pads_models as pads\n"
        "r = pads.run(pads.load_study('builtin:budget/pads_baseline'))\n"
        "r.to_dict(); r.tables(); r.text()\n"
        "pads.run(pads.load_study('builtin:simulate/geo_baseline', {'run.runs': 1,"
        " 'run.duration': '10 min'}))\n"
        "assert 'click' not in sys.modules, 'click imported'\n"
        "assert not any(m.startswith('pads_cli') for m in sys.modules)\n"
    )
    proc = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=300)
    assert proc.returncode == 0, proc.stderr


def test_the_library_refuses_what_the_study_schema_refuses():
    """A configuration built directly is checked as a study file is: the update interval
    that is not a whole number of Level-1 cycles, with the same words."""
    from pads_models.analyses.simulation import SimulationConfig

    with pytest.raises(ValueError) as library:
        SimulationConfig(update_interval_s=300.1)
    with pytest.raises(StudyError) as study:
        pads.load_study("builtin:simulate/geo_baseline", {"run.update_interval": "300.1 s"})
    assert "must be a whole number of Level-1 cycles" in str(library.value)
    assert str(library.value) in str(study.value)


@pytest.mark.parametrize(
    "make, fragment",
    [
        ("analyses.simulation:GyroConfig(axes=((1, 0, 0), (0, 1, 0), (0, 0, 0)))", "span three"),
        ("analyses.simulation:TrackerConfig(encoder_bits=50)", "encoder_bits"),
        ("analyses.simulation:TrackerConfig(selection_margin_rad=1.0)", "selection_margin_rad"),
        ("analyses.simulation:FilterConfig(r_rad=0.0)", "r_rad: expected a positive"),
        ("analyses.simulation:SimulationConfig(signs='some')", "signs"),
        ("analyses.performance:MetricsConfig(cumulative_form='median')", "cumulative_form"),
        ("analyses.availability:Rules(outer_limit_rad=2.0)", "outer_limit_rad"),
        ("analyses.availability:StructureZone('x', (0, 0, 0), 0.1)", "non-zero direction"),
        ("analyses.servo.loop:LoopModel(lead_ratio=0.5)", "lead_ratio"),
        ("analyses.servo.loop:Simulation(time_step_s=float('nan'))", "time_step_s"),
        ("analyses.servo.synthesis:Limits(gain_min=0.0)", "gain_min"),
        ("analyses.servo.bending:FilterSection('notch', 100.0)", "kind"),
        ("hardware.star_sensor:Photometry(aperture_m2=-1.0)", "aperture_m2"),
        ("analyses.budget:BudgetNode('x', 'x', sigma_rad=-1.0)", "sigma"),
        (
            "analyses.budget:BudgetNode('x', 'x', model='bias_over_interval', "
            "params={'rate': 1e-8, 'interval': -5.0})",
            "interval: expected a non-negative time",
        ),
    ],
)
def test_every_configuration_checks_itself(make, fragment):
    import importlib

    module, _, call = make.partition(":")
    namespace = vars(importlib.import_module(f"pads_models.{module}"))
    with pytest.raises(ValueError, match=fragment):
        eval(call, dict(namespace))
