"""The start-up of ``pads budget`` (issue 22): the Computation row of the built-in arithmetics
is shipped (``analyses.computation_table``), the same bits as the kernels give, so the first
budget after install compiles nothing."""

from __future__ import annotations

import json
import os
import subprocess
import sys

import pytest

from pads_models.analyses import computation, computation_table
from pads_models.analyses.commutation import Coning
from pads_models.analyses.roundoff import Motion
from pads_models.flight.word import Arithmetic

from .conftest import ROOT, run_process


def _arguments(key: str) -> tuple:
    arithmetic, level1_s, interval_s, duration_s, motion, coning = json.loads(key)
    return (
        Arithmetic(*arithmetic),
        level1_s,
        interval_s,
        duration_s,
        Motion(*motion),
        None if coning is None else Coning(*coning),
    )


@pytest.mark.parametrize("key", sorted(computation_table.ROWS))
def test_every_shipped_row_is_what_the_kernels_compute_bit_for_bit(key):
    """A change of the kernels (or of anything the row depends on) that moves a row fails
    here, with the entry to ship in its place."""
    args = _arguments(key)
    assert computation._inputs(*args) == json.loads(key)  # the key is every input, exactly
    fresh = computation.computation_error(*args, cache=False)
    assert computation_table.ROWS[key] == (
        fresh.roundoff_rad,
        fresh.commutation_limit_cycle_rad,
        fresh.commutation_coning_rad,
    ), f"ship {key!r}: {(fresh.roundoff_rad, fresh.commutation_limit_cycle_rad, 0.0)!r}"


def test_the_baseline_row_is_shipped_and_a_new_input_is_computed(monkeypatch):
    dpa = Arithmetic("fixed", 32, "round", 1)
    calls = []
    monkeypatch.setattr(computation, "_compute", lambda *a: calls.append(a) or "computed")
    monkeypatch.setattr(computation, "_read", lambda key: None)
    monkeypatch.setattr(computation, "_write", lambda key, row: None)
    shipped = computation.computation_error(dpa, 0.2, 300.0, 7200.0)
    assert (shipped.roundoff_rad, calls) == (2.3179367867226722e-07, [])
    assert computation.computation_error(dpa, 0.2, 600.0, 7200.0) == "computed"
    assert computation.computation_error(dpa, 0.2, 300.0, 7200.0, cache=False) == "computed"


def test_the_first_budget_after_install_compiles_nothing(tmp_path):
    """Empty user caches: no "compiling" notice, nothing cached, the baseline total."""
    cache = tmp_path / "cache"
    env = {**os.environ, "XDG_CACHE_HOME": str(cache), "MPLCONFIGDIR": str(tmp_path / "mpl")}
    env.pop("NUMBA_CACHE_DIR", None)
    env.pop("PADS_NO_CACHE", None)
    proc = run_process("budget", "--no-save", "--format", "json", env=env)
    assert proc.returncode == 0, proc.stderr
    assert "compiling" not in proc.stderr
    assert not list((cache / "pads" / "computation").glob("*"))
    assert json.loads(proc.stdout)["total"]["sigma_arcsec"] == pytest.approx(2.2100, abs=5e-4)


OTHER_KINDS = {  # what a command imports only for the kind that needs it (issue 22, item 1):
    # modules of pads_models, and top-level packages (a name without a dot)
    "budget": [
        "study.schemas.servo",
        "study.schemas.flight_software",
        "study.schemas.simulation",
        "study.schemas.availability",
        "analyses.servo",
        "analyses.flight_sizing",
        "analyses.simulation",
        "analyses.covariance",
        "analyses.availability",
        "ground.astro",
        "erfa",
    ],
    "servo-design": [
        "study.schemas.budget",
        "study.schemas.flight_software",
        "study.schemas.simulation",
        "study.schemas.availability",
        "analyses.budget",
        "analyses.flight_sizing",
        "analyses.simulation",
        "analyses.availability",
        "ground.astro",
        "erfa",
    ],
    "simulate": [
        "study.schemas.servo",
        "study.schemas.flight_software",
        "study.schemas.budget",
        "analyses.servo",
        "analyses.budget",
    ],
    "covariance": [
        "study.schemas.servo",
        "study.schemas.flight_software",
        "study.schemas.budget",
        "analyses.servo",
        "analyses.budget",
    ],
}
NEVER = ["numba", "scipy", "matplotlib", "pyarrow", "mcap"]  # in a run that is not saved


