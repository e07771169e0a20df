"""A study report (``pads report``): one self-contained HTML page of stored runs.  Above the
study database and the kinds it reads (render, below the kinds, draws one result).

Per run: the study's title, its overrides and sha256, the headline results (the manifest's
summary) with the requirements and their verdicts, every table the run stores (budget
tree, P(N), Tables 3-8/3-9, per-update statistics, covariance contributions, flight-software
sizing: whatever the kind's run holds), the figures and every result value.  Several runs of
one kind are also overlaid and tabulated side by side as ``pads compare`` does; runs of
different kinds are each reported, and overlaid only with runs of their own kind.

Everything comes from the stored run (manifest, result.json, study.json, Parquet tables), so
a report of a 1000-run simulation takes 1.5 s: its figures are drawn from the stored tables
(the overlay of ``pads compare`` for one run) and the PNGs saved with the run (every figure
of a simulation, availability or servo run) are embedded.  Budget and flight-software runs,
whose figures are drawn on demand and which compute again in a fraction of a second, are
computed again for every figure of their result, as ``pads plot`` does; ``recompute=True``
does so for every kind (slow for Monte Carlo runs).

The page needs no network: figures are inline SVG (PNGs as ``data:`` URIs), styles inline,
and a Content-Security-Policy forbids every script and every outside resource.  Every text
that comes from a run (titles, overrides, study values, table cells) is escaped with
``html.escape``, its control characters written as escapes (``printable``).  For the tools
that read it (validators, screen readers): one ``<main>``, tables with ``<thead>`` and
``<tbody>``, wide tables in labelled scroll boxes a keyboard can reach, every figure with
a description of what it shows, inline SVG without matplotlib's metadata and with ids
unique on the page.
"""

from __future__ import annotations

import base64
import html
import io
import math
import re

from pads_models import __version__
from pads_models.data import shown, shown_in
from pads_models.db.compare import brief, compare_documents
from pads_models.render.tables import printable
from pads_models.results import flatten

MAX_ROWS = 60  # rows of a table shown; longer ones are cut (pads query has them)
OPEN_ROWS = 40  # longer tables are folded (a <details> element)
MAX_VALUES = 400  # result values listed under "All results"
MAX_COMPARE_ROWS = 60
RESULT_TABLES = ("contributions",)  # result lists shown as tables (covariance)
LONG_CELL = 60  # characters: a wider, smaller cell (notes, reasons)

CSP = "default-src 'none'; style-src 'unsafe-inline'; img-src data:"
STYLE = """
body{font-family:system-ui,-apple-system,'Segoe UI',Roboto,sans-serif;margin:0 auto;
max-width:1100px;padding:1em 2em;color:#1b1f24;background:#fff;line-height:1.4}
h1{font-size:1.6em;margin-bottom:.2em}h2{border-bottom:2px solid #d0d7de;padding-bottom:.2em;
margin-top:2em}h3{margin-top:1.4em}h4{margin:1em 0 .3em}
table{border-collapse:collapse;margin:.4em 0 1em;font-size:.85em}
th,td{border:1px solid #d0d7de;padding:.2em .5em;vertical-align:top;max-width:30em}
th{background:#f3f5f7;text-align:left}td.n{text-align:right;font-variant-numeric:tabular-nums}
td.long{min-width:26em;max-width:44em;font-size:.85em}
table.kv th{width:14em}code,.mono{font-family:ui-monospace,Menlo,Consolas,monospace;
font-size:.92em;word-break:break-all}
.met{color:#1a7f37;font-weight:600}.notmet{color:#cf222e;font-weight:600}
.note{color:#57606a;font-size:.85em}figure{margin:1em 0}
figure svg,figure img{max-width:100%;height:auto;display:block;border:1px solid #eaeef2}
figcaption{color:#57606a;font-size:.85em}nav ul{columns:2;font-size:.9em}
details{margin:1em 0}summary{cursor:pointer;font-weight:600}
.scroll{overflow-x:auto}.scroll:focus-visible{outline:2px solid #0969da;outline-offset:2px}
"""
# what each figure a run saves shows (the alt text of its PNG); a figure drawn for the page
# is described from its own texts (``describe``)
SAVED_FIGURES = {
    "figure_3_2.png": "Figure 3-2: the RSS attitude error of the Monte Carlo runs (median "
    "and 10 to 90 % band), sqrt(trace P) after each update and the "
    "cumulative measure against time, log scale",
    "availability.png": "Figure 3-1: P(N), the probability that N stars are available, and "
    "the number of available stars against time",
    "figure_3_9.png": "Figure 3-9: the error after a friction reversal against time, a curve "
    "per natural frequency, both scaled by the formula",
    "figure_3_11.png": "Figure 3-11: the tracking error with gimbal position leakage in the "
    "rate loop against time, and its change from no leakage",
    "figure_3_13.png": "Figure 3-13: gain against phase of the gimbal rate loop with bending, "
    "a curve per filter option",
}
LISTED = 8  # names of lines, bars or categories a description lists
NO_METADATA = dict.fromkeys(("Creator", "Date", "Format", "Type"))  # SVG: no <metadata>


