"""The compiled kernels (numba) of the sequential loops: the Level-1 recursion, the truth
attitude, the gyro pulse loop and the gimbal friction loop.

They are compiled on first use and cached in the user's cache folder
(``$XDG_CACHE_HOME/pads/numba``, else ``~/.cache/pads/numba``; ``NUMBA_CACHE_DIR``, when the
user sets it, instead), not beside the installed package, which may be read-only.  numba's
cache is pickles, so it is used under ``pads_models.cache``'s rule: every folder from
``pads`` (or from ``NUMBA_CACHE_DIR``) down to the kernel's own is checked when the kernel
is first compiled, and a folder that fails (or ``PADS_NO_CACHE=1``, ``--no-cache``) leaves
the kernels compiled in memory, nothing read or written.  An entry numba cannot read (a
truncated or garbage index or data file, a FIFO in its place) is dropped and the kernel
compiled again, said once.  ``announce`` says, before a kernel is first compiled, that it
will be (``pads_models.notices``, which the command line sends to stderr: "compiling ...
(first run only)").

numba itself (0.2-0.5 s) is imported only when a kernel is first called or looked into:
``njit`` returns a ``Kernel`` standing for the dispatcher, and the first use of any kernel
makes the dispatchers of all of them, putting each in place of its ``Kernel`` in the modules
of the kernels (so that kernels calling kernels see dispatchers, as numba needs).  A command
that defines kernels but runs none (``pads budget``) never imports numba.
"""

from __future__ import annotations

import os
import sys
from pathlib import Path

from pads_models import cache, notices

if os.environ.get("NUMBA_CACHE_DIR"):  # the user's choice, checked as ours
    TOP, BELOW = Path(os.environ["NUMBA_CACHE_DIR"]), ()
else:  # given to numba before any kernel is compiled
    TOP, BELOW = cache.root(), ("numba",)
_kernels: list[Kernel] = []  # every kernel defined, in order
_numba = None  # the numba module, once a kernel has been used


def cache_folder() -> Path:
    return TOP.joinpath(*BELOW)


def njit(function=None, **options):
    """``numba.njit`` with the GIL released (the kernels touch no Python object) and its
    cache through ``KernelCache``, made on first use (``Kernel``)."""
    if function is None:
        return lambda f: njit(f, **options)
    kernel = Kernel(function, options)
    _kernels.append(kernel)
    return kernel.dispatcher() if _numba is not None else kernel


class Kernel:
    """A kernel whose numba dispatcher is made on first use: calls and attributes go to it."""

    def __init__(self, function, options):
        self.__name__ = function.__name__
        self.__qualname__ = function.__qualname__
        self.__module__ = function.__module__
        self.__doc__ = function.__doc__
        self._function, self._options, self._dispatcher = function, options, None

    def dispatcher(self):
        if self._dispatcher is None:
            _build()
        return self._dispatcher

    def __call__(self, *args, **kwargs):
        return self.dispatcher()(*args, **kwargs)

    def __getattr__(self, name):
        if name.startswith("__") or name in ("_function", "_options", "_dispatcher"):
            raise AttributeError(name)
        return getattr(self.dispatcher(), name)


def _build() -> None:
    """Import numba, make every kernel's dispatcher and put it in place of its ``Kernel``
    in the kernels' modules."""
    global _numba
    import numba
    from numba.core import config

    from pads_models.jit_cache import KernelCache

    config.CACHE_DIR = str(cache_folder())
    _numba = numba
    for kernel in _kernels:
        if kernel._dispatcher is None:
            d = numba.njit(nogil=True, **kernel._options)(kernel._function)
            d._cache = KernelCache(kernel._function, (TOP, *BELOW))  # not numba's own
            kernel._dispatcher = d
    built = {id(k): k._dispatcher for k in _kernels}
    for module in {k._function.__module__ for k in _kernels}:
        names = vars(sys.modules[module]) if module in sys.modules else {}
        for name, value in list(names.items()):
            if isinstance(value, Kernel) and id(value) in built:
                names[name] = built[id(value)]


def uncached(kernels) -> list:
    """The kernels that have no compiled version in the cache yet (numba's own index)."""
    from pads_models.jit_cache import KernelCache

    return [
        k
        for k in kernels
        if not k.signatures and not (isinstance(k._cache, KernelCache) and k._cache.cached())
    ]


def announce(what: str, kernels) -> None:
    """Say that ``what`` is being compiled when some of ``kernels`` are not cached."""
    missing = uncached(kernels) if notices.handler is not None else []
    if missing:
        on = all(k._cache.cache_path for k in missing)
        notices.notify(
            f"compiling {what} "
            + (f"(first run only; cached in {cache_folder()})" if on else "(not cached)")
        )
