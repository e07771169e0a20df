"""The error budget reads the registry of error sources (issue 19 items 3 and 4): a
``model: error_source`` leaf is the budget formula a source declares, of its parameters as
the study's system gives them; ``ssu_adc_quantization`` is such a leaf of the Sensor
Electronics.  The contract: a source that names a budget element has a formula and a leaf
of the built-in budget, so a new source cannot silently miss the budget."""

from __future__ import annotations

import json
import math
from functools import reduce

import pytest
import yaml

import pads_models as pads_api
from pads_models import sources
from pads_models.analyses.simulation import SimulationConfig
from pads_models.hardware import leaves
from pads_models.units import ARCSEC_PER_RAD

from .conftest import ROOT, one_line_error, tree_digest

BASELINE = ROOT / "studies/budget/pads_baseline.yaml"
BUDGETS = sorted((ROOT / "studies/budget").glob("*.yaml"))  # the built-in budget studies
# The sources before the registry whose budget rows are the budget's own models of the same
# system keys (the gyro's Table 3-4 rows) or that have no hardware model (the Inductosyn's
# white readout noise, the tracker's misalignment from the reference block): they declare no
# formula.  A star tracker source whose parameter a system may write as `derived` is fed by
# the hardware models of its budget leaves (docs/budget.md); every later source that names a
# budget element declares a formula.  This list only shrinks.
REPORT_ROWS = {
    "initial_attitude_error",
    "gyro_bias",
    "gyro_arw",
    "gyro_rrw",
    "gyro_ramp",
    "gyro_scale_factor",
    "gyro_misalignment",
    "pulse_quantization",
    "readout_noise",
    "track_error",
    "tracker_misalignment",
}
FED_BY_HARDWARE = {"tracker.inductosyn.encoder_bits", *leaves.SIMULATION}


def _nodes(elements, parent=None):
    for node in elements:
        yield parent, node
        yield from _nodes(node.get("children", []), node["id"])


def _budget_doc() -> dict:
    return yaml.safe_load(BASELINE.read_text())


def _json(out) -> dict:
    assert out.exit_code == 0, out.stderr
    doc = json.loads(out.stdout)
    return {n["id"]: n for _, n in _nodes(doc["elements"])} | {"total": doc["total"]}


@pytest.mark.parametrize("source", sources.SOURCES, ids=lambda s: s.name)
def test_a_source_naming_a_budget_element_has_a_formula_and_a_leaf(source):
    if source.budget_id is None:
        assert source.budget is None, "a budget formula needs the leaf it is (budget_id)"
        return
    if source.name in REPORT_ROWS and source.budget is None:
        return
    key = source.parameters[0].study_key
    if key in FED_BY_HARDWARE:  # the simulation's value derived by the leaves' models
        names = leaves.SIMULATION[key][0] if key in leaves.SIMULATION else ("sea_resolution",)
        tree = {n["id"]: n for _, n in _nodes(_budget_doc()["elements"])}
        below = {source.budget_id} | {
            n["id"] for _, n in _nodes(tree[source.budget_id].get("children", []))
        }
        assert set(names) & below, (source.name, names, source.budget_id)  # its element's
        assert all(tree[n]["model"] == "hardware" and tree[n]["leaf"] == n for n in names)
        return
    assert source.budget is not None, (
        f"{source.name} names budget element {source.budget_id!r} but declares no budget "
        "formula (ErrorSource.budget)"
    )
    homes = [
        (path, leaf)
        for path in BUDGETS
        for _, leaf in _nodes(yaml.safe_load(path.read_text()).get("elements", []))
        if leaf["id"] == source.budget_id and leaf.get("model") == "error_source"
    ]
    assert homes, f"no built-in budget study has an error_source leaf {source.budget_id!r}"
    for path, leaf in homes:
        assert leaf["error_source"] == source.name, path
        system = pads_api.load_study(str(path)).system.model
        for key in source.budget_study_keys:  # the leaf reads each value from the system
            assert reduce(getattr, key.split("."), system) is not None, key


def test_the_adc_leaf_is_in_the_sensor_electronics_and_agrees_with_the_covariance():
    parents = {n["id"]: parent for parent, n in _nodes(_budget_doc()["elements"])}
    adc = sources.by_name("ssu_adc_quantization")
    assert adc.budget_id == "sea_ssu_adc" and parents["sea_ssu_adc"] == "sea"
    sigma, basis = adc.budget(12, math.radians(0.25))
    assert sigma * ARCSEC_PER_RAD == pytest.approx(0.4394 / math.sqrt(12), abs=1e-4)
    assert "0.4395 arcsec LSB / sqrt(12)" in basis
    # the covariance analysis' measurement noise of the source, from the same LSB
    config = SimulationConfig()
    assert sigma == pytest.approx(math.sqrt(adc.noise_variance(config, None)), rel=1e-12)