def escape(text: str) -> str:
    """``html.escape`` of a text made ``printable`` (no raw control character on the
    page)."""
    return html.escape(printable(text))


# --------------------------------------------------------------------------- cells


def _text(value) -> str:
    """A value as a person reads it, escaped."""
    if isinstance(value, bool):
        return "yes" if value else "no"
    if isinstance(value, float) and not math.isfinite(value):
        return "-"
    return escape(brief(value))


def _cell(value) -> str:
    number = isinstance(value, (int, float)) and not isinstance(value, bool)
    if number:
        return f'<td class="n">{_text(value)}</td>'
    text = _text(value)
    return f'<td class="long">{text}</td>' if len(text) > LONG_CELL else f"<td>{text}</td>"


def _verdict(value) -> str:
    if value is None:
        return '<td class="note">not stated</td>'
    return '<td class="met">met</td>' if value else '<td class="notmet">NOT MET</td>'


def _table(headers: list[str], rows: list[list], label: str, note: str = "") -> str:
    """A table in a scroll box (wide tables scroll sideways) that a keyboard can focus: a
    region named ``label`` (unique on the page) for screen readers."""
    head = "".join(f"<th>{escape(str(h))}</th>" for h in headers)
    body = "".join("<tr>" + "".join(_cell(v) for v in r) + "</tr>" for r in rows)
    out = (
        f'<section class="scroll" tabindex="0" aria-label="{escape(label)}">'
        f"<table><thead><tr>{head}</tr></thead><tbody>{body}</tbody></table></section>"
    )
    return out + (f'<p class="note">{escape(note)}</p>' if note else "")


def _kv(rows: list[tuple[str, str]]) -> str:
    """A two-column table of (label, HTML already escaped)."""
    return (
        '<table class="kv"><tbody>'
        + "".join(f"<tr><th>{escape(k)}</th><td>{v}</td></tr>" for k, v in rows)
        + "</tbody></table>"
    )


# --------------------------------------------------------------------------- figures


def svg(fig, prefix: str) -> str:
    """A matplotlib Figure as inline SVG, closed: text as text, no XML prologue and no
    metadata block, every id (and every reference to one) prefixed with ``prefix`` so
    that several figures on a page keep their ids apart, and described (``describe``) as
    an image for screen readers."""
    import matplotlib
    import matplotlib.pyplot as plt

    buf = io.StringIO()
    with matplotlib.rc_context({"svg.fonttype": "none"}):
        fig.savefig(buf, format="svg", metadata=NO_METADATA)
    label = describe(fig)
    plt.close(fig)
    text = buf.getvalue()
    text = text[text.index("<svg") :]
    # in tags alone (not comments): matplotlib escapes '<' and '>' in texts and values
    text = re.sub(
        r"<(?!!--)[^>]*>",
        lambda tag: re.sub(r'(\sid="|url\(#|href="#)', rf"\g<1>{prefix}", tag.group(0)),
        text,
    )
    return f'<svg role="img" aria-label="{escape(label)}"' + text[len("<svg") :]


