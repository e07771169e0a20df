"""Where the work runs: in this process, in a local process pool, or on a Dask cluster.

Work is split into chunks that do not depend on the number of workers (a simulation's chunk is
a fixed block of Monte Carlo runs), and results come back in chunk order, so every executor and
every worker count gives the same bits.

With a Dask executor each chunk is sent to a worker and its result is returned to this process,
which alone writes the study database (docs/cluster.md).  Dask is imported only when a Dask
executor is chosen.
"""

from __future__ import annotations

import itertools
import os
import signal
from collections import deque
from contextlib import contextmanager
from dataclasses import dataclass
from typing import Callable, Iterable, Iterator

from pads_models import DISTRIBUTION
from pads_models.errors import PadsError

EXECUTORS = ("local", "dask", "dask-local")
CONNECT_TIMEOUT_S = 5.0
DASK_EXTRA = (
    f"install the dask extra: pip install '{DISTRIBUTION}[dask]' (in a clone: "
    "pip install -e '.[dask]')"
)


@dataclass(frozen=True)
class Execution:
    """How to run: where (``local``, ``dask`` on the cluster at ``scheduler``, ``dask-local``
    on a cluster started for the command), on how many worker processes (``local`` and
    ``dask-local``; a cluster's workers are its own).  Not part of a study: it never changes
    a result, so it does not change the study's sha256; the manifest records it."""

    executor: str = "local"
    workers: int = 1
    scheduler: str | None = None
    map: Callable | None = None  # instead of all that: map(fn, chunks) -> results in order
    connect_timeout_s: float = CONNECT_TIMEOUT_S  # for the scheduler of ``dask``

    def __post_init__(self):
        if self.executor not in EXECUTORS:
            raise PadsError(
                f"executor: expected one of {', '.join(EXECUTORS)}, got {self.executor!r}"
            )
        if (
            isinstance(self.workers, bool)
            or not isinstance(self.workers, int)
            or not 1 <= self.workers <= 256
        ):
            raise PadsError(f"workers: expected a whole number from 1 to 256, got {self.workers!r}")

    @classmethod
    def from_options(cls, executor: str, workers: int, scheduler: str | None) -> Execution:
        """A checked Execution from the command-line options: PadsError on a bad combination,
        a malformed scheduler address, or a Dask executor without Dask installed."""
        if scheduler is not None and executor != "dask":
            raise PadsError(f"--scheduler is for --executor dask (got --executor {executor})")
        if executor == "dask" and scheduler is None:
            raise PadsError(
                "--executor dask needs --scheduler ADDRESS (e.g. tcp://10.0.0.5:8786;"
                " --executor dask-local starts a local cluster)"
            )
        if executor == "dask" and workers != 1:
            raise PadsError(
                "--workers is not used with --executor dask: a cluster's workers "
                "are set where they start (dask worker ADDRESS --nworkers N)"
            )
        if executor != "local":
            try:
                from distributed.comm.addressing import get_address_host_port
            except ImportError:
                raise PadsError(f"--executor {executor}: {DASK_EXTRA}") from None
            try:
                if scheduler is not None:
                    get_address_host_port(scheduler)
            except ValueError as exc:
                raise PadsError(
                    f"--scheduler {scheduler}: not a Dask scheduler address ({exc});"
                    " expected e.g. tcp://10.0.0.5:8786"
                ) from None
        timeout = os.environ.get("PADS_DASK_CONNECT_TIMEOUT_S")
        try:
            connect = float(timeout) if timeout else CONNECT_TIMEOUT_S
        except ValueError:
            raise PadsError(
                f"PADS_DASK_CONNECT_TIMEOUT_S: expected seconds, got {timeout!r}"
            ) from None
        return cls(executor, workers, scheduler, connect_timeout_s=connect)

    def record(self) -> dict:
        return {
            "executor": "map" if self.map is not None else self.executor,
            "workers": self.workers,
            "scheduler": self.scheduler,
        }


IN_PROCESS = Execution()

_SINGLE_THREAD = {
    "OMP_NUM_THREADS": "1",
    "OPENBLAS_NUM_THREADS": "1",
    "MKL_NUM_THREADS": "1",
    "NUMBA_NUM_THREADS": "1",
}


def map_chunks(
    fn: Callable,
    chunks: Iterable,
    execution: Execution = IN_PROCESS,
    progress: Callable[[int], None] | None = None,
) -> list:
    """[fn(c) for c in chunks], in order, where ``execution`` says (see ``imap_chunks``);
    ``progress(1)`` is called as each chunk completes."""
    out = []
    for result in imap_chunks(fn, chunks, execution):
        out.append(result)
        if progress:
            progress(1)
    return out


