"""System files (``pads-system/1``, docs/systems.md): the hardware declared once, read by
every kind's study (``system:``, ``--system``), recorded with the run, compared; the
built-in systems reproduce the studies as they were; bad input is one line, exit 2."""

from __future__ import annotations

import copy
import json
import math
from dataclasses import replace
from functools import reduce

import pytest

import pads_models as pads
import pads_models as pads_api
from pads_models import sources
from pads_models.hardware import leaves
from pads_models.study.builtin import builtin_names, builtin_system_names, describe
from pads_models.study.schemas.hardware import GyroSpec, TrackerSpec, VehicleSpec

from .conftest import one_line_error, tree_digest

ARCSEC = math.pi / 180 / 3600
MY_GYRO = (
    "schema: pads-system/1\nbase: builtin:systems/pads_1977\n"
    "title: PADS with a 300 ppm gyro scale-factor error\ngyro:\n  scale_factor: 300 ppm\n"
)


@pytest.fixture
def my_gyro(tmp_path):
    path = tmp_path / "my_gyro.yaml"
    path.write_text(MY_GYRO)
    return path


def test_the_built_in_systems():
    assert builtin_system_names() == [
        "systems/modern_smallsat",
        "systems/pads_1977",
        "systems/pads_1977_specification",
    ]
    assert not any(n.startswith("systems/") for n in builtin_names())  # not studies


def test_pads_1977_is_the_simulation_of_table_3_6():
    """The simulation's hardware sections, read from pads_1977, are the schema's Table 3-6
    defaults."""
    model = pads.load_study("builtin:simulate/geo_baseline").model
    for section, spec in (("vehicle", VehicleSpec), ("gyro", GyroSpec), ("tracker", TrackerSpec)):
        assert getattr(model, section).model_dump() == spec().model_dump(), section


def test_the_specification_system_is_table_3_1_where_it_differs():
    system = pads.load_study("builtin:budget/pads_baseline").system
    assert system.source == "builtin:systems/pads_1977_specification"
    assert system.model.gyro.scale_factor == pytest.approx(100e-6)
    assert system.model.gyro.misalignment == pytest.approx(10 * ARCSEC)
    # the star tracker's error sources are derived by the models of the budget's leaves
    budget = pads.run(pads.load_study("builtin:budget/pads_baseline"))
    leaf = {n.id: n.sigma_rad for n in budget.rollup.nodes}
    assert system.model.tracker.sensor_bias == pytest.approx(
        math.hypot(leaf["ssu_electronic_bias"], leaf["ssu_thermomech"]), rel=1e-12
    )
    assert system.model.tracker.sensor_noise == pytest.approx(leaf["ssu_nea"], rel=1e-12)
    assert system.model.tracker.runout == pytest.approx(math.sqrt(2) * leaf["sgu_runout"])
    assert set(system.derived) == {
        "tracker.sensor_bias",
        "tracker.sensor_noise",
        "tracker.runout",
        "tracker.perpendicularity",
        "tracker.inductosyn.one_speed",
        "tracker.inductosyn.speed_256",
        "tracker.inductosyn.speed_512",
    }


@pytest.mark.parametrize("name", builtin_names())
def test_every_built_in_study_reads_a_built_in_system(name):
    study = pads.load_study(f"builtin:{name}")
    assert study.system is not None, name
    assert study.system.source.startswith("builtin:systems/"), name
    assert describe(name).kind != "system"


def test_a_copied_built_in_system_runs_from_any_folder(pads, tmp_path):
    copy = tmp_path / "spec.yaml"
    result = pads("studies", "copy", "systems/pads_1977_specification", str(copy), db=False)
    assert result.exit_code == 0, result.stderr
    assert "base: builtin:systems/pads_1977\n" in copy.read_text()
    study = pads_api.load_study("builtin:budget/pads_baseline", system=copy)
    assert study.system.model == pads_api.load_study("builtin:budget/pads_baseline").system.model