def describe(fig) -> str:
    """A figure in words, for its alt text, from its own texts: its title, then per plot
    its title, what it plots against what (log scales said), the categories of a bar chart
    and the names of its lines and bars (the first few of each)."""
    from matplotlib.ticker import LogFormatter, ScalarFormatter

    def listed(names: list[str]) -> str:
        names = [n.strip() for n in names if n.strip()]
        more = f" and {len(names) - LISTED} more" if len(names) > LISTED else ""
        return "; ".join(names[:LISTED]) + more

    def axis_text(axis) -> str:
        return axis.get_label().get_text() + (" (log scale)" if axis.get_scale() == "log" else "")

    def categories(axis) -> str:
        if isinstance(axis.get_major_formatter(), (ScalarFormatter, LogFormatter)):
            return ""
        return listed([t.get_text() for t in axis.get_ticklabels()])

    parts = [fig.get_suptitle()]
    for ax in fig.axes:
        x, y = categories(ax.xaxis), categories(ax.yaxis)
        if y:  # horizontal bars
            what = f"{axis_text(ax.xaxis) or 'values'} for {y}"
        else:
            what = axis_text(ax.yaxis) or "values"
            what += (
                f" for {x}"
                if x
                else (f" against {axis_text(ax.xaxis)}" if ax.xaxis.get_label().get_text() else "")
            )
        legend = ax.get_legend()
        if legend is not None:
            what += f"; showing {listed([t.get_text() for t in legend.get_texts()])}"
        parts.append(f"{ax.get_title()}: {what}" if ax.get_title() else what)
    return (
        "Figure. "
        + ". ".join(
            "; ".join(" ".join(line.split()) for line in p.splitlines()) for p in parts if p.strip()
        )
        + "."
    )


def _figure(body: str, caption: str) -> str:
    return f"<figure>{body}<figcaption>{escape(caption)}</figcaption></figure>"


def _saved_figure(run, name: str) -> str:
    """A PNG saved with the run, with the description of what it shows as its alt text."""
    data = base64.b64encode(run.entry.file(name).read_bytes()).decode()
    title = run.manifest.get("title") or run.manifest.get("study") or run.run_id
    alt = f"{SAVED_FIGURES.get(name, name)}; run {title}"
    return _figure(
        f'<img alt="{escape(alt)}" src="data:image/png;base64,{data}">',
        f"{name} (saved with the run)",
    )


def _figures(index: int, run, recompute: bool) -> list[str]:
    """The run's figures.  Recomputed (``recompute``, or ``Kind.recompute_figures``: its figures
    are drawn on demand, not saved, and computing it again is cheap): every figure of its
    result as SVG, and a note if the results no longer match the stored ones.  Otherwise the
    figure drawn from its stored tables and the PNGs saved with the run (every figure of a
    simulation, availability or servo run).  ``index``: the run's number on the page."""
    import json

    from pads_models.errors import PadsError
    from pads_models.kinds import KINDS

    kind = KINDS.get(run.kind)
    out = []
    result = None
    if recompute:
        result = run.recompute()
    elif kind is not None and kind.recompute_figures:
        try:
            result = run.recompute()
        except PadsError as exc:  # asked for nothing: fall back to the stored tables
            out.append(
                f'<p class="note">not computed again ({escape(str(exc)[:300])}): '
                "the figure is drawn from the stored tables.</p>"
            )
    if result is not None:
        if run.result() != json.loads(json.dumps(result.to_dict(), default=str)):
            out.append(
                '<p class="note">The recomputed results differ from the stored run '
                f"(written by pads {escape(str(run.manifest.get('package_version')))}"
                f", this is {escape(__version__)}): the figures show the recomputed "
                "results.</p>"
            )
        for k, (name, fig) in enumerate(result.figures().items()):
            out.append(
                _figure(
                    svg(fig, f"r{index}f{k}-"),
                    f"{name.rsplit('.', 1)[0]} (computed again from the recorded study)",
                )
            )
        return out
    if kind is not None:
        try:
            out.append(
                _figure(
                    svg(kind.overlay_figure([run.entry]), f"r{index}-"),
                    "drawn from the run's stored tables",
                )
            )
        except Exception as exc:  # a figure that cannot be drawn is said, not fatal
            out.append(f'<p class="note">figure not drawn: {escape(str(exc)[:200])}</p>')
    out += [
        _saved_figure(run, f["name"])
        for f in run.manifest.get("files", [])
        if f["name"].endswith(".png")
    ]
    return out


