"""The compiled kernels of the sequential loops: the Level-1 recursion, the truth attitude,
the gyro pulse loop, the covariance step sums and the gimbal friction loop.

A kernel is a numba function.  One declared with the types of its arguments
(``njit(signature=...)``, an entry point called from Python) is compiled ahead of time when
pads is installed (``pads_models.jit_compile``, into the extension module
``pads_models._kernels``): its call imports neither numba nor anything else, and runs the
same machine code as numba's JIT would, to the bit (tests/test_jit_compile.py).  The
compiled version is used when it was built from the kernel's module as it is now (a
fingerprint of the module's file) and the call's arguments are of the declared types
(C-contiguous arrays of the declared dtype and dimensions, the written ones writeable);
otherwise, or with ``PADS_JIT=1``, the kernel goes through numba's JIT as below.  Both
release the GIL while a kernel runs, so kernels run side by side in threads: ``across_runs``
splits a call of a kernel over independent runs in two, on a machine with two processors.

numba's JIT compiles on first use and caches in the user's cache folder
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

numba itself (0.3-0.7 s with the scipy it loads) is imported only when a kernel goes through
the JIT or is looked into: ``njit`` returns a ``Kernel`` standing for the dispatcher, and
the first such use makes the dispatchers of all of them, putting the dispatchers of the
helpers (the kernels without a signature, which only kernels call) in place of their
``Kernel`` in the modules, as numba needs.
"""

from __future__ import annotations

import hashlib
import os
import re
import sys
import threading
from pathlib import Path

import numpy as np

from pads_models import cache, notices

if os.environ.get("NUMBA_CACHE_DIR"):  # the user's choice, checked as ours
    TOP, BELOW = Path(os.environ["NUMBA_CACHE_DIR"]), ()
else:  # given to numba before any kernel is compiled
    TOP, BELOW = cache.root(), ("numba",)
_kernels: list[Kernel] = []  # every kernel defined, in order
_numba = None  # the numba module, once a kernel has been used
_sources: dict[str, bytes] = {}  # module name -> its file, read on its kernels' first call
# how the compiled versions are built (``jit_compile``): a new recipe makes them out of date
RECIPE = b"pycc, the GIL released\n"
DTYPES = {"f8": np.float64, "i8": np.int64, "b1": np.bool_}
SCALARS = {  # the Python values a scalar argument takes in the compiled version
    "f8": (float, int, np.floating, np.integer),
    "i8": (int, np.integer),
    "b1": (bool, np.bool_),
}


def cache_folder() -> Path:
    return TOP.joinpath(*BELOW)


def njit(function=None, *, signature: str | None = None, **options):
    """``numba.njit`` with the GIL released (the kernels touch no Python object) and its
    cache through ``KernelCache``, made on first use (``Kernel``).  ``signature``: the
    argument types of an entry point, compiled ahead of time, e.g. ``"f8[:], i8, out
    f8[:,:]"`` (scalars f8, i8, b1; arrays of them, C-contiguous; ``out``: written)."""
    if function is None:
        return lambda f: njit(f, signature=signature, **options)
    kernel = Kernel(function, options, signature)
    _kernels.append(kernel)
    return kernel.dispatcher() if _numba is not None and signature is None else kernel


def parse_signature(signature: str) -> tuple[tuple[str, int, bool], ...]:
    """(dtype code, dimensions (0: a scalar), written) of each argument of a signature."""
    args = []
    for text in re.split(r",(?![^\[]*\])", signature):  # the commas outside brackets
        match = re.fullmatch(r"\s*(out\s+)?(f8|i8|b1)(\[[:,\s]*\])?\s*", text)
        if match is None or (match[1] and not match[3]):
            raise ValueError(f"kernel signature: {text.strip()!r} is not a type")
        args.append((match[2], (match[3] or "").count(":"), bool(match[1])))
    return tuple(args)


