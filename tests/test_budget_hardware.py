"""Table 3-1 from the hardware (issue 21): every leaf of the Star Tracker, the Sensor
Electronics and the Reference Block is derived by a hardware model from the system's
physical inputs; the budget says which model, what-ifs on those inputs move their rows as
the physics says, the total's elasticities reach them, and the same models give the
simulation's `derived` parameters.  Each model's own checks against an independent
computation are in tests/test_hw_*.py."""

from __future__ import annotations

import importlib
import math
import re

import pytest
import yaml

import pads_models as pads_api
from pads_models.hardware import leaves
from pads_models.hardware.derivation import inputs_of, shown_field, yaml_key
from pads_models.units import ARCSEC_PER_RAD, RAD_PER_ARCSEC

from .conftest import BASELINE, ROOT, one_line_error, tree_digest

HARDWARE_LEAVES = set(leaves.LEAVES)


def _nodes(doc: dict) -> dict:
    out = {}

    def walk(node):
        out[node["id"]] = node
        for child in node["children"]:
            walk(child)

    for element in doc["elements"]:
        walk(element)
    return out | {"total": doc["total"]}


def _budget(pads, *args) -> dict:
    return _nodes(pads.json("budget", "--no-save", *args))


@pytest.fixture(scope="module")
def baseline():
    return _nodes(pads_api.run(pads_api.load_study(str(BASELINE))).to_dict())


def test_every_star_tracker_electronics_and_block_leaf_names_its_model(baseline, pads):
    """The default budget: no leaf is a given number; each of the 17 hardware leaves names
    its model (a function of pads_models.hardware), its report section, its equation and its
    physical inputs; the rest are the budget's models (the GRA rows, Computation, the SSU
    A/D)."""
    leaf_nodes = {k: n for k, n in baseline.items() if k != "total" and not n["children"]}
    assert not [k for k, n in leaf_nodes.items() if n["provenance"] == "given"]
    derived = {k for k, n in leaf_nodes.items() if n["provenance"] == "derived"}
    assert derived == HARDWARE_LEAVES and len(derived) == 17
    for name in derived:
        d = baseline[name]["derivation"]
        module, function = d["model"].split(".")
        assert callable(
            getattr(importlib.import_module(f"pads_models.hardware.{module}"), function)
        )
        assert d["section"].startswith("Sec. ") and d["equation"] and d["inputs"]
        assert all(k.startswith("system.") for k in d["inputs"])
        assert baseline[name]["basis"].startswith(d["model"] + ": ")
    assert {k for k, n in leaf_nodes.items() if n["provenance"] == "model"} == {
        "sea_ssu_adc",
        "gra_bias",
        "gra_random_drift",
        "gra_scale_factor",
        "gra_ia_alignment",
        "gra_pulse_weight",
        "computation",
    }
    text = pads("budget", "--no-save").stdout
    assert "Derived from the hardware (17 leaves" in text
    assert "  Electronic Bias                  star_sensor.electronic_bias (Sec. 4.1.1)" in text
    assert "Given by the study" not in text


def test_the_five_leaves_pads_had_models_for_are_derived_by_default(baseline):
    """Each against the report's own numbers, computed here from them."""
    arcsec = {k: n["sigma_arcsec"] for k, n in baseline.items()}
    null_shift = math.hypot(3.7 * 0.117, 0.667 * 0.31) / 6.67  # Sec. 4.1.1: 0.48 mV / 6.67
    assert arcsec["ssu_electronic_bias"] == pytest.approx(null_shift, abs=5e-4)  # 0.072
    assert arcsec["ssu_nea"] == pytest.approx(88.6 / math.sqrt(850) / math.sqrt(6), abs=3e-3)
    delta = 3.3e-3 * 0.05 + 2e-4  # Sec. 4.2.1.2: 3.65e-4
    peak = delta / 2 / 256 * ARCSEC_PER_RAD  # 0.147
    assert arcsec["sea_gain_unbalance"] == pytest.approx(peak / math.sqrt(2), rel=5e-3)  # 0.104
    assert arcsec["sea_a_phi"] == pytest.approx(0.03 * 3600 / 256 / 3, rel=1e-9)  # 0.141
    assert arcsec["sea_resolution"] == pytest.approx(1296000 / 2**22 / math.sqrt(12), rel=1e-9)
    for name, printed in [
        ("ssu_electronic_bias", 0.14),
        ("sea_gain_unbalance", 0.13),
        ("sea_a_phi", 0.13),
        ("sea_resolution", 0.08),
    ]:  # the report check lists each difference, with its reason
        assert baseline[name]["report_diffs"] == [
            f"sigma {printed:g} vs computed {arcsec[name]:.4g}"
        ] or baseline[name]["report_diffs"][0].startswith(f"sigma {printed:g} vs computed")
        assert baseline[name]["known_difference"]


