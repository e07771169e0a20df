"""Bad input: one line on stderr naming the file, key path and what was expected; exit 2;
no traceback; nothing written to the study database."""

import os
import textwrap

import pytest

from pads_models.study.builtin import builtin_names

from .conftest import BASELINE, run_process

GOOD = """\
schema: pads-budget/1
title: small
requirement: 3.6 arcsec
parameters:
  update_interval: 5 min
elements:
  - id: gyro
    name: Gyro
    allocation: 2.0
    children:
      - {id: bias, name: Bias, model: bias_over_interval, rate: 0.002 deg/hr,
         interval: $update_interval}
      - {id: noise, name: Noise, sigma: 0.9}
"""


def write(tmp_path, text, name="study.yaml"):
    path = tmp_path / name
    path.write_text(textwrap.dedent(text))
    return path


def assert_user_error(pads, result, *fragments):
    assert result.exit_code == 2, (result.stdout, result.stderr)
    err = result.stderr.strip()
    assert len(err.splitlines()) == 1, err
    assert err.startswith("pads: error: ")
    assert "Traceback" not in err
    for fragment in fragments:
        assert fragment in err, err
    assert result.stdout == ""
    assert not pads.db.exists(), "nothing may be written to the study database"


def test_the_good_study_runs(pads, tmp_path):
    doc = pads.json("budget", str(write(tmp_path, GOOD)))
    assert doc["total"]["sigma_arcsec"] == pytest.approx((0.6**2 + 0.9**2) ** 0.5)
    assert len(pads.runs()) == 1


@pytest.mark.parametrize(
    "old, new, fragments",
    [
        ("title: small", "title: [unclosed", ["malformed YAML", "flow sequence at line 2"]),
        ("title: small", "title: small\ncolour: red", ["study.yaml:3:", "unknown key 'colour'"]),
        (
            "allocation: 2.0",
            "alocation: 2.0",
            ["elements[0].alocation", "unknown key", "did you mean 'allocation'"],
        ),
        ("    name: Gyro\n", "", ["elements[0].name", "missing required key 'name'"]),
        (
            "interval: $update_interval",
            "interval: 5 deg",
            ["elements[0].children[0].interval", "expected a time", "'deg' is an angle"],
        ),
        ("rate: 0.002 deg/hr", "rate: 0.002 deg/hr^2", ["children[0].rate", "expected a rate"]),
        ("sigma: 0.9", "sigma: true", ["children[1].sigma: expected a number, not true"]),
        ("title: small", "title: yes", ["title: expected text, not true (YAML reads yes/no"]),
        ("allocation: 2.0", "allocation: no", ["elements[0].allocation: expected a number, not "]),
        (
            "{id: noise, name: Noise, sigma: 0.9}",
            "{id: noise, name: Noise, model: voltage_offsets, terms: [{gain: 1, offset: 1 mV}, "
            "{gain: off, offset: 1 mV}], scale_factor: 1 mV/arcsec}",
            ["children[1].terms[1].gain: expected a number, not false"],
        ),
        ("sigma: 0.9", "sigma: -0.9", ["elements[0].children[1].sigma", "non-negative sigma"]),
        ("rate: 0.002 deg/hr", "rate: -0.002 deg/hr", ["children[0].rate", "non-negative rate"]),
        (
            "model: bias_over_interval",
            "model: bias_over_lunch",
            ["elements[0].children[0]", "unknown model 'bias_over_lunch'"],
        ),
        (
            "sigma: 0.9",
            "sigma: 0.9, model: quantization_lsb",
            ["children[1]", "exactly one of 'children', 'sigma' or 'model'"],
        ),
        ("$update_interval", "$update_intervall", ["unknown parameter '$update_intervall'"]),
        ("id: noise", "id: bias", ["elements", "duplicate node id 'bias'"]),
        ("title: small", "title: small\ntitle: again", ["study.yaml:3:", "duplicate key 'title'"]),
        (
            "schema: pads-budget/1",
            "schema: pads-servo/1",
            ["schema", "pads-servo/1 study", "pads servo-design"],
        ),
        ("schema: pads-budget/1", "schema: pads-budget/7", ["unsupported version"]),
        ("schema: pads-budget/1", "schema: budget", ["expected 'pads-<kind>/<version>'"]),
        ("schema: pads-budget/1\n", "", ["missing 'schema:' line"]),
        ("requirement: 3.6 arcsec", "requirement: 3.6", ["requirement", "add a unit"]),
        ("combine", "combine", []),
    ],
)
def test_malformed_studies(pads, tmp_path, old, new, fragments):
    text = (
        GOOD.replace(old, new, 1)
        if old != "combine"
        else GOOD.replace("    allocation: 2.0\n", "    allocation: 2.0\n    combine: quadratic\n")
    )
    if old == "combine":
        fragments = ["elements[0].combine", "expected 'rss' or 'linear'", "'quadratic'"]
    assert text != GOOD
    path = write(tmp_path, text)
    assert_user_error(pads, pads("budget", str(path)), str(path), *fragments)


