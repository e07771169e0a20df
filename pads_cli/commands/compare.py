"""``pads compare``: runs side by side: results with differences, what the studies change,
and an overlay plot."""

from __future__ import annotations

import click

from pads_models.db.compare import brief, compare_documents
from pads_models.db.store import find_run, resolve_db
from pads_models.errors import PadsError
from pads_models.outputs import check_output, replacing
from pads_models.render.tables import printable, text_table
from pads_models.results import flatten

from .. import completion
from ..options import db_option
from ..output import echo, emit_json

EPILOG = """\b
Examples:
  pads compare 20261214T0401 20261214T0402
  pads compare RUN_A RUN_B RUN_C --plot table_3_7.png
  pads compare RUN_A RUN_B --all --format json
  pads compare builtin:systems/pads_1977 builtin:systems/pads_1977_specification
"""
MAX_ROWS = 40  # rows of differing results shown without --all


def _rel(x) -> str:
    return "-" if x is None else f"{100 * x:+.1f}%"


@click.command(epilog=EPILOG)
@click.argument(
    "run_ids",
    nargs=-1,
    required=True,
    metavar="RUN_A RUN_B [...]",
    shell_complete=completion.run_id,
)
@click.option(
    "--all", "show_all", is_flag=True, help="Show every value, not only those that differ."
)
@click.option(
    "--plot",
    "plot_path",
    metavar="PNG",
    help="Where to write the overlay plot [default: compare-<first run>.png].",
)
@click.option("--no-plot", is_flag=True, help="Do not write the overlay plot.")
@db_option()
@click.option(
    "--format", "fmt", type=click.Choice(("table", "json")), default="table", show_default=True
)
def command(run_ids, show_all, plot_path, no_plot, db, fmt):
    """Compare runs of one kind: their results side by side with differences and relative
    changes (against the first run), which hardware values their systems and which
    parameters their resolved studies change, and an overlay plot (simulations: the Figure
    3-2 curves; budgets: the trees side by side; availability: P(N); servo: the table
    transients; flight software: adds/s per function).  Given system files (FILE.yaml or
    builtin:NAME) instead of runs, the hardware values that differ between them."""
    from pads_models.kinds import KINDS
    from pads_models.study import system_diff

    if system_diff.looks_like_systems(run_ids):
        _systems(system_diff.compare_systems(list(run_ids)), fmt)
        return
    if len(run_ids) < 2:
        raise PadsError("compare needs at least two runs")
    database = resolve_db(db)
    entries = [find_run(database, r).require_usable() for r in run_ids]
    kinds = sorted({e.manifest["kind"] for e in entries})
    pair = _beside(entries)
    if pair:
        _against(*pair, fmt)
        return
    if len(kinds) > 1:
        pairs = " or ".join(f"a {k.name} and a {o}" for k in KINDS.values() for o in k.beside)
        raise PadsError(
            f"compare takes runs of one kind (or {pairs} run); these are {' and '.join(kinds)} runs"
        )
    plot_file = None
    if not no_plot and kinds[0] in KINDS:
        plot_file = plot_path or f"compare-{entries[0].run_id}.png"
        _check_plot(plot_file, database)
    docs = [e.read_json("result.json") for e in entries]
    headline = tuple(k for e in entries for k in flatten(e.manifest.get("summary") or {}))
    metrics = compare_documents(
        [{**(e.manifest.get("summary") or {}), **d} for e, d in zip(entries, docs, strict=True)],
        show_all,
        headline,
    )
    study_rows = compare_documents([e.study_document() for e in entries])
    hardware = system_diff.recorded_differences([e.manifest for e in entries])
    if hardware is not None:  # the system's values are the hardware differences
        study_rows = [r for r in study_rows if not r["key"].startswith("system.")]
    if plot_file:
        with replacing(plot_file, force=True, db=database) as tmp:
            KINDS[kinds[0]].overlay(entries, str(tmp))
    doc = {
        "runs": [e.run_id for e in entries],
        "kinds": kinds,
        "studies": [e.manifest["study"] for e in entries],
        "metrics": metrics,
        "study_differences": [{"key": r["key"], "values": r["values"]} for r in study_rows],
        "system_differences": hardware,
        "plot": plot_file,
    }
    if fmt == "json":
        emit_json(doc)
        return
    short = [f"run {i + 1}" for i in range(len(entries))]
    for i, e in enumerate(entries):
        echo(f"run {i + 1}: {_run_line(e)}")
    click.echo("")
    if hardware:
        click.echo("Hardware (system) differences:")
        click.echo(_hardware_table(hardware, short) + "\n")
    if study_rows:
        click.echo("Study differences:")
        click.echo(
            text_table(
                ["key"] + short,
                [[r["key"]] + [brief(v) for v in r["values"]] for r in study_rows],
                "l" * (1 + len(short)),
            )
        )
    else:
        click.echo(
            "The resolved studies are the same (sha256 "
            f"{entries[0].manifest['study_sha256'][:12]})."
        )
    click.echo("")
    if metrics:
        head = (
            ["result"]
            + short
            + [f"{s} - run 1" for s in short[1:]]
            + [f"{s} rel." for s in short[1:]]
        )
        rows = metrics if show_all else metrics[:MAX_ROWS]
        body = [
            [r["key"]]
            + [brief(v) for v in r["values"]]
            + [brief(d) for d in r["diff"]]
            + [_rel(x) for x in r["rel"]]
            for r in rows
        ]
        click.echo(text_table(head, body, "l" + "r" * (len(head) - 1)))
        if len(rows) < len(metrics):
            click.echo(f"({len(metrics) - len(rows)} more differing values: --all)")
    else:
        click.echo("The results are identical.")
    if plot_file:
        click.echo(f"overlay plot: {plot_file}", err=True)


