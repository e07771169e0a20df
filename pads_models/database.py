"""Reading the study database from Python (``pads_models.open_database``): the runs as a
DataFrame, one run's tables, result and study, and read-only SQL.  Every file read is
checked against its manifest first (a damaged run is a one-line error, never wrong data).
Above the study loader and the runner (a stored run's study validated again, the run computed
again), so outside the ``db`` package they use."""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

from pads_models.db.store import RunEntry, find_run, list_runs, resolve_db


@dataclass(frozen=True)
class StoredRun:
    """One run of the database."""

    entry: RunEntry

    @property
    def run_id(self) -> str:
        return self.entry.run_id

    @property
    def manifest(self) -> dict:
        return self.entry.require_usable().manifest

    @property
    def kind(self) -> str:
        return self.manifest["kind"]

    def table_names(self) -> list[str]:
        return [f["name"][:-8] for f in self.manifest["files"] if f["name"].endswith(".parquet")]

    def table(self, name: str):
        """One of the run's Parquet tables as a pandas DataFrame."""
        import pyarrow.parquet as pq

        return pq.read_table(self.entry.file(f"{name}.parquet")).to_pandas()

    def tables(self) -> dict:
        """{name: DataFrame} of every table of the run."""
        return {name: self.table(name) for name in self.table_names()}

    def result(self) -> dict:
        """The run's JSON result (what its command printed, less run_id)."""
        return self.entry.read_json("result.json")

    def study(self):
        """The study the run recorded (resolved, with its overrides), validated again."""
        from pads_models.study.loader import study_from_document

        m = self.manifest
        return study_from_document(
            self.entry.study_document(), m["study_file"], tuple(m.get("overrides", []))
        )

    def attitude(self, run: int = 0, which: str = "truth"):
        """A simulation run's stored attitude of Monte Carlo run ``run`` (one of the first
        ``run.timeseries_runs``), the truth or the estimate: an ``AttitudeSeries`` (UTC
        times in Unix ns, simulated times, ESP scalar last, ECI (GCRS) -> PADS)."""
        from pads_models.db.export import entry_attitude

        return entry_attitude(self.entry, run, which)

    def recompute(self):
        """The run computed again from its recorded study and options (in memory)."""
        from pads_models import runner

        return runner.run_study(self.study(), **(self.manifest.get("options") or {}))


class Database:
    def __init__(self, path: str | Path | None = None):
        self.path = resolve_db(path)

    def runs(self, kind: str | None = None, verify: bool = False):
        """Every run, newest first, one row each: id, kind, study, status, times, overrides,
        sweep, why it is unusable (``problem``) and each summary value as a column."""
        import pandas as pd

        rows = []
        for entry in list_runs(self.path, verify):
            row = entry.row()
            if kind and row["kind"] != kind:
                continue
            summary = row.pop("summary") or {}
            sweep = row.pop("sweep") or {}
            row["overrides"] = " ".join(row["overrides"] or [])
            row.update(sweep_id=sweep.get("id"), sweep_case=sweep.get("case"))
            row.update({k: v for k, v in summary.items() if k not in row})
            rows.append(row)
        return pd.DataFrame(rows)

    def run(self, run_id: str) -> StoredRun:
        """A run by its id or a unique prefix of it."""
        return StoredRun(find_run(self.path, run_id))

    def export(self, run_id: str, output: str | Path, fmt: str = "aem", **options) -> str:
        """Write a run for other tools, as ``pads export`` (``fmt`` aem, aem-xml, csv or
        parquet; options which, run, frame, version, table, force); returns what it
        wrote, in one line."""
        from pads_models.db.export import export

        return export(self.path, run_id, output, fmt, **options)

    def query(
        self,
        sql: str,
        timeout_s: float | None = None,
        max_rows: int = 1_000_000,
        memory_limit: str | None = None,
    ):
        """A read-only SQL query (DuckDB; see ``pads query --help`` for the tables) as a
        pandas DataFrame; an answer of more than ``max_rows`` rows is an error (never a
        part of it), and the engine gets ``memory_limit`` (1GiB unless given)."""
        import pandas as pd

        from pads_models.db.query import DEFAULT_MEMORY_LIMIT, DEFAULT_TIMEOUT_S, run_query
        from pads_models.errors import PadsError

        answer = run_query(
            self.path,
            sql,
            DEFAULT_TIMEOUT_S if timeout_s is None else timeout_s,
            max_rows=max_rows,
            memory_limit=memory_limit or DEFAULT_MEMORY_LIMIT,
        )
        if answer.truncated:
            raise PadsError(
                f"query: more than {max_rows} rows (max_rows); aggregate them in "
                "SQL, or raise max_rows"
            )
        return pd.DataFrame([list(r) for r in answer.rows], columns=answer.columns)
