"""Hostile targets for the files pads writes where the user says (issue 18: export, report,
plot, regress --junit, compare --plot, availability --catalog-out; pads_models.outputs),
damaged or crafted time series read back by export, and values that would inject keywords
into an AEM.  Every refusal: its exit status, one line on stderr, no traceback, nothing
outside the database changed, and the database still whole (runs list --verify)."""

from __future__ import annotations

import errno
import hashlib
import json
import os
import socket
import stat

import numpy as np
import pytest

from .conftest import ROOT, one_line_error, tree_digest


def sim_id(world) -> str:
    return next(p.name for p in world.runs() if "-simulation-" in p.name)


def budget_id(world) -> str:
    return next(p.name for p in world.runs() if "-budget-" in p.name)


def still_whole(world) -> None:
    """Both runs listed complete with every byte checked, and the database marker read."""
    runs = world.json("runs", "list", "--verify")["runs"]
    assert sorted(r["status"] for r in runs) == ["complete", "complete"], runs


def refused(world, args, status: int, *fragments: str) -> str:
    """``args`` fail as one line with ``status`` and change nothing under the test's
    folder (the database and the files beside it)."""
    before = tree_digest(world.root)
    err = one_line_error(world(*args), status, *fragments)
    assert tree_digest(world.root) == before
    still_whole(world)
    return err


# --------------------------------------------------------------------------- item 1: no
# target inside the database, whichever writer and however it is spelt


def _writers(world):
    """Every user-named output, aimed at ``target`` (a file) or ``folder`` (plot)."""
    sim, budget = sim_id(world), budget_id(world)
    return {
        "export": lambda t: ["export", sim, "-o", t, "--force"],
        "export-csv": lambda t: [
            "export",
            budget,
            "--format",
            "csv",
            "--table",
            "tree",
            "-o",
            t,
            "--force",
        ],
        "report": lambda t: ["report", budget, "-o", t, "--force"],
        "regress": lambda t: [
            "regress",
            str(ROOT / "studies" / "budget" / "table_3_1.yaml"),
            "--junit",
            t,
        ],
        "compare": lambda t: ["compare", sim, sim, "--plot", t],
        "availability": lambda t: ["availability", "--select-catalog", "--catalog-out", t],
    }


@pytest.mark.parametrize(
    "writer", ["export", "export-csv", "report", "regress", "compare", "availability"]
)
@pytest.mark.parametrize(
    "target",
    ["runs/{run}/manifest.json", "pads-db.json", "runs/{run}/figure_3_2.png", "new-file.txt"],
)
def test_no_writer_writes_inside_the_database(world, writer, target):
    """A run's own file, the database marker, a file beside them: refused with --force,
    before any work (regress and availability compute nothing first)."""
    path = world.db / target.format(run=sim_id(world))
    refused(world, _writers(world)[writer](str(path)), 2, "inside the study database")


@pytest.mark.parametrize("writer", ["export", "report", "compare"])
def test_the_database_through_a_link_or_another_spelling_is_refused(world, writer):
    """A folder outside that links into the database, and a path through ``..``: the
    folder is compared by device and inode once its links are resolved."""
    (world.outside / "into").symlink_to(world.db / "runs" / sim_id(world))
    for path in (
        world.outside / "into" / "figure_3_2.png",
        world.outside / ".." / "db" / "runs" / sim_id(world) / "figure_3_2.png",
    ):
        refused(world, _writers(world)[writer](str(path)), 2, "inside the study database")


def test_plot_into_the_database_is_refused_before_computing(world):
    for folder in (world.db / "runs" / sim_id(world), world.db, world.db / "new"):
        refused(
            world, ["plot", sim_id(world), "--out", str(folder)], 2, "inside the study database"
        )


def test_plot_refuses_a_figure_name_that_is_a_link(world):
    """A figure file of the output folder that is a link is not replaced (nor followed)."""
    out = world.outside / "figures"
    out.mkdir()
    (out / "figure_3_2.png").symlink_to(world.outside / "precious.txt")
    refused(world, ["plot", sim_id(world), "--out", str(out)], 2, "is a symbolic link")
    assert (world.outside / "precious.txt").read_text() == "do not touch\n"


# --------------------------------------------------------------------------- item 2: only
# regular files are replaced


def _fifo(world):
    path = world.outside / "fifo"
    os.mkfifo(path)
    return path, "is a FIFO"


def _socket(world):
    path = world.outside / "sock"
    s = socket.socket(socket.AF_UNIX)
    s.bind(str(path))
    s.close()
    return path, "is a socket"


def _link(world):
    path = world.outside / "link"
    path.symlink_to(world.outside / "precious.txt")
    return path, "is a symbolic link"


