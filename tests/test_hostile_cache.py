"""The user's cache folder under attack (issue 18): numba's kernels are pickles, so a cache
folder another user (or anyone) can write is not used; a Computation row edited, damaged, or
a FIFO, link or device in its place, is never the result; a truncated or garbage numba index
is dropped and the kernel compiled again (numba's JIT: ``PADS_JIT=1``, as when the install has
no compiled kernels); ``--no-cache`` and ``PADS_NO_CACHE=1`` use nothing
there and write nothing.  The suite runs as root in CI: bad folders are made with chmod, or
chown to another uid when root, rather than by another user."""

from __future__ import annotations

import json
import os
import shutil
import stat
import subprocess
import sys
from pathlib import Path

import pytest

from pads_models import cache, notices
from pads_models.analyses import computation
from pads_models.analyses.computation import computation_error
from pads_models.flight.word import Arithmetic

from .conftest import ROOT, run_process, tree_digest

DPA = Arithmetic("fixed", 32, "round", 1)
UNSHIPPED = ("--set", "update_interval=10 min")  # a row not in computation_table: compiled
UNSHIPPED_TOTAL = 3.0785  # arcsec, the budget at that interval (with the SSU A/D)
ROOT_USER = os.geteuid() == 0


@pytest.fixture
def notes(monkeypatch) -> list[str]:
    """The library's notices of the test (each one at most once per process, so the memory
    of what was said is emptied first)."""
    said: list[str] = []
    monkeypatch.setattr(notices, "handler", said.append)
    monkeypatch.setattr(cache, "_noted", set())
    return said


def row() -> computation.ComputationError:
    return computation_error(DPA, 0.2, 600.0, 7200.0)


def entries(folder: Path) -> list[Path]:
    return sorted(folder.glob("*.json")) if folder.is_dir() else []


def mode(path: Path) -> int:
    return stat.S_IMODE(os.lstat(path).st_mode)


# --------------------------------------------------------------------------- folders (item 3)


def test_missing_cache_folders_are_made_private_whatever_the_umask(xdg):
    old = os.umask(0o002)
    try:
        right = computation_error(DPA, 0.2, 600.0, 7200.0, cache=False)
        assert row() == right
    finally:
        os.umask(old)
    for folder in (xdg, xdg / "pads", xdg / "pads" / "computation"):
        assert mode(folder) == 0o700, folder
    assert [mode(e) for e in entries(xdg / "pads" / "computation")] == [0o600]


def bad_folder(path: Path, how: str) -> None:
    if how == "other-user":
        os.chown(path, 12345, 12345)
    else:
        path.chmod({"group-writable": 0o770, "world-writable": 0o777}[how])


HOW = [
    "group-writable",
    "world-writable",
    pytest.param(
        "other-user",
        marks=pytest.mark.skipif(not ROOT_USER, reason="chown to another uid needs root"),
    ),
]


@pytest.mark.parametrize("how", HOW)
@pytest.mark.parametrize("which", ["pads", "pads/computation"])
def test_a_cache_folder_others_can_write_is_not_used(xdg, notes, which, how):
    """A planted entry in a folder others can write (or that another user owns) is never
    read; the row is computed, nothing is written there, and one line says why."""
    right = computation_error(DPA, 0.2, 600.0, 7200.0, cache=False)
    row()
    folder = xdg / "pads" / "computation"
    [entry] = entries(folder)
    doc = json.loads(entry.read_text())
    planted = {**doc, "roundoff_rad": 1e-5}
    entry.write_text(json.dumps({**planted, "sha256": computation._checksum(planted)}))
    before = tree_digest(xdg)
    bad_folder(xdg / which, how)
    for _ in range(2):
        assert row() == right
    assert tree_digest(xdg) == before  # nothing read, nothing rewritten
    [note] = notes  # once, however often it is asked
    assert note.startswith(f"cache folder {xdg / which} ") and "not used" in note
    assert {
        "group-writable": "writable by group or others (mode 0770)",
        "world-writable": "writable by group or others (mode 0777)",
        "other-user": "belongs to another user (uid 12345)",
    }[how] in note


