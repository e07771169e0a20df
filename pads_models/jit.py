"""The compiled kernels (numba) of the sequential loops: the Level-1 recursion, the truth
attitude, the gyro pulse loop and the gimbal friction loop.

They are compiled on first use and cached in the user's cache folder
(``$XDG_CACHE_HOME/pads/numba``, else ``~/.cache/pads/numba``; ``NUMBA_CACHE_DIR`` wins), not
beside the installed package, which may be read-only.  ``announce`` says, before a kernel
is first compiled, that it will be (``pads_models.notices``, which the command line sends to
stderr: "compiling ... (first run only)").
"""

from __future__ import annotations

from pathlib import Path
import numba
from numba.core import config

from pads_models import cache, notices


def cache_folder() -> Path:
    return cache.folder("numba")


if not config.CACHE_DIR:              # set before any kernel is decorated
    config.CACHE_DIR = str(cache_folder())


def njit(*args, **kwargs):
    """``numba.njit`` with the cache on and the GIL released (the kernels touch no Python
    object)."""
    return numba.njit(*args, cache=True, nogil=True, **kwargs)


def uncached(kernels) -> list:
    """The kernels that have no compiled version in the cache yet (numba's own index; an
    unknown numba layout counts as cached, so that nothing is announced wrongly)."""
    out = []
    for kernel in kernels:
        try:
            if not kernel.signatures and not kernel._cache._cache_file._load_index():
                out.append(kernel)
        except (AttributeError, OSError):
            continue
    return out


def announce(what: str, kernels) -> None:
    """Say that ``what`` is being compiled when some of ``kernels`` are not cached."""
    if notices.handler is not None and uncached(kernels):
        notices.notify(f"compiling {what} (first run only; cached in {config.CACHE_DIR})")