def _hardware_table(rows: list[dict], short: list[str]) -> str:
    return text_table(
        ["key"] + short,
        [[r["key"]] + [brief(v) for v in r["values"]] for r in rows],
        "l" * (1 + len(short)),
    )


def _systems(doc: dict, fmt: str) -> None:
    """``pads compare`` of system files: the hardware values that differ."""
    if fmt == "json":
        emit_json(doc)
        return
    short = [f"system {i + 1}" for i in range(len(doc["systems"]))]
    for name, source, title in zip(short, doc["systems"], doc["titles"], strict=True):
        echo(f"{name}: {source}" + (f" ({title})" if title else ""))
    click.echo("")
    if doc["differences"]:
        click.echo(_hardware_table(doc["differences"], short))
    else:
        click.echo("The systems' hardware values are the same.")


def _run_line(entry) -> str:
    """A run's id, its study, the overrides it ran with and what it read from the cache."""
    sets = " ".join(entry.manifest.get("overrides") or [])
    cached = (entry.manifest.get("summary") or {}).get("read_from_cache")
    cached = (
        f"; read from the cache: {', '.join(map(str, cached))}"
        if isinstance(cached, list) and cached
        else ""
    )
    return f"{entry.run_id}  ({entry.manifest['study']}{'; ' + sets if sets else ''}{cached})"


def _check_plot(path: str, database) -> None:
    """The overlay's file may be written (``check_output``; replaced if it is a regular
    file) and its suffix, its format, is one matplotlib writes (or none: PNG)."""
    from pathlib import Path

    from matplotlib.backend_bases import FigureCanvasBase

    check_output(path, force=True, db=database)
    suffix = Path(path).suffix[1:].lower()
    known = FigureCanvasBase.get_supported_filetypes()
    if suffix and suffix not in known:
        raise PadsError(
            f"--plot {path}: a .{suffix} file; expected one of "
            f"{', '.join('.' + k for k in sorted(known))}"
        )


def _beside(entries):
    """(run, other run) when two runs are of kinds ``pads compare`` sets beside each other
    (``Kind.beside``: a budget and a covariance run), else None."""
    from pads_models.kinds import KINDS

    if len(entries) == 2:
        for run, other in (entries, entries[::-1]):
            kind = KINDS.get(run.manifest["kind"])
            if kind is not None and other.manifest["kind"] in kind.beside:
                return run, other
    return None


def _against(run, other, fmt: str) -> None:
    """A run beside a run of another kind (``Kind.against``; a budget's Table 3-1
    allocations and hand-summed sigmas against each element's sources through the filter),
    with a warning when a parameter both studies set differs (two set-ups, not one)."""
    from pads_models.db.compare import parameter_differences
    from pads_models.kinds import KINDS

    kinds = [run.manifest["kind"], other.manifest["kind"]]
    kind = KINDS[kinds[0]]
    doc = kind.against(kinds[1], run.read_json("result.json"), other.read_json("result.json"))
    differences = parameter_differences([run.study_document(), other.study_document()])
    for d in differences:
        click.echo(
            printable(
                f"pads: warning: the runs differ in {d['name']}: "
                f"{brief(d['values'][0])} ({kinds[0]}) against "
                f"{brief(d['values'][1])} ({kinds[1]}), so this compares two "
                "set-ups"
            ),
            err=True,
        )
    if fmt == "json":
        emit_json(
            {
                "runs": [run.run_id, other.run_id],
                "kinds": kinds,
                "overrides": [
                    run.manifest.get("overrides") or [],
                    other.manifest.get("overrides") or [],
                ],
                "parameter_differences": differences,
                f"{kind.identifier}_against_{KINDS[kinds[1]].identifier}": doc,
            }
        )
        return
    width = max(map(len, kinds)) + 2
    for k, e in zip(kinds, (run, other), strict=True):
        echo(f"{k + ':':<{width}}{_run_line(e)}")
    click.echo("")
    click.echo(kind.against_text(kinds[1], doc))
