"""The strapdown tracker's budget formulas (issue 20 item 4): the typical frame's closed form
against the Shuster-Oh covariance of random frames, the leaves of
studies/budget/modern_smallsat.yaml equal to the formulas, a what-if through the system, and
a gimballed budget refused on a strapdown system (and the other way round)."""

from __future__ import annotations

import json
import math

import numpy as np
import pytest

import pads_models as pads_api
from pads_models import sources
from pads_models.hardware.strapdown import solution_covariance
from pads_models.sources.strapdown import typical_frame_information, worst_pads_axis
from pads_models.units import ARCSEC_PER_RAD

from .conftest import ROOT, one_line_error, tree_digest

STUDY = ROOT / "studies/budget/modern_smallsat.yaml"
BASELINE = ROOT / "studies/budget/pads_baseline.yaml"


def random_frames(n_frames: int, n_stars: int, half_field_rad: float, seed: int) -> np.ndarray:
    """Star directions (n_frames, n_stars, 3), tracker axes, uniform over the circular field
    about the boresight (the second axis): cos(theta) uniform on [cos rho, 1]."""
    rng = np.random.default_rng(seed)
    u = rng.uniform(math.cos(half_field_rad), 1.0, (n_frames, n_stars))
    phi = rng.uniform(0.0, 2 * math.pi, (n_frames, n_stars))
    s = np.sqrt(1.0 - u * u)
    return np.stack([s * np.cos(phi), u, s * np.sin(phi)], -1)


@pytest.mark.parametrize("n_stars", [3, 10, 50])
@pytest.mark.parametrize("half_field_deg", [5.5, 10.0, 30.0])
def test_the_closed_form_is_the_mean_information_of_random_frames(n_stars, half_field_deg):
    rho = math.radians(half_field_deg)
    b = random_frames(20000, n_stars, rho, seed=n_stars)
    information = np.linalg.inv(solution_covariance(b, np.ones(b.shape[:2]))).mean(0)
    closed = typical_frame_information(n_stars, rho)
    assert np.allclose(np.diag(information), np.diag(closed), rtol=0.02)
    assert np.abs(information - np.diag(np.diag(information))).max() < 0.02 * closed.max()


@pytest.mark.parametrize("half_field_deg", [5.5, 30.0])
def test_its_inverse_is_the_mean_covariance_of_many_star_frames(half_field_deg):
    """The mean of the frames' covariances is the inverse of the mean information to 2 % at
    a hundred stars; at ten (the budget's typical frame) Jensen's inequality makes it larger:
    about 6 % across and 17 % about the boresight, in variance (docs/budget.md)."""
    rho = math.radians(half_field_deg)
    for n, low, high in [(100, 1.0, 1.02), (10, 1.03, 1.22)]:
        b = random_frames(20000, n, rho, seed=n)
        mean = solution_covariance(b, np.ones(b.shape[:2])).mean(0)
        ratio = np.diag(mean) / np.diag(np.linalg.inv(typical_frame_information(n, rho)))
        assert np.all((low <= ratio) & (ratio <= high)), (n, ratio)


def test_a_small_field_and_the_limits():
    """1 - cos rho is computed without cancellation; a hemisphere gives s = 2/3."""
    tiny = typical_frame_information(1, 1e-6)
    assert tiny[1, 1] == pytest.approx(1e-12 / 2, rel=1e-6)
    assert np.diag(typical_frame_information(4, math.pi / 2)) == pytest.approx(
        [4 * 2 / 3, 4 * 2 / 3, 4 * 2 / 3]
    )


def test_the_projection_takes_the_worst_pads_axis():
    boresight, outer = (0.0, -math.sqrt(0.5), -math.sqrt(0.5)), (1.0, 0.0, 0.0)
    sigma, axis = worst_pads_axis([1.0, 9.0, 1.0], boresight, outer)
    assert sigma == pytest.approx(math.sqrt(5.0)) and axis == "worst PADS axis y"
    sigma, axis = worst_pads_axis([4.0, 1.0, 1.0], (0.0, -1.0, 0.0), outer)
    assert sigma == pytest.approx(2.0) and axis == "worst PADS axis x"