@pytest.mark.parametrize("which", ["pads", "pads/computation"])
def test_a_symlinked_cache_folder_is_not_used(xdg, tmp_path, notes, which):
    elsewhere = tmp_path / "elsewhere"
    elsewhere.mkdir(mode=0o700)
    (xdg / which).parent.mkdir(parents=True, mode=0o700, exist_ok=True)
    (xdg / which).symlink_to(elsewhere)
    assert row() == computation_error(DPA, 0.2, 600.0, 7200.0, cache=False)
    assert list(elsewhere.iterdir()) == []
    assert notes == [
        f"cache folder {xdg / which} is a symbolic link: not used (nothing is "
        "read from it or written to it)"
    ]


def test_a_folder_above_that_others_can_write_needs_the_sticky_bit(xdg, notes):
    """Whoever can write the folder holding ``pads`` could swap it between the check and
    the read, unless the sticky bit stops them (as in /tmp)."""
    xdg.mkdir(mode=0o700)
    xdg.chmod(0o777)
    assert cache.folder("computation") is None
    assert "which others can write (mode 0777, no sticky bit)" in notes[0]
    xdg.chmod(0o1777)
    assert cache.folder("computation") == xdg / "pads" / "computation"


def test_the_cache_folder_is_the_users_own_one(xdg, monkeypatch):
    """A relative XDG_CACHE_HOME is ignored, as the XDG specification asks."""
    assert cache.root() == xdg / "pads"
    monkeypatch.setenv("XDG_CACHE_HOME", "relative/cache")
    assert cache.root() == Path.home() / ".cache" / "pads"


# --------------------------------------------------------------------------- numba (items 3, 9)

KERNEL = """\
from pads_models.jit import njit


@njit
def add_one(x):
    return x + 1.0
"""

PROBE = """\
import sys
from pads_models import jit, notices
notices.handler = lambda m: print("pads: " + m, file=sys.stderr)
sys.path.insert(0, sys.argv[1])
import kernel
jit.announce("the test kernel", [kernel.add_one])
print(kernel.add_one(1.0), sum(kernel.add_one.stats.cache_hits.values()))
"""


@pytest.fixture
def probe(tmp_path):
    """A one-line kernel through pads_models.jit, run in a fresh process against the
    test's cache: returns (result, cache hits, stderr lines, the kernel's cache folder)."""
    code = tmp_path / "kernel_module"
    code.mkdir()
    (code / "kernel.py").write_text(KERNEL)
    (tmp_path / "probe.py").write_text(PROBE)
    env = {**os.environ, "XDG_CACHE_HOME": str(tmp_path / "xdg"), "PYTHONPATH": str(ROOT)}
    env.pop("NUMBA_CACHE_DIR", None)
    env.pop(cache.OFF, None)

    def run(**extra):
        proc = subprocess.run(
            [sys.executable, str(tmp_path / "probe.py"), str(code)],
            capture_output=True,
            text=True,
            env={**env, **extra},
            timeout=300,
        )
        assert proc.returncode == 0, proc.stderr
        assert "Traceback" not in proc.stderr
        value, hits = proc.stdout.split()
        return float(value), int(hits), proc.stderr.splitlines()

    run.tmp = tmp_path
    run.numba = tmp_path / "xdg" / "pads" / "numba"
    return run


def kernel_folder(numba: Path) -> Path:
    [folder] = [p for p in numba.iterdir() if p.name.startswith("kernel_module_")]
    return folder


def test_kernels_are_cached_in_private_folders_and_loaded_again(probe):
    old = os.umask(0o002)
    try:
        assert probe()[:2] == (2.0, 0)
    finally:
        os.umask(old)
    folder = kernel_folder(probe.numba)
    for path in (probe.numba.parent, probe.numba, folder):
        assert mode(path) == 0o700, path
    value, hits, err = probe()
    assert (value, hits, err) == (2.0, 1, [])  # loaded, nothing announced


