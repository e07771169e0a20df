#!/usr/bin/env python3
"""Set up and run pads from a fresh checkout that has only python3.

    python3 scripts/dev.py run [PADS ARGS...]    create .venv, install, run the main job: the
                                                 report's analyses on the built-in studies
                                                 (or `pads PADS ARGS...`)
    python3 scripts/dev.py test [PYTEST ARGS...] create .venv, install, run the test suite, the
                                                 regression of the report's studies, then the
                                                 wheel check (the built wheel installed in a
                                                 fresh venv, run from an empty folder)

The virtual environment is (re)installed only when pyproject.toml or constraints.txt change.
"""

from __future__ import annotations

import hashlib
import os
import subprocess
import sys
import tempfile
import venv
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
VENV = ROOT / ".venv"
BIN = VENV / ("Scripts" if os.name == "nt" else "bin")
STAMP = VENV / ".pads-installed"
MAIN_JOB = [["budget"], ["availability", "builtin:availability/geo_table_3_5"],
            ["servo-design"], ["simulate"]]
# what an installed wheel must run from an empty folder (the issue-11 wheel check)
WHEEL_COMMANDS = [["budget"], ["availability", "--orbit", "leo-sso", "--duration", "1d"],
                  ["servo-design", "--analysis", "tables"], ["simulate", "--runs", "2"]]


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


def wheel_check() -> int:
    """Build the wheel, install it with the constraints into a fresh venv and run the main
    commands there from an empty folder: the product works outside the checkout."""
    print("\n$ wheel check: build, install in a fresh venv, run from an empty folder",
          file=sys.stderr, flush=True)
    with tempfile.TemporaryDirectory(prefix="pads-wheel-") as tmp:
        tmp = Path(tmp)
        pip = [str(BIN / "python"), "-m", "pip", "--disable-pip-version-check", "-q"]
        subprocess.run(pip + ["wheel", "--no-deps", "-w", str(tmp / "dist"), str(ROOT)],
                       check=True)
        wheel = next((tmp / "dist").glob("pads_attitude-*.whl"))
        venv.EnvBuilder(with_pip=True).create(tmp / "venv")
        bin_dir = tmp / "venv" / ("Scripts" if os.name == "nt" else "bin")
        subprocess.run([str(bin_dir / "python"), "-m", "pip", "install", "-q",
                        "--disable-pip-version-check", "-c", str(ROOT / "constraints.txt"),
                        str(wheel)], check=True)
        empty = tmp / "empty"
        empty.mkdir()
        env = {k: v for k, v in os.environ.items() if k not in ("PYTHONPATH", "PADS_DB")}
        for args in WHEEL_COMMANDS:
            proc = subprocess.run([str(bin_dir / "pads"), *args], cwd=empty, env=env,
                                  capture_output=True, text=True)
            ok = proc.returncode == 0 and "Traceback" not in proc.stderr
            print(f"  pads {' '.join(args)}: {'ok' if ok else 'FAILED'}", file=sys.stderr)
            if not ok:
                print(proc.stdout[-2000:] + proc.stderr[-2000:], file=sys.stderr)
                return 1
        runs = list((empty / "pads-results" / "runs").iterdir())
        if len(runs) != len(WHEEL_COMMANDS):
            print(f"  expected {len(WHEEL_COMMANDS)} saved runs, found {len(runs)}",
                  file=sys.stderr)
            return 1
    return 0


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
        code = subprocess.run([str(BIN / "pads"), "regress", "--junit", "regress-junit.xml"],
                              cwd=ROOT).returncode
        return code or wheel_check()
    for args in [argv[1:]] if argv[1:] else MAIN_JOB:
        print(f"\n$ pads {' '.join(args)}", file=sys.stderr, flush=True)
        code = subprocess.run([str(BIN / "pads")] + args, cwd=ROOT).returncode
        if code:
            return code
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
