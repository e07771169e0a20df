"""numba's cache of the kernels of ``pads_models.jit``, under ``pads_models.cache``'s rule
(imported with numba, when a kernel is first used)."""

from __future__ import annotations

import inspect
import os
import stat
from pathlib import Path

from numba.core.caching import FunctionCache, UserProvidedCacheLocator, _Cache

from pads_models import cache, notices

_dropped: list[str] = []  # kernels whose unreadable entries were dropped


class KernelCache(_Cache):
    """numba's cache of one kernel, opened only in a trusted folder with the cache on, and
    whatever numba raises on reading an entry (any exception: garbage unpickles to anything)
    turned into a dropped entry and a compilation."""

    def __init__(self, function, folder: tuple[Path, ...]):
        self._function, self._folder = function, folder  # (top, *below): jit's cache folder
        self._inner: FunctionCache | None = None

    def _open(self) -> FunctionCache | None:
        """numba's cache of the kernel in its checked folder, or None (cache off, folder
        refused, or numba would cache somewhere else)."""
        if not cache.enabled():
            return None
        module = inspect.getfile(self._function)
        folder = cache.trusted(
            *self._folder, UserProvidedCacheLocator.get_suitable_cache_subpath(module)
        )
        if folder is None:
            return None
        if self._inner is None or Path(os.path.realpath(self._inner.cache_path)) != folder:
            try:
                inner = FunctionCache(self._function)
            except Exception:  # noqa: BLE001 (no locator: numba's RuntimeError)
                return None
            if Path(os.path.realpath(inner.cache_path)) != folder:
                return None  # never numba's fall-backs (__pycache__, ...)
            self._inner = inner
        if not _plain_files(self._inner):
            return None
        return self._inner

    def _drop(self, inner: FunctionCache, exc: Exception) -> None:
        """Empty the kernel's index (numba's own flush: written beside, then renamed), so
        that it is compiled and saved again."""
        name = self._function.__qualname__
        try:
            inner.flush()
            what = "dropped; compiling it again"
        except OSError:
            self._inner = None
            what = "compiling it without the cache"
        if not _dropped:  # one note, however many entries are bad
            notices.notify(
                f"numba's cache of {name} could not be read ({type(exc).__name__}): {what}"
            )
        _dropped.append(name)

    @property
    def cache_path(self):
        return None if self._inner is None else self._inner.cache_path

    def load_overload(self, sig, target_context):
        inner = self._open()
        if inner is None:
            return None
        try:
            return inner.load_overload(sig, target_context)
        except Exception as exc:  # noqa: BLE001 (see the class)
            self._drop(inner, exc)
            return None

    def save_overload(self, sig, data):
        inner = self._open()
        if inner is None:
            return
        try:
            inner.save_overload(sig, data)
        except Exception as exc:  # noqa: BLE001 (a cache not written is no error)
            self._drop(inner, exc)

    def cached(self) -> bool:
        """Whether numba's index holds a compiled version (an unreadable one is dropped)."""
        inner = self._open()
        if inner is None:
            return False
        load = getattr(getattr(inner, "_cache_file", None), "_load_index", None)
        if load is None:
            return True  # an unknown numba: nothing announced wrongly
        try:
            return bool(load())
        except Exception as exc:  # noqa: BLE001 (see the class)
            self._drop(inner, exc)
            return False

    def enable(self):
        pass

    def disable(self):
        pass

    def flush(self):
        inner = self._open()
        if inner is not None:
            inner.flush()


def _plain_files(inner: FunctionCache) -> bool:
    """Remove the kernel's entries that are not regular files of this user (numba would
    follow a link, or wait on a FIFO for ever); False if one cannot be removed."""
    index = getattr(getattr(inner, "_cache_file", None), "_index_path", None)
    if index is None:
        return True  # an unknown numba: its own files
    prefix = os.path.basename(index)[: -len("nbi")]
    try:
        entries = [e for e in os.scandir(os.path.dirname(index)) if e.name.startswith(prefix)]
        for entry in entries:
            st = entry.stat(follow_symlinks=False)
            if not stat.S_ISREG(st.st_mode) or (cache.POSIX and st.st_uid != os.geteuid()):
                os.unlink(entry.path)
    except OSError:
        return False
    return True
