"""A kernel call split across the runs (``jit.across_runs``, issue 22): the Monte Carlo's
three kernels give the same bits split in two halves, one in a helper thread, as in one call;
a machine with one processor, a small call, a pool worker or ``NUMBA_NUM_THREADS=1`` is not
split; a forked child splits with a helper of its own."""

from __future__ import annotations

import os
import signal

import numpy as np
import pytest

from pads_models import jit
from pads_models.flight import gyro_reference
from pads_models.hardware import gyro, vehicle

MODULES = (vehicle, gyro, gyro_reference)


@pytest.fixture(scope="module")
def calls(tmp_path_factory):
    """(kernel, runs, arguments) of the largest call of each kernel in a short simulation."""
    from .conftest import Pads

    recorded = {}

    def record(kernel, runs, *args):
        size = max(args[i].size for i in runs)
        if kernel.__qualname__ not in recorded or size > recorded[kernel.__qualname__][3]:
            recorded[kernel.__qualname__] = (kernel, runs, _copies(args), size)
        return jit.across_runs(kernel, runs, *args)

    with pytest.MonkeyPatch.context() as mp:
        for module in MODULES:
            mp.setattr(module, "across_runs", record)
        result = Pads(tmp_path_factory.mktemp("db"))(
            "simulate", "--runs", "5", "--duration", "10 min", "--no-save"
        )
    assert result.exit_code == 0, result.stderr
    return recorded


def _copies(args) -> list:
    return [np.copy(a) if isinstance(a, np.ndarray) else a for a in args]


def test_the_three_monte_carlo_kernels_are_split(calls):
    assert set(calls) == {"_truth_kernel", "_pulse_kernel", "_propagate_kernel"}


@pytest.mark.parametrize("name", ["_truth_kernel", "_pulse_kernel", "_propagate_kernel"])
def test_a_split_call_gives_the_bits_of_one_call(calls, name, monkeypatch):
    """Every argument, the written ones (and the carried gyro remainders) too, ends with the
    same bytes; the halves are the two halves of the runs."""
    kernel, runs, args, _ = calls[name]
    n = args[runs[0]].shape[0]
    assert n >= 2
    whole, split = _copies(args), _copies(args)
    kernel(*whole)
    monkeypatch.setattr(jit, "SPLIT_MIN_VALUES", 0)
    monkeypatch.setattr(jit, "_n_processors", 2)
    halves = []

    def half(*a):
        halves.append(a[runs[0]].shape[0])
        kernel(*a)

    jit.across_runs(half, runs, *split)
    assert sorted(halves) == [n // 2, n - n // 2]
    assert [np.asarray(a).tobytes() for a in split] == [np.asarray(a).tobytes() for a in whole]


@pytest.mark.parametrize("processors, minimum", [(1, 0), (2, 10**12)])
def test_one_processor_or_a_small_call_is_one_call(calls, monkeypatch, processors, minimum):
    _, runs, args, _ = calls["_propagate_kernel"]
    monkeypatch.setattr(jit, "_n_processors", processors)
    monkeypatch.setattr(jit, "SPLIT_MIN_VALUES", minimum)
    seen = []
    jit.across_runs(lambda *a: seen.append(a[runs[0]].shape[0]), runs, *_copies(args))
    assert seen == [args[runs[0]].shape[0]]


@pytest.mark.skipif(not hasattr(os, "fork"), reason="no fork here")
def test_a_forked_child_splits_with_a_helper_of_its_own(calls, monkeypatch):
    """A process pool's worker is forked from a process that may have split calls already:
    its copy of the helper thread does not run, so the child makes its own."""
    kernel, runs, args, _ = calls["_propagate_kernel"]
    monkeypatch.setattr(jit, "SPLIT_MIN_VALUES", 0)
    monkeypatch.setattr(jit, "_n_processors", 2)
    whole, split = _copies(args), _copies(args)
    kernel(*whole)
    jit.across_runs(kernel, runs, *_copies(args))  # the parent's helper exists now
    pid = os.fork()
    if pid == 0:  # the child: a hung split is killed by the alarm
        signal.alarm(30)
        jit.across_runs(kernel, runs, *split)
        same = [np.asarray(a).tobytes() for a in split] == [np.asarray(a).tobytes() for a in whole]
        os._exit(0 if same else 1)
    _, status = os.waitpid(pid, 0)
    assert os.waitstatus_to_exitcode(status) == 0


def _processors(_chunk) -> int:
    return jit.processors()


def test_a_pool_worker_does_not_split(monkeypatch):
    """A local pool has a worker process for each processor: its workers' calls are whole."""
    from pads_models.execution import Execution, map_chunks

    monkeypatch.setattr(jit, "_n_processors", 2)
    assert map_chunks(_processors, [0, 1], Execution(workers=2)) == [1, 1]


@pytest.mark.parametrize("limit, expected", [("1", 1), ("", None), ("0", None), ("x", None)])
def test_numba_num_threads_limits_the_split(monkeypatch, limit, expected):
    monkeypatch.setattr(jit, "_n_processors", None)
    monkeypatch.setenv("NUMBA_NUM_THREADS", limit)
    try:
        n = len(os.sched_getaffinity(0))
    except AttributeError:
        n = os.cpu_count() or 1
    assert jit.processors() == (expected or n)