# --------------------------------------------------------------------------- tables


NUMPY_TYPES = {
    "double": "float64",
    "float": "float32",
    "halffloat": "float16",
    "int64": "int64",
    "int32": "int32",
    "int16": "int16",
    "int8": "int8",
    "uint64": "uint64",
    "uint32": "uint32",
    "uint16": "uint16",
    "uint8": "uint8",
}


def _read(run, name: str) -> dict:
    """A stored table as {column: numpy array of numbers (NaN where null), or the pyarrow
    column}: pyarrow alone, and from its buffers, since ``to_numpy`` would import
    pyarrow.compute (0.3 s) and ``to_pandas`` pandas (0.3 s)."""
    import pyarrow.parquet as pq

    table = pq.ParquetFile(run.entry.file(f"{name}.parquet")).read()
    return {
        col: _numbers(values) if str(values.type) in NUMPY_TYPES else values
        for col, values in zip(table.column_names, table.columns, strict=True)
    }


def _numbers(column):
    import numpy as np

    dtype = NUMPY_TYPES[str(column.type)]
    parts = []
    for chunk in column.chunks:
        validity, data = chunk.buffers()[:2]
        x = (
            np.frombuffer(data, dtype)[chunk.offset : chunk.offset + len(chunk)]
            if data is not None
            else np.zeros(len(chunk), dtype)
        )
        if chunk.null_count:
            bits = np.unpackbits(np.frombuffer(validity, np.uint8), bitorder="little")
            x = np.where(bits[chunk.offset : chunk.offset + len(chunk)].astype(bool), x, np.nan)
        parts.append(x)
    return np.concatenate(parts) if parts else np.zeros(0, dtype)


def _length(table: dict) -> int:
    return len(next(iter(table.values()), []))


def _numeric(values) -> bool:
    return getattr(values, "dtype", None) is not None and values.dtype.kind in "iuf"


def _floats(values):
    import numpy as np

    return np.asarray(values, float)


def _per_update(table: dict) -> dict:
    """A Monte Carlo ``updates`` table (a row per run and update) as per-update statistics
    over the runs: the mean of every number (NaN left out), and the 90th percentile of the
    RSS error."""
    import numpy as np

    updates, index = np.unique(np.asarray(table["update"]), return_inverse=True)
    counts = np.bincount(index, minlength=len(updates))
    out = {"update": updates.tolist(), "runs": counts.tolist()}
    for col, values in table.items():
        if col in ("run", "update") or not _numeric(values):
            continue
        x = _floats(values)
        ok = np.isfinite(x)
        n = np.bincount(index, weights=ok, minlength=len(updates))
        total = np.bincount(index, weights=np.where(ok, x, 0.0), minlength=len(updates))
        with np.errstate(invalid="ignore", divide="ignore"):
            out[col] = [None if k == 0 else float(v) for v, k in zip(total / n, n, strict=True)]
        if col == "error_rss_arcsec":
            out["error_rss_p90_arcsec"] = [
                float(np.percentile(x[(index == i) & ok], 90)) if n[i] else None
                for i in range(len(updates))
            ]
    return out


def _per_column(table: dict) -> dict:
    """A long table of runs as the statistics of each column: numbers by count, mean,
    minimum and maximum; text by its most common values."""
    from collections import Counter

    import numpy as np

    out = {k: [] for k in ("column", "count", "mean", "min", "max", "values")}
    for col, values in table.items():
        if col == "run":
            continue
        out["column"].append(col)
        if _numeric(values):
            x = _floats(values)
            x = x[np.isfinite(x)]
            out["count"].append(len(x))
            stats = (float(x.mean()), float(x.min()), float(x.max())) if len(x) else (None,) * 3
            common = ""
        else:
            present = [v for v in _pylist(values) if v is not None]
            out["count"].append(len(present))
            stats = (None,) * 3
            common = ", ".join(
                f"{k} ({v})" for k, v in Counter(str(v) for v in present).most_common(3)
            )
        for key, v in zip(("mean", "min", "max"), stats, strict=True):
            out[key].append(v)
        out["values"].append(common)
    return out


