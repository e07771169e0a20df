#!/usr/bin/env python3
"""Set up and run pads from a fresh checkout that has only python3.

    python3 scripts/dev.py run [PADS ARGS...]    create .venv, install, run the main job: the
                                                 report's analyses on the built-in studies
                                                 (or `pads PADS ARGS...`)
    python3 scripts/dev.py test [PYTEST ARGS...] create .venv, install, run the test suite, then
                                                 the regression of the report's studies

The virtual environment is (re)installed only when pyproject.toml or constraints.txt change.
"""

from __future__ import annotations

import hashlib
import os
import subprocess
import sys
import venv
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
VENV = ROOT / ".venv"
BIN = VENV / ("Scripts" if os.name == "nt" else "bin")
STAMP = VENV / ".pads-installed"
MAIN_JOB = [["budget"], ["availability", "--catalog", "table-3-5"], ["servo-design"],
            ["simulate"]]


def _fingerprint() -> str:
    digest = hashlib.sha256()
    for name in ("pyproject.toml", "constraints.txt"):
        digest.update((ROOT / name).read_bytes())
    return digest.hexdigest()


def ensure_venv() -> None:
    if not (BIN / "python").exists():
        print(f"creating {VENV}", file=sys.stderr)
        venv.EnvBuilder(with_pip=True).create(VENV)
    if STAMP.exists() and STAMP.read_text() == _fingerprint():
        return
    print("installing pads and its dependencies (first run only)", file=sys.stderr)
    pip = [str(BIN / "python"), "-m", "pip", "install", "--disable-pip-version-check", "-q"]
    subprocess.run(pip + ["-c", str(ROOT / "constraints.txt"), "-e", f"{ROOT}[test]"],
                   check=True)
    STAMP.write_text(_fingerprint())


def main(argv: list[str]) -> int:
    if not argv or argv[0] not in ("run", "test"):
        print(__doc__, file=sys.stderr)
        return 2
    ensure_venv()
    if argv[0] == "test":
        code = subprocess.run([str(BIN / "python"), "-m", "pytest"] + argv[1:],
                              cwd=ROOT).returncode
        if code or argv[1:]:
            return code
        print("\n$ pads regress --junit regress-junit.xml", file=sys.stderr, flush=True)
        return subprocess.run([str(BIN / "pads"), "regress", "--junit", "regress-junit.xml"],
                              cwd=ROOT).returncode
    for args in [argv[1:]] if argv[1:] else MAIN_JOB:
        print(f"\n$ pads {' '.join(args)}", file=sys.stderr, flush=True)
        code = subprocess.run([str(BIN / "pads")] + args, cwd=ROOT).returncode
        if code:
            return code
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
