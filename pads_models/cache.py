"""The user's cache folder of pads (``$XDG_CACHE_HOME/pads``, else ``~/.cache/pads``): the
compiled kernels (``jit``), the memoised Computation row (``analyses.computation``) and the
parsed star catalogues (``ground.catalog``).  Nothing there is a result of record: every
entry is checked when read and recomputed when it does not pass.

What it trusts (numba's kernels are pickles, so whoever can write them runs code in pads):
a folder is used only if it and every folder below it down to the one read (``pads``,
``pads/numba``, ``pads/numba/<module>``, ``pads/computation``, ``pads/catalog``) is a real
folder (not a symbolic link), owned by the user running pads and not writable by group or
others, and no folder above it is writable by others without the sticky bit (where they
could swap it); ownership and modes are POSIX rules, elsewhere only the link and folder
checks apply.  Missing folders are made 0700.  A folder that fails is not used, said once through
``notices``; pads then runs without it.  Entries are read only from regular files (never a
symbolic link, FIFO or device), of a bounded size.

``PADS_NO_CACHE=1`` (or the block of ``disabled()``, which the command line's ``--no-cache``
enters) turns the cache off: nothing is read from it or written to it.
"""

from __future__ import annotations

import os
import stat
import tempfile
from contextlib import contextmanager
from contextvars import ContextVar
from pathlib import Path

from pads_models import notices

OFF = "PADS_NO_CACHE"
POSIX = os.name == "posix"  # ownership and mode bits mean something (not on Windows)
READ_FLAGS = (
    os.O_RDONLY
    | getattr(os, "O_NOFOLLOW", 0)
    | getattr(os, "O_NONBLOCK", 0)
    | getattr(os, "O_CLOEXEC", 0)
)
_noted: set[str] = set()
_reads: ContextVar[list | None] = ContextVar("pads_cache_reads", default=None)


def enabled() -> bool:
    """Whether the cache is on: ``PADS_NO_CACHE`` unset, empty or 0 (false, no, off)."""
    return os.environ.get(OFF, "").strip().lower() in ("", "0", "false", "no", "off")


@contextmanager
def disabled():
    """The cache off within the block, for this process and the worker processes it starts
    (``PADS_NO_CACHE=1`` is set in the environment, and restored afterwards)."""
    before = os.environ.get(OFF)
    os.environ[OFF] = "1"
    try:
        yield
    finally:
        if before is None:
            del os.environ[OFF]
        else:
            os.environ[OFF] = before


def record() -> dict:
    """The cache as a run's manifest records it (like the executor: how, not what)."""
    return {"enabled": enabled(), "folder": str(root())}


def root() -> Path:
    """``$XDG_CACHE_HOME/pads`` (an absolute XDG_CACHE_HOME, as the XDG specification asks;
    else ``~/.cache/pads``)."""
    base = os.environ.get("XDG_CACHE_HOME", "")
    return Path(base if os.path.isabs(base) else Path.home() / ".cache") / "pads"


def folder(*names: str) -> Path | None:
    """The cache folder ``root()/names...``, checked (and made where missing), or None when
    the cache is off or the folder is not trusted."""
    return trusted(root(), *names) if enabled() else None


def trusted(top: Path, *names: str) -> Path | None:
    """``top/names...`` when every folder from ``top`` down passes the rule of this module
    (made 0700 where missing), else None, the reason said once."""
    try:
        os.makedirs(top.parent, mode=0o700, exist_ok=True)
        parent = Path(os.path.realpath(top.parent))
    except OSError as exc:
        return _refuse(top, f"cannot be made ({exc.strerror or exc})")
    for above in (parent, *parent.parents):
        try:
            mode = os.stat(above).st_mode
        except OSError as exc:
            return _refuse(top, f"cannot be checked ({exc.strerror or exc})")
        if POSIX and mode & stat.S_IWOTH and not mode & stat.S_ISVTX:
            return _refuse(
                top,
                f"is inside {above}, which others can write (mode "
                f"{stat.S_IMODE(mode):04o}, no sticky bit)",
            )
    path = parent / top.name
    for name in ("", *names):
        path = path / name if name else path
        why = _untrusted(path)
        if why:
            return _refuse(path, why)
    return path


def _untrusted(path: Path) -> str | None:
    """Why ``path`` (made 0700 when missing) is not a folder pads may trust, or None."""
    try:
        os.mkdir(path, 0o700)
    except FileExistsError:
        pass
    except OSError as exc:
        return f"cannot be made ({exc.strerror or exc})"
    try:
        st = os.lstat(path)
    except OSError as exc:
        return f"cannot be checked ({exc.strerror or exc})"
    if stat.S_ISLNK(st.st_mode):
        return "is a symbolic link"
    if not stat.S_ISDIR(st.st_mode):
        return "is not a folder"
    if POSIX and st.st_uid != os.geteuid():
        return f"belongs to another user (uid {st.st_uid})"
    if POSIX and st.st_mode & (stat.S_IWGRP | stat.S_IWOTH):
        return f"is writable by group or others (mode {stat.S_IMODE(st.st_mode):04o})"
    return None


def _refuse(path: Path, why: str) -> None:
    message = f"cache folder {path} {why}: not used (nothing is read from it or written to it)"
    if message not in _noted:
        _noted.add(message)
        notices.notify(message)
    return None


# --------------------------------------------------------------------------- entries


def read_entry(path: Path, max_bytes: int) -> bytes | None:
    """The bytes of the entry at ``path`` if it is a regular file of at most ``max_bytes``
    (checked before it is opened, and again on the open file: a symbolic link is not
    followed, a FIFO not waited on), else None."""
    try:
        if not stat.S_ISREG(os.lstat(path).st_mode):
            return None
        fd = os.open(path, READ_FLAGS)
    except OSError:
        return None
    with open(fd, "rb", closefd=True) as f:
        st = os.fstat(f.fileno())
        if not stat.S_ISREG(st.st_mode) or st.st_size > max_bytes:
            return None
        data = f.read(max_bytes + 1)
    return data if len(data) <= max_bytes else None


def write_entry(path: Path, data: bytes) -> None:
    """Write the entry whole or not at all (beside, then renamed over whatever was there);
    a cache that cannot be written is no error."""
    tmp = None
    try:
        fd, tmp = tempfile.mkstemp(dir=path.parent, suffix=".tmp")
        with open(fd, "wb", closefd=True) as f:
            f.write(data)
        os.replace(tmp, path)
    except OSError:
        if tmp is not None:
            try:
                os.unlink(tmp)
            except OSError:
                pass


@contextmanager
def reads():
    """The names of the entries read from the cache within the block (a list filled as
    they are used), so that a result can say what it did not compute."""
    found: list[str] = []
    token = _reads.set(found)
    try:
        yield found
    finally:
        _reads.reset(token)


def used(name: str) -> None:
    """Record that the entry ``name`` was read and used (see ``reads``)."""
    found = _reads.get()
    if found is not None:
        found.append(name)