def _pylist(values) -> list:
    return values.to_pylist() if hasattr(values, "to_pylist") else list(values)


def _result_tables(result: dict, where: str = "") -> list[str]:
    """The lists of flat records a result holds that no stored table shows as they are
    (a covariance analysis' steady-state contributions, one row per source); ``where``
    leads their labels ("run 2: ")."""
    out = []
    for key in RESULT_TABLES:
        records = result.get(key)
        if not (
            isinstance(records, list) and records and all(isinstance(r, dict) for r in records)
        ):
            continue
        cols = list(
            dict.fromkeys(k for r in records for k in r if not isinstance(r[k], (dict, list)))
        )
        rows = [[r.get(c) for c in cols] for r in records[:MAX_ROWS]]
        note = f"first {MAX_ROWS} of {len(records)}" if len(records) > MAX_ROWS else ""
        out.append(
            f"<h4>{escape(key)} (steady state)</h4>"
            + _table(cols, rows, f"{where}{key} (steady state)", note)
        )
    return out


def _plain(value):
    """A numpy or pyarrow scalar as a Python value (NaN as None)."""
    tolist = getattr(value, "tolist", None) or getattr(value, "as_py", None)
    value = tolist() if tolist is not None else value
    return None if isinstance(value, float) and not math.isfinite(value) else value


def _tables(run, where: str) -> list[str]:
    """Every table the run stores (``where`` leads their labels)."""
    out = []
    for name in run.table_names():
        table = _read(run, name)
        title, n = name, _length(table)
        if (
            {"run", "update"} <= set(table)
            and _length(table)
            and _floats(table["run"]).min() < _floats(table["run"]).max()
        ):
            table, title = _per_update(table), f"{name}: per-update statistics (mean over the runs)"
        elif n > MAX_ROWS and "run" in table:
            table, title = _per_column(table), f"{name}: statistics of its {n} rows"
        n = _length(table)
        rows = [[_plain(v[i]) for v in table.values()] for i in range(min(n, MAX_ROWS))]
        note = f"first {MAX_ROWS} of {n} rows (all of them: pads query)" if n > MAX_ROWS else ""
        body = _table(list(table), rows, where + title, note)
        if n > OPEN_ROWS:  # a long table folded, so the page stays readable
            out.append(f"<details><summary>{escape(title)} ({n} rows)</summary>{body}</details>")
        else:
            out.append(f"<h4>{escape(title)}</h4>{body}")
    return out


# --------------------------------------------------------------------------- results


def _requirements_html(kind: str, result: dict) -> str:
    """The requirements a result states (``Kind.requirements``) with their verdicts."""
    from pads_models.kinds import KINDS

    rows = KINDS[kind].requirements(result) if kind in KINDS else []
    if not rows:
        return '<p class="note">The study states no requirement.</p>'
    body = "".join(
        f"<tr><td>{escape(str(r[0]))}</td>{_cell(r[1])}{_cell(r[2])}{_verdict(r[3])}</tr>"
        for r in rows
    )
    return (
        "<table><thead><tr><th>requirement</th><th>value</th><th>limit</th><th>verdict"
        f"</th></tr></thead><tbody>{body}</tbody></table>"
    )


def _headline(summary: dict) -> str:
    rows = []
    for key, value in summary.items():
        if isinstance(value, bool) and key.endswith("met"):
            rows.append(f"<tr><th>{escape(key)}</th>{_verdict(value)}</tr>")
        else:
            rows.append(f"<tr><th>{escape(key)}</th>{_cell(value)}</tr>")
    return '<table class="kv"><tbody>' + "".join(rows) + "</tbody></table>"


