"""The study database: one folder per run, visible only once complete.

Layout (``DB`` is ``--db``, ``$PADS_DB`` or ``./pads-results``)::

    DB/runs/<run_id>/manifest.json      run id, kind, study, resolved study + sha256, versions,
                                        times, status, files with sizes and sha256
    DB/runs/<run_id>/<table>.parquet    result tables (pyarrow; schema metadata carries versions)
    DB/runs/<run_id>/<name>.png|.mcap   plots and time series
    DB/.tmp/<run_id>.<pid>.<start>/     a run being written by process <pid> (started at
                                        <start>); renamed into runs/ when complete
    DB/.tmp/case-<sha256>.lock          held by the sweep computing that case

A run is written into ``.tmp`` and renamed in one ``os.rename``: a killed process leaves only
an invisible temporary folder, and concurrent writers never share a folder.
"""

from __future__ import annotations

import hashlib
import json
import os
import re
import secrets
import shutil
import sys
import time
from dataclasses import dataclass
from datetime import datetime, timezone
from pathlib import Path
from stat import S_ISREG

from pads_models import __version__
from pads_models.errors import EnvironmentRefused, PadsError

try:
    import fcntl
except ImportError:  # Windows: no flock, sweep cases are not locked
    fcntl = None

DB_FORMAT = "pads-db/1"
MANIFEST_FORMAT = "pads-run/1"
TABLE_FORMAT = "pads-table/1"
DEFAULT_DB = "pads-results"


def resolve_db(db: str | None) -> Path:
    """``--db`` if given, else ``$PADS_DB``, else ``./pads-results``."""
    return Path(db or os.environ.get("PADS_DB") or DEFAULT_DB)


def utc_now() -> str:
    return datetime.now(timezone.utc).isoformat(timespec="milliseconds").replace("+00:00", "Z")


def atomic_write_text(path: Path, text: str) -> None:
    """Write a file completely or not at all: a temporary file beside it, flushed to disk,
    then renamed over it."""
    atomic_write_bytes(path, text.encode())


def atomic_write_bytes(path: Path, data: bytes) -> None:
    """``atomic_write_text`` for bytes."""
    path = Path(path)
    tmp = path.with_name(f".{path.name}.{os.getpid()}.{secrets.token_hex(4)}.tmp")
    try:
        with open(tmp, "wb") as fh:
            fh.write(data)
            fh.flush()
            os.fsync(fh.fileno())
        os.replace(tmp, path)
    finally:
        tmp.unlink(missing_ok=True)


def _fsync_dir(path: Path) -> None:
    fd = os.open(path, os.O_RDONLY)
    try:
        os.fsync(fd)
    finally:
        os.close(fd)


def _sha256_file(path: Path) -> str:
    digest = hashlib.sha256()
    with open(path, "rb") as fh:
        for block in iter(lambda: fh.read(1 << 20), b""):
            digest.update(block)
    return digest.hexdigest()


def arrow_column(values, string: bool = False):
    """A pyarrow array from a list (None becomes null) or a 1-D numeric numpy array, built
    from buffers: ``pa.array`` imports pandas on first use, 0.2 s of a 0.5 s `pads budget`.
    With ``string`` a list of text and None is text even if every value is None."""
    import numpy as np

    if isinstance(values, np.ndarray) and not string:
        if values.ndim != 1 or values.dtype.kind not in "biuf":
            raise TypeError(f"cannot store a {values.ndim}-D {values.dtype} array as a column")
        return _from_numpy(values, None)
    items = list(values)
    mask = np.array([v is not None for v in items], dtype=bool)
    present = [v for v in items if v is not None]
    if (present or string) and all(isinstance(v, str) for v in present):
        return _strings(items, mask)
    if present and all(isinstance(v, (bool, np.bool_)) for v in present):
        dtype, fill = bool, False
    elif present and all(
        isinstance(v, (int, np.integer)) and not isinstance(v, bool) for v in present
    ):
        dtype, fill = np.int64, 0
    elif all(isinstance(v, (int, float, np.number)) for v in present):
        dtype, fill = np.float64, np.nan
    else:
        kinds = sorted({type(v).__name__ for v in present})
        raise TypeError(f"cannot store a column mixing {kinds}")
    return _from_numpy(np.array([fill if v is None else v for v in items], dtype=dtype), mask)


def _validity(mask):
    import numpy as np
    import pyarrow as pa

    if mask is None or mask.all():
        return None, 0
    return pa.py_buffer(np.packbits(mask, bitorder="little")), int((~mask).sum())


