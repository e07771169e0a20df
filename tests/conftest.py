"""Shared fixtures: a CLI runner bound to a temporary study database."""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

import pytest
from click.testing import CliRunner

from pads_cli.main import cli

ROOT = Path(__file__).resolve().parents[1]
BASELINE = ROOT / "studies" / "budget" / "pads_baseline.yaml"
TABLE_3_1 = ROOT / "studies" / "budget" / "table_3_1.yaml"     # Computation at the report's 0.5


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


def run_process(*args: str, cwd=None, env=None, timeout=120) -> subprocess.CompletedProcess:
    """``pads`` as a real process (exit statuses, stderr, tracebacks as users see them)."""
    return subprocess.run([sys.executable, "-m", "pads_cli", *args], capture_output=True,
                          text=True, cwd=cwd, env=env, timeout=timeout)