def test_a_wider_temperature_band_moves_the_thermal_rows_as_their_physics_says(pads, baseline):
    wide = _budget(pads, "--set", "system.thermal.steady_band=10 K")
    for name in ("ssu_thermomech", "sgu_thermal_shifts", "rba", "sea_zero_crossing"):
        assert wide[name]["sigma_arcsec"] == pytest.approx(
            2 * baseline[name]["sigma_arcsec"], rel=1e-9
        ), name  # a gradient proportional to the band
    # the null shift: the op-amp drifts double, the error detector's 0.3 mV does not
    d3, d1_drift, detector = 0.117, 0.0757, 0.3
    expected = math.hypot(3.7 * 2 * d3, 0.667 * math.hypot(2 * d1_drift, detector)) / 6.67
    assert wide["ssu_electronic_bias"]["sigma_arcsec"] == pytest.approx(expected, rel=0.01)
    for name in ("ssu_nea", "sgu_runout", "inductosyn_1x", "sea_resolution", "gra"):
        assert wide[name]["sigma_arcsec"] == baseline[name]["sigma_arcsec"], name
    assert wide["total"]["sigma_arcsec"] > baseline["total"]["sigma_arcsec"] + 0.2


def test_the_encoder_word_moves_the_resolution_and_the_simulation_alike(pads, baseline):
    finer = _budget(pads, "--set", "system.tracker.inductosyn.encoder_bits=23")
    assert finer["sea_resolution"]["sigma_arcsec"] == pytest.approx(
        baseline["sea_resolution"]["sigma_arcsec"] / 2, rel=1e-12
    )
    # the simulation's encoder quantization reads the same key of the system
    from pads_models.sources.tracker import encoder_lsb_rad

    study = pads_api.load_study(
        "builtin:covariance/geo_baseline", overrides=["tracker.inductosyn.encoder_bits=23"]
    )
    tracker = study.model.simulation_config().tracker
    lsb = encoder_lsb_rad(tracker) / math.sqrt(12) * ARCSEC_PER_RAD
    assert lsb == pytest.approx(finer["sea_resolution"]["sigma_arcsec"], rel=1e-12)


def test_the_inductosyn_speed_divides_its_electrical_errors(pads, baseline):
    fast = _budget(pads, "--set", "system.gimbal_unit.inductosyn.speed=512")
    for name in ("sea_gain_unbalance", "sea_a_phi", "sea_cross_coupling"):
        assert fast[name]["sigma_arcsec"] == pytest.approx(
            baseline[name]["sigma_arcsec"] / 2, rel=2e-3
        ), name  # an electrical error over twice the speed
    # the once-per-turn row: eccentricity through the gap's pitch-weighted variation, x speed
    assert fast["inductosyn_1x"]["sigma_arcsec"] == pytest.approx(
        2 * baseline["inductosyn_1x"]["sigma_arcsec"], rel=1e-9
    )


def test_the_optics_and_the_star_move_the_nea(pads, baseline):
    big = _budget(pads, "--set", "system.star_sensor.photometry.aperture=108 cm^2")
    assert big["ssu_nea"]["sigma_arcsec"] == pytest.approx(
        baseline["ssu_nea"]["sigma_arcsec"] / math.sqrt(2), rel=1e-9
    )
    bright = _budget(pads, "--set", "system.star_sensor.sensitivity.limit_magnitude=2.5")
    assert bright["ssu_nea"]["sigma_arcsec"] == pytest.approx(
        baseline["ssu_nea"]["sigma_arcsec"] / 10**0.2, rel=1e-9
    )