def _from_numpy(data, mask):
    import numpy as np
    import pyarrow as pa

    valid, nulls = _validity(mask)
    if data.dtype.kind == "b":
        arrow_type, buffer = pa.bool_(), pa.py_buffer(np.packbits(data, bitorder="little"))
    else:
        data = np.ascontiguousarray(data)
        arrow_type, buffer = pa.from_numpy_dtype(data.dtype), pa.py_buffer(data)
    return pa.Array.from_buffers(arrow_type, len(data), [valid, buffer], null_count=nulls)


def _strings(items, mask):
    import numpy as np
    import pyarrow as pa

    encoded = [(v or "").encode() for v in items]
    offsets = np.cumsum([0] + [len(b) for b in encoded], dtype=np.int64)
    valid, nulls = _validity(mask)
    return pa.Array.from_buffers(
        pa.large_string(),
        len(items),
        [valid, pa.py_buffer(offsets), pa.py_buffer(b"".join(encoded))],
        null_count=nulls,
    )


def arrow_table(columns: dict, metadata: dict, kind: str, strings: tuple[str, ...] = ()):
    """A pyarrow table of equal-length columns, with the pads schema metadata; the columns
    named in ``strings`` are text even where every value is None."""
    import pyarrow as pa

    table = pa.Table.from_arrays(
        [arrow_column(v, string=k in strings) for k, v in columns.items()], names=list(columns)
    )
    meta = {
        "pads_format": TABLE_FORMAT,
        "pads_version": __version__,
        "kind": kind,
        **(metadata or {}),
    }
    return table.replace_schema_metadata({k: json.dumps(v) for k, v in meta.items()})


class TableAppender:
    """A Parquet table written a batch (row group) at a time, so that a long Monte Carlo
    never holds all its rows; every batch must have the first one's columns."""

    def __init__(self, path: Path, kind: str, metadata: dict | None, strings: tuple[str, ...] = ()):
        self.path, self.kind, self.metadata, self.strings = path, kind, metadata, strings
        self.writer = None

    def append(self, columns: dict) -> None:
        import pyarrow.parquet as pq

        table = arrow_table(columns, self.metadata, self.kind, self.strings)
        if self.writer is None:
            self.writer = pq.ParquetWriter(self.path, table.schema)
        elif table.schema != self.writer.schema:
            table = table.cast(self.writer.schema)
        self.writer.write_table(table)

    def close(self) -> None:
        if self.writer is not None:
            self.writer.close()
            self.writer = None


class RunFiles:
    """The files of a run being assembled in a folder (Parquet tables, JSON, anything
    written through ``path``): the sink a kind writes a saved run into."""

    stores_files = True  # figures and time series are written too

    def __init__(self, folder: Path, kind: str):
        self.tmp, self.kind = folder, kind
        self.files: list[str] = []
        self.summary: dict = {}
        self.extra: dict = {}
        self.appenders: list[TableAppender] = []

    def path(self, name: str) -> Path:
        """Where to write a file of this run (inside its folder)."""
        if not FILE_NAME.fullmatch(name):
            raise ValueError(f"not a plain file name: {name!r}")
        self.files.append(name)
        return self.tmp / name

    def write_table(
        self,
        name: str,
        columns: dict[str, list],
        metadata: dict | None = None,
        strings: tuple[str, ...] = (),
    ):
        """Write a Parquet table from equal-length columns (lists or numpy arrays)."""
        import pyarrow.parquet as pq

        pq.write_table(
            arrow_table(columns, metadata, self.kind, strings), self.path(f"{name}.parquet")
        )

    def table_writer(
        self, name: str, metadata: dict | None = None, strings: tuple[str, ...] = ()
    ) -> TableAppender:
        """A Parquet table to append batches to (closed by ``close_tables``)."""
        appender = TableAppender(self.path(f"{name}.parquet"), self.kind, metadata, strings)
        self.appenders.append(appender)
        return appender

    def close_tables(self) -> None:
        for appender in self.appenders:
            appender.close()

    def write_json(self, name: str, obj) -> None:
        self.path(name).write_text(json.dumps(obj, indent=2, default=str) + "\n")

    def contents(self) -> dict[str, bytes]:
        """Every file written so far, by name (to send a run computed elsewhere)."""
        self.close_tables()
        return {name: (self.tmp / name).read_bytes() for name in self.files}