def _nodes(elements):
    for node in elements:
        yield node
        yield from _nodes(node.get("children", []))


def _json(out) -> dict:
    assert out.exit_code == 0, out.stderr
    doc = json.loads(out.stdout)  # one JSON object
    return {n["id"]: n for n in _nodes(doc["elements"])} | {"total": doc["total"]}


def test_the_leaves_are_the_formulas_of_the_system():
    system = pads_api.load_study(str(STUDY)).system.model
    sd, tracker = system.tracker.strapdown, system.tracker
    mount = (tracker.boresight, tracker.outer_axis)
    result = pads_api.run(pads_api.load_study(str(STUDY)))
    leaf = {
        n: result.rollup.node(n).sigma_rad for n in ("sta_nea", "sta_bias", "sta_low_frequency")
    }
    P = sd.star_nea**2 / typical_frame_information(sd.max_stars, sd.half_field).diagonal()
    assert leaf["sta_nea"] == pytest.approx(worst_pads_axis(P, *mount)[0], rel=1e-12)
    # 10 arcsec / sqrt(10) over 5.5 deg: 3.166 across, 46.64 about; PADS y is 45 deg from both
    assert math.sqrt(P[0]) * ARCSEC_PER_RAD == pytest.approx(3.166, abs=5e-4)
    assert math.sqrt(P[1]) * ARCSEC_PER_RAD == pytest.approx(46.64, abs=5e-3)
    assert leaf["sta_nea"] == pytest.approx(math.sqrt((P[0] + P[1]) / 2), rel=1e-9)
    bias = np.square(sd.bias)
    assert leaf["sta_bias"] == pytest.approx(math.sqrt((bias[1] + bias[2]) / 2), rel=1e-12)
    assert leaf["sta_bias"] * ARCSEC_PER_RAD == pytest.approx(7.3824, abs=5e-4)
    lf = np.square(sd.low_frequency)
    assert leaf["sta_low_frequency"] == pytest.approx(math.sqrt((lf[1] + lf[2]) / 2), rel=1e-12)
    for name, node in [
        ("strapdown_nea", "sta_nea"),
        ("strapdown_bias", "sta_bias"),
        ("strapdown_low_frequency", "sta_low_frequency"),
    ]:
        assert sources.by_name(name).budget_id == node
        assert result.rollup.node(node).basis.startswith(f"error_source {name}: ")
        assert "worst PADS axis y" in result.rollup.node(node).basis


def test_the_budget_as_json_and_a_what_if_of_the_nea(pads):
    nodes = _json(pads("budget", str(STUDY), "--no-save", "--format", "json"))
    assert nodes["sta_nea"]["sigma_arcsec"] == pytest.approx(33.057, abs=5e-3)
    assert nodes["total"]["sigma_arcsec"] == pytest.approx(44.925, abs=5e-3)
    assert nodes["gra_random_drift"]["sigma_arcsec"] == pytest.approx(9 * math.sqrt(10), rel=1e-6)
    assert nodes["gra_scale_factor"]["sigma_arcsec"] == pytest.approx(500e-6 * 0.62 * 3600)
    assert nodes["gra_ia_alignment"]["sigma_arcsec"] == pytest.approx(1e-3 * 0.62 * 3600)
    set_nea = "system.tracker.strapdown.star_nea=20 arcsec"
    twice = _json(pads("budget", str(STUDY), "--no-save", "--format", "json", "--set", set_nea))
    assert twice["sta_nea"]["sigma_arcsec"] == pytest.approx(
        2 * nodes["sta_nea"]["sigma_arcsec"], rel=1e-12
    )
    assert twice["total"]["sigma_arcsec"] ** 2 - nodes["total"]["sigma_arcsec"] ** 2 == (
        pytest.approx(3 * nodes["sta_nea"]["sigma_arcsec"] ** 2, rel=1e-9)
    )
    more = _json(
        pads(
            "budget",
            str(STUDY),
            "--no-save",
            "--format",
            "json",
            "--set",
            "system.tracker.strapdown.max_stars=40",
        )
    )
    assert more["sta_nea"]["sigma_arcsec"] == pytest.approx(
        nodes["sta_nea"]["sigma_arcsec"] / 2, rel=1e-12
    )
    assert more["total"]["sigma_arcsec"] < nodes["total"]["sigma_arcsec"]


