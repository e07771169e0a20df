"""The code's style is held by a tool, not by a reader: ruff's linter (pycodestyle, pyflakes,
bugbear, import order) and its formatter, at 100 columns (``[tool.ruff]`` in pyproject.toml),
over every Python file of the checkout.  A failure names the file and line; ``ruff format .``
and ``ruff check --fix .`` repair most."""

from __future__ import annotations

import subprocess
import sys

from .conftest import ROOT


def _ruff(*args: str) -> subprocess.CompletedProcess:
    return subprocess.run(
        [sys.executable, "-m", "ruff", *args], cwd=ROOT, capture_output=True, text=True, timeout=300
    )


def test_the_linter_finds_nothing():
    proc = _ruff("check", "--output-format", "concise", ".")
    assert proc.returncode == 0, proc.stdout + proc.stderr


def test_the_code_is_as_the_formatter_writes_it():
    proc = _ruff("format", "--check", ".")
    assert proc.returncode == 0, proc.stdout + proc.stderr