def imap_chunks(fn: Callable, chunks: Iterable, execution: Execution = IN_PROCESS) -> Iterator:
    """fn(c) for each chunk, yielded in chunk order as they complete, where ``execution``
    says: in this process (``local`` with 1 worker, or a single chunk), a local process
    pool, or a Dask cluster.  At most a few chunks per worker are in flight, so results
    never pile up faster than the caller consumes them; a chunk's exception is raised here.
    The pool's workers exit when this process dies."""
    chunks = list(chunks)
    if execution.map is not None:
        yield from _checked_map(fn, chunks, execution.map)
        return
    if execution.executor != "local":
        yield from _imap_dask(fn, chunks, execution)
        return
    workers = execution.workers
    if in_process(execution, len(chunks)):
        for chunk in chunks:
            yield fn(chunk)
        return
    import multiprocessing
    from concurrent.futures import ProcessPoolExecutor

    context = multiprocessing.get_context("fork" if os.name == "posix" else "spawn")
    ahead = 2 * workers
    with ProcessPoolExecutor(
        max_workers=min(workers, len(chunks)),
        mp_context=context,
        initializer=_start_worker,
        initargs=(os.getpid(),),
    ) as pool:
        pending = deque()
        items = iter(chunks)
        for chunk in itertools.islice(items, ahead):
            pending.append(pool.submit(fn, chunk))
        while pending:
            result = pending.popleft().result()
            for chunk in itertools.islice(items, 1):
                pending.append(pool.submit(fn, chunk))
            yield result


# chunks computed at once in this process (``local`` with one worker) on two or more
# processors: the kernels release the GIL, but Python's work between them runs one thread at
# a time, so a third thread would add little (benchmarks/RESULTS-startup.md)
CHUNK_THREADS = 2


def chunk_threads(n_chunks: int) -> int:
    """How many of ``n_chunks`` chunks ``stream_chunks`` computes at once in this process: two
    on two or more processors (``jit.processors``: a pool worker or ``NUMBA_NUM_THREADS=1``
    has one), one otherwise."""
    from pads_models import jit

    return max(1, min(CHUNK_THREADS, n_chunks, jit.processors()))


def stream_chunks(parts_of: Callable, chunks: list, threads: int = 1) -> Iterator:
    """The parts of every chunk (``parts_of(chunk)``, an iterator), in chunk order, computed
    in this process, ``threads`` chunks at a time: each in a thread of its own whose kernel
    calls are whole (``jit.whole_calls``), handing over one part at a time (a thread waits
    while its finished part is not taken), the next chunk started when one has been taken
    whole.  A chunk's exception is raised where its parts stop.  Closing the stream (an
    error, Ctrl-C) does not wait for the threads: they stop at their next part, and as
    daemons they do not keep an interrupted command from exiting (they write nothing)."""
    if threads <= 1 or len(chunks) <= 1:
        for chunk in chunks:
            yield from parts_of(chunk)
        return
    import queue
    import threading

    closed = threading.Event()

    def hand_over(box, item) -> bool:
        while not closed.is_set():
            try:
                box.put(item, timeout=0.05)
                return True
            except queue.Full:
                pass
        return False

    def compute(chunk, box):
        from pads_models import jit

        jit.whole_calls()
        try:
            for part in parts_of(chunk):
                if not hand_over(box, (False, part)):
                    return
            hand_over(box, (True, None))
        except BaseException as exc:  # raised in the stream, in chunk order
            hand_over(box, (True, exc))

    def start(chunk):
        box = queue.Queue(maxsize=1)
        thread = threading.Thread(target=compute, args=(chunk, box), name="pads-chunk")
        thread.daemon = True
        thread.start()
        return thread, box

    todo = iter(chunks)
    running = deque(start(chunk) for chunk in itertools.islice(todo, threads))
    try:
        while running:
            thread, box = running.popleft()
            while True:
                last, item = box.get()
                if not last:
                    yield item
                elif item is None:
                    break
                else:
                    raise item
            thread.join()  # it has handed over its last part
            running.extend(start(chunk) for chunk in itertools.islice(todo, 1))
    finally:
        closed.set()