def test_model_with_both_alternatives(pads, tmp_path):
    path = write(
        tmp_path,
        GOOD.replace(
            "{id: noise, name: Noise, sigma: 0.9}",
            "{id: sf, name: SF, model: scale_factor, ratio: 100 ppm, rotation: 1 deg, "
            "rate: 0.005 deg/s, interval: 5 min}",
        ),
    )
    assert_user_error(
        pads,
        pads("budget", str(path)),
        "elements[0].children[1]",
        "exactly one of 'rotation' or 'rate'+'interval'",
    )


@pytest.mark.parametrize(
    "content, fragment",
    [
        (b"", "empty study file"),
        (b"   \n# only a comment\n", "empty study file"),
        (b"\x89PNG\r\n\x1a\n\x00\x00", "binary content"),
        (b"schema: pads-budget/1\ntitle: \xff\xfe\n", "not UTF-8"),
        (b"- just\n- a list\n", "expected a mapping of keys at the top level"),
    ],
)
def test_unreadable_files(pads, tmp_path, content, fragment):
    path = tmp_path / "bad.yaml"
    path.write_bytes(content)
    assert_user_error(pads, pads("budget", str(path)), str(path), fragment)


def test_missing_file_and_directory(pads, tmp_path):
    assert_user_error(pads, pads("budget", str(tmp_path / "nope.yaml")), "no such study file")
    assert_user_error(pads, pads("budget", str(tmp_path)), "is a directory")


@pytest.mark.skipif(os.geteuid() == 0, reason="root reads any file")
def test_permission_denied(pads, tmp_path):
    path = write(tmp_path, GOOD)
    path.chmod(0)
    assert_user_error(pads, pads("budget", str(path)), "permission denied")


@pytest.mark.parametrize(
    "override, fragments",
    [
        ("update_interval=5 deg", ["--set update_interval=5 deg", "expected a time"]),
        ("colour=red", ["unknown key 'colour'", "--set colour=red"]),
        ("elements.gyro.children.bias.rat=1 deg/hr", ["unknown key 'rat'"]),
        ("elements.gyro.kids.x=1", ["--set elements.gyro.kids.x", "no key 'kids'"]),
        ("elements.7.name=x", ["no item '7'"]),
        ("update_intervall=5 min", ["unknown key 'update_intervall'"]),
        ("noequals", ["--set expects NAME=VALUE"]),
        ("bias.sigma=0.5", ["exactly one of"]),
    ],
)
def test_bad_overrides(pads, tmp_path, override, fragments):
    path = write(tmp_path, GOOD)
    assert_user_error(pads, pads("budget", str(path), "--set", override), *fragments)