def numba_signature(signature: str) -> str:
    """The numba signature of the compiled version: ``void(...)``, arrays C-contiguous."""
    return "void({})".format(
        ", ".join(
            code if not n else f"{code}[{', '.join([':'] * (n - 1) + ['::1'])}]"
            for code, n, _ in parse_signature(signature)
        )
    )


def export_name(kernel: Kernel) -> str:
    """The kernel's name in ``pads_models._kernels``."""
    return f"{kernel.__module__.replace('.', '_')}__{kernel.__name__}"


def fingerprint(kernel: Kernel) -> int:
    """A signed 64-bit digest of the kernel's module file and signature: the compiled
    version is current when it was built with the same."""
    module = kernel.__module__
    if module not in _sources:
        _sources[module] = Path(sys.modules[module].__file__).read_bytes()
    digest = hashlib.sha256(RECIPE + _sources[module] + kernel.signature.encode()).digest()
    return int.from_bytes(digest[:8], "little", signed=True)


class Kernel:
    """A kernel: its compiled version when current and the arguments conform, else its numba
    dispatcher, made on first use (attributes also go to it)."""

    def __init__(self, function, options, signature=None):
        self.__name__ = function.__name__
        self.__qualname__ = function.__qualname__
        self.__module__ = function.__module__
        self.__doc__ = function.__doc__
        self._function, self._options, self._dispatcher = function, options, None
        self.signature = signature
        self._args = parse_signature(signature) if signature else ()
        self._compiled = None  # the compiled version, False when there is none to use

    def dispatcher(self):
        if self._dispatcher is None:
            with _building:  # kernels are called from threads (servo-design's analyses)
                if self._dispatcher is None:
                    _build()
        return self._dispatcher

    def compiled(self):
        """The compiled version of the kernel when it is current, else None."""
        if self._compiled is None:
            self._compiled = _compiled_version(self) or False
        return self._compiled or None

    def conforms(self, args) -> bool:
        """Whether ``args`` are of the declared types (the compiled version checks none)."""
        if len(args) != len(self._args):
            return False
        for value, (code, n, written) in zip(args, self._args, strict=True):
            if not n:
                if not isinstance(value, SCALARS[code]) or (
                    code != "b1" and isinstance(value, (bool, np.bool_))
                ):
                    return False
            elif not (
                type(value) is np.ndarray
                and value.dtype == DTYPES[code]
                and value.ndim == n
                and value.flags.c_contiguous
                and value.flags.aligned
                and (value.flags.writeable or not written)
            ):
                return False
        return True

    def __call__(self, *args, **kwargs):
        compiled = self.compiled() if self.signature else None
        if compiled is not None and not kwargs and self.conforms(args):
            return compiled(*args)
        return self.dispatcher()(*args, **kwargs)

    def __getattr__(self, name):
        if name.startswith("__") or name in ("_function", "_options", "_dispatcher"):
            raise AttributeError(name)
        return getattr(self.dispatcher(), name)


_module = None  # pads_models._kernels, False when it cannot be imported
_building = threading.Lock()  # held while the dispatchers are made


def _compiled_version(kernel: Kernel):
    """The kernel's function in ``pads_models._kernels`` if it was built from the kernel as
    it is now (and ``PADS_JIT`` is not 1), else None."""
    global _module
    if os.environ.get("PADS_JIT") == "1":
        return None
    if _module is None:
        try:
            from pads_models import _kernels as _module
        except ImportError:  # not built (a checkout before its first install), or broken
            _module = False
    name = export_name(kernel)
    built = getattr(_module, name + "__fingerprint", None) if _module else None
    try:
        if built is None or built() != fingerprint(kernel):
            return None
    except OSError:  # the module's file cannot be read: nothing to check against
        return None
    return getattr(_module, name)


def _build() -> None:
    """Import numba, make every kernel's dispatcher and put those of the helpers in place of
    their ``Kernel`` in the kernels' modules (an entry point stays a ``Kernel``, to choose
    its compiled version at each call)."""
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
    helpers = {id(k): k._dispatcher for k in _kernels if k.signature is None}
    for module in {k._function.__module__ for k in _kernels}:
        names = vars(sys.modules[module]) if module in sys.modules else {}
        for name, value in list(names.items()):
            if isinstance(value, Kernel) and id(value) in helpers:
                names[name] = helpers[id(value)]


