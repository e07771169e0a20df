"""``pads regress``: the report's studies pass, a perturbed model fails, and the report and
baseline machinery behave."""

import json
import textwrap
import xml.etree.ElementTree as ET

import pytest

from .conftest import ROOT
from .test_study_errors import assert_user_error


def test_report_studies_pass_with_a_junit_report(pads, tmp_path):
    """A subset here; `python3 scripts/dev.py test` (and CI) runs every study after the
    unit tests."""
    junit = tmp_path / "regress.xml"
    result = pads(
        "regress",
        str(ROOT / "studies" / "budget"),
        str(ROOT / "studies" / "simulate" / "geo_baseline.yaml"),
        "--junit",
        str(junit),
        db=False,
    )
    assert result.exit_code == 0, result.stdout[-3000:]
    assert " 0 failed" in result.stdout
    tree = ET.parse(junit).getroot()
    assert tree.get("failures") == "0" and int(tree.get("tests")) > 25
    suites = {s.get("name") for s in tree}
    assert {
        "studies/budget/pads_baseline.yaml",
        "studies/budget/pads_as_reported.yaml",
        "studies/simulate/geo_baseline.yaml",
    } <= suites


def test_a_perturbed_budget_model_fails(pads, monkeypatch, tmp_path):
    from pads_models.analyses import error_models

    real = error_models.bias_over_interval_rad
    monkeypatch.setattr(
        error_models, "bias_over_interval_rad", lambda *a, **k: 1.05 * real(*a, **k)
    )
    junit = tmp_path / "regress.xml"
    result = pads("regress", str(ROOT / "studies" / "budget"), "--junit", str(junit), db=False)
    assert result.exit_code == 1
    assert "FAIL  studies/budget/pads_baseline.yaml  gra_bias.sigma_arcsec" in result.stdout
    failures = [
        c.get("name") for s in ET.parse(junit).getroot() for c in s if c.find("failure") is not None
    ]
    assert "gra_random_drift.sigma_arcsec" in failures and "total.sigma_arcsec" in failures


def test_a_perturbed_simulation_fails_against_its_baseline(pads, monkeypatch):
    from pads_models.flight import kalman

    real = kalman.update
    monkeypatch.setattr(
        kalman, "update", lambda P, H, R, r, *args, **kw: real(P, H, R * 1.5, r, *args, **kw)
    )
    result = pads("regress", str(ROOT / "studies" / "simulate" / "geo_baseline.yaml"), db=False)
    assert result.exit_code == 1
    assert "FAIL  studies/simulate/geo_baseline.yaml  metrics.nees_mean" in result.stdout


def study(tmp_path, expectations: str):
    path = tmp_path / "mine.yaml"
    path.write_text(
        f"schema: pads-budget/1\nbase: {ROOT / 'studies/budget/table_3_1.yaml'}"
        "\n" + textwrap.dedent(expectations)
    )
    return path


def test_baselines_are_written_on_request_and_then_checked(pads, tmp_path):
    path = study(
        tmp_path,
        """\
        expectations:
          metrics:
            - {path: total.sigma_arcsec, baseline: true, rel_tolerance: 1.0e-9}
            - {path: gra.sigma_arcsec, at_most: 2.0, source: allocation}
        """,
    )
    first = pads("regress", str(path), db=False)
    assert first.exit_code == 1 and "no accepted baseline" in first.stdout
    assert pads("regress", str(path), "--update-baselines", db=False).exit_code == 0
    baseline = json.loads(path.with_suffix(".baseline.json").read_text())
    assert baseline["values"]["total.sigma_arcsec"] == pytest.approx(2.32255, abs=1e-5)
    again = pads.json("regress", str(path))
    assert again["failed"] == 0 and again["passed"] == 2


def test_expectations_do_not_change_the_study_sha(pads, tmp_path):
    path = study(tmp_path, "expectations:\n  metrics:\n    - {path: x, at_most: 1}\n")
    plain = tmp_path / "plain.yaml"
    plain.write_text(f"schema: pads-budget/1\nbase: {ROOT / 'studies/budget/table_3_1.yaml'}\n")
    from pads_models.study.loader import load_study

    assert load_study(path, "budget").sha256 == load_study(plain, "budget").sha256


@pytest.mark.parametrize(
    "body, fragment",
    [
        ("expectations:\n  metrics:\n    - {path: x, value: 1}\n", "tolerance"),
        (
            "expectations:\n  metrics:\n    - {path: x, value: 1, baseline: true, tolerance: 1}\n",
            "exactly one reference",
        ),
        ("expectations:\n  metrics: []\n", "expectations.metrics"),
        ("expectations:\n  metrics:\n    - {path: x, at_most: 1, tolerance: 1}\n", "no tolerance"),
        ("expectations:\n  metric:\n    - {path: x, at_most: 1}\n", "expectations.metric"),
    ],
)
def test_malformed_expectations(pads, tmp_path, body, fragment):
    assert_user_error(pads, pads("regress", str(study(tmp_path, body)), db=False), fragment)


def test_a_missing_result_is_a_failure_not_a_crash(pads, tmp_path):
    path = study(tmp_path, "expectations:\n  metrics:\n    - {path: nowhere.x, at_most: 1}\n")
    result = pads("regress", str(path), db=False)
    assert result.exit_code == 1 and "no such numeric result" in result.stdout


def test_no_studies_is_a_user_error(pads, tmp_path):
    (tmp_path / "empty").mkdir()
    assert_user_error(
        pads, pads("regress", str(tmp_path / "empty"), db=False), "no study with expectations"
    )
