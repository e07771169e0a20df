"""Chunks two at a time in this process (``execution.stream_chunks``, issue 22): the parts
come in chunk order while a later chunk runs ahead; a chunk's error is raised after the
earlier chunks' parts and stops the rest; closing the stream stops every thread; a thread's
kernel calls are whole; one processor is one chunk at a time; a simulation's tables and
time series are the same bytes either way, and so is a covariance analysis' --check-mc."""

from __future__ import annotations

import threading

import numpy as np
import pytest

from pads_models import execution, jit
from pads_models.execution import chunk_threads, stream_chunks

WAIT_S = 30.0  # a bound on a hand-over that should be immediate: only a hang reaches it


def _chunk_threads() -> list[threading.Thread]:
    return [t for t in threading.enumerate() if t.name.startswith("pads-chunk")]


def _chunk_threads_ended() -> bool:
    """Whether the stream's threads end (they stop at their next part after it closed)."""
    for thread in _chunk_threads():
        thread.join(WAIT_S)
    return not _chunk_threads()


def test_the_parts_come_in_chunk_order_while_the_next_chunk_runs_ahead():
    ahead = threading.Event()  # set by chunk 1 once its first part was handed over
    names = {}

    def parts_of(chunk):
        names[chunk] = threading.current_thread().name
        if chunk == 0:
            assert ahead.wait(WAIT_S), "chunk 1 did not run beside chunk 0"
        yield f"{chunk}a"
        if chunk == 1:
            ahead.set()
        yield f"{chunk}b"

    assert list(stream_chunks(parts_of, [0, 1, 2, 3], threads=2)) == [
        "0a", "0b", "1a", "1b", "2a", "2b", "3a", "3b"
    ]  # fmt: skip
    assert all(name.startswith("pads-chunk") for name in names.values())
    assert not _chunk_threads()  # each joined once its parts were taken


def test_a_chunks_error_comes_after_the_earlier_chunks_parts_and_stops_the_rest():
    started = []

    def parts_of(chunk):
        started.append(chunk)
        yield chunk
        if chunk == 1:
            raise ValueError("chunk 1 failed")

    stream = stream_chunks(parts_of, list(range(6)), threads=2)
    got = []
    with pytest.raises(ValueError, match="chunk 1 failed"):
        for part in stream:
            got.append(part)
    assert got == [0, 1]
    assert _chunk_threads_ended()
    assert 5 not in started  # at most the two in flight after it were started


def test_closing_the_stream_stops_every_thread_at_its_next_part():
    made = {0: 0, 1: 0}

    def parts_of(chunk):
        for i in range(1000):
            made[chunk] += 1
            yield chunk, i

    stream = stream_chunks(parts_of, [0, 1], threads=2)
    assert next(stream) == (0, 0)
    stream.close()  # an error or Ctrl-C in the consumer: it returns at once
    assert all(t.daemon for t in _chunk_threads())  # an interrupted command does not wait
    assert _chunk_threads_ended()
    assert made[0] < 10 and made[1] < 10  # a part handed over, one waiting, one being made


def test_one_thread_or_one_chunk_runs_in_the_calling_thread():
    here = threading.current_thread().name

    def parts_of(chunk):
        yield chunk, threading.current_thread().name

    for chunks, threads in (([0, 1, 2], 1), ([0], 2)):
        assert list(stream_chunks(parts_of, chunks, threads)) == [(c, here) for c in chunks]


@pytest.mark.parametrize(
    "processors, chunks, expected", [(1, 4, 1), (2, 4, 2), (8, 4, 2), (8, 1, 1)]
)
def test_two_chunks_at_a_time_on_two_or_more_processors(monkeypatch, processors, chunks, expected):
    monkeypatch.setattr(jit, "_n_processors", processors)
    assert chunk_threads(chunks) == expected


def test_a_chunk_threads_kernel_calls_are_whole(monkeypatch):
    monkeypatch.setattr(jit, "_n_processors", 2)
    big = np.zeros((4, jit.SPLIT_MIN_VALUES))

    def kernel(runs):
        calls.append((threading.current_thread().name, len(runs)))

    def parts_of(chunk):
        jit.across_runs(kernel, (0,), big)
        yield chunk

    calls = []
    list(stream_chunks(parts_of, [0, 1], threads=2))
    assert sorted(n for _, n in calls) == [4, 4]  # each call whole, in its chunk's thread
    assert all(name.startswith("pads-chunk") for name, _ in calls)
    calls = []
    jit.across_runs(kernel, (0,), big)  # the calling thread still splits
    assert sorted(n for _, n in calls) == [2, 2]


def test_a_simulation_is_the_same_bytes_one_chunk_or_two_at_a_time(pads, monkeypatch):
    """Eight chunks of three runs, each in three segments: the tables, the time series and
    the metrics of two chunks at a time are those of one at a time."""
    monkeypatch.setattr(jit, "_n_processors", 2)
    args = ["simulate", "--runs", "24", "--duration", "30 min", "--set", "run.chunk_runs=3"]
    args += ["--set", "run.segment=10 min", "--set", "run.timeseries_runs=all"]
    docs = {}
    for threads in (1, 2):
        monkeypatch.setattr(execution, "CHUNK_THREADS", threads)
        docs[threads] = pads.json(*args)
    one, two = (pads.db / "runs" / docs[t]["run_id"] for t in (1, 2))
    for name in ("updates.parquet", "runs.parquet", "timeseries.mcap"):
        assert (one / name).read_bytes() == (two / name).read_bytes(), name
    assert docs[1]["metrics"] == docs[2]["metrics"]


def test_a_covariance_check_mc_is_the_same_one_chunk_or_two_at_a_time(pads, monkeypatch):
    """--check-mc: four chunks of three runs, each in three segments."""
    monkeypatch.setattr(jit, "_n_processors", 2)
    args = ["covariance", "--check-mc", "12", "--duration", "45 min", "--no-save"]
    args += ["--set", "run.chunk_runs=3", "--set", "run.segment=15 min"]
    checks = {}
    for threads in (1, 2):
        monkeypatch.setattr(execution, "CHUNK_THREADS", threads)
        checks[threads] = pads.json(*args)["check_mc"]
    assert checks[1] == checks[2]
    assert checks[1]["runs"] == 12 and checks[1]["nees_mean"] > 0