class MemorySink:
    """A sink that keeps a run's tables in memory (``pads_models.run`` without a database):
    no figures or time series are written; ``frames()`` gives the tables."""

    stores_files = False

    def __init__(self, kind: str = ""):
        self.kind = kind
        self.batches: dict[str, list[dict]] = {}
        self.metadata: dict[str, dict] = {}

    def write_table(
        self, name: str, columns: dict, metadata: dict | None = None, strings: tuple[str, ...] = ()
    ) -> None:
        self.batches[name] = [dict(columns)]
        self.metadata[name] = dict(metadata or {})

    def table_writer(self, name: str, metadata: dict | None = None, strings: tuple[str, ...] = ()):
        self.batches[name] = []
        self.metadata[name] = dict(metadata or {})
        sink = self

        class _Appender:
            def append(self, columns: dict) -> None:
                sink.batches[name].append(dict(columns))

            def close(self) -> None:
                pass

        return _Appender()

    def path(self, name: str):
        raise ValueError("a memory sink stores no files")

    def frames(self) -> dict:
        """{name: pandas.DataFrame} of the tables written."""
        import numpy as np
        import pandas as pd

        out = {}
        for name, batches in self.batches.items():
            columns = {}
            for key in batches[0] if batches else {}:
                parts = [b[key] for b in batches]
                columns[key] = (
                    np.concatenate(parts)
                    if all(isinstance(p, np.ndarray) for p in parts)
                    else [v for p in parts for v in p]
                )
            out[name] = pd.DataFrame(columns)
        return out


class RunWriter(RunFiles):
    """Collects a run's files in a temporary folder of the database; ``commit`` makes the run
    visible.  The database is checked (its format, that it can be written) when the writer
    is made, before anything is computed; its folders are made when the first file is
    written, so bad input found while computing writes nothing."""

    def __init__(self, db: Path, kind: str, study, command: list[str], seed: int | None = None):
        self.db, self.study = Path(db), study
        self.started = utc_now()
        self.seed = seed
        self.command = command
        self.kind = kind
        self.run_id = self._new_id()
        super().__init__(self.db / ".tmp" / f"{self.run_id}.{writer_token()}", kind)
        check_db_format(self.db)
        check_writable(self.db)
        self.made = False

    def _make(self) -> None:
        if self.made:
            return
        try:
            self.tmp.mkdir(parents=True)
            mark_db(self.db)
        except OSError as exc:
            raise EnvironmentRefused(
                f"{self.db}: cannot write the study database: {exc.strerror or exc}"
            ) from None
        self.made = True

    def path(self, name: str) -> Path:
        self._make()
        return super().path(name)

    def _new_id(self) -> str:
        stamp = datetime.now(timezone.utc).strftime("%Y%m%dT%H%M%S")
        return f"{stamp}-{self.kind}-{secrets.token_hex(4)}"

    def manifest(self, status: str) -> dict:
        """The run's manifest: small, so that listing ten thousand runs stays fast (the
        resolved study itself is ``study.json``, listed among the files)."""
        study = self.study
        return {
            "format": MANIFEST_FORMAT,
            "db_format": DB_FORMAT,
            "run_id": self.run_id,
            "kind": self.kind,
            "study": study.name,
            "title": getattr(study.model, "title", ""),
            "study_file": study.location,
            "schema": study.schema,
            "study_sha256": study.sha256,
            "overrides": list(study.overrides),
            "seed": self.seed,
            "package_version": __version__,
            "python": sys.version.split()[0],
            "command": self.command,
            "started": self.started,
            "finished": utc_now(),
            "status": status,
            "summary": self.summary,
            **self.extra,
            "files": [
                {
                    "name": f,
                    "bytes": (self.tmp / f).stat().st_size,
                    "sha256": _sha256_file(self.tmp / f),
                }
                for f in self.files
            ],
        }

    def commit(self, status: str = "complete") -> Path:
        """Write the manifest, flush everything to disk and rename into ``runs/``."""
        self.close_tables()
        self.write_json("study.json", self.study.document)
        manifest_path = self.tmp / "manifest.json"
        manifest_path.write_bytes(self._manifest_bytes(status))
        for f in self.files + ["manifest.json"]:
            with open(self.tmp / f, "rb") as fh:
                os.fsync(fh.fileno())
        _fsync_dir(self.tmp)
        runs = self.db / "runs"
        runs.mkdir(parents=True, exist_ok=True)
        while True:
            final = runs / self.run_id
            try:
                os.rename(self.tmp, final)
                break
            except OSError:
                if not final.exists():
                    raise
                self.run_id = self._new_id()  # a concurrent run took this id
                manifest_path.write_bytes(self._manifest_bytes(status))
        _fsync_dir(runs)
        return final

    def _manifest_bytes(self, status: str) -> bytes:
        """The manifest as written, refused if ``read_manifest`` would refuse its size (the
        run is then thrown away, not saved damaged)."""
        data = (json.dumps(self.manifest(status), indent=2, default=str) + "\n").encode()
        if len(data) > MAX_MANIFEST_BYTES:
            raise PadsError(
                f"the run's manifest would be {len(data) / 2**20:.0f} MiB, more "
                f"than the {MAX_MANIFEST_BYTES >> 20} MiB pads reads (a title, "
                "overrides or command line too long): nothing saved"
            )
        return data

    def abort(self) -> None:
        for appender in self.appenders:
            try:
                appender.close()
            except Exception:  # the run is being thrown away
                pass
        shutil.rmtree(self.tmp, ignore_errors=True)

    def __enter__(self):
        return self

    def __exit__(self, exc_type, exc, tb):
        if exc_type is not None:
            self.abort()
        return False