def test_the_elasticities_reach_the_physical_inputs():
    """d ln(total)/d ln(input) of the budget equals a central difference of the whole budget
    rolled up again with the input moved (Budget.with_input)."""
    from pads_models.analyses.budget import rollup

    study = pads_api.load_study(str(BASELINE))
    result = pads_api.run(study)
    listed = {e.input: e.elasticity for e in result.physical_elasticities}
    budget = result.rollup.budget
    for key in (
        "system.thermal.steady_band",
        "system.star_sensor.photometry.ifov",
        "system.gimbal_unit.inductosyn.diameter",
        "system.reference_block.thickness",
    ):
        kind = budget.input_kind(key)
        assert kind != "count"
        node = next(n for _, n in budget.walk() if n.physical_input(key) is not None)
        path, f = node.physical_input(key)
        value = getattr(node.designs[path], f.name)
        h = 1e-4
        up = rollup(budget.with_input(key, value * (1 + h))).total.sigma_rad
        down = rollup(budget.with_input(key, value * (1 - h))).total.sigma_rad
        expected = (math.log(up) - math.log(down)) / (math.log1p(h) - math.log1p(-h))
        assert listed[key] == pytest.approx(expected, rel=1e-4, abs=1e-9), key
    assert listed["system.reference_block.thickness"] < 0 < listed["system.thermal.steady_band"]
    ordered = [abs(e.elasticity) for e in result.physical_elasticities]
    assert ordered == sorted(ordered, reverse=True)
    assert "Physical inputs (elasticity of the total, largest first):" in result.text()


def test_a_sweep_over_a_physical_input(pads):
    doc = pads.json("budget", "--no-save", "--sweep", "system.thermal.steady_band=1 K:20 K:5")
    sweep = doc["sweep"]
    assert sweep["parameter"] == "system.thermal.steady_band" and sweep["unit"] == "K"
    assert sweep["sigma_arcsec"]["total"] == sorted(sweep["sigma_arcsec"]["total"])
    assert sweep["sigma_arcsec"]["gra"] == [sweep["sigma_arcsec"]["gra"][0]] * 5
    crossing = {c["id"]: c["at"] for c in sweep["crossings"]}
    assert 14 < crossing["sta"] < 16 and 13 < crossing["rba"] < 15


@pytest.mark.parametrize(
    "args, fragments",
    [
        (
            ["--set", "system.thermal.steady_band=5 m"],
            ["thermal.steady_band", "expected a temperature difference", "'m' is a length"],
        ),
        (
            ["--set", "system.reference_block.thickness=-1 in"],
            ["reference_block", "thickness"],
        ),
        (
            ["--set", "system.gimbal_unit.inductosyn.speed=0"],
            ["gimbal_unit.inductosyn.speed", "greater than or equal to 1"],
        ),
        (["--set", "system.star_sensor.null_shift.no_such=1"], ["no_such", "unknown key"]),
        (
            ["--set", "system.tracker.track_error=derived"],
            ["tracker.track_error", "the hardware models derive only tracker.sensor_bias"],
        ),
        (
            ["--set", "system.thermal.steady_band=1e300 K"],
            ["system.tracker.sensor_bias: derived: the derived sigma", "from 0 to 180 deg"],
        ),
        (
            [
                "--system",
                "builtin:systems/pads_1977",
                "--set",
                "system.thermal.steady_band=1e300 K",
            ],
            ["node 'ssu_electronic_bias'", "is not an angle from 0 to 180 deg"],
        ),
        (
            ["--sweep", "system.thermal.no_such=1 K:2 K:3"],
            ["is not a physical input of the budget's hardware leaves"],
        ),
        (
            ["--sweep", "system.tracker.inductosyn.encoder_bits=20:23:7"],
            ["expected a whole number"],
        ),
        (
            ["--sweep", "system.tracker.inductosyn.encoder_bits=20 K:23 K:4"],
            ["expected a bare whole number, got '20 K'"],
        ),
    ],
)
def test_bad_physical_input_is_one_line(pads, tmp_path, args, fragments):
    before = tree_digest(tmp_path)
    one_line_error(pads("budget", *args), 2, *fragments)
    assert not pads.runs()
    assert tree_digest(tmp_path) == before


def test_a_system_file_cannot_write_the_derived_record(pads, tmp_path):
    system = tmp_path / "s.yaml"
    system.write_text(
        "schema: pads-system/1\nbase: builtin:systems/pads_1977\n"
        "derived: {tracker.runout: made up}\n"
    )
    one_line_error(
        pads("budget", "--system", str(system)), 2, "s.yaml:3: derived: pads records here"
    )
    assert not pads.runs()