def _all_values(result: dict, where: str) -> str:
    flat = [(k, v) for k, v in flatten(result).items() if k not in ("format",)]
    rows = [[k, v] for k, v in flat[:MAX_VALUES]]
    note = (
        f"first {MAX_VALUES} of {len(flat)} values (all: result.json of the run)"
        if len(flat) > MAX_VALUES
        else ""
    )
    return (
        f"<details><summary>All results ({len(flat)} values)</summary>"
        f"{_table(['result', 'value'], rows, f'{where}all results', note)}</details>"
    )


def _run_section(index: int, run, recompute: bool) -> str:
    m = run.manifest
    result = run.result()
    title = m.get("title") or result.get("title") or m.get("study") or run.run_id
    overrides = m.get("overrides") or []
    sweep = m.get("sweep")
    info = [
        ("run id", f"<code>{escape(run.run_id)}</code>"),
        ("kind", escape(run.kind)),
        (
            "study",
            escape(str(m.get("study"))) + f' <span class="note">'
            f"{escape(shown(str(m.get('study_file') or '')))}</span>",
        ),
        (
            "overrides",
            "<br>".join(f"<code>{escape(shown_in(str(o)))}</code>" for o in overrides)
            if overrides
            else '<span class="note">none</span>',
        ),
        ("study sha256", f'<span class="mono">{escape(str(m.get("study_sha256")))}</span>'),
        ("seed", escape(str(m.get("seed")))) if m.get("seed") is not None else None,
        ("sweep case", escape(f"{sweep.get('id')} {sweep.get('case')}"))
        if isinstance(sweep, dict)
        else None,
        ("status", escape(str(m.get("status")))),
        ("computed", escape(f"{m.get('started')} to {m.get('finished')}")),
        ("pads version", escape(str(m.get("package_version")))),
        ("command", "<code>" + escape(" ".join(map(str, m.get("command") or []))) + "</code>"),
    ]
    parts = [
        f'<section id="run-{index}"><h2>{index}. {escape(str(title))}</h2>',
        _kv([r for r in info if r is not None]),
        "<h3>Headline results</h3>",
        _headline(m.get("summary") or {}),
        "<h3>Requirements</h3>",
        _requirements_html(run.kind, result),
    ]
    where = f"run {index}: "
    tables = _result_tables(result, where) + _tables(run, where)
    if tables:
        parts += ["<h3>Tables</h3>", *tables]
    figures = _figures(index, run, recompute)
    parts += ["<h3>Figures</h3>", *(figures or ['<p class="note">This run has no figures.</p>'])]
    parts += [_all_values(result, where), "</section>"]
    return "\n".join(parts)


def _comparison(kind: str, runs: list, numbers: list[int]) -> str:
    """Runs of one kind side by side (``pads compare``): the results that differ, what the
    studies change, and the overlay."""
    from pads_models.kinds import KINDS

    short = [f"run {n}" for n in numbers]
    headline = tuple(k for r in runs for k in flatten(r.manifest.get("summary") or {}))
    metrics = compare_documents(
        [{**(r.manifest.get("summary") or {}), **r.result()} for r in runs], False, headline
    )
    studies = compare_documents([r.entry.study_document() for r in runs])
    parts = [
        f'<section id="compare-{escape(kind)}"><h2>{escape(kind)}: {", ".join(short)} compared</h2>'
    ]
    if studies:
        parts += [
            "<h3>Study differences</h3>",
            _table(
                ["key"] + short,
                [[r["key"]] + r["values"] for r in studies],
                f"{kind}: study differences",
            ),
        ]
    else:
        parts.append('<p class="note">The resolved studies are the same.</p>')
    if metrics:
        head = ["result"] + short + [f"{s} - {short[0]}" for s in short[1:]]
        rows = [[r["key"]] + r["values"] + r["diff"] for r in metrics[:MAX_COMPARE_ROWS]]
        note = (
            f"first {MAX_COMPARE_ROWS} of {len(metrics)} differing values (pads compare --all)"
            if len(metrics) > MAX_COMPARE_ROWS
            else ""
        )
        parts += [
            "<h3>Results that differ</h3>",
            _table(head, rows, f"{kind}: results that differ", note),
        ]
    else:
        parts.append('<p class="note">The results are identical.</p>')
    try:
        parts += [
            "<h3>Overlay</h3>",
            _figure(
                svg(KINDS[kind].overlay_figure([r.entry for r in runs]), f"c-{kind}-"),
                f"{kind}: " + ", ".join(short),
            ),
        ]
    except Exception as exc:
        parts.append(f'<p class="note">overlay not drawn: {escape(str(exc)[:200])}</p>')
    return "\n".join(parts + ["</section>"])


