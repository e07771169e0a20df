"""Text that a terminal or a file cannot take (issue 18): escape sequences in what pads prints
on stderr, and bytes that are not UTF-8 typed on the command line or given from Python."""

from __future__ import annotations

import json
import os
import subprocess
import sys

import pytest

import pads_models as pads
from pads_models.errors import StudyError

from .conftest import Pads


def _process(*args: str, cwd) -> subprocess.CompletedProcess:
    """``pads`` with raw bytes in its arguments (surrogate-escaped as Python decodes them)."""
    argv = [os.fsencode(a) for a in (sys.executable, "-m", "pads_cli", *args)]
    return subprocess.run(
        argv,
        capture_output=True,
        cwd=cwd,
        timeout=300,
        env={**os.environ, "PYTHONPATH": os.getcwd()},
    )


@pytest.mark.parametrize(
    "args",
    [
        ["budget", "--no-save", "--set", "nokey\x1b]0;pwned\x07=1"],
        ["budget", "no\x1b[2Jfile.yaml"],
        ["budget", "--no-save", "--set", "update_interval=5 m\x1b[31min"],
    ],
)
def test_an_error_never_sends_an_escape_sequence(tmp_path, args):
    proc = _process(*args, "--db", str(tmp_path / "db"), cwd=tmp_path)
    err = proc.stderr.decode()
    assert proc.returncode == 2 and "Traceback" not in err, err
    assert len(err.strip().splitlines()) == 1 and err.startswith("pads: error: ")
    assert "\x1b" not in err and "\x07" not in err and "\\x1b" in err
    assert not (tmp_path / "db").exists()


def test_a_newline_in_an_error_stays_on_one_line(tmp_path):
    proc = _process("budget", "no\nsuch.yaml", cwd=tmp_path)
    err = proc.stderr.decode()
    assert proc.returncode == 2 and err.count("\n") == 1 and "no\\nsuch.yaml" in err, err


@pytest.mark.parametrize(
    "args, fragment",
    [
        (["--set", "title=a\udc9bb"], "--set title: not UTF-8 text (character 8 is the byte"),
        (["--set", "description=\udcff"], "--set description: not UTF-8 text"),
    ],
)
def test_bytes_that_are_not_utf8_on_the_command_line(tmp_path, args, fragment):
    proc = _process("budget", *args, "--db", str(tmp_path / "db"), cwd=tmp_path)
    err = proc.stderr.decode()
    assert proc.returncode == 2 and "Traceback" not in err, err
    assert len(err.strip().splitlines()) == 1 and fragment in err, err
    assert not (tmp_path / "db").exists()


def test_bytes_that_are_not_utf8_from_python(tmp_path):
    study = {
        "schema": "pads-budget/1",
        "title": "x\udc80",
        "elements": [{"id": "a", "name": "A", "sigma": 1}],
    }
    with pytest.raises(StudyError, match=r"title: not UTF-8 text"):
        pads.load_study(study)
    with pytest.raises(StudyError, match=r"not UTF-8 text"):
        pads.load_study({**study, "title": "x", "elements": [{"id": "a", "name\udc80": "A"}]})
    base = pads.load_study("builtin:budget/pads_baseline")
    with pytest.raises(StudyError, match=r"not UTF-8 text"):
        pads.override(base, {"title": "\udc80"})


def test_a_name_with_an_escape_is_printed_escaped_in_a_notice(tmp_path):
    """Notices (stderr lines that are not errors) are printable too: a study's title in a
    sweep's note, say.  The budget's derived Computation row notes its cache; any notice
    carrying user text goes through the same function."""
    from click.testing import CliRunner

    from pads_cli.main import _notice

    runner = CliRunner()

    import click

    @click.command()
    def probe():
        _notice("title \x1b]0;x\x07")

    err = runner.invoke(probe).stderr
    assert "\x1b" not in err and "\\x1b]0;x\\x07" in err


def test_in_process_errors_are_escaped_too(tmp_path):
    result = Pads(tmp_path / "db")("budget", "no\x1b[2Jfile.yaml")
    assert result.exit_code == 2 and "\x1b" not in result.stderr
    assert "no\\x1b[2Jfile.yaml" in result.stderr


@pytest.mark.parametrize("title", ["A\nOBJECT_NAME = EVIL", "a\x1b]0;x\x07", "bidi \u202e"])
def test_a_title_is_one_line_of_printable_text(tmp_path, title):
    """A title lands in headers, file formats (an AEM's COMMENT) and terminals: a newline,
    an escape or a bidi override is refused at load, located, with nothing saved."""
    study = tmp_path / "t.yaml"
    study.write_text(
        "schema: pads-budget/1\nbase: builtin:budget/pads_baseline\ntitle: "
        + json.dumps(title)
        + "\n"
    )
    pads = Pads(tmp_path / "db")
    result = pads("budget", str(study))
    err = result.stderr.strip()
    assert result.exit_code == 2 and len(err.splitlines()) == 1, err
    assert "t.yaml:3: title: expected one line of printable text" in err
    assert not pads.db.exists()
    if "\n" not in title:  # a --set value is YAML: a plain newline folds into a space
        result = pads("budget", "--set", f"title={title}")
        assert result.exit_code == 2 and "(from --set title=" in result.stderr
