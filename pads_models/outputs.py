"""The files a user names for pads to write (``export -o``, ``report -o``, ``plot --out``,
``regress --junit``, ``compare --plot``, ``availability --catalog-out``, ``studies copy``):
one check decides, before any work, whether a path may be written, and one writer writes it.

A path is refused, with nothing written, when it is longer than the file system allows (a
name over its NAME_MAX bytes, a path over PATH_MAX), its folder does not exist, it lies inside
the study database (the folder's links resolved, then compared by device and inode, so no
other spelling of the database gets in: a run's own file or the database's marker could be
replaced), it exists and is not a regular file (a symbolic link, dangling or not, a folder, a
device, a FIFO or a socket, whatever ``force`` says: writing there would put a regular file
where the link or the device was), it is a regular file and ``force`` is not given, or its
folder is on a read-only file system or not writable.

The write is atomic: a temporary file beside the target (a short name of its own, so that a
target name at the limit still fits), flushed to disk, the target checked once more, then the
temporary file renamed over it and the folder flushed.  The system's refusals become one
line: a full disk, a read-only file system or no permission are ``EnvironmentRefused``
(exit 1), the rest (a name too long, a folder gone) ``PadsError``.
"""

from __future__ import annotations

import errno
import os
import secrets
import stat
from contextlib import contextmanager
from pathlib import Path

from pads_models.errors import EnvironmentRefused, PadsError

_ENVIRONMENT = {
    errno.ENOSPC: "no space left on the device",
    errno.EDQUOT: "disk quota exceeded",
    errno.EROFS: "read-only file system",
    errno.EACCES: "permission denied",
    errno.EPERM: "permission denied",
    errno.EFBIG: "file too large for the file system",
    errno.EIO: "input/output error",
}
_KINDS = [
    (stat.S_ISLNK, "a symbolic link"),
    (stat.S_ISDIR, "a folder"),
    (stat.S_ISCHR, "a character device"),
    (stat.S_ISBLK, "a block device"),
    (stat.S_ISFIFO, "a FIFO"),
    (stat.S_ISSOCK, "a socket"),
]


def shown(path) -> str:
    """A path as one line of an error message (quoted if it holds a control character)."""
    text = str(path)
    return text if text.isprintable() else repr(text)


def os_error(path, exc: OSError) -> PadsError:
    """The one-line error of a system call that failed on ``path``."""
    reason = _ENVIRONMENT.get(exc.errno)
    if reason:
        return EnvironmentRefused(f"{shown(path)}: cannot write: {reason}")
    return PadsError(f"{shown(path)}: cannot write: {(exc.strerror or str(exc)).lower()}")


def _limits(path: Path) -> None:
    """The name and path length limits of the file system (``os.pathconf``)."""
    if "\0" in str(path):
        raise PadsError(f"{shown(path)}: a path cannot hold a NUL character")
    whole = len(os.fsencode(os.path.abspath(path)))
    path_max = os.pathconf("/", "PC_PATH_MAX")
    if whole >= path_max:
        raise PadsError(
            f"{shown(path)[:60]}...: the path is {whole} bytes long; the system "
            f"takes paths of up to {path_max - 1}"
        )
    existing = path.parent
    while not os.path.isdir(existing) and existing != existing.parent:
        existing = existing.parent
    name_max = os.pathconf(existing, "PC_NAME_MAX")
    for part in path.parts:
        if len(os.fsencode(part)) > name_max:
            raise PadsError(
                f"{shown(part)[:60]}...: a name of {len(os.fsencode(part))} "
                f"bytes; the file system takes names of up to {name_max}"
            )


def _inside(folder: Path, db) -> bool:
    """Whether ``folder`` (resolved) is the database folder ``db`` or inside it."""
    if db is None:
        return False
    try:
        db_stat = os.stat(db)
    except OSError:
        return False  # no database yet: nothing to damage
    for f in (folder, *folder.parents):
        try:
            if os.path.samestat(os.stat(f), db_stat):
                return True
        except OSError:
            continue
    return False


def _writable(folder: Path, path: Path) -> None:
    if os.statvfs(folder).f_flag & os.ST_RDONLY:
        raise EnvironmentRefused(
            f"{shown(path)}: cannot write: {shown(folder)} is on a read-only file system"
        )
    if not os.access(folder, os.W_OK | os.X_OK):
        raise EnvironmentRefused(
            f"{shown(path)}: cannot write in {shown(folder)}: permission denied"
        )