@pytest.mark.parametrize(
    "spec, fragment",
    [
        ("update_interval", "NAME=START:STOP:N"),
        ("update_interval=1 min:20 min:x", "expected START:STOP:N"),
        ("update_interval=1 min:20 deg:5", "units of one kind"),
        ("update_interval=1 min:20 min:1", "N must be between"),
        ("update_interval=1 deg:20 deg:5", "expected a time"),
    ],
)
def test_bad_sweeps(pads, tmp_path, spec, fragment):
    path = write(tmp_path, GOOD)
    assert_user_error(pads, pads("budget", str(path), "--sweep", spec), fragment)


def test_base_errors(pads, tmp_path):
    write(tmp_path, GOOD, "base.yaml")
    child = write(
        tmp_path,
        "schema: pads-budget/1\nbase: base.yaml\nreplace:\n  - {id: nothere, name: x, sigma: 1}\n",
    )
    assert_user_error(pads, pads("budget", str(child)), "replace[0].id", "no single node")
    missing = write(tmp_path, "schema: pads-budget/1\nbase: gone.yaml\n", "m.yaml")
    assert_user_error(pads, pads("budget", str(missing)), "gone.yaml", "no such study file")


def test_real_process_has_no_traceback_and_exit_2(tmp_path):
    path = write(tmp_path, GOOD.replace("sigma: 0.9", "sigma: -1"))
    proc = run_process("budget", str(path), "--db", str(tmp_path / "db"))
    assert proc.returncode == 2
    assert proc.stderr.count("\n") == 1 and "Traceback" not in proc.stderr
    assert proc.stdout == ""
    assert not (tmp_path / "db").exists()


def test_json_format_errors_keep_stdout_empty(pads, tmp_path):
    path = write(tmp_path, GOOD.replace("sigma: 0.9", "sigma: fast"))
    assert_user_error(pads, pads("budget", str(path), "--format", "json"), "sigma")


@pytest.mark.parametrize("name", builtin_names())
def test_every_built_in_study_is_valid(name):
    """Each shipped study loads and validates, with its sweep and expectations parsed, and
    says which kind it is (the baseline among them)."""
    import pads_models as pads

    study = pads.load_study(f"builtin:{name}")
    assert study.kind and study.model is not None
    assert name.split("/")[0] in (
        "budget",
        "availability",
        "servo",
        "simulate",
        "covariance",
        "flight_software",
    )


def test_unreadable_file(pads, tmp_path, monkeypatch):
    """Permission errors (root reads everything, so the failure is injected)."""
    path = write(tmp_path, GOOD)
    real = type(path).read_bytes

    def deny(self):
        if self == path:
            raise PermissionError(13, "Permission denied")
        return real(self)

    monkeypatch.setattr(type(path), "read_bytes", deny)
    assert_user_error(pads, pads("budget", str(path)), str(path), "permission denied")


def test_loaded_documents_pickle_for_worker_processes():
    import pickle

    from pads_models.study.loader import load_study

    study = load_study(BASELINE, "budget")
    again = pickle.loads(pickle.dumps(study.document))
    assert again == study.document
    value = again["elements"][2]["reported"]["sigma"]
    assert value == 1.25 and value.text == "1.25"


@pytest.mark.parametrize(
    "old, new, fragment",
    [
        ("sigma: 0.9", "sigma: .nan", "finite"),
        ("sigma: 0.9", "sigma: .inf", "finite"),
        ("title: small", "title: small\n[a, b]: 1", "a key must be text"),
        (
            "{id: noise, name: Noise, sigma: 0.9}",
            "{id: noise, name: Noise, model: random_walk_over_interval, sigma_ref: 1 arcsec, "
            "interval_ref: 0 s, interval: 5 min}",
            "positive",
        ),
        (
            "{id: noise, name: Noise, sigma: 0.9}",
            "{id: noise, name: Noise, model: voltage_offsets, terms: [{gain: 1, offset: 1 mV}], "
            "scale_factor: 0 mV/arcsec}",
            "positive",
        ),
    ],
)
def test_non_finite_zero_and_unhashable_inputs(pads, tmp_path, old, new, fragment):
    assert_user_error(pads, pads("budget", str(write(tmp_path, GOOD.replace(old, new)))), fragment)