def _dangling(world):
    path = world.outside / "dangling"
    path.symlink_to(world.outside / "nothing-here")
    return path, "is a symbolic link"


def _folder(world):
    return world.outside / "old", "is a folder"


@pytest.mark.parametrize("make", [_fifo, _socket, _link, _dangling, _folder])
@pytest.mark.parametrize("writer", ["export", "report", "regress", "compare"])
def test_only_a_regular_file_is_replaced(world, writer, make):
    path, fragment = make(world)
    mode = os.lstat(path).st_mode
    refused(world, _writers(world)[writer](str(path)), 2, fragment)
    assert os.lstat(path).st_mode == mode


@pytest.mark.parametrize("writer", ["export", "report"])
def test_a_character_device_is_refused_before_anything_is_written(world, writer):
    """``-o /dev/null --force``: refused by its mode, before anything is created beside it
    or renamed over it; /dev/null is still the same character device."""
    before = os.stat("/dev/null")
    assert stat.S_ISCHR(before.st_mode)
    listing = sorted(os.listdir("/dev"))
    refused(world, _writers(world)[writer]("/dev/null"), 2, "is a character device")
    after = os.stat("/dev/null")
    assert stat.S_ISCHR(after.st_mode) and after.st_rdev == before.st_rdev
    assert (after.st_ino, after.st_dev) == (before.st_ino, before.st_dev)
    assert sorted(os.listdir("/dev")) == listing


def test_a_regular_file_is_replaced_only_with_force(world):
    target = world.outside / "precious.txt"
    refused(world, _writers(world)["report"](str(target))[:-1], 2, "exists (use --force")
    assert world(*_writers(world)["report"](str(target))).exit_code == 0
    assert target.read_text().startswith("<!DOCTYPE html>")
    still_whole(world)


# --------------------------------------------------------------------------- item 9: the
# system's refusals and limits as one line


@pytest.mark.parametrize(
    "code, words",
    [
        (errno.ENOSPC, "no space left"),
        (errno.EDQUOT, "disk quota exceeded"),
        (errno.EROFS, "read-only file system"),
        (errno.EIO, "input/output error"),
    ],
)
@pytest.mark.parametrize("writer", ["export", "report"])
def test_a_disk_that_refuses_the_write_is_one_line_exit_1(world, monkeypatch, code, words, writer):
    """The write fails as a full (or read-only, or failing) disk would make it: exit 1,
    one line naming the file and why, no file and no temporary file left."""
    import pads_models.outputs as outputs

    real = os.fsync

    def failing(fd):
        raise OSError(code, os.strerror(code))

    monkeypatch.setattr(outputs.os, "fsync", failing)
    target = world.outside / "out.file"
    before = tree_digest(world.root)
    one_line_error(world(*_writers(world)[writer](str(target))), 1, str(target), words)
    monkeypatch.setattr(outputs.os, "fsync", real)
    assert tree_digest(world.root) == before
    still_whole(world)


class _ReadOnly:
    f_flag = os.ST_RDONLY


@pytest.mark.parametrize("writer", ["export", "report", "regress", "compare", "availability"])
def test_a_read_only_file_system_is_said_so(world, monkeypatch, writer):
    """A folder on a read-only mount (``statvfs``' ST_RDONLY, what a read-only mount
    reports): 'read-only file system', not 'permission denied', exit 1."""
    import pads_models.outputs as outputs

    monkeypatch.setattr(outputs.os, "statvfs", lambda path: _ReadOnly())
    err = refused(
        world, _writers(world)[writer](str(world.outside / "x.file")), 1, "read-only file system"
    )
    assert "permission denied" not in err


def test_a_read_only_database_is_said_so(world, monkeypatch):
    import pads_models.db.store as store

    monkeypatch.setattr(store.os, "statvfs", lambda path: _ReadOnly())
    err = refused(world, ["budget"], 1, "read-only file system")
    assert "permission denied" not in err


def test_a_name_of_255_bytes_is_written_and_of_256_refused(world):
    """The temporary file has a short name of its own, so a name at the file system's
    limit (NAME_MAX, 255 bytes here) is written; one byte more is refused as such."""
    at_limit = world.outside / ("a" * (255 - 4) + ".aem")
    assert world("export", sim_id(world), "-o", str(at_limit)).exit_code == 0
    assert at_limit.read_text().startswith("CCSDS_AEM_VERS")
    assert sorted(p.name for p in world.outside.iterdir()) == sorted(
        ["old", "precious.txt", at_limit.name]
    )
    over = world.outside / ("b" * (256 - 4) + ".aem")
    refused(world, ["export", sim_id(world), "-o", str(over)], 2, "a name of 256 bytes")
    refused(
        world,
        ["report", budget_id(world), "-o", str(world.outside / ("b" * (256 - 5) + ".html"))],
        2,
        "a name of 256 bytes",
    )
    refused(
        world,
        ["export", sim_id(world), "-o", str(world.outside / ("c" * 300) / "x")],
        2,
        "a name of 300 bytes",
    )


