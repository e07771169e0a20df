"""Shared fixtures: a CLI runner bound to a temporary study database, and for hostile input
a filled database, a world around it to protect, and the checks of a one-line error."""

from __future__ import annotations

import hashlib
import json
import os
import shutil
import subprocess
import sys
import time
from pathlib import Path

import pytest
from click.testing import CliRunner

from pads_cli.main import cli
from pads_models import cache

ROOT = Path(__file__).resolve().parents[1]
BASELINE = ROOT / "studies" / "budget" / "pads_baseline.yaml"
TABLE_3_1 = ROOT / "studies" / "budget" / "table_3_1.yaml"  # Computation at the report's 0.5


class Pads:
    """Runs ``pads`` in-process against one database folder."""

    def __init__(self, db: Path):
        self.db = db
        self.runner = CliRunner()

    def __call__(self, *args: str, db: bool = True):
        argv = list(args)
        if db and argv and argv[0] not in ("--help", "-h", "--version"):
            argv = self._with_db(argv)
        return self.runner.invoke(cli, argv, catch_exceptions=False)

    def _with_db(self, argv):
        if argv[0] == "runs" and len(argv) > 1:
            return argv[:2] + ["--db", str(self.db)] + argv[2:]
        return argv[:1] + ["--db", str(self.db)] + argv[1:]

    def json(self, *args: str) -> dict:
        result = self(*args, "--format", "json")
        assert result.exit_code == 0, result.stderr
        return json.loads(result.stdout)

    def runs(self) -> list[Path]:
        runs = self.db / "runs"
        return sorted(runs.iterdir()) if runs.exists() else []


@pytest.fixture
def pads(tmp_path) -> Pads:
    return Pads(tmp_path / "db")


@pytest.fixture
def xdg(tmp_path, monkeypatch) -> Path:
    """An empty XDG_CACHE_HOME of the test (its folder is the test's private tmp_path), the
    cache on."""
    base = tmp_path / "xdg"
    monkeypatch.setenv("XDG_CACHE_HOME", str(base))
    monkeypatch.delenv(cache.OFF, raising=False)
    return base


def run_process(*args: str, cwd=None, env=None, timeout=120) -> subprocess.CompletedProcess:
    """``pads`` as a real process (exit statuses, stderr, tracebacks as users see them)."""
    return subprocess.run(
        [sys.executable, "-m", "pads_cli", *args],
        capture_output=True,
        text=True,
        cwd=cwd,
        env=env,
        timeout=timeout,
    )


# --------------------------------------------------------------------------- hostile input


def tree_digest(root: Path) -> str:
    """A digest of every path, type, size and content under ``root`` (links not followed)."""
    h = hashlib.sha256()
    for path in sorted(root.rglob("*")):
        rel = str(path.relative_to(root)).encode()
        if path.is_symlink():
            h.update(b"L" + rel + os.readlink(path).encode())
        elif path.is_file():
            h.update(b"F" + rel + hashlib.sha256(path.read_bytes()).digest())
        else:
            h.update(b"D" + rel)
    return h.hexdigest()


def one_line_error(result, status: int = 2, *fragments: str) -> str:
    """The result of a CLI call is a clean one-line error with ``status``."""
    err = result.stderr.strip()
    assert result.exit_code == status, (result.exit_code, result.stdout, err)
    assert len(err.splitlines()) == 1, err
    assert err.startswith("pads: error: ") and "Traceback" not in err, err
    for fragment in fragments:
        assert fragment in err, err
    return err


@pytest.fixture(scope="session")
def filled(tmp_path_factory):
    """A database with a budget run and a small simulation, made once, copied fresh for each
    test by ``world``."""
    base = tmp_path_factory.mktemp("filled")
    pads = Pads(base / "db")
    assert pads("budget").exit_code == 0
    assert pads("simulate", "--runs", "2", "--duration", "20 min").exit_code == 0
    return base / "db"


@pytest.fixture
def world(tmp_path, filled):
    """tmp/db (a copy of the filled database) beside tmp/outside (files to protect)."""
    shutil.copytree(filled, tmp_path / "db")
    outside = tmp_path / "outside"
    outside.mkdir()
    (outside / "precious.txt").write_text("do not touch\n")
    (outside / "old").mkdir()
    (outside / "old" / "data.bin").write_bytes(b"\x00" * 100)
    past = time.time() - 10 * 86400
    for p in outside.rglob("*"):
        os.utime(p, (past, past))
    pads = Pads(tmp_path / "db")
    pads.root = tmp_path
    pads.outside = outside
    return pads