def report_html(runs: list, recompute: bool = False, generated: str | None = None) -> str:
    """The HTML page of stored runs (``pads_models.database.StoredRun``)."""
    from pads_models.db.store import utc_now
    from pads_models.kinds import KINDS
    from pads_models.render.tables import pyplot

    pyplot()  # the Agg backend before any figure
    by_kind: dict[str, list[int]] = {}
    for i, r in enumerate(runs):
        by_kind.setdefault(r.kind, []).append(i)
    sections = [_run_section(i + 1, r, recompute) for i, r in enumerate(runs)]
    compared = [(k, idx) for k, idx in by_kind.items() if len(idx) > 1]
    sections += [
        _comparison(k, [runs[i] for i in idx], [i + 1 for i in idx]) for k, idx in compared
    ]
    titles = [escape(str(r.manifest.get("title") or r.manifest.get("study"))) for r in runs]
    toc = "".join(
        f'<li><a href="#run-{i + 1}">{i + 1}. {t}</a> '
        f'<span class="note">{escape(r.kind)} {escape(r.run_id)}</span></li>'
        for i, (t, r) in enumerate(zip(titles, runs, strict=True))
    )
    toc += "".join(
        f'<li><a href="#compare-{escape(k)}">{escape(k)}: runs '
        f"{', '.join(str(i + 1) for i in idx)} compared</a></li>"
        for k, idx in compared
    )
    mixed = len(by_kind) > 1
    note = (
        " Runs of different kinds are overlaid only with runs of their own kind." if mixed else ""
    )
    head = (
        f'<!DOCTYPE html>\n<html lang="en"><head><meta charset="utf-8">'
        f'<meta http-equiv="Content-Security-Policy" content="{CSP}">'
        '<meta name="viewport" content="width=device-width, initial-scale=1">'
        f"<title>pads report: {titles[0] if len(runs) == 1 else f'{len(runs)} runs'}"
        f"</title><style>{STYLE}</style></head><body>"
    )
    cheap = " and ".join(k.name for k in KINDS.values() if k.recompute_figures)
    how = (
        "recomputed from the recorded studies"
        if recompute
        else f"drawn from the stored tables ({cheap} runs: recomputed)"
    )
    intro = (
        f'<header><h1>pads study report</h1><p class="note">{len(runs)} run'
        f"{'s' if len(runs) != 1 else ''}; generated {escape(generated or utc_now())} "
        f"by pads {escape(__version__)}; figures "
        f"{how}.{note}</p><nav><ul>{toc}</ul></nav></header>"
    )
    return head + intro + "<main>\n" + "\n".join(sections) + "</main></body></html>\n"


def write_report(
    run_ids: list[str], path, db=None, *, force: bool = False, recompute: bool = False
) -> list:
    """Write the report of the runs ``run_ids`` (ids or unique prefixes) of the database
    ``db`` to ``path``, completely or not at all; returns the runs.  Bad input (an unknown
    run, a path ``pads_models.outputs.check_output`` refuses: a missing folder, a place
    inside the database, a link or a device, an existing file without ``force``) is a
    one-line PadsError raised before anything is read or written."""
    from pads_models.database import StoredRun
    from pads_models.db.store import find_run, resolve_db
    from pads_models.errors import PadsError
    from pads_models.outputs import check_output, write_output

    if not run_ids:
        raise PadsError("report needs at least one run id")
    database = resolve_db(db)
    check_output(path, force=force, db=database)
    runs = [StoredRun(find_run(database, r).require_usable()) for r in run_ids]
    seen = set()
    for r in runs:
        if r.run_id in seen:
            raise PadsError(f"{r.run_id}: named twice")
        seen.add(r.run_id)
    write_output(path, report_html(runs, recompute=recompute), force=force, db=database)
    return runs