@pytest.mark.parametrize("writer", ["export", "report", "regress", "compare", "availability"])
def test_a_path_over_path_max_is_refused(world, writer):
    deep = world.outside.joinpath(*["d" * 250] * 20, "x.out")
    assert len(os.fsencode(str(deep))) > os.pathconf("/", "PC_PATH_MAX")
    refused(world, _writers(world)[writer](str(deep)), 2, "the path is", "bytes long")


def test_a_missing_folder_is_refused(world):
    refused(
        world,
        ["export", sim_id(world), "-o", str(world.outside / "no" / "x.aem")],
        2,
        "no such folder",
    )


# --------------------------------------------------------------------------- item 9: a
# damaged time series, its manifest rewritten to agree


def _rewrite(world, body: bytes) -> None:
    """Replace the simulation's timeseries.mcap and make its manifest agree."""
    run = world.db / "runs" / sim_id(world)
    (run / "timeseries.mcap").write_bytes(body)
    manifest = json.loads((run / "manifest.json").read_text())
    for f in manifest["files"]:
        if f["name"] == "timeseries.mcap":
            f["bytes"], f["sha256"] = len(body), hashlib.sha256(body).hexdigest()
    (run / "manifest.json").write_text(json.dumps(manifest))


def _mcap(world) -> bytes:
    return (world.db / "runs" / sim_id(world) / "timeseries.mcap").read_bytes()


def _flip(data: bytes, at: int) -> bytes:
    return data[:at] + bytes([data[at] ^ 0x20]) + data[at + 1 :]


def _summary_start(data: bytes) -> int:
    return int.from_bytes(data[-8 - 20 : -8 - 12], "little")