def test_a_gyro_value_moves_budget_covariance_and_simulation(my_gyro):
    """300 ppm of scale factor: the budget's row is ratio x limit-cycle rate x interval
    (1.62 arcsec); the covariance analysis and the simulation feel it through the limit
    cycle's amplitude (the filter takes the orbit rate's part as a bias): about
    300 ppm x 0.1 deg = 0.11 arcsec."""
    base = "builtin:systems/pads_1977"
    budget = {
        s: pads.run(pads.load_study("builtin:budget/pads_baseline", system=s)).to_dict()
        for s in (base, my_gyro)
    }
    row = {s: _node(budget[s], "gra_scale_factor")["sigma_arcsec"] for s in budget}
    assert row[base] == 0
    assert row[my_gyro] == pytest.approx(300e-6 * 0.005 * 300 * 3600, rel=1e-9)
    totals = {s: budget[s]["total"]["sigma_arcsec"] for s in budget}
    assert totals[my_gyro] ** 2 - totals[base] ** 2 == pytest.approx(row[my_gyro] ** 2)

    def covariance(system):
        study = pads.load_study("builtin:covariance/geo_baseline", system=system)
        doc = pads.run(study).to_dict()
        share = [c for c in doc["contributions"] if c["source"] == "gyro_scale_factor"]
        return doc["steady_state"]["true_rss_arcsec"], share[0]["steady_state_rss_arcsec"]

    (before, none), (after, sf) = covariance(base), covariance(my_gyro)
    assert none == 0 and 0.05 < sf < 300e-6 * 0.1 * 3600 * 1.2
    assert after > before and after**2 - before**2 == pytest.approx(sf**2, rel=1e-6)

    def simulation(system):
        study = pads.load_study(
            "builtin:simulate/geo_baseline",
            {"run.runs": 2, "run.duration": "1 hr"},
            system=system,
        )
        assert study.model.gyro.scale_factor == pytest.approx(
            0 if system == base else 300e-6, abs=1e-15
        )
        return pads.run(study).to_dict()["metrics"]["steady_state_rss_arcsec"]

    assert simulation(my_gyro) != simulation(base)


def _node(doc: dict, node_id: str) -> dict:
    found = []

    def visit(nodes):
        for n in nodes:
            if n.get("id") == node_id:
                found.append(n)
            visit(n.get("children") or [])

    visit(doc["elements"])
    return found[0]


def test_what_a_study_writes_overrides_its_system(my_gyro):
    study = pads.load_study("builtin:simulate/table_3_7/scale_factor_100", system=str(my_gyro))
    assert study.model.gyro.scale_factor == pytest.approx(100e-6)
    assert study.system.model.gyro.scale_factor == pytest.approx(300e-6)


def test_a_study_names_its_system_beside_it(tmp_path, my_gyro):
    (tmp_path / "mine.yaml").write_text(
        "schema: pads-simulation/1\nbase: builtin:simulate/geo_baseline\nsystem: my_gyro.yaml\n"
    )
    study = pads.load_study(tmp_path / "mine.yaml")
    assert study.system_source == str(my_gyro)
    assert study.model.gyro.scale_factor == pytest.approx(300e-6)
    assert study.model.tracker.sensor_bias == pytest.approx(1.4 * ARCSEC)  # the base's


def test_a_null_in_the_study_gives_the_schema_default(tmp_path):
    (tmp_path / "arw.yaml").write_text(
        "schema: pads-simulation/1\nbase: builtin:simulate/geo_baseline\n"
        "gyro: {noise: null, smoothing: null, arw: 0.001 deg/sqrt(hr)}\n"
    )
    study = pads.load_study(tmp_path / "arw.yaml")
    assert study.model.gyro.arw == pytest.approx(math.radians(0.001) / 60)
    again = pads.load_study(study.document)  # the recorded document reads back the same
    assert again.model == study.model


def test_set_reaches_the_system_and_the_study(pads):
    doc = pads.json("budget", "--no-save", "--set", "system.gyro.scale_factor=200 ppm")
    assert _node(doc, "gra_scale_factor")["sigma_arcsec"] == pytest.approx(1.08, rel=1e-9)
    doc = pads.json("budget", "--no-save", "--set", "system.vehicle.limit_cycle_rate=0.01 deg/s")
    assert _node(doc, "gra_scale_factor")["sigma_arcsec"] == pytest.approx(1.08, rel=1e-9)