def in_process(execution: Execution, n_chunks: int) -> bool:
    """Whether ``imap_chunks`` runs the chunks in this process (``local`` with one worker,
    or a single chunk; not a ``map``)."""
    return (
        execution.map is None
        and execution.executor == "local"
        and (execution.workers <= 1 or n_chunks <= 1)
    )


class _Numbered:
    """``fn`` of a numbered chunk, returned with its number (picklable when ``fn`` is), so
    that what a ``map`` gives back can be checked against the chunks sent."""

    def __init__(self, fn: Callable):
        self.fn = fn

    def __call__(self, item):
        number, chunk = item
        return number, self.fn(chunk)


def _checked_map(fn: Callable, chunks: list, map_: Callable) -> Iterator:
    """The results of ``map_(fn, chunks)``, checked to be those of every chunk once, in
    order: a map that drops, repeats or reorders chunks is a PadsError, not results of the
    wrong runs."""
    rule = "a map must return fn(chunk) for every chunk once, in order"
    expected = 0
    for item in map_(_Numbered(fn), list(enumerate(chunks))):
        number = (
            item[0]
            if isinstance(item, tuple) and len(item) == 2 and isinstance(item[0], int)
            else None
        )
        if expected >= len(chunks):
            raise PadsError(f"map: returned more results than the {len(chunks)} chunks ({rule})")
        if number != expected:
            got = (
                "something that is not fn(chunk)"
                if number is None
                else f"chunk {number}'s result again"
                if number < expected
                else f"chunk {number}'s result"
            )
            raise PadsError(
                f"map: returned {got} where chunk {expected}'s was due, of {len(chunks)} ({rule})"
            )
        expected += 1
        yield item[1]
    if expected < len(chunks):
        raise PadsError(f"map: returned {expected} results for {len(chunks)} chunks ({rule})")


def _start_worker(parent_pid: int) -> None:
    """A pool worker's start: it exits when the parent process dies (even by SIGKILL), takes
    SIGTERM's default action (a handler inherited from the parent would raise in the
    task, which the pool reports and survives) and leaves Ctrl-C to the parent; its kernel
    calls are not split across threads."""
    signal.signal(signal.SIGTERM, signal.SIG_DFL)
    signal.signal(signal.SIGINT, signal.SIG_IGN)
    try:
        import ctypes

        libc = ctypes.CDLL("libc.so.6", use_errno=True)
        libc.prctl(1, signal.SIGTERM)  # PR_SET_PDEATHSIG
    except (OSError, AttributeError):
        pass
    if os.getppid() != parent_pid:  # the parent died before prctl
        os._exit(1)
    from pads_models import jit

    jit.single_threaded()  # the pool has a worker for each processor: no kernel call is split


def _imap_dask(fn: Callable, chunks: list, execution: Execution) -> Iterator:
    """Chunks on a Dask cluster, a bounded number in flight, yielded in order."""
    with _dask_client(execution) as client:
        ahead = max(4, 2 * len(client.scheduler_info().get("workers", {})))
        pending = deque()
        items = iter(chunks)
        for chunk in itertools.islice(items, ahead):
            pending.append(client.submit(fn, chunk, pure=False))
        while pending:
            result = pending.popleft().result()  # raises the chunk's exception
            for chunk in itertools.islice(items, 1):
                pending.append(client.submit(fn, chunk, pure=False))
            yield result


@contextmanager
def _dask_client(execution: Execution) -> Iterator:
    """A client of the cluster at ``execution.scheduler``, or of a LocalCluster of
    ``execution.workers`` processes of one thread, closed afterwards.  The LocalCluster's
    worker processes start with single-threaded BLAS and numba (set before they import
    anything); a cluster's workers are started so by whoever starts them (docs/cluster.md)."""
    import logging

    from distributed import Client, LocalCluster

    if execution.executor == "dask-local":
        # silent: the workers' shutdown races log tracebacks; a chunk's error still comes back
        with (
            LocalCluster(
                n_workers=execution.workers,
                threads_per_worker=1,
                processes=True,
                dashboard_address="127.0.0.1:0",
                silence_logs=logging.CRITICAL,
                env=_SINGLE_THREAD,
            ) as cluster,
            Client(cluster, set_as_default=False) as client,
        ):
            yield client
        return
    try:
        client = Client(
            execution.scheduler, timeout=execution.connect_timeout_s, set_as_default=False
        )
    except Exception as exc:  # refused, timed out, or something else answered
        raise PadsError(
            f"--scheduler {execution.scheduler}: cannot reach a Dask scheduler ({exc})"
        ) from None
    with client:
        yield client