@dataclass(frozen=True)
class RunEntry:
    """One run of the database as listed: its manifest, or why it cannot be used.
    ``status`` is the manifest's (``complete``), or ``damaged`` (unreadable manifest, a file
    missing, truncated or not valid Parquet) or ``unsupported`` (written by a newer pads)."""

    run_id: str
    path: Path
    manifest: dict | None
    problem: str = ""
    state: str = ""

    @property
    def status(self) -> str:
        if self.state:
            return self.state
        return "damaged" if self.manifest is None else self.manifest.get("status", "?")

    @property
    def usable(self) -> bool:
        return self.manifest is not None and not self.state

    def require_usable(self) -> RunEntry:
        """This entry, or a one-line error saying why it cannot be read."""
        if not self.usable:
            raise PadsError(f"{self.run_id}: {self.status} ({self.problem})")
        return self

    def row(self) -> dict:
        m = self.manifest or {}
        return {
            "run_id": self.run_id,
            "kind": m.get("kind"),
            "study": m.get("study"),
            "status": self.status,
            "started": m.get("started"),
            "finished": m.get("finished"),
            "overrides": m.get("overrides", []),
            "sweep": m.get("sweep"),
            "summary": m.get("summary", {}),
            "problem": self.problem,
            "path": str(self.path),
        }

    def file(self, name: str) -> Path:
        """The path of one of the run's files, checked against its sha256 in the manifest: a
        one-line error if it is damaged or missing."""
        listed = [f for f in self.manifest.get("files", []) if f["name"] == name]
        if listed:
            problem = _file_problem(str(self.path), listed[0], verify=True)
        else:
            problem = "" if os.path.isfile(self.path / name) else f"{name} is missing"
        if problem:
            raise PadsError(
                f"{self.run_id}: damaged run ({problem}); see pads runs show {self.run_id}"
            )
        return self.path / name

    def read_json(self, name: str):
        """One of the run's JSON files (``result.json``, ``study.json``), checked."""
        try:
            doc = json.loads(self.file(name).read_bytes())
        except (OSError, ValueError, RecursionError) as exc:
            why = (
                "nested too deep"
                if isinstance(exc, RecursionError)
                else str(exc).splitlines()[0][:200]
            )
            raise PadsError(
                f"{self.run_id}: damaged run ({name}: {why}); see pads runs show {self.run_id}"
            ) from None
        if not isinstance(doc, dict):
            raise PadsError(
                f"{self.run_id}: damaged run ({name} is not a JSON object); see "
                f"pads runs show {self.run_id}"
            )
        return doc

    def study_document(self) -> dict:
        """The resolved study the run recorded."""
        if self.manifest and "resolved_study" in self.manifest:  # format 0
            return self.manifest["resolved_study"]
        return self.read_json("study.json")


def format_version(text: str | None, family: str) -> int:
    """'pads-run/1' -> 1; a manifest without a format is version 0 (before versioning)."""
    if text is None:
        return 0
    name, _, version = str(text).partition("/")
    if name != family or not version.isdigit():
        raise ValueError(f"unknown format {text!r}")
    return int(version)


def _migrate_0_to_1(manifest: dict) -> dict:
    """Format 0 (no ``format`` key; resolved study inside the manifest, read from there)."""
    return {**manifest, "format": MANIFEST_FORMAT, "db_format": DB_FORMAT}