@pytest.mark.parametrize("command", sorted(OTHER_KINDS))
def test_a_command_imports_no_other_kinds_schema_nor_what_it_does_not_use(tmp_path, command):
    """Reading a system builds the sections it shares with the studies of the other kinds
    (servo, flight software, simulation, availability) from ``study.schemas.hardware`` and
    ``.tracker``, not from their schemas; an unsaved run imports no numba (the kernels are
    compiled ahead of time), scipy (the servo's discretisation is ``servo.lti.expm``),
    matplotlib, pyarrow or mcap."""
    argv = [command, "--db", str(tmp_path / "db"), "--no-save"]
    if command in ("simulate", "covariance"):
        argv += ["--set", "run.duration=10 min"] + (
            ["--runs", "2"] if command == "simulate" else []
        )
    code = (
        "import sys\nfrom click.testing import CliRunner\nfrom pads_cli.main import cli\n"
        f"r = CliRunner().invoke(cli, {argv!r})\nassert r.exit_code == 0, r.output\n"
        "print('\\n'.join(sorted(sys.modules)))\n"
    )
    proc = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, cwd=ROOT)
    assert proc.returncode == 0, proc.stderr
    modules = set(proc.stdout.split())
    unwanted = [f"pads_models.{m}" if "." in m else m for m in OTHER_KINDS[command]]
    unwanted += NEVER
    if command != "budget" and not any((ROOT / "pads_models").glob("_kernels.*")):
        unwanted = [m for m in unwanted if m not in ("numba", "scipy")]  # no compiler: the JIT
    assert "pads_models.study.schemas.system" in modules
    assert not [m for m in unwanted if m in modules]


GC_PROBE = """
import gc, json, sys
import pads_models.runner as runner, pads_models.study.loader as loader
from pads_cli.main import main
seen = {}
def probe(name, f):
    def wrapped(*args, **kwargs):
        seen.setdefault(name, [gc.isenabled(), gc.get_freeze_count() > 10_000])
        return f(*args, **kwargs)
    return wrapped
loader.load_study = probe("reading the study", loader.load_study)
runner.run_study = probe("the analysis", runner.run_study)
sys.argv = ["pads", *sys.argv[1:]]
try:
    main()
except SystemExit as exit:
    assert not exit.code, exit.code
print(json.dumps({"seen": seen, "enabled after": gc.isenabled()}))
"""


@pytest.mark.parametrize(
    "argv, seen",
    [
        (
            ["budget", "--no-save"],
            {"reading the study": [False, False], "the analysis": [True, True]},
        ),
        (["runs", "list"], {}),  # a tool reads no study: collected from the start
    ],
)
def test_the_collector_pauses_while_a_process_starts_and_collects_in_the_analysis(
    tmp_path, argv, seen
):
    """``pads_cli.startup``: the process's entry point pauses cyclic collection until the
    study is read, then freezes what start-up made (some 10^5 objects or more) and collects
    again: [collecting, frozen] on entering each step."""
    argv = [*argv, "--db", str(tmp_path / "db")]
    proc = subprocess.run(
        [sys.executable, "-c", GC_PROBE, *argv], capture_output=True, text=True, cwd=ROOT
    )
    assert proc.returncode == 0, proc.stderr
    assert json.loads(proc.stdout.splitlines()[-1]) == {"seen": seen, "enabled after": True}


def test_an_in_process_command_leaves_the_callers_collector_alone(pads):
    """Tests and notebooks call ``cli``, not ``main``: their collector is never paused or
    frozen."""
    import gc

    frozen = gc.get_freeze_count()
    assert pads("budget", "--no-save", "--format", "json").exit_code == 0
    assert gc.isenabled() and gc.get_freeze_count() == frozen