def test_the_run_records_its_system(pads, my_gyro):
    result = pads("budget", "--system", str(my_gyro))
    assert result.exit_code == 0, result.stderr
    (run,) = pads.runs()
    manifest = json.loads((run / "manifest.json").read_text())
    system = manifest["system"]
    assert system["source"] == str(my_gyro.resolve())
    assert system["title"] == "PADS with a 300 ppm gyro scale-factor error"
    assert system["values"]["gyro"]["scale_factor"] == "300 ppm"
    recorded = json.loads((run / "study.json").read_text())["system"]
    assert system["sha256"] == pads_sha256(recorded)
    again = pads_api.open_database(pads.db).run(run.name).study()
    assert again.system.model.gyro.scale_factor == pytest.approx(300e-6)
    shown = pads("runs", "show", run.name).stdout
    assert f"my_gyro.yaml (sha256 {system['sha256'][:16]})" in shown


def pads_sha256(doc) -> str:
    from pads_models.study.loader import sha256_of

    return sha256_of(doc)


def test_every_study_command_takes_system(pads, my_gyro):
    """Each study command's --help has the option and an example of it (every example is run
    by tests/test_docs_commands.py)."""
    import click

    from pads_cli.main import cli, commands

    ctx = click.Context(cli)
    study_commands = [
        n for n in commands() if any(p.name == "system" for p in cli.get_command(ctx, n).params)
    ]
    assert sorted(study_commands) == sorted(
        ("budget", "availability", "servo-design", "simulate", "covariance", "flight-software")
    )
    for command in study_commands:
        text = pads(command, "--help").stdout
        assert "--system FILE|builtin:NAME" in text, command
        examples = text.split("Examples:", 1)[1].splitlines()
        assert any(
            line.strip().startswith(f"pads {command} ") and " --system builtin:systems/" in line
            for line in examples
        ), command


def test_compare_two_systems(pads, my_gyro):
    doc = pads.json("compare", "builtin:systems/pads_1977", str(my_gyro))
    assert doc["differences"] == [{"key": "gyro.scale_factor", "values": ["0 ppm", "300 ppm"]}]
    text = pads("compare", "builtin:systems/pads_1977", "builtin:systems/pads_1977_specification")
    assert text.exit_code == 0
    for key in ("gyro.scale_factor", "gyro.misalignment", "tracker.sensor_bias"):
        assert key in text.stdout


def test_compare_two_runs_on_different_systems(pads, my_gyro):
    runs = []
    for system in ("builtin:systems/pads_1977", str(my_gyro)):
        result = pads("budget", "--system", system)
        assert result.exit_code == 0
        runs.append(result.stderr.split("saved run ")[1].split()[0])
    doc = pads.json("compare", *runs, "--no-plot")
    assert doc["system_differences"] == [
        {"key": "gyro.scale_factor", "values": ["0 ppm", "300 ppm"]}
    ]
    assert not any(r["key"].startswith("system.") for r in doc["study_differences"])
    text = pads("compare", *runs, "--no-plot").stdout
    assert "Hardware (system) differences:" in text and "300 ppm" in text


def test_compare_a_run_without_a_recorded_system(pads, my_gyro):
    """A run saved before systems (no system in its manifest) shows as without one."""
    for system in ("builtin:systems/pads_1977", str(my_gyro)):
        assert pads("budget", "--system", system).exit_code == 0
    older = pads.runs()[0] / "manifest.json"
    manifest = json.loads(older.read_text())
    del manifest["system"]
    older.write_text(json.dumps(manifest))
    doc = pads.json("compare", *[r.name for r in pads.runs()], "--no-plot")
    assert "(no system)" in doc["system_differences"][0]["values"]


# --------------------------------------------------------------------------- bad input


def _bad(tmp_path, text: str, name: str = "bad.yaml"):
    path = tmp_path / name
    path.write_text(text)
    return path