# a call whose run arrays hold fewer values than this is not split (a hand-over to the helper
# thread costs some 0.05 ms)
SPLIT_MIN_VALUES = 20_000
_helper = None  # the thread that runs the second half of a split call, made on first use
_n_processors = None
_thread = threading.local()  # .whole: this thread's calls are not split (whole_calls)


def across_runs(kernel, runs: tuple[int, ...], *args) -> None:
    """``kernel(*args)`` for a kernel whose runs are independent (its loop over the runs
    touches nothing of another run), with the runs split in two on a machine with two or more
    processors: the arguments at positions ``runs`` have the runs on their first axis, and
    the second half of them goes to a helper thread while this one does the first.  Each
    run's arithmetic is the same, so are its bits (tests/test_across_runs.py)."""
    global _helper
    n_runs = args[runs[0]].shape[0]
    if (
        n_runs < 2
        or max(args[i].size for i in runs) < SPLIT_MIN_VALUES
        or processors() < 2
        or getattr(_thread, "whole", False)
    ):
        kernel(*args)
        return
    half = n_runs // 2
    first = [a[:half] if i in runs else a for i, a in enumerate(args)]
    second = [a[half:] if i in runs else a for i, a in enumerate(args)]
    if _helper is None:
        from concurrent.futures import ThreadPoolExecutor

        _helper = ThreadPoolExecutor(1, thread_name_prefix="pads-kernel")
    other = _helper.submit(kernel, *second)
    try:
        kernel(*first)
    finally:
        other.result()


def single_threaded() -> None:
    """Run this process's kernel calls whole, in the calling thread (a pool worker: the pool
    has a process for each processor already)."""
    global _n_processors
    _n_processors = 1


def whole_calls() -> None:
    """Run the calling thread's kernel calls whole (a thread of ``execution.stream_chunks``:
    the chunks computed beside it use the other processors)."""
    _thread.whole = True


def _forget_helper() -> None:
    """In a forked child: the helper thread was not copied, so a new one is made on use, and
    the child's processors are looked up again."""
    global _helper, _n_processors
    _helper = _n_processors = None


if hasattr(os, "register_at_fork"):
    os.register_at_fork(after_in_child=_forget_helper)


def processors() -> int:
    """The processors this process's kernels may run on (looked up once): those it may run
    on, at most ``NUMBA_NUM_THREADS`` when that is set (a ``dask-local`` worker's is 1)."""
    global _n_processors
    if _n_processors is None:
        try:
            n = len(os.sched_getaffinity(0))
        except (AttributeError, OSError):
            n = os.cpu_count() or 1
        limit = os.environ.get("NUMBA_NUM_THREADS", "")
        _n_processors = min(n, int(limit)) if limit.isdigit() and int(limit) > 0 else n
    return _n_processors


def uncached(kernels) -> list:
    """The kernels that have no compiled version in the cache yet (numba's own index)."""
    from pads_models.jit_cache import KernelCache

    return [
        k
        for k in kernels
        if not k.signatures and not (isinstance(k._cache, KernelCache) and k._cache.cached())
    ]


def announce(what: str, kernels) -> None:
    """Say that ``what`` is being compiled when some of ``kernels`` are not cached (none are
    when every entry point among them has its current compiled version: the helpers are
    compiled into them)."""
    entries = [k for k in kernels if getattr(k, "signature", None)]
    if notices.handler is None or (entries and all(k.compiled() for k in entries)):
        return
    missing = uncached(kernels)
    if missing:
        on = all(k._cache.cache_path for k in missing)
        notices.notify(
            f"compiling {what} "
            + (f"(first run only; cached in {cache_folder()})" if on else "(not cached)")
        )
