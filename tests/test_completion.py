"""Shell completion (README "Shell completion"): study files, built-in studies of the
command's kind, --orbit names and the database's run ids, through click's bash protocol."""

from __future__ import annotations

import os
import subprocess
import sys


def _complete(words: str, cwd, db) -> list[tuple[str, str]]:
    env = {
        **os.environ,
        "_PADS_COMPLETE": "bash_complete",
        "COMP_WORDS": f"pads {words}",
        "COMP_CWORD": str(len(words.split()) + words.endswith(" ")),
        "PADS_DB": str(db),
    }
    proc = subprocess.run(
        [sys.executable, "-c", "from pads_cli.main import main; main()"],
        cwd=cwd,
        env=env,
        capture_output=True,
        text=True,
        timeout=60,
    )
    assert proc.returncode == 0 and proc.stderr == "", proc.stderr
    return [tuple(line.split(",", 1)) for line in proc.stdout.splitlines() if line]


def test_builtin_studies_of_the_commands_kind(tmp_path):
    items = _complete("servo-design builtin:", tmp_path, tmp_path / "db")
    assert items and all(kind == "plain" and v.startswith("builtin:servo/") for kind, v in items)
    assert ("plain", "builtin:budget/pads_baseline") in _complete(
        "budget bu", tmp_path, tmp_path / "db"
    )


def test_a_path_is_left_to_the_shell(tmp_path):
    assert _complete("simulate studies/sim", tmp_path, tmp_path / "db") == [("file", "studies/sim")]


def test_orbit_names(tmp_path):
    assert _complete("availability --orbit ", tmp_path, tmp_path / "db") == [
        ("plain", o) for o in ("geo", "leo-sso", "equatorial", "kepler", "tle")
    ]
    assert _complete("availability --orbit e", tmp_path, tmp_path / "db") == [
        ("plain", "equatorial")
    ]


def test_run_ids_newest_first_and_nothing_without_a_database(tmp_path, pads):
    assert _complete("runs show 2", tmp_path, tmp_path / "nothing") == []
    pads("budget")
    pads("budget", "--set", "update_interval=10 min")
    ids = sorted((p.name for p in pads.runs()), reverse=True)
    assert _complete("compare ", tmp_path, pads.db) == [("plain", i) for i in ids]
    assert _complete(f"runs rm {ids[0][:15]}", tmp_path, pads.db)[0] == ("plain", ids[0])
    assert _complete(f"plot --db {pads.db} {ids[1]}", tmp_path, tmp_path / "x") == [
        ("plain", ids[1])
    ]


def test_the_documented_activation_prints_a_completion_script(tmp_path):
    """README: eval "$(_PADS_COMPLETE=bash_source pads)" (and zsh, fish)."""
    for shell, marker in (
        ("bash", "complete -o nosort -F"),
        ("zsh", "compdef"),
        ("fish", "complete --no-files --command pads"),
    ):
        proc = subprocess.run(
            [sys.executable, "-c", "from pads_cli.main import main; main()"],
            env={**os.environ, "_PADS_COMPLETE": f"{shell}_source"},
            capture_output=True,
            text=True,
            timeout=60,
            cwd=tmp_path,
        )
        assert proc.returncode == 0 and marker in proc.stdout, (shell, proc.stdout[:300])