@pytest.mark.parametrize(
    "system, fragments",
    [
        ("gyro:\n  scale_fator: 1 ppm\n", ("bad.yaml:5: gyro.scale_fator: unknown key",)),
        ("gyro:\n  scale_factor: 5 deg\n", ("bad.yaml:5: gyro.scale_factor: expected a ratio",)),
        (
            "processor: {mips: 5}\n",
            ("bad.yaml:4: processor: expected instruction_time or mips, not both",),
        ),
    ],
)
def test_a_bad_system_file(pads, tmp_path, system, fragments):
    path = _bad(tmp_path, "schema: pads-system/1\nbase: builtin:systems/pads_1977\n\n" + system)
    before = tree_digest(tmp_path)
    one_line_error(pads("budget", "--system", str(path)), 2, *fragments)
    assert tree_digest(tmp_path) == before and not pads.runs()


def test_bad_system_names(pads, tmp_path):
    cases = [
        (["--system", str(tmp_path / "none.yaml")], "--system: no such system file"),
        (["--system", "builtin:systems/nope"], "no such built-in system"),
        (["--system", "builtin:budget/pads_baseline"], "no such built-in system"),
        (
            ["--system", str(pads_file(tmp_path))],
            "expected a system file ('schema: pads-system/1'), got a pads-budget/1 study",
        ),
        ([str(_bad(tmp_path, MY_GYRO, "sys.yaml"))], "this is a pads-system/1 file"),
    ]
    before = tree_digest(tmp_path)
    for args, fragment in cases:
        one_line_error(pads("budget", *args), 2, fragment)
    assert tree_digest(tmp_path) == before and not pads.runs()


def pads_file(tmp_path):
    return _bad(tmp_path, "schema: pads-budget/1\nelements: []\n", "study.yaml")


def test_a_base_cycle(pads, tmp_path):
    _bad(tmp_path, "schema: pads-system/1\nbase: b.yaml\n", "a.yaml")
    _bad(tmp_path, "schema: pads-system/1\nbase: a.yaml\n", "b.yaml")
    one_line_error(
        pads("simulate", "--system", str(tmp_path / "a.yaml")),
        2,
        "b.yaml:2: base: base 'a.yaml' is a base of itself (a cycle)",
    )
    assert not pads.runs()


def test_a_missing_system_named_by_a_study(pads, tmp_path):
    path = _bad(tmp_path, "schema: pads-servo/1\nsystem: gone.yaml\n", "servo.yaml")
    one_line_error(pads("servo-design", str(path)), 2, "servo.yaml:2: system: no such system file")


def test_system_option_replaces_a_missing_system_of_the_study(pads, tmp_path, my_gyro):
    """--system replaces the study's system: key, so a system: naming a missing file (in
    the study or in its base) is not read."""
    base = _bad(
        tmp_path,
        "schema: pads-budget/1\nbase: builtin:budget/pads_baseline\nsystem: gone.yaml\n",
        "base.yaml",
    )
    own = _bad(tmp_path, "schema: pads-budget/1\nbase: base.yaml\n", "own.yaml")
    for study in (base, own):
        one_line_error(pads("budget", str(study)), 2, "base.yaml:3: system: no such system file")
        result = pads("budget", str(study), "--system", str(my_gyro))
        assert result.exit_code == 0, result.stderr
    runs = pads.runs()
    assert len(runs) == 2
    for run in runs:
        system = json.loads((run / "manifest.json").read_text())["system"]
        assert system["source"] == str(my_gyro.resolve())
    text = (
        "schema: pads-budget/1\nsystem: gone.yaml\n"
        "elements:\n  - {id: a, name: A, sigma: $system.gyro.pulse_weight}\n"
    )
    mapping = pads_api.load_study(text, system=my_gyro).document
    mapping["system"] = "gone.yaml"
    for source in (base, str(base), text, mapping):
        study = pads_api.load_study(source, system=my_gyro, folder=tmp_path)
        assert study.system.model.gyro.scale_factor == pytest.approx(300e-6)


def test_system_references_need_a_written_value(pads, tmp_path):
    no_system = _bad(
        tmp_path,
        "schema: pads-budget/1\nelements:\n"
        "  - {id: a, name: A, sigma: $system.gyro.pulse_weight}\n",
        "a.yaml",
    )
    one_line_error(pads("budget", str(no_system)), 2, "elements[0].sigma: '$system.gyro.")
    bare = _bad(tmp_path, "schema: pads-system/1\n", "bare.yaml")
    one_line_error(
        pads("budget", str(no_system), "--system", str(bare)),
        2,
        "writes no 'gyro.pulse_weight'",
    )
    plain = _bad(tmp_path, "schema: pads-budget/1\nelements:\n  - {id: a, name: A, sigma: 1}\n")
    with pytest.raises(pads_api.StudyError, match="the study has no system"):
        pads_api.load_study(plain, {"system.gyro.pulse_weight": "1 arcsec"})
    assert not pads.runs()