DAMAGE = {
    "emptied": lambda d: b"",
    "the magic only": lambda d: d[:8],
    "truncated to half": lambda d: d[: len(d) // 2],
    "its last byte cut": lambda d: d[:-1],
    "a bit of the first chunk": lambda d: _flip(d, 400),
    "a bit of the chunk index": lambda d: _flip(d, _summary_start(d) + 40),
    "a bit of the footer": lambda d: _flip(d, len(d) - 20),
    "a bit of the channels in the summary": lambda d: _flip(d, len(d) - 400),
}


@pytest.mark.parametrize("damage", list(DAMAGE))
def test_a_damaged_time_series_is_one_line(world, damage):
    _rewrite(world, DAMAGE[damage](_mcap(world)))
    out = world.outside / "x.aem"
    refused(world, ["export", sim_id(world), "-o", str(out)], 2, "timeseries.mcap cannot be read")


def test_no_bit_flip_is_a_traceback(world, tmp_path):
    """A bit flipped anywhere (every 257th byte) in a file whose manifest agrees: export
    writes the AEM (the flip was where export does not read: a message index, the
    metadata) or refuses it in one line; never anything else."""
    from pads_models.db.export import export
    from pads_models.errors import PadsError

    original = _mcap(world)
    outcomes = set()
    for at in range(0, len(original), 257):
        _rewrite(world, _flip(original, at))
        try:
            export(world.db, sim_id(world), tmp_path / "x.aem", force=True)
            outcomes.add("written")
        except PadsError as exc:
            assert "\n" not in str(exc)
            outcomes.add("refused")
    assert outcomes == {"written", "refused"}


def _crafted(world, p_true, t_s=None) -> None:
    """A time series that pads could have written, holding ``p_true`` as the truth of both
    runs (``t_s`` its times), the manifest rewritten to agree."""
    from pads_models.kinds.timeseries import TimeseriesWriter

    n = len(p_true)
    t = np.arange(n) * 10.0 if t_s is None else np.asarray(t_s, dtype=float)
    zeros = np.zeros((n, 3))
    steps = {
        "t_s": t,
        "p_true": np.asarray(p_true, dtype=float),
        "p_hat": np.tile([0.0, 0.0, 0.0, 1.0], (n, 1)),
        "eps_o_rad": np.zeros(n),
        "eps_i_rad": np.zeros(n),
        "error_rad": zeros,
        "omega_true_rad_per_s": zeros,
        "omega_hat_rad_per_s": zeros,
    }
    updates = {
        "t_s": np.zeros(0),
        "sigma_rad": np.zeros((0, 3)),
        "error_post_rad": np.zeros((0, 3)),
        "error_pre_rad": np.zeros((0, 3)),
        "residual_rad": np.zeros((0, 2)),
        "nis": np.zeros(0),
        "nees": np.zeros(0),
        "eps_o_rad": np.zeros(0),
        "eps_i_rad": np.zeros(0),
        "star": np.zeros(0, np.int32),
        "measured": np.zeros(0, bool),
    }
    path = world.root / "crafted.mcap"
    w = TimeseriesWriter(path, 953_510_400 * 10**9, 2, "crafted")
    for run in range(2):
        w.add_run(run, steps, updates)
    w.close()
    body = path.read_bytes()
    path.unlink()
    _rewrite(world, body)


UNIT = [0.0, 0.0, 0.0, 1.0]


@pytest.mark.parametrize(
    "bad, fragment",
    [
        ([0.0, 0.0, 0.0, 0.0], "norm is 0, not 1"),
        ([0.0, 0.0, 0.0, 2.0], "norm is 2, not 1"),
        ([0.6, 0.0, 0.0, 0.6], "not 1"),
    ],
)
def test_a_quaternion_of_another_norm_is_refused(world, bad, fragment):
    _crafted(world, [UNIT, UNIT, bad, UNIT])
    for fmt in ("aem", "aem-xml"):
        refused(
            world,
            [
                "export",
                sim_id(world),
                "--format",
                fmt,
                "--frame",
                "ICRF",
                "-o",
                str(world.outside / "q.aem"),
            ],
            2,
            "at t = 20 s",
            fragment,
        )


def test_times_that_go_back_are_refused(world):
    _crafted(world, [UNIT] * 4, [0.0, 10.0, 10.0, 20.0])
    refused(
        world,
        ["export", sim_id(world), "-o", str(world.outside / "q.aem")],
        2,
        "does not follow the one before",
    )


def test_a_crafted_unit_series_is_written(world):
    """The crafted file itself is well formed: with unit quaternions it exports."""
    _crafted(world, [UNIT] * 4)
    assert (
        world(
            "export", sim_id(world), "--frame", "ICRF", "-o", str(world.outside / "q.aem")
        ).exit_code
        == 0
    )


# --------------------------------------------------------------------------- item 5: no
# keyword injected into the AEM


def _set_manifest(world, **fields) -> None:
    path = world.db / "runs" / sim_id(world) / "manifest.json"
    manifest = json.loads(path.read_text())
    manifest.update(fields)
    path.write_text(json.dumps(manifest))


@pytest.mark.parametrize("fmt", ["aem", "aem-xml"])
@pytest.mark.parametrize(
    "field, value, fragment",
    [
        ("title", "A\nOBJECT_NAME = EVIL\nREF_FRAME_A = ICRF", "study title"),
        ("title", "tab\there", "study title"),
        ("title", "nul\x00", "study title"),
        ("study", "evil\nOBJECT_ID = 1", "object name"),
    ],
)
def test_a_line_break_in_a_stored_value_is_refused(world, fmt, field, value, fragment):
    """The title and the study's name come from the run's manifest: a control character in
    either is refused, as in --object-name, and no AEM is written."""
    _set_manifest(world, **{field: value})
    refused(
        world,
        ["export", sim_id(world), "--format", fmt, "-o", str(world.outside / "evil.aem")],
        2,
        fragment,
        "printable characters on one line",
    )


@pytest.mark.parametrize("option", ["--object-name", "--object-id", "--originator"])
def test_a_line_break_in_a_name_option_is_refused(world, option):
    refused(
        world,
        [
            "export",
            sim_id(world),
            option,
            "X\nREF_FRAME_A = ICRF",
            "-o",
            str(world.outside / "evil.aem"),
        ],
        2,
        "printable characters on one line",
    )


def test_every_header_and_metadata_value_is_one_printable_line():
    """The library's check, whatever the caller: a failure note or a creation date with a
    line break are refused too."""
    from pads_models.db.export import AttitudeSeries, aem_kvn
    from pads_models.errors import PadsError

    series = AttitudeSeries(
        "RUN", 0, "truth", [953_510_400 * 10**9], [0.0], [UNIT], "study", "title"
    )
    assert "OBJECT_NAME = study" in aem_kvn(series, created="2026-01-01T00:00:00")
    bad = AttitudeSeries(
        "RUN",
        0,
        "truth",
        [953_510_400 * 10**9],
        [0.0],
        [UNIT],
        "study",
        "title",
        note="failed\nOBJECT_NAME = EVIL",
    )
    with pytest.raises(PadsError, match="failure note"):
        aem_kvn(bad)
    with pytest.raises(PadsError, match="creation date"):
        aem_kvn(series, created="2026\nOBJECT_NAME = EVIL")
