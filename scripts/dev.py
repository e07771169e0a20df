#!/usr/bin/env python3
"""Set up and run pads from a fresh checkout that has only python3.

    python3 scripts/dev.py run [PADS ARGS...]    create .venv, install, run the main job: the
                                                 report's analyses on the built-in studies
                                                 (or `pads PADS ARGS...`)
    python3 scripts/dev.py test                  create .venv, install, and run every stage,
                                                 each even if one before failed: the test suite
                                                 (skip reasons shown), the regression of the
                                                 report's studies, the wheel check (the built
                                                 wheel installed in a fresh venv, run from an
                                                 empty folder); a summary line per stage; exit
                                                 status 1 if any failed
    python3 scripts/dev.py test PYTEST ARGS...   create .venv, install, run pytest ARGS only

The virtual environment is (re)installed only when pyproject.toml or constraints.txt change;
the kernels are compiled ahead of time when missing or changed (python -m pads_models.jit_compile).
"""

from __future__ import annotations

import hashlib
import os
import shlex
import subprocess
import sys
import tempfile
import time
import venv
from pathlib import Path
from typing import Callable

ROOT = Path(__file__).resolve().parents[1]
VENV = ROOT / ".venv"
BIN = VENV / ("Scripts" if os.name == "nt" else "bin")
STAMP = VENV / ".pads-installed"
MAIN_JOB = [
    ["budget"],
    ["availability", "builtin:availability/geo_table_3_5"],
    ["servo-design"],
    ["simulate"],
]
# what an installed wheel must run from an empty folder (the wheel check); each saves a run
WHEEL_COMMANDS = [
    ["budget"],
    ["availability", "--orbit", "leo-sso", "--duration", "1d"],
    ["servo-design", "--analysis", "tables"],
    ["simulate", "--runs", "2"],
    ["simulate", "on_builtin.yaml"],
]
# what it must run too, saving nothing: a study on a built-in system named by --system
UNSAVED_WHEEL_COMMANDS = [["budget", "--system", "builtin:systems/pads_1977", "--no-save"]]
# a study of the user's own, built on a shipped one by its name
ON_BUILTIN = (
    "schema: pads-simulation/1\nbase: builtin:simulate/geo_baseline\n"
    "title: a user's variant of the built-in baseline\n"
    "run: {runs: 2, duration: 20 min}\n"
)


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
    subprocess.run(pip + ["-c", str(ROOT / "constraints.txt"), "-e", f"{ROOT}[test]"], check=True)
    STAMP.write_text(_fingerprint())


def ensure_kernels() -> None:
    """Compile the kernels ahead of time (pads_models.jit_compile) when they are missing or a
    kernel's module changed: about 15 s, said on stderr; nothing when current.  Without a C
    compiler it fails, said in one line, and the kernels compile on first use instead."""
    command = [str(BIN / "python"), "-m", "pads_models.jit_compile"]
    if subprocess.run(command, cwd=ROOT).returncode:
        print(
            "the kernels were not compiled ahead of time: numba compiles them on first use",
            file=sys.stderr,
        )


def wheel_check() -> int:
    """Build the wheel, install it with the constraints into a fresh venv and run the main
    commands there from an empty folder: the product works outside the checkout."""
    with tempfile.TemporaryDirectory(prefix="pads-wheel-") as tmp:
        tmp = Path(tmp)
        pip = [str(BIN / "python"), "-m", "pip", "--disable-pip-version-check", "-q"]
        if subprocess.run(
            pip + ["wheel", "--no-deps", "-w", str(tmp / "dist"), str(ROOT)]
        ).returncode:
            print("  building the wheel failed", file=sys.stderr)
            return 1
        wheel = next((tmp / "dist").glob("pads_attitude-*.whl"))
        venv.EnvBuilder(with_pip=True).create(tmp / "venv")
        bin_dir = tmp / "venv" / ("Scripts" if os.name == "nt" else "bin")
        if subprocess.run(
            [
                str(bin_dir / "python"),
                "-m",
                "pip",
                "install",
                "-q",
                "--disable-pip-version-check",
                "-c",
                str(ROOT / "constraints.txt"),
                str(wheel),
            ]
        ).returncode:
            print("  installing the wheel failed", file=sys.stderr)
            return 1
        empty = tmp / "empty"
        empty.mkdir()
        (empty / "on_builtin.yaml").write_text(ON_BUILTIN)
        env = {k: v for k, v in os.environ.items() if k not in ("PYTHONPATH", "PADS_DB")}

        def pads(*args: str) -> subprocess.CompletedProcess:
            return subprocess.run(
                [str(bin_dir / "pads"), *args], cwd=empty, env=env, capture_output=True, text=True
            )

        listed = pads("studies", "list")
        failed = _verdict(
            ["studies", "list"],
            listed,
            listed.returncode == 0
            and "simulate/geo_baseline" in listed.stdout
            and "systems/pads_1977 " in listed.stdout,
        )
        for args in WHEEL_COMMANDS + UNSAVED_WHEEL_COMMANDS:
            proc = pads(*args)
            failed |= _verdict(args, proc, proc.returncode == 0)
        runs = list((empty / "pads-results" / "runs").iterdir())
        if len(runs) != len(WHEEL_COMMANDS):
            print(
                f"  expected {len(WHEEL_COMMANDS)} saved runs, found {len(runs)}", file=sys.stderr
            )
            failed = True
        # an example naming a study of the checkout (studies/...) cannot run outside it: it
        # must fail in one line that names the built-in to use instead
        examples = [
            args[: args.index("|")] if "|" in args else args  # the pads command of a pipe
            for args in (shlex.split(e, comments=True)[1:] for e in _documented_examples(pads))
            if any(a.startswith("studies/") for a in args) and "--scheduler" not in args
        ]  # a cluster example needs its cluster
        for args in examples:
            proc = pads(*args)
            failed |= _verdict(
                args,
                proc,
                proc.returncode == 2
                and "builtin:" in proc.stderr
                and len(proc.stderr.strip().splitlines()) == 1,
            )
        print(
            f"  {len(examples)} documented examples naming studies/... name their built-in",
            file=sys.stderr,
        )
    return 1 if failed else 0