def test_a_bad_override_of_the_system_is_located_under_system(pads):
    err = one_line_error(
        pads("simulate", "--no-save", "--set", "system.gyro.scale_factor=5 deg"),
        2,
        "system.gyro.scale_factor: expected a ratio",
        "(from --set system.gyro.scale_factor=5 deg)",
    )
    assert "geo_baseline" in err
    one_line_error(
        pads("budget", "--set", "system=builtin:systems/pads_1977"), 2, "given with --system"
    )
    assert not pads.runs()


# --------------------------------------------------------------------------- who reads what

READERS = ("budget", "simulation", "availability", "servo", "flight-software")
COLUMNS = ("key", "budget leaf", "simulation, covariance", "availability", "servo")
COLUMNS += ("flight software",)


def _leaves(doc: dict, prefix: tuple = ()):
    """Every dotted key of a nested mapping, in its order."""
    for key, value in doc.items():
        if isinstance(value, dict):
            yield from _leaves(value, (*prefix, key))
        else:
            yield ".".join((*prefix, key))


def _found(node, match, owner=None):
    """(owner, match(value)) of every scalar of ``node`` ``match`` accepts; owner: the id
    of the innermost mapping with one (a budget element), or None."""
    if isinstance(node, dict):
        owner = node["id"] if isinstance(node.get("id"), str) else owner
        for value in node.values():
            yield from _found(value, match, owner)
    elif isinstance(node, list):
        for value in node:
            yield from _found(value, match, owner)
    elif isinstance(node, str) and (found := match(node)):
        yield owner, found


def system_readers() -> dict[str, dict[str, set]]:
    """{system key: {kind: readers}} from the code: the keys a kind's schema takes from its
    system's sections ("x"), and the ``$system`` references of the built-in studies (the
    budget's: the leaves that read them, directly or through a parameter; another kind's:
    the built-in studies that write them)."""
    import importlib
    import itertools

    import yaml

    from pads_models.kinds import KINDS
    from pads_models.study.builtin import builtin_study
    from pads_models.study.loader import read_system
    from pads_models.study.system import SYSTEM_REF, sections_for

    systems = [  # the report's system, then a modern one (the keys only it writes)
        with_budget_keys(read_system(f"builtin:systems/{name}", "test"))
        for name in ("pads_1977", "modern_smallsat")
    ]
    keys = []
    for system in systems:
        keys += [k for k in _leaves(system.document) if k not in keys]
    table = {k: {kind: set() for kind in READERS} for k in keys}
    for header in ("schema", "title", "description"):
        table.pop(header, None)
    for name, system in itertools.product(READERS, systems):
        module, _, cls = KINDS[name].schema.partition(":")
        for key in _leaves(sections_for(getattr(importlib.import_module(module), cls), system)):
            table[key][name].add("x")
    for name in builtin_names():
        kind = describe(name).kind
        doc = yaml.safe_load(builtin_study(name).read_text(encoding="utf-8"))
        for owner, key in _found(doc, lambda s: (m := SYSTEM_REF.match(s)) and m.group(1)):
            if kind != "budget":
                table[key][kind].add(name.split("/", 1)[1])
            elif owner is not None:
                table[key][kind].add(owner)
            else:  # a parameter's value: the leaves that use the parameter
                params = [p for p, v in doc["parameters"].items() if v == f"$system.{key}"]
                for param in params:
                    users = _found(doc["elements"], lambda s, p=param: s == f"${p}")
                    table[key][kind].update(owner for owner, _ in users)
        for leaf in _model_leaves(doc.get("elements", []), "error_source"):
            for key in sources.by_name(leaf["error_source"]).budget_study_keys:
                table[key][kind].add(leaf["id"])
        for leaf in _model_leaves(doc.get("elements", []), "hardware"):
            for key in hardware_keys(leaf["leaf"]):
                table[key][kind].add(leaf["id"])
    for key, (names, _) in leaves.SIMULATION.items():  # `derived` from the budget's leaves
        for name in names:
            for source in hardware_keys(name):
                table[source]["simulation"].add(f"{key} (derived)")
    return table