MANIFEST_VERSION = format_version(MANIFEST_FORMAT, "pads-run")
MAX_MANIFEST_BYTES = 16 << 20
MIGRATIONS = {0: _migrate_0_to_1}
PARQUET_MAGIC = b"PAR1"


# The manifest keys pads reads and their JSON types: a manifest that breaks them is damaged.
MANIFEST_TYPES = {
    "kind": str,
    "study": str,
    "title": str,
    "study_file": str,
    "schema": str,
    "study_sha256": str,
    "package_version": str,
    "status": str,
    "started": str,
    "finished": str,
    "overrides": list,
    "command": list,
    "summary": dict,
    "options": dict,
    "sweep": dict,
    "resolved_study": dict,
    "files": list,
}
REQUIRED_KEYS = ("kind", "study", "study_file", "study_sha256", "overrides", "files")
FILE_NAME = re.compile(r"[A-Za-z0-9][A-Za-z0-9._-]*")
JSON_TYPES = {str: "a string", list: "a list", dict: "an object"}


def _kinds() -> dict:
    from pads_models.kinds import KINDS

    return KINDS


def manifest_problem(manifest: dict, required: bool = True) -> str:
    """What makes a manifest unusable (a key of the wrong type, a file entry without its
    name, size and sha256; with ``required``, a key missing), or ''."""
    for key, kind in MANIFEST_TYPES.items():
        value = manifest.get(key)
        if value is None:
            if required and key in REQUIRED_KEYS:
                return f"no {key}"
        elif not isinstance(value, kind):
            return f"{key} is not {JSON_TYPES[kind]}"
    for key in ("overrides", "command"):
        if not all(isinstance(v, str) for v in manifest.get(key) or ()):
            return f"{key} is not a list of strings"
    if "kind" in manifest and manifest["kind"] not in _kinds():
        return f"kind {manifest['kind'][:40]!r} is not one of {', '.join(_kinds())}"
    for f in manifest.get("files") or ():
        if not (
            isinstance(f, dict)
            and isinstance(f.get("name"), str)
            and FILE_NAME.fullmatch(f["name"])
            and type(f.get("bytes")) is int
            and isinstance(f.get("sha256"), str)
        ):
            return f"file entry {json.dumps(f)[:60]} is not a file name, bytes and sha256"
    return ""


def _file_problem(run_dir: str, entry: dict, verify: bool = False) -> str:
    """Why a listed file is not what the manifest says (size, Parquet framing; with
    ``verify`` its sha256), or ''.  Plain ``os`` calls: this runs for every file of every run
    when listing."""
    name = entry["name"]
    path = os.path.join(run_dir, name)
    try:
        info = os.lstat(path)
        if not S_ISREG(info.st_mode):
            return f"{name} is not a regular file (a symbolic link?)"
        size = info.st_size
        if size != entry["bytes"]:
            return f"{name} has {size} bytes, the manifest says {entry['bytes']}"
        if name.endswith(".parquet"):
            fd = os.open(path, os.O_RDONLY)
            try:
                head, tail = os.pread(fd, 4, 0), os.pread(fd, 4, max(size - 4, 0))
            finally:
                os.close(fd)
            if head != PARQUET_MAGIC or tail != PARQUET_MAGIC:
                return f"{name} is not a valid Parquet file"
        if verify and _sha256_file(path) != entry["sha256"]:
            return f"{name} does not match its sha256"
    except OSError as exc:
        return (
            f"{name} is missing"
            if isinstance(exc, FileNotFoundError)
            else f"{name} cannot be read ({exc.strerror})"
        )
    return ""