def test_the_budget_total_moves_by_the_adc(pads):
    nodes = _json(pads("budget", "--no-save", "--format", "json"))
    adc = nodes["sea_ssu_adc"]["sigma_arcsec"]
    assert adc == pytest.approx(0.12686, abs=1e-5)
    assert nodes["sea"]["sigma_arcsec"] == pytest.approx(0.2953, abs=5e-4)
    assert nodes["total"]["sigma_arcsec"] == pytest.approx(2.2100, abs=5e-4)
    off = _json(
        pads("budget", "--no-save", "--format", "json", "--set", "system.tracker.adc_bits=0")
    )
    assert off["sea_ssu_adc"]["sigma_arcsec"] == 0
    assert off["total"]["sigma_arcsec"] == pytest.approx(2.2063, abs=5e-4)
    assert nodes["total"]["sigma_arcsec"] ** 2 - off["total"]["sigma_arcsec"] ** 2 == (
        pytest.approx(adc**2, rel=1e-9)
    )
    fine = _json(
        pads("budget", "--no-save", "--format", "json", "--set", "system.tracker.adc_bits=14")
    )
    assert fine["sea_ssu_adc"]["sigma_arcsec"] == pytest.approx(adc / 4, rel=1e-12)


def test_a_system_file_moves_the_leaf(pads, tmp_path):
    system = tmp_path / "wide.yaml"
    system.write_text(
        "schema: pads-system/1\nbase: builtin:systems/pads_1977_specification\n"
        "tracker:\n  linear_range: 0.5 deg\n  adc_bits: 10\n"
    )
    nodes = _json(pads("budget", "--no-save", "--format", "json", "--system", str(system)))
    expected = 2 * 0.5 * 3600 / 2**10 / math.sqrt(12)
    assert nodes["sea_ssu_adc"]["sigma_arcsec"] == pytest.approx(expected, rel=1e-12)


def test_table_3_1_as_printed_has_no_adc():
    result = pads_api.run(pads_api.load_study("builtin:budget/table_3_1"))
    assert result.total.sigma_arcsec == pytest.approx(2.3225, abs=5e-4)
    assert result.rollup.node("sea_ssu_adc").sigma_rad == 0
    assert result.report_check.unknown == 0


def _leaf_study(tmp_path, leaf: str, system: bool = True) -> str:
    path = tmp_path / "leaf.yaml"
    path.write_text(
        "schema: pads-budget/1\n"
        + ("system: builtin:systems/pads_1977\n" if system else "")
        + "elements:\n  - {id: a, name: A, sigma: 1}\n"
        + f"  - {{id: b, name: B, model: error_source{leaf}}}\n"
    )
    return str(path)


@pytest.mark.parametrize(
    "leaf, system, fragments",
    [
        (
            ", error_source: no_such_source",
            True,
            [
                "leaf.yaml:5: elements[1].error_source: unknown error source 'no_such_source'",
                "(error sources with a budget formula: ssu_adc_quantization, strapdown_nea, "
                "strapdown_bias, strapdown_low_frequency)",
            ],
        ),
        (
            ", error_source: gyro_bias",
            True,
            [
                "elements[1].error_source: error source 'gyro_bias' declares no budget formula",
                "give the leaf a sigma or a model",
            ],
        ),
        ("", True, ["elements[1].error_source: "]),
        (", error_source: ssu_adc_quantization, adc_bits: 14", True, ["elements[1].adc_bits"]),
        (
            ", error_source: ssu_adc_quantization",
            False,
            [
                "node 'b' (error_source): ssu_adc_quantization reads its parameters from the "
                "study's system"
            ],
        ),
    ],
    ids=["unknown", "no-formula", "no-name", "extra-key", "no-system"],
)
def test_a_bad_error_source_leaf(pads, tmp_path, leaf, system, fragments):
    study = _leaf_study(tmp_path, leaf, system)
    before = tree_digest(tmp_path)
    one_line_error(pads("budget", study), 2, *fragments)
    assert not pads.runs()
    assert tree_digest(tmp_path) == before


def test_the_model_list_names_error_source(pads, tmp_path):
    study = tmp_path / "m.yaml"
    study.write_text(
        "schema: pads-budget/1\nelements:\n  - {id: a, name: A, model: no_such_model}\n"
    )
    one_line_error(
        pads("budget", str(study)), 2, "unknown model 'no_such_model'", "error_source, hardware)"
    )
    assert not pads.runs()