@pytest.mark.parametrize("how", HOW)
@pytest.mark.parametrize("which", ["pads", "pads/numba", "kernel"])
def test_a_kernel_folder_others_can_write_is_not_used(probe, which, how):
    """The kernel runs, compiled in memory: nothing of the folder is loaded (a pickle there
    would run code) or written, and one line says why."""
    probe()
    folder = kernel_folder(probe.numba) if which == "kernel" else probe.tmp / "xdg" / which
    bad_folder(folder, how)
    before = tree_digest(probe.tmp / "xdg")
    value, hits, err = probe()
    assert (value, hits) == (2.0, 0)
    assert tree_digest(probe.tmp / "xdg") == before
    assert err[0].startswith(f"pads: cache folder {folder} ") and "not used" in err[0]
    assert err[1:] == ["pads: compiling the test kernel (not cached)"]


def test_a_symlinked_kernel_folder_is_not_used(probe):
    probe()
    folder = kernel_folder(probe.numba)
    moved = probe.tmp / "moved"
    folder.rename(moved)
    folder.symlink_to(moved)
    value, hits, err = probe()
    assert (value, hits) == (2.0, 0) and "is a symbolic link: not used" in err[0]


def test_numba_cache_dir_of_the_user_wins_and_is_checked_the_same(probe):
    """NUMBA_CACHE_DIR, when set, is where the kernels go, under the same rule."""
    mine = probe.tmp / "numba_cache"
    assert probe(NUMBA_CACHE_DIR=str(mine))[:2] == (2.0, 0)
    assert not probe.numba.exists() and mode(mine) == 0o700
    assert probe(NUMBA_CACHE_DIR=str(mine))[:2] == (2.0, 1)
    mine.chmod(0o777)
    value, hits, err = probe(NUMBA_CACHE_DIR=str(mine))
    assert (value, hits) == (2.0, 0) and err[0].startswith(f"pads: cache folder {mine} ")


def damage_index(index: Path, how: str, tmp: Path) -> None:
    if how == "empty":
        index.write_bytes(b"")
    elif how == "truncated":
        index.write_bytes(index.read_bytes()[:10])
    elif how == "garbage":
        index.write_bytes(bytes(range(256)) * 3)
    elif how == "fifo":
        index.unlink()
        os.mkfifo(index)
    else:  # a link to a file of someone else
        target = tmp / "elsewhere.nbi"
        target.write_bytes(index.read_bytes())
        index.unlink()
        index.symlink_to(target)


@pytest.mark.parametrize("how", ["empty", "truncated", "garbage", "fifo", "symlink"])
def test_a_bad_numba_index_is_dropped_and_compiled_again(probe, how):
    """At most one line, the kernel compiled again and its cache written afresh (the next
    process loads it); a FIFO is never opened (the probe would wait for ever)."""
    probe()
    [index] = kernel_folder(probe.numba).glob("*.nbi")
    damage_index(index, how, probe.tmp)
    value, hits, err = probe()
    assert (value, hits) == (2.0, 0)
    if how in ("empty", "truncated", "garbage"):
        assert (
            len(err) == 2
            and err[0].startswith("pads: numba's cache of add_one could not be read (")
            and "compiling it again" in err[0]
        )
    assert stat.S_ISREG(os.lstat(index).st_mode)
    assert probe()[:3] == (2.0, 1, [])


@pytest.fixture(scope="module")
def warm(tmp_path_factory) -> Path:
    """A cache filled by one `pads budget` (its kernels and Computation rows)."""
    home = tmp_path_factory.mktemp("warm")
    proc = run_process("budget", *UNSHIPPED, "--no-save", env=budget_env(home))
    assert proc.returncode == 0, proc.stderr
    return home / "xdg"


def budget_env(home: Path) -> dict:
    """The environment of a budget whose kernels go through numba's JIT and its cache (not
    the compiled kernels of the install, which no cache can touch)."""
    env = {**os.environ, "XDG_CACHE_HOME": str(home / "xdg"), "HOME": str(home), "PADS_JIT": "1"}
    env.pop("NUMBA_CACHE_DIR", None)
    env.pop(cache.OFF, None)
    return env