def test_the_derived_simulation_parameters_are_the_budget_leaves(baseline):
    """pads_1977_specification writes the star tracker's error sources as `derived`: the
    covariance analysis of that system runs on the RSS of the leaves of each source."""
    study = pads_api.load_study(
        "builtin:covariance/geo_baseline", system="builtin:systems/pads_1977_specification"
    )
    t = study.model.simulation_config().tracker
    rad = {k: n["sigma_arcsec"] * RAD_PER_ARCSEC for k, n in baseline.items()}
    assert t.sensor_noise_rad == pytest.approx(rad["ssu_nea"], rel=1e-12)
    assert t.sensor_bias_rad == pytest.approx(
        math.hypot(rad["ssu_electronic_bias"], rad["ssu_thermomech"]), rel=1e-12
    )
    assert t.runout_rad == pytest.approx(math.sqrt(2) * rad["sgu_runout"], rel=1e-12)
    assert t.perpendicularity_rad == pytest.approx(rad["sgu_perpendicularity"], rel=1e-12)
    # harmonics_are: sigma, which the truth takes as amplitudes sqrt 2 sigma
    one, two56, five12 = (a / math.sqrt(2) for a in t.harmonics_rad)
    assert one == pytest.approx(rad["inductosyn_1x"], rel=1e-12)
    assert two56 == pytest.approx(
        math.hypot(rad["inductosyn_256x"], rad["sea_excitation_harmonics"]), rel=1e-12
    )
    assert five12 == pytest.approx(
        math.sqrt(
            sum(rad[k] ** 2 for k in ("sea_cross_coupling", "sea_gain_unbalance", "sea_a_phi"))
        ),
        rel=1e-12,
    )
    record = study.system.derived
    assert record["tracker.sensor_noise"].startswith("ssu_nea 1.24")
    assert (
        "RSS(ssu_electronic_bias 0.07194, ssu_thermomech 0.5227)" in record["tracker.sensor_bias"]
    )


def test_pads_1977_writes_every_physical_input_at_the_models_default():
    """The system file and the designs' declarations agree, key for key (the file documents
    every input with its source; a new input cannot be missing from it)."""
    doc = yaml.safe_load((ROOT / "studies/systems/pads_1977.yaml").read_text())
    system = pads_api.load_study("builtin:simulate/geo_baseline").system.model
    for path, cls in leaves.DESIGNS.items():
        written = doc
        for part in path.split("."):
            written = written[part]
        fields = inputs_of(cls)
        assert set(written) == {yaml_key(f) for f in fields}, path
        default, read = cls(), leaves.design_of(system, path)
        for f in fields:
            assert getattr(read, f.name) == pytest.approx(getattr(default, f.name), rel=1e-15), (
                path,
                f.name,
            )
            assert shown_field(default, f)  # each can be shown as the file writes it


def leaf_table() -> list[str]:
    """docs/budget.md's table of the leaves: each derived value beside the printed one."""
    doc = yaml.safe_load(BASELINE.read_text())
    known = doc["known_differences"]
    nodes = _nodes(pads_api.run(pads_api.load_study(str(BASELINE))).to_dict())
    rows = [
        "| leaf | model (pads_models.hardware) | report | derived | printed | why they differ |",
        "|---|---|---|---:|---:|---|",
    ]
    for name, leaf in leaves.LEAVES.items():
        node = nodes[name]
        printed = next(
            n["reported"]["sigma"]
            for n in _yaml_nodes(doc["elements"])
            if n["id"] == name and "reported" in n
        )
        rows.append(
            f"| {node['name']} | `{leaf.model}` | {leaf.section} | "
            f"{node['sigma_arcsec']:.3g} | {printed:g} | {known.get(name, 'agrees')} |"
        )
    return rows


def _yaml_nodes(nodes):
    for node in nodes:
        yield node
        yield from _yaml_nodes(node.get("children", []))


def test_the_docs_table_of_the_leaves_is_the_codes():
    text = (ROOT / "docs" / "budget.md").read_text()
    section = text.split("\n## Every leaf, derived and printed\n", 1)[1].split("\n## ", 1)[0]
    shown = [line for line in section.splitlines() if line.startswith("|")]
    expected = leaf_table()
    assert shown == expected, "the table should read:\n" + "\n".join(expected)
    assert re.search(r"\| Reference Block \| `reference_block.stability` \|", text)