def read_manifest(run_dir: Path, verify: bool = False) -> RunEntry:
    """A run's manifest, migrated to this version, with its files checked: sizes and the
    Parquet framing always, the sha256 of every byte with ``verify``."""
    try:
        with open(os.path.join(run_dir, "manifest.json"), "rb") as fh:
            if os.fstat(fh.fileno()).st_size > MAX_MANIFEST_BYTES:
                raise ValueError(f"larger than {MAX_MANIFEST_BYTES >> 20} MiB")
            data = fh.read()
        manifest = json.loads(data)
        if not isinstance(manifest, dict) or manifest.get("run_id") != run_dir.name:
            raise ValueError("manifest does not describe this run")
        version = format_version(manifest.get("format"), "pads-run")
    except RecursionError:
        return RunEntry(run_dir.name, run_dir, None, "unreadable manifest: nested too deep")
    except (OSError, ValueError) as exc:
        return RunEntry(
            run_dir.name, run_dir, None, f"unreadable manifest: {str(exc).splitlines()[0][:200]}"
        )
    problem = manifest_problem(manifest, required=version <= MANIFEST_VERSION)
    if problem:
        return RunEntry(run_dir.name, run_dir, None, f"malformed manifest: {problem}")
    if version > MANIFEST_VERSION:
        return RunEntry(
            run_dir.name,
            run_dir,
            manifest,
            f"written by a newer pads ({manifest['format']}); this pads "
            f"{__version__} reads {MANIFEST_FORMAT} and older",
            "unsupported",
        )
    while version < MANIFEST_VERSION:
        manifest = MIGRATIONS[version](manifest)
        version += 1
    folder = str(run_dir)
    for entry in manifest["files"]:
        problem = _file_problem(folder, entry, verify)
        if problem:
            return RunEntry(run_dir.name, run_dir, manifest, problem, "damaged")
    return RunEntry(run_dir.name, run_dir, manifest)


def check_writable(db: Path) -> None:
    """Refuse, before any work, a database folder that cannot be written (or made)."""
    folder = Path(db)
    while not folder.exists() and folder != folder.parent:
        folder = folder.parent
    if not folder.is_dir():
        raise PadsError(f"{db}: not a folder, so it cannot be a study database")
    if os.statvfs(folder).f_flag & os.ST_RDONLY:
        raise EnvironmentRefused(
            f"{db}: cannot write the study database: {folder} is on a read-only file system"
        )
    if not os.access(folder, os.W_OK | os.X_OK):
        raise EnvironmentRefused(
            f"{db}: cannot write the study database: permission denied "
            f"({folder} is read-only to this user)"
        )


def check_db_format(db: Path) -> None:
    """Refuse a database written by a newer pads (``DB/pads-db.json``)."""
    marker = db / "pads-db.json"
    try:
        found = json.loads(marker.read_text()).get("format")
    except FileNotFoundError:
        return
    except (OSError, ValueError) as exc:
        raise PadsError(f"{marker}: unreadable database marker: {exc}") from None
    try:
        newer = format_version(found, "pads-db") > format_version(DB_FORMAT, "pads-db")
    except ValueError as exc:
        raise PadsError(f"{marker}: {exc}") from None
    if newer:
        raise PadsError(
            f"{db}: the study database was written by a newer pads ({found}); this "
            f"pads {__version__} reads {DB_FORMAT}: upgrade pads to use it"
        )


def mark_db(db: Path) -> None:
    """Write the database marker once (atomically)."""
    marker = db / "pads-db.json"
    if not marker.exists():
        atomic_write_text(marker, json.dumps({"format": DB_FORMAT}) + "\n")


def list_runs(db: Path, verify: bool = False) -> list[RunEntry]:
    """Every visible run, newest first."""
    check_db_format(db)
    runs = db / "runs"
    if not runs.is_dir():
        return []
    with os.scandir(runs) as it:
        entries = [read_manifest(Path(d.path), verify) for d in it if d.is_dir()]
    return sorted(
        entries, key=lambda e: ((e.manifest or {}).get("started", ""), e.run_id), reverse=True
    )


RUN_ID_PREFIX = re.compile(r"^[0-9A-Za-z][0-9A-Za-z_-]*$")


def find_run(db: Path, run_id: str, verify: bool = False) -> RunEntry:
    """A run by its id or a unique prefix of it (letters, digits, '-' and '_' only: never a
    path, so nothing outside ``runs/`` can be named)."""
    check_db_format(db)
    if not RUN_ID_PREFIX.match(run_id):
        raise PadsError(
            f"{run_id!r} is not a run id (such as 20261214T030150-budget-1a2b3c4d)"
            " or a prefix of one"
        )
    runs = db / "runs"
    exact = runs / run_id
    if exact.is_dir():
        return read_manifest(exact, verify)
    matches = (
        sorted(p for p in runs.iterdir() if p.is_dir() and p.name.startswith(run_id))
        if runs.is_dir()
        else []
    )
    if len(matches) == 1:
        return read_manifest(matches[0], verify)
    if not matches:
        raise PadsError(f"{db}: no run '{run_id}'")
    raise PadsError(f"{db}: '{run_id}' matches {len(matches)} runs; give more of the id")


# --------------------------------------------------------------------------- removing