def test_the_budget_survives_a_truncated_numba_index(tmp_path, warm):
    """The issue's case: every ``*.nbi`` truncated printed only "Aborted!"; now the budget
    is right, with one line about the cache (and the usual one about compiling)."""
    shutil.copytree(warm, tmp_path / "xdg", symlinks=True)
    env = budget_env(tmp_path)
    for index in (tmp_path / "xdg" / "pads" / "numba").rglob("*.nbi"):
        index.write_bytes(b"")
    for entry in entries(tmp_path / "xdg" / "pads" / "computation"):
        entry.unlink()
    proc = run_process("budget", *UNSHIPPED, "--no-save", "--format", "json", env=env)
    assert proc.returncode == 0, proc.stderr
    assert json.loads(proc.stdout)["total"]["sigma_arcsec"] == pytest.approx(
        UNSHIPPED_TOTAL, abs=5e-4
    )
    err = proc.stderr.splitlines()
    assert len([line for line in err if "could not be read" in line]) == 1, err
    assert "Aborted" not in proc.stderr and "Traceback" not in proc.stderr


# --------------------------------------------------------------------------- rows (item 4)


def plant(entry: Path, **values) -> None:
    """Edit an entry's values, leaving its (now wrong) checksum as it was."""
    entry.write_text(json.dumps({**json.loads(entry.read_text()), **values}))


@pytest.mark.parametrize("roundoff", [1e-5, 3.14159])
def test_an_edited_row_is_recomputed_and_rewritten(xdg, roundoff):
    """The issue's edit moved the total from 2.269 to 3.066 arcsec (647,999 with 3.14159):
    the checksum no longer matches, so the row is computed and the entry rewritten."""
    right = computation_error(DPA, 0.2, 600.0, 7200.0, cache=False)
    row()
    [entry] = entries(xdg / "pads" / "computation")
    plant(entry, roundoff_rad=roundoff)
    assert row() == right
    doc = json.loads(entry.read_text())
    assert doc["roundoff_rad"] == right.roundoff_rad and doc["sha256"] == computation._checksum(doc)


def test_the_checksum_is_no_protection_against_whoever_can_write_the_folder(xdg):
    """An entry with its checksum recomputed is read (the checksum catches damage only):
    the trust is the folder's, so in a folder others can write the same entry is not."""
    right = computation_error(DPA, 0.2, 600.0, 7200.0, cache=False)
    row()
    [entry] = entries(xdg / "pads" / "computation")
    doc = {**json.loads(entry.read_text()), "roundoff_rad": 1e-5}
    del doc["sha256"]
    entry.write_text(json.dumps({**doc, "sha256": computation._checksum(doc)}))
    assert row().roundoff_rad == 1e-5  # the user's own folder: believed
    (xdg / "pads").chmod(0o777)
    assert row() == right


def test_a_link_or_device_in_place_of_an_entry_is_never_read(xdg, tmp_path):
    """A symbolic link is not followed, even to a well-formed entry (with its checksum);
    a device is never opened; reading is bounded whatever the file."""
    right = computation_error(DPA, 0.2, 600.0, 7200.0, cache=False)
    row()
    [entry] = entries(xdg / "pads" / "computation")
    doc = {**json.loads(entry.read_text()), "roundoff_rad": 1e-5}
    del doc["sha256"]
    forged = tmp_path / "forged.json"
    forged.write_text(json.dumps({**doc, "sha256": computation._checksum(doc)}))
    entry.unlink()
    entry.symlink_to(forged)
    assert row() == right
    assert stat.S_ISREG(os.lstat(entry).st_mode)  # rewritten as a plain file
    assert cache.read_entry(Path("/dev/zero"), 4096) is None
    if ROOT_USER:
        entry.unlink()
        try:
            os.mknod(entry, stat.S_IFCHR | 0o600, os.makedev(1, 5))  # /dev/zero's numbers
        except PermissionError:
            return  # a container without mknod
        assert row() == right