def test_the_budget_and_the_covariance_of_one_hardware_description():
    """docs/covariance.md's table: the default budget beside the covariance analysis of its
    system (pads compare BUDGET COVARIANCE), each element's sources through the filter."""
    from pads_models.kinds.budget import against

    budget = pads_api.run(pads_api.load_study(str(BASELINE))).to_dict()
    covariance = pads_api.run(
        pads_api.load_study(
            "builtin:covariance/geo_baseline", system="builtin:systems/pads_1977_specification"
        )
    ).to_dict()
    doc = against("covariance", budget, covariance)
    rows = {r["id"]: r for r in doc["rows"]}
    shown = {
        "sta": (1.77, 1.72),
        "ssu_nea": (1.24, 1.31),
        "sgu_alignment": (0.41, 0.20),
        "inductosyn_mech": (1.03, 0.99),
        "sea": (0.30, 0.33),
        "gra": (1.24, 0.26),
    }
    for node, (sigma, through) in shown.items():
        assert round(rows[node]["budget_sigma_arcsec"], 2) == sigma, node
        assert round(rows[node]["through_filter_arcsec"], 2) == through, node
    assert round(doc["total"]["budget_sigma_arcsec"], 2) == 2.21
    assert round(doc["total"]["through_filter_arcsec"], 2) == 1.77
    for node in ("sgu_thermomech", "sea_harmonic_256"):
        assert rows[node]["through_filter_arcsec"] is None, node  # no source: not modelled


def test_pads_compare_of_the_systems_says_which_values_are_derived(pads):
    doc = pads.json(
        "compare", "builtin:systems/pads_1977", "builtin:systems/pads_1977_specification"
    )
    rows = {r["key"]: r["values"] for r in doc["differences"]}
    assert rows["tracker.sensor_bias"] == ["1.4 arcsec", "derived (0.5276 arcsec)"]
    assert rows["tracker.runout"] == ["0.35 arcsec", "derived (0.3195 arcsec)"]
    assert not any(key.startswith("derived.") for key in rows)  # pads' record, not hardware


def test_a_derived_simulation_value_follows_a_what_if_and_yields_to_its_own_override():
    spec = "builtin:systems/pads_1977_specification"

    def sensor_bias_arcsec(*overrides):
        study = pads_api.load_study("builtin:covariance/geo_baseline", list(overrides), system=spec)
        return study.model.simulation_config().tracker.sensor_bias_rad * ARCSEC_PER_RAD

    assert sensor_bias_arcsec() == pytest.approx(0.5276, abs=1e-4)
    assert sensor_bias_arcsec("system.thermal.steady_band=10 K") == pytest.approx(
        math.hypot(0.1342, 1.0453), abs=2e-4
    )  # both SSU rows moved by the band, as the budget's
    assert sensor_bias_arcsec("system.tracker.sensor_bias=3 arcsec") == pytest.approx(3.0)


@pytest.mark.parametrize(
    "header, fragment",
    [
        ("[1, 2]", "system.derived: expected a valid dictionary"),
        ("{tracker.runout: 5}", "system.derived.tracker.runout: expected a valid dictionary"),
        (
            "{tracker.track_error: {value: 1 arcsec, basis: x}}",
            "system.derived.tracker.track_error.[key]: expected 'tracker.sensor_bias'",
        ),
    ],
)
def test_a_study_whose_system_records_a_malformed_derived_header_is_refused(
    pads, tmp_path, header, fragment
):
    """A resolved system (a recorded study.json, or a study that writes its system inline)
    may carry pads' record of the values it derived; anything else there is a one-line error."""
    study = tmp_path / "s.yaml"
    study.write_text(
        "schema: pads-budget/1\ntitle: t\nsystem:\n  schema: pads-system/1\n"
        f"  derived: {header}\nelements:\n  - {{id: a, name: A, sigma: 1}}\n"
    )
    before = tree_digest(tmp_path)
    one_line_error(pads("budget", str(study)), 2, f"s.yaml:5: {fragment}")
    assert not pads.runs()
    assert tree_digest(tmp_path) == before


def test_a_derived_simulation_value_out_of_range_is_one_line(pads, tmp_path):
    """The covariance analysis of a system whose inputs take a derived parameter beyond any
    angle: the system file named, nothing written."""
    system = tmp_path / "hot.yaml"
    system.write_text(
        "schema: pads-system/1\nbase: builtin:systems/pads_1977_specification\n"
        "thermal: {steady_band: 1e300 K}\n"
    )
    before = tree_digest(tmp_path)
    one_line_error(
        pads("covariance", "--system", str(system)),
        2,
        "hot.yaml: tracker.sensor_bias: derived: the derived sigma",
    )
    assert not pads.runs()
    assert tree_digest(tmp_path) == before