TMP_RUN = re.compile(
    r"^(?P<run_id>\d{8}T\d{6}-[a-z]+(?:-[a-z]+)*-[0-9a-f]{8})\.(?P<pid>\d+)"
    r"(?:\.(?P<start>\d+))?$"
)
CASE_LOCK = re.compile(r"^case-[0-9a-f]{64}\.lock$")
TMP_TRASH = re.compile(r"^rm-\d{8}T\d{6}-[a-z]+(?:-[a-z]+)*-[0-9a-f]{8}-\d+$")


def require_database(db: Path) -> Path:
    """``db`` if it is a pads study database (a real folder holding ``pads-db.json``), or a
    one-line refusal: a command that deletes never works on anything else."""
    import stat

    db = Path(db)
    try:
        folder = os.lstat(db)
        marker = os.lstat(db / "pads-db.json")
    except FileNotFoundError:
        raise PadsError(
            f"{db}: not a pads study database (no pads-db.json); nothing removed"
        ) from None
    except OSError as exc:
        raise EnvironmentRefused(f"{db}: cannot read: {exc.strerror or exc}") from None
    if not stat.S_ISDIR(folder.st_mode) or not stat.S_ISREG(marker.st_mode):
        raise PadsError(
            f"{db}: not a pads study database (a symbolic link, or its "
            "pads-db.json is not a file); nothing removed"
        )
    check_db_format(db)
    return db


def _real_folder(path: Path) -> bool:
    import stat

    try:
        return stat.S_ISDIR(os.lstat(path).st_mode)
    except OSError:
        return False


def process_start(pid: int) -> str | None:
    """When process ``pid`` started, as digits: its start time in clock ticks after boot
    (``/proc/<pid>/stat``, field 22), or where there is no ``/proc`` psutil's creation time
    in microseconds, if psutil is installed; None if it is not known.  With the pid it names
    one process: a later process given the same pid has another start."""
    if os.path.exists("/proc/self/stat"):
        try:
            with open(f"/proc/{pid}/stat", "rb") as fh:
                return fh.read().rsplit(b")", 1)[1].split()[19].decode()
        except (OSError, IndexError):
            return None
    try:
        import psutil

        return str(round(psutil.Process(pid).create_time() * 1e6))
    except Exception:  # no psutil, or no such process
        return None


def writer_token() -> str:
    """``<pid>.<start>`` of this process (``<pid>`` alone where the start is not known): the
    suffix of the temporary folder of a run it writes, by which gc knows its writer."""
    pid, start = os.getpid(), process_start(os.getpid())
    return f"{pid}.{start}" if start else str(pid)


def _alive(pid: int, start: str | None = None) -> bool:
    """Whether the process ``pid`` (that started at ``start``, if given) still runs; a pid
    that exists with an unknown start counts as alive."""
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except PermissionError:
        pass
    now = process_start(pid) if start else None
    return now is None or now == start


class CaseLock:
    """The lock of one sweep case in a database (``DB/.tmp/case-<key>.lock``, ``key`` a
    sha256 hex digest): an exclusive ``flock`` on an open file, so the kernel releases it
    when its holder exits or is killed (even by SIGKILL) and no case stays locked.  The
    holder removes the file as it releases it; a waiter that then holds a removed file
    opens the new one."""

    def __init__(self, db: Path, key: str):
        self.db, self.path, self.fd = Path(db), Path(db) / ".tmp" / f"case-{key}.lock", None

    def acquire(self, wait: bool) -> bool:
        """Take the lock (waiting for its holder with ``wait``); False if another process
        holds it.  Without ``fcntl`` (Windows) there is no lock and this is always True."""
        if fcntl is None:
            return True
        _make_tmp(self.db)
        while True:
            try:
                fd = os.open(self.path, os.O_RDWR | os.O_CREAT | os.O_NOFOLLOW, 0o644)
            except OSError as exc:
                raise EnvironmentRefused(
                    f"{self.path}: cannot lock the sweep case: {exc.strerror or exc}"
                ) from None
            try:
                fcntl.flock(fd, fcntl.LOCK_EX | (0 if wait else fcntl.LOCK_NB))
            except BlockingIOError:
                os.close(fd)
                return False
            except OSError as exc:  # a filesystem without locks
                os.close(fd)
                raise EnvironmentRefused(
                    f"{self.path}: cannot lock the sweep case: {exc.strerror or exc}"
                ) from None
            try:
                current = os.stat(self.path, follow_symlinks=False)
                held = os.fstat(fd)
                if (current.st_dev, current.st_ino) == (held.st_dev, held.st_ino):
                    os.ftruncate(fd, 0)
                    os.write(fd, f"{os.getpid()}\n".encode())
                    self.fd = fd
                    return True
            except FileNotFoundError:
                pass
            os.close(fd)  # its holder removed it: lock the new one

    def holder(self) -> str:
        """The pid the holder wrote, or '' (not written yet, or released)."""
        try:
            with open(self.path, "rb") as fh:
                return fh.read(32).decode(errors="replace").strip()
        except OSError:
            return ""

    def release(self) -> None:
        if self.fd is not None:
            self.path.unlink(missing_ok=True)
            os.close(self.fd)
            self.fd = None