def test_a_fifo_in_place_of_an_entry_does_not_block(tmp_path, warm):
    """The issue's mkfifo made ``pads budget`` wait for ever: now it computes the row and
    writes the entry in place of the FIFO (a hang fails at run_process' timeout)."""
    shutil.copytree(warm, tmp_path / "xdg", symlinks=True)
    env = budget_env(tmp_path)
    folder = tmp_path / "xdg" / "pads" / "computation"
    for entry in entries(folder):
        entry.unlink()
        os.mkfifo(entry)
    proc = run_process("budget", *UNSHIPPED, "--no-save", "--format", "json", env=env)
    assert proc.returncode == 0, proc.stderr
    doc = json.loads(proc.stdout)
    assert doc["total"]["sigma_arcsec"] == pytest.approx(UNSHIPPED_TOTAL, abs=5e-4)
    assert all(stat.S_ISREG(os.lstat(e).st_mode) for e in entries(folder))


def manifests(pads) -> dict:
    return {
        m["run_id"]: m
        for m in (json.loads((run / "manifest.json").read_text()) for run in pads.runs())
    }


def test_a_row_read_from_the_cache_is_said_in_the_text_and_the_manifest(pads, xdg):
    """The result's JSON is the same bit for bit (`pads plot` compares it with the stored
    one); what was read from the cache is the run's record, and the text says it."""
    first, second = pads("budget", *UNSHIPPED), pads("budget", *UNSHIPPED)
    cached = "Read from the cache, not computed: Computation (--no-cache computes it)."
    assert cached not in first.stdout and cached in second.stdout
    runs = manifests(pads)
    old, new = (r.stderr.split("saved run ")[1].split()[0] for r in (first, second))
    assert runs[old]["summary"]["read_from_cache"] == []
    assert runs[new]["summary"]["read_from_cache"] == ["computation"]
    assert runs[new]["cache"] == {"enabled": True, "folder": str(xdg / "pads")}
    results = [(run / "result.json").read_text() for run in pads.runs()]
    assert results[0] == results[1]
    compare = pads("compare", old, new, "--no-plot").stdout
    assert f"{new}  (pads_baseline; update_interval=10 min; read from the cache: computation)" in (
        compare
    )
    assert "The results are identical." in compare


@pytest.mark.parametrize("switch", ["--no-cache", "PADS_NO_CACHE=1"])
def test_no_cache_recomputes_and_touches_nothing(pads, xdg, monkeypatch, switch):
    """Edited entries are not read, nothing is written; the run records it as it records
    the executor, and the study (its sha256) is the same as without it."""
    plain = pads.json("budget", *UNSHIPPED)
    for entry in entries(xdg / "pads" / "computation"):
        plant(entry, roundoff_rad=1e-5)
    before = tree_digest(xdg)
    if switch == "--no-cache":
        doc = pads.json("budget", *UNSHIPPED, "--no-cache")
    else:
        monkeypatch.setenv(cache.OFF, "1")
        doc = pads.json("budget", *UNSHIPPED)
    assert doc["total"]["sigma_arcsec"] == pytest.approx(UNSHIPPED_TOTAL, abs=5e-4)
    assert tree_digest(xdg) == before
    runs = manifests(pads)
    off, on = runs[doc["run_id"]], runs[plain["run_id"]]
    assert off["summary"]["read_from_cache"] == []
    assert off["cache"]["enabled"] is False and on["cache"]["enabled"] is True
    assert off["options"] == on["options"] and off["study_sha256"] == on["study_sha256"]
    if switch == "--no-cache":
        assert cache.OFF not in os.environ  # the flag's switch is put back


@pytest.mark.parametrize(
    "command", [["simulate"], ["servo-design"], ["covariance"], ["flight-software"], ["budget"]]
)
def test_every_command_with_kernels_takes_no_cache(pads, command):
    result = pads(*command, "--help", db=False)
    assert result.exit_code == 0 and "--no-cache" in result.stdout
    assert "PADS_NO_CACHE=1" in " ".join(result.stdout.split())


def test_no_cache_is_recorded_by_a_kernel_command(pads):
    result = pads("flight-software", "--analysis", "sizing", "--no-cache")
    assert result.exit_code == 0, result.stderr
    [run] = pads.runs()
    assert json.loads((run / "manifest.json").read_text())["cache"]["enabled"] is False
