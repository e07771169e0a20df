"""Where the work runs: in this process, or in a local process pool.

Work is split into chunks that do not depend on the number of workers (a simulation's chunk is
a fixed block of Monte Carlo runs), and results come back in chunk order, so every executor and
every worker count gives the same bits.
"""

from __future__ import annotations

import multiprocessing
import os
from concurrent.futures import ProcessPoolExecutor
from dataclasses import asdict, dataclass
from typing import Callable, Iterable


@dataclass(frozen=True)
class Execution:
    """How to run: where (``local``), on how many worker processes.  Not part of a study:
    it never changes a result, so it does not change the study's sha256; the manifest
    records it."""

    executor: str = "local"
    workers: int = 1
    scheduler: str | None = None

    def record(self) -> dict:
        return asdict(self)


IN_PROCESS = Execution()

_SINGLE_THREAD = {"OMP_NUM_THREADS": "1", "OPENBLAS_NUM_THREADS": "1", "MKL_NUM_THREADS": "1",
                  "NUMBA_NUM_THREADS": "1"}


def _init_worker() -> None:
    os.environ.update(_SINGLE_THREAD)


def map_chunks(fn: Callable, chunks: Iterable, execution: Execution = IN_PROCESS,
               progress: Callable[[int], None] | None = None) -> list:
    """[fn(c) for c in chunks], in order, on ``execution.workers`` processes (1: in this
    process).  ``progress(1)`` is called as each chunk completes."""
    chunks = list(chunks)
    workers = execution.workers
    if workers <= 1 or len(chunks) <= 1:
        out = []
        for chunk in chunks:
            out.append(fn(chunk))
            if progress:
                progress(1)
        return out
    context = multiprocessing.get_context("fork" if os.name == "posix" else "spawn")
    with ProcessPoolExecutor(max_workers=min(workers, len(chunks)), mp_context=context,
                             initializer=_init_worker) as pool:
        futures = [pool.submit(fn, chunk) for chunk in chunks]
        out = []
        for future in futures:
            out.append(future.result())
            if progress:
                progress(1)
        return out