def hardware_keys(name: str) -> list[str]:
    """The system keys a hardware leaf reads: its designs' physical inputs and its scalars."""
    from pads_models.hardware.derivation import inputs_of, yaml_key

    keys = []
    for path in leaves.LEAVES[name].inputs:
        if path in leaves.SCALARS:
            keys.append(path)
        else:
            keys += [f"{path}.{yaml_key(f)}" for f in inputs_of(leaves.DESIGNS[path])]
    return keys


def _model_leaves(nodes: list, model: str):
    for node in nodes:
        if node.get("model") == model:
            yield node
        yield from _model_leaves(node.get("children", []), model)


def with_budget_keys(system):
    """The system with the parameters of the registry's budget formulas written (at its
    values) where the file leaves them to their defaults (``tracker.adc_bits``)."""
    document = copy.deepcopy(system.document)
    for source in sources.SOURCES:
        for study_key in source.budget_study_keys if source.budget else ():
            *path, key = study_key.split(".")
            section = reduce(lambda d, k: d.setdefault(k, {}), path, document)
            section.setdefault(key, reduce(getattr, study_key.split("."), system.model))
    return replace(system, document=document)


def readers_table() -> list[str]:
    """The table of docs/systems.md's "Which analysis reads which value": one row per group
    of keys of a section that the same analyses read."""
    readers_of = system_readers()
    groups: dict[tuple, list[str]] = {}
    for key, readers in readers_of.items():
        cells = tuple(", ".join(sorted(readers[kind])) for kind in READERS)
        groups.setdefault((key.split(".")[0], cells), []).append(key)
    rows = ["| " + " | ".join(COLUMNS) + " |", "|" + "---|" * len(COLUMNS)]
    for (section, cells), keys in groups.items():
        rows.append(f"| {_keys(section, keys, list(readers_of))} | " + " | ".join(cells) + " |")
    return rows


def _keys(section: str, keys: list[str], all_keys: list[str]) -> str:
    """``tracker.slew_rate``, ``.search.*`` ...: a group's keys, a whole subsection as one."""
    every = [k for k in all_keys if k.startswith(section + ".")]
    if keys == every:
        return f"`{section}.*`"
    shown, done = [], set()
    for key in keys:
        parent = key.rsplit(".", 1)[0]
        inside = [k for k in every if k.startswith(parent + ".")]
        if parent != section and set(inside) <= set(keys):
            if parent not in done:
                shown.append(parent + ".*")
                done.add(parent)
        else:
            shown.append(key)
    rest = [f"`.{k.removeprefix(section + '.')}`" for k in shown[1:]]
    return ", ".join([f"`{shown[0]}`", *rest])


def test_the_docs_say_which_analysis_reads_which_value():
    """docs/systems.md's table is the code's: what each kind's schema takes from the system
    and every $system reference of the built-in studies (so the table cannot drift)."""
    from .conftest import ROOT

    text = (ROOT / "docs" / "systems.md").read_text()
    section = text.split("\n## Which analysis reads which value\n", 1)[1].split("\n## ", 1)[0]
    shown = [line for line in section.splitlines() if line.startswith("|")]
    expected = readers_table()
    assert shown == expected, "the table should read:\n" + "\n".join(expected)
    readers = system_readers()
    assert readers["tracker.outer_limit"]["availability"] == {"x"}
    assert readers["gyro.scale_factor"]["budget"] == {"gra_scale_factor"}
    assert readers["vehicle.limit_cycle_rate"]["budget"] >= {"gra_scale_factor", "computation"}
    assert readers["gimbal.inertia"]["servo"] == {"pads_sta"}
    assert readers["processor.arithmetic_bits"]["budget"] == {"computation"}
    assert readers["tracker.adc_bits"]["budget"] == {"sea_ssu_adc"}  # through the registry