def test_a_mount_along_the_boresight_moves_the_worst_axis(pads, tmp_path):
    system = tmp_path / "along.yaml"
    system.write_text(
        "schema: pads-system/1\nbase: builtin:systems/modern_smallsat\n"
        "tracker:\n  boresight: [0, -1, 0]\n  outer_axis: [1, 0, 0]\n"
    )
    nodes = _json(
        pads("budget", str(STUDY), "--no-save", "--format", "json", "--system", str(system))
    )
    # the boresight along PADS -y: the about-boresight error is all on y
    assert nodes["sta_bias"]["sigma_arcsec"] == pytest.approx(10.0, rel=1e-9)
    assert nodes["sta_nea"]["sigma_arcsec"] == pytest.approx(46.64, abs=5e-3)


@pytest.mark.parametrize(
    "study, system, fragments",
    [
        (
            BASELINE,
            "builtin:systems/modern_smallsat",
            [
                "pads_baseline.yaml:38: elements[0].children[0].children[0].leaf: "
                "ssu_electronic_bias is a gimballed tracker's hardware leaf and the study's "
                "system has a strapdown tracker",
                "use a strapdown tracker's budget, e.g. builtin:budget/modern_smallsat",
            ],
        ),
        (
            STUDY,
            "builtin:systems/pads_1977",
            [
                "modern_smallsat.yaml:32: elements[0].children[0].error_source: strapdown_nea is "
                "a strapdown tracker's error source and the study's system has a gimballed "
                "tracker",
                "e.g. builtin:budget/pads_baseline",
            ],
        ),
    ],
    ids=["gimballed-tree-strapdown-system", "strapdown-tree-gimballed-system"],
)
def test_a_tree_of_the_other_tracker_is_refused(pads, tmp_path, study, system, fragments):
    before = tree_digest(tmp_path)
    one_line_error(pads("budget", str(study), "--system", system), 2, *fragments)
    assert not pads.runs()
    assert tree_digest(tmp_path) == before


def test_a_fully_written_strapdown_system_is_refused_too(pads, tmp_path):
    """A system that writes every gimballed value (based on pads_1977) but a strapdown
    tracker: the budget's SSU A/D leaf is a gimballed tracker's source."""
    system = tmp_path / "sd.yaml"
    system.write_text(
        "schema: pads-system/1\nbase: builtin:systems/pads_1977\ntracker:\n  type: strapdown\n"
    )
    study = tmp_path / "b.yaml"
    study.write_text(
        "schema: pads-budget/1\nsystem: sd.yaml\nelements:\n"
        "  - {id: adc, name: ADC, model: error_source, error_source: ssu_adc_quantization}\n"
    )
    one_line_error(
        pads("budget", str(study)),
        2,
        "b.yaml:4: elements[0].error_source: ssu_adc_quantization is a gimballed tracker's "
        "error source",
        "builtin:budget/modern_smallsat",
    )
    assert not pads.runs()


def test_the_budget_keys_are_in_the_modern_system():
    system = pads_api.load_study(str(STUDY)).system
    for name in ("strapdown_nea", "strapdown_bias", "strapdown_low_frequency"):
        for key in sources.by_name(name).budget_study_keys:
            system.value(key)  # written by the system file (KeyError if not)