def _verdict(args: list[str], proc: subprocess.CompletedProcess, ok: bool) -> bool:
    """Print the outcome of one command of the wheel check; True if it failed."""
    ok = ok and "Traceback" not in proc.stderr
    print(f"  pads {' '.join(args)}: {'ok' if ok else 'FAILED'}", file=sys.stderr)
    if not ok:
        print(proc.stdout[-2000:] + proc.stderr[-2000:], file=sys.stderr)
    return not ok


def _documented_examples(pads: Callable[..., subprocess.CompletedProcess]) -> list[str]:
    """The `pads ...` commands of README.md, docs/*.md and the installed tool's --help
    examples (continuation lines, a trailing backslash or a quote still open, joined)."""
    texts = [p.read_text() for p in [ROOT / "README.md", *sorted((ROOT / "docs").glob("*.md"))]]
    commands = [""]
    while commands:  # every command and subcommand's --help, breadth first
        prefix = commands.pop(0)
        text = pads(*prefix.split(), "--help").stdout
        texts.append(text)
        listing = text.partition("\nCommands:\n")[2]
        commands += [
            f"{prefix} {line.split()[0]}".strip()
            for line in listing.splitlines()
            if line.startswith("  ") and not line.startswith("   ")
        ]
    found = []
    for text in texts:
        lines = text.splitlines()
        for i, line in enumerate(lines):
            line = line.strip().removeprefix("$ ")
            if not line.startswith("pads "):
                continue
            while (line.endswith("\\") or not _balanced(line)) and i + 1 < len(lines):
                i += 1
                line = line.removesuffix("\\") + " " + lines[i].strip()
            if _balanced(line):
                found.append(line)
    return found


def _balanced(command: str) -> bool:
    try:
        shlex.split(command, comments=True)
        return True
    except ValueError:
        return False


def test_stages() -> list[tuple[str, Callable[[], int]]]:
    """What `dev.py test` runs, in order: (name, a call returning its exit status)."""

    def run(*command: str) -> Callable[[], int]:
        return lambda: subprocess.run(list(command), cwd=ROOT).returncode

    return [
        ("tests", run(str(BIN / "python"), "-m", "pytest", "-rs")),
        ("pads regress", run(str(BIN / "pads"), "regress", "--junit", "regress-junit.xml")),
        ("wheel check", wheel_check),
    ]


def run_stages(stages: list[tuple[str, Callable[[], int]]]) -> int:
    """Every stage, even after one fails, then a summary line per stage; 1 if any failed."""
    outcomes = []
    for name, stage in stages:
        print(f"\n$ {name}", file=sys.stderr, flush=True)
        started = time.monotonic()
        try:
            code = stage()
        except Exception as exc:  # a stage that crashed failed; the others still run
            print(f"  {name}: {type(exc).__name__}: {exc}", file=sys.stderr)
            code = 1
        outcomes.append((name, code, time.monotonic() - started))
    print("\nsummary:", file=sys.stderr)
    for name, code, seconds in outcomes:
        verdict = "passed" if code == 0 else f"FAILED (exit status {code})"
        print(f"  {name:14s} {verdict}  ({seconds:.0f} s)", file=sys.stderr)
    return 1 if any(code for _, code, _ in outcomes) else 0


def main(argv: list[str]) -> int:
    if not argv or argv[0] not in ("run", "test"):
        print(__doc__, file=sys.stderr)
        return 2
    ensure_venv()
    ensure_kernels()
    if argv[0] == "test":
        if argv[1:]:
            return subprocess.run(
                [str(BIN / "python"), "-m", "pytest"] + argv[1:], cwd=ROOT
            ).returncode
        return run_stages(test_stages())
    for args in [argv[1:]] if argv[1:] else MAIN_JOB:
        print(f"\n$ pads {' '.join(args)}", file=sys.stderr, flush=True)
        code = subprocess.run([str(BIN / "pads")] + args, cwd=ROOT).returncode
        if code:
            return code
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
