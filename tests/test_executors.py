"""Executors: the same bits from the local pool, dask-local and a Dask cluster; map_chunks
keeps chunk order, reports progress and raises a chunk's error; bad execution options are
one-line errors; Dask is imported only when chosen."""

import json
import logging
import os
import socket
import subprocess
import sys
import textwrap
import time

import pytest

from pads_models.execution import Execution, map_chunks

from .conftest import run_process
from .test_simulate_cli import _table_digest
from .test_study_errors import assert_user_error

ARGS = ["--runs", "8", "--duration", "30 min", "--set", "run.chunk_runs=3"]


@pytest.fixture(scope="module")
def cluster():
    """A Dask cluster of two single-threaded worker processes, reached by its address as a
    real cluster would be."""
    from distributed import LocalCluster

    with LocalCluster(
        n_workers=2,
        threads_per_worker=1,
        processes=True,
        dashboard_address="127.0.0.1:0",
        silence_logs=logging.CRITICAL,
    ) as local:
        yield local


def test_the_same_bits_from_every_executor(pads, cluster):
    address = cluster.scheduler_address
    docs = {
        name: pads.json("simulate", *ARGS, *options)
        for name, options in {
            "local, 1 worker": ["--workers", "1"],
            "local, 2 workers": ["--workers", "2"],
            "dask-local, 2 workers": ["--executor", "dask-local", "--workers", "2"],
            "dask": ["--executor", "dask", "--scheduler", address],
        }.items()
    }
    for table in ("updates", "runs"):
        digests = {name: _table_digest(pads, doc["run_id"], table) for name, doc in docs.items()}
        assert len(set(digests.values())) == 1, (table, digests)
    metrics = [doc["metrics"] for doc in docs.values()]
    assert all(m == metrics[0] for m in metrics)
    manifests = {
        name: json.loads((pads.db / "runs" / doc["run_id"] / "manifest.json").read_text())
        for name, doc in docs.items()
    }
    assert len({m["study_sha256"] for m in manifests.values()}) == 1
    assert manifests["dask-local, 2 workers"]["execution"] == {
        "executor": "dask-local",
        "workers": 2,
        "scheduler": None,
    }
    assert manifests["dask"]["execution"] == {
        "executor": "dask",
        "workers": 1,
        "scheduler": address,
    }


def _square_late(x):
    """x * x, the first chunks finishing last."""
    time.sleep(0.05 * (5 - x))
    return x * x


def _fail_on_3(x):
    if x == 3:
        raise ValueError("chunk 3 failed")
    return x


def _threads(_):
    import numba

    return (
        os.environ["OMP_NUM_THREADS"],
        os.environ["OPENBLAS_NUM_THREADS"],
        numba.config.NUMBA_NUM_THREADS,
    )


def test_map_chunks_keeps_order_reports_progress_and_raises_errors(cluster):
    for execution in (
        Execution(),
        Execution(workers=2),
        Execution("dask", 1, cluster.scheduler_address),
    ):
        ticks = []
        assert map_chunks(_square_late, range(5), execution, ticks.append) == [0, 1, 4, 9, 16]
        assert ticks == [1] * 5
        with pytest.raises(ValueError, match="chunk 3 failed"):
            map_chunks(_fail_on_3, range(5), execution)


def test_dask_local_workers_are_single_threaded():
    assert map_chunks(_threads, range(2), Execution("dask-local", 2)) == [("1", "1", 1)] * 2


@pytest.mark.parametrize(
    "args, fragments",
    [
        (
            ["--scheduler", "tcp://127.0.0.1:8786"],
            ["--scheduler is for --executor dask", "got --executor local"],
        ),
        (
            ["--executor", "dask-local", "--scheduler", "tcp://127.0.0.1:8786"],
            ["--scheduler is for --executor dask", "got --executor dask-local"],
        ),
        (["--executor", "dask"], ["--executor dask needs --scheduler ADDRESS"]),
        (
            ["--executor", "dask", "--scheduler", "tcp://127.0.0.1:8786", "--workers", "2"],
            ["--workers is not used with --executor dask", "--nworkers"],
        ),
        (
            ["--executor", "dask", "--scheduler", "node7"],
            ["--scheduler node7: not a Dask scheduler address", "missing port"],
        ),
        (
            ["--executor", "dask", "--scheduler", "http://node7:8786"],
            ["not a Dask scheduler address", "unknown address scheme 'http'"],
        ),
    ],
)
def test_bad_execution_options(pads, args, fragments):
    assert_user_error(pads, pads("simulate", "--runs", "2", *args), *fragments)


def run_python(code: str, *args: str) -> subprocess.CompletedProcess:
    """``python -c CODE ARGS...`` as a real process."""
    return subprocess.run(
        [sys.executable, "-c", code, *args], capture_output=True, text=True, timeout=120
    )


def _free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def test_an_unreachable_scheduler_is_one_line_after_the_connect_timeout(tmp_path):
    """No elapsed-time assertion (CI machines are loaded): the timeout is passed in and the
    message says which one gave up."""
    db = tmp_path / "db"
    address = f"tcp://127.0.0.1:{_free_port()}"
    result = run_process(
        "simulate",
        "--db",
        str(db),
        "--runs",
        "2",
        "--duration",
        "30 min",
        "--executor",
        "dask",
        "--scheduler",
        address,
        env={**os.environ, "PADS_DASK_CONNECT_TIMEOUT_S": "1"},
    )
    assert result.returncode == 2, result.stderr
    assert result.stderr.splitlines() == [
        f"pads: error: --scheduler {address}: cannot reach a Dask scheduler (Timed out trying "
        f"to connect to {address} after 1 s)"
    ]
    assert result.stdout == "" and not db.exists()


def test_without_dask_installed_the_dask_executors_say_how_to_install_it(tmp_path):
    db = tmp_path / "db"
    code = (
        "import sys; sys.modules['distributed'] = None\n"
        "from pads_cli.main import cli\n"
        "cli(sys.argv[1:], prog_name='pads')"
    )
    for executor in ("dask", "dask-local"):
        args = ["simulate", "--db", str(db), "--executor", executor]
        if executor == "dask":
            args += ["--scheduler", "tcp://127.0.0.1:8786"]
        result = run_python(code, *args)
        assert result.returncode == 2, result.stderr
        assert result.stderr.splitlines() == [
            f"pads: error: --executor {executor}: install the dask extra: "
            "pip install 'pads-attitude[dask]' (in a clone: pip install -e '.[dask]')"
        ]
        assert not db.exists()


def test_help_and_budget_do_not_import_dask():
    code = textwrap.dedent("""\
        import sys
        from pads_cli.main import cli
        for argv in (["--help"], ["simulate", "--help"], ["budget", "--no-save"]):
            try:
                cli(argv, prog_name="pads")
            except SystemExit as exc:
                assert not exc.code, (argv, exc.code)
        print(sorted(m for m in sys.modules if m.split(".")[0] in ("dask", "distributed")))
        """)
    result = run_python(code)
    assert result.returncode == 0, result.stderr
    assert result.stdout.splitlines()[-1] == "[]"