def _make_tmp(db: Path) -> None:
    """``DB/.tmp`` made (and the database marked), or a one-line refusal; never through a
    symbolic link."""
    tmp = db / ".tmp"
    if os.path.lexists(tmp) and not _real_folder(tmp):
        raise PadsError(f"{tmp}: not a folder (a symbolic link?)")
    try:
        tmp.mkdir(parents=True, exist_ok=True)
        mark_db(db)
    except OSError as exc:
        raise EnvironmentRefused(
            f"{db}: cannot write the study database: {exc.strerror or exc}"
        ) from None


def remove_run(db: Path, entry: RunEntry) -> None:
    """Remove one run: renamed out of sight into ``.tmp`` first (so a half-removed run is
    never listed), then deleted.  Only a real folder directly under ``runs/`` is removed."""
    db = require_database(db)
    check_writable(db)
    path = db / "runs" / entry.run_id
    if not _real_folder(path) or path.parent.resolve() != (db / "runs").resolve():
        raise PadsError(
            f"{entry.run_id}: not a run folder of {db} (a symbolic link?); nothing removed"
        )
    trash = db / ".tmp"
    try:
        if not _real_folder(trash):
            if os.path.lexists(trash):
                raise PadsError(f"{trash}: not a folder (a symbolic link?); nothing removed")
            trash.mkdir()
        doomed = trash / f"rm-{entry.run_id}-{time.time_ns()}"
        os.rename(path, doomed)
    except OSError as exc:
        raise EnvironmentRefused(f"{path}: cannot remove: {exc.strerror or exc}") from None
    shutil.rmtree(doomed, ignore_errors=True)


def collect_garbage(db: Path, older_than_s: float = 3600.0) -> int:
    """Remove what killed or interrupted runs left in ``DB/.tmp`` and is older than
    ``older_than_s``: the folders of runs being written (``<run_id>.<pid>.<start>``) whose
    process is gone (a pid now used by a process with another start is gone), the remains of
    ``runs rm`` and the lock files of sweep cases no process holds.  Nothing else is
    touched: no symbolic link is followed, no file pads did not create is removed, and a run
    whose writer is still alive is left alone whatever its age.  Returns how many were
    removed."""
    db = require_database(db)
    tmp = db / ".tmp"
    if not os.path.lexists(tmp):
        return 0
    if not _real_folder(tmp):
        raise PadsError(f"{tmp}: not a folder (a symbolic link?); nothing removed")
    now = time.time()
    removed = 0
    with os.scandir(tmp) as listing:
        names = [e.name for e in listing]
    for name in names:
        path = tmp / name
        if CASE_LOCK.match(name):
            removed += _remove_free_lock(path, now - older_than_s)
            continue
        writing = TMP_RUN.match(name)
        if not (writing or TMP_TRASH.match(name)) or not _real_folder(path):
            continue
        if writing and _alive(int(writing.group("pid")), writing.group("start")):
            continue
        try:
            if now - os.lstat(path).st_mtime < older_than_s:
                continue
            shutil.rmtree(path)
            removed += 1
        except FileNotFoundError:  # another gc took it
            continue
        except OSError as exc:
            raise EnvironmentRefused(f"{path}: cannot remove: {exc.strerror or exc}") from None
    return removed


def _remove_free_lock(path: Path, before: float) -> int:
    """1 if the lock file ``path`` (a regular file last changed before ``before``) was
    held by no process and is removed, else 0."""
    import stat

    try:
        info = os.lstat(path)
    except FileNotFoundError:
        return 0
    if not stat.S_ISREG(info.st_mode) or info.st_mtime >= before:
        return 0
    lock = CaseLock(path.parent.parent, path.name[len("case-") : -len(".lock")])
    if not lock.acquire(wait=False):
        return 0
    lock.release()
    return 1