def _target(path: Path, force: bool) -> None:
    """Refuse an existing target that is not a regular file, or any without ``force``."""
    try:
        mode = os.lstat(path).st_mode
    except FileNotFoundError:
        return
    if not stat.S_ISREG(mode):
        kind = next((k for test, k in _KINDS if test(mode)), "not a regular file")
        advice = (
            "give a file name"
            if stat.S_ISDIR(mode)
            else "pads replaces only regular files; give another name"
        )
        raise PadsError(f"{shown(path)}: is {kind}; {advice}")
    if not force:
        raise PadsError(f"{shown(path)}: exists (use --force to replace it)")


def check_output(output, *, force: bool = False, db=None) -> Path:
    """The path ``output`` if pads may write it (see the module's docstring), else a one-line
    error; nothing is written.  ``db``: the study database to keep out of."""
    path = Path(output)
    try:
        _limits(path)
        parent = path.parent
        if not parent.is_dir():
            raise PadsError(f"{shown(path)}: no such folder {shown(parent)}")
        if _inside(parent.resolve(), db):
            raise PadsError(
                f"{shown(path)}: inside the study database {shown(db)}; write it elsewhere"
            )
        _target(path, force)
        _writable(parent, path)
    except OSError as exc:
        raise os_error(path, exc) from None
    return path


def check_output_folder(folder, *, db=None) -> Path:
    """A folder for pads to write files into (missing folders are made by
    ``write_figures``), kept out of the study database ``db``; nothing is written."""
    path = Path(folder)
    try:
        _limits(path)
        if os.path.lexists(path) and not path.is_dir():
            raise PadsError(f"{shown(path)}: exists and is not a folder")
        if _inside(path.resolve(), db):
            raise PadsError(
                f"{shown(path)}: inside the study database {shown(db)}; write it elsewhere"
            )
        existing = path
        while not existing.is_dir() and existing != existing.parent:
            existing = existing.parent
        _writable(existing, path)
    except OSError as exc:
        raise os_error(path, exc) from None
    return path


def write_figures(figures: dict, folder, fmt: str = "png", *, db=None) -> list[Path]:
    """Each {name: matplotlib Figure} as ``folder/<name>.<fmt>`` (replacing regular files
    of those names), every target checked before the first is written; each figure closed
    afterwards.  Returns the paths written."""
    import matplotlib.pyplot as plt

    out = check_output_folder(folder, db=db)
    try:
        out.mkdir(parents=True, exist_ok=True)
    except OSError as exc:
        raise os_error(out, exc) from None
    paths = [out / f"{name.rsplit('.', 1)[0]}.{fmt}" for name in figures]
    for path in paths:
        check_output(path, force=True, db=db)
    for path, fig in zip(paths, figures.values(), strict=True):
        with replacing(path, force=True, db=db) as tmp:
            fig.savefig(tmp, format=fmt)
        plt.close(fig)
    return paths


@contextmanager
def replacing(output, *, force: bool = False, db=None):
    """Write ``output`` atomically through a temporary path beside it (with the same
    suffix, for writers that read the format from it): ``with replacing(p) as tmp:`` write
    ``tmp``; on leaving, it is flushed and renamed over ``p``.  ``output`` is checked as
    ``check_output`` does, before and once more just before the rename."""
    path = check_output(output, force=force, db=db)
    suffix = path.suffix if len(path.suffix) <= 16 else ""
    tmp = path.with_name(f".pads-{secrets.token_hex(4)}.tmp{suffix}")
    try:
        yield tmp
        with open(tmp, "rb+") as fh:
            os.fsync(fh.fileno())
        _target(path, force)
        os.replace(tmp, path)
        fd = os.open(path.parent, os.O_RDONLY)
        try:
            os.fsync(fd)
        finally:
            os.close(fd)
    except OSError as exc:
        raise os_error(path, exc) from None
    finally:
        try:
            tmp.unlink(missing_ok=True)
        except OSError:
            pass


def write_output(output, data: bytes | str, *, force: bool = False, db=None) -> Path:
    """Write ``data`` (text is UTF-8) to ``output``, completely or not at all, as
    ``replacing`` does; returns the path."""
    body = data.encode() if isinstance(data, str) else data
    with replacing(output, force=force, db=db) as tmp:
        fd = os.open(tmp, os.O_WRONLY | os.O_CREAT | os.O_EXCL | os.O_CLOEXEC, 0o666)
        with os.fdopen(fd, "wb") as fh:
            fh.write(body)
    return Path(output)
