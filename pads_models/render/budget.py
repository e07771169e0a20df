"""Budget results shown: the Table 3-1 style tree as text, Markdown or CSV, its Parquet
columns, the budget-tree figure and the sweep plot."""

from __future__ import annotations

import math

from pads_models.units import ARCSEC_PER_RAD, UNITS

from .tables import csv_text, literal_texts, markdown_table, pyplot, text_table


def _opt(rad: float | None) -> float | None:
    return None if rad is None else rad * ARCSEC_PER_RAD


def tree_columns(r) -> dict[str, list]:
    a = ARCSEC_PER_RAD
    nodes = [r.total, *r.nodes]
    return {
        "node_id": [n.id for n in nodes],
        "parent_id": [n.parent for n in nodes],
        "depth": [n.depth for n in nodes],
        "name": [n.name for n in nodes],
        "is_leaf": [n.is_leaf for n in nodes],
        "sigma_arcsec": [n.sigma_rad * a for n in nodes],
        "computed_sigma_arcsec": [n.computed_sigma_rad * a for n in nodes],
        "allocation_arcsec": [_opt(n.allocation_rad) for n in nodes],
        "margin_arcsec": [_opt(n.margin_rad) for n in nodes],
        "headroom_arcsec": [_opt(n.headroom_rad) for n in nodes],
        "var_share": [n.var_share for n in nodes],
        "over_allocation": [n.over_allocation for n in nodes],
        "report_diffs": ["; ".join(n.report_diffs) for n in nodes],
        "known_difference": [n.known_difference for n in nodes],
        "basis": [n.basis for n in nodes],
        "error_type": [n.error_type for n in nodes],
    }


def sweep_columns(s) -> dict[str, list]:
    ids = ["total"] + [e.id for e in s.rollups[0].budget.elements]
    rows = [
        (v, i, ro.node(i).sigma_rad * ARCSEC_PER_RAD)
        for v, ro in zip(s.values, s.rollups, strict=True)
        for i in ids
    ]
    return {
        "value": [r[0] for r in rows],
        "node_id": [r[1] for r in rows],
        "sigma_arcsec": [r[2] for r in rows],
    }


# --------------------------------------------------------------------------- text


def _fmt(x: float | None, digits: int = 2, sign: bool = False) -> str:
    if x is None or not math.isfinite(x):
        return ""
    return f"{x:+.{digits}f}" if sign else f"{x:.{digits}f}"


def _sig(x: float) -> str:
    return f"{x:.2f}" if abs(x) >= 0.095 or x == 0 else f"{x:.3f}"


def _rows(r, check_on: bool) -> list[list[str]]:
    u = r.budget.unit_rad
    rows = []
    for n in (*r.nodes, r.total):
        name = "Total " + r.budget.combine.upper() if n.id == "total" else "  " * n.depth + n.name
        status = (
            ""
            if n.allocation_rad is None
            else (
                f"OVER by {(n.sigma_rad - n.allocation_rad) / u:.2f}" if n.over_allocation else "ok"
            )
        )
        if n.suballocation_exceeded:
            status += " (sub-allocations exceed)"
        report = (
            (
                ("known " if n.known_difference else "DIFF ") + "; ".join(n.report_diffs)
                if n.report_diffs
                else "ok"
            )
            if check_on and n.has_report
            else ""
        )
        alloc = None if n.allocation_rad is None else n.allocation_rad / u
        rows.append(
            [
                name,
                _fmt(alloc),
                _sig(n.sigma_rad / u),
                f"{(n.sigma_rad / u) ** 2:.3f}",
                f"{100 * n.var_share:.1f}",
                _fmt(None if n.margin_rad is None else n.margin_rad / u, sign=True),
                _fmt(None if n.headroom_rad is None else n.headroom_rad / u),
                status,
                report,
            ]
        )
    return rows


def text(result, markdown: bool = False) -> str:
    """The command's text (or Markdown) output: the tree, the verdict, the report check (for
    a study that carries printed values), contributors, error types, elasticities and the
    sweep."""
    r, swept = result.rollup, result.swept
    unit = r.budget.unit
    u = r.budget.unit_rad
    check_on = result.report_check.enabled and result.reported
    headers = ["element", "alloc", "sigma", "sigma^2", "%var", "margin", "headroom", "status"]
    rows = _rows(r, check_on)
    align = "lrrrrrrl"
    if check_on:
        headers.append("report check")
        align += "l"
    else:
        rows = [row[:-1] for row in rows]
    table = (markdown_table if markdown else text_table)(headers, rows, align)
    mode = "as reported" if r.as_reported else "computed"
    lines = [
        f"{'## ' if markdown else ''}{result.title or result.study}",
        f"[{mode}; 1 sigma per axis; {unit}; {r.budget.combine.upper()}]"
        + (f"  with {' '.join(result.overrides)}" if result.overrides else ""),
        "",
        table,
        "",
    ]
    t = r.total
    req = r.budget.requirement_rad
    if req is not None:
        verdict = "met" if r.requirement_met else "NOT MET"
        lines.append(
            f"Requirement {req / u:.2f} {unit} ({req / UNITS['angle']['deg']:g} deg):"
            f" {verdict}; capability {t.sigma_rad / u:.2f} = "
            f"{100 * t.sigma_rad / req:.0f}% of it; margin {t.margin_rad / u:.2f} "
            f"linear, {t.headroom_rad / u:.2f} quadrature."
        )
        if r.unallocated_reserve_rad is not None:
            lines.append(
                f"Allocations RSS {t.children_allocation_rad / u:.3f} {unit} -> "
                f"unallocated reserve {r.unallocated_reserve_rad / u:.2f} (quadrature)."
            )
    over = [n for n in r.nodes if n.over_allocation]
    if over:
        lines.append(
            "Over allocation: "
            + ", ".join(f"{n.name} by {(n.sigma_rad - n.allocation_rad) / u:.2f}" for n in over)
            + f" {unit}."
        )
    if result.reported:
        lines += report_check_lines(result)
    if result.read_from_cache:
        names = ", ".join(r.node(i).name for i in result.read_from_cache)
        lines.append(f"Read from the cache, not computed: {names} (--no-cache computes it).")
    if result.top_contributors:
        lines += ["", "Top contributors (share of total variance):"]
        for n, without in r.top_contributors(len(result.top_contributors)):
            lines.append(
                f"  {n.name:<34} {_sig(n.sigma_rad / u):>6} {100 * n.var_share:5.1f}%"
                f"   total without it: {without / u:.2f}"
            )
    if result.by_error_type:
        parts = ", ".join(f"{k} {s / u:.2f}" for k, s in r.by_error_type().items())
        lines += ["", f"By error type (RSS of the leaves, {unit}): {parts}."]
        if r.bias_linear_total_rad is not None:
            mixed = r.bias_linear_total_rad
            verdict = (
                ""
                if req is None
                else (" (within the requirement)" if mixed <= req else " (OVER the requirement)")
            )
            lines.append(
                f"Biases added linearly to the RSS of the rest: {mixed / u:.2f} "
                f"{unit}{verdict}" + ("; the report RSSes every term." if result.reported else ".")
            )
    if result.elasticities:
        lines += ["", "Parameters (elasticity of the total, d ln sigma / d ln p):"]
        for name, e in result.elasticities.items():
            lines.append(f"  {name} = {e.value:<16} {e.elasticity:.3f}")
    if result.physical_elasticities:
        lines += ["", "Physical inputs (elasticity of the total, largest first):"]
        shown = result.physical_elasticities[:PHYSICAL_SHOWN]
        width = max(len(f"{e.input} = {e.value}") for e in shown)
        for e in shown:
            lines.append(f"  {f'{e.input} = {e.value}':<{width}}  {e.elasticity:+.3f}")
        rest = len(result.physical_elasticities) - PHYSICAL_SHOWN
        if rest > 0:
            lines.append(f"  ... and {rest} more (--format json lists every one)")
    lines += provenance_lines(result)
    if swept:
        lines += ["", sweep_text(swept, markdown)]
    if markdown:
        lines = [ln if ln.startswith(("|", "#")) or not ln else ln + "  " for ln in lines]
    return "\n".join(lines).rstrip()


PHYSICAL_SHOWN = 8


def provenance_lines(result) -> list[str]:
    """Where each leaf comes from: the hardware model that derives it, the budget model
    that computes it, or the number the study gives (with its note or source)."""
    derived, modelled, given = [], [], []

    def walk(node):
        if node.children:
            for child in node.children:
                walk(child)
        elif node.provenance == "derived":
            d = node.derivation
            derived.append(f"  {node.name:<32} {d.model} ({d.section})")
        elif node.provenance == "model":
            modelled.append(f"  {node.name:<32} {node.basis.split(':', 1)[0]}")
        elif node.provenance == "given":
            why = node.note or node.source
            given.append(f"  {node.name:<32} {why}" if why else f"  {node.name}")

    for element in result.elements:
        walk(element)
    lines = []
    if derived:
        lines += [
            "",
            f"Derived from the hardware ({len(derived)} leaves; --format json: each "
            "one's equation, basis and inputs):",
            *derived,
        ]
    if modelled and derived:
        lines += [f"Computed by the budget's models ({len(modelled)}):", *modelled]
    if given and derived:
        lines += [f"Given by the study ({len(given)}):", *given]
    return lines


def report_check_lines(result) -> list[str]:
    """The verdict of the report check: the differences, those the study marks known (with
    its reasons) and the marks that no longer apply."""
    check = result.report_check
    if not check.enabled:
        return ["Report check off: --set overrides are active."]
    names = {
        n.id: "Total" if n.id == "total" else n.name
        for n in (result.rollup.total, *result.rollup.nodes)
    }
    known = [d for d in check.diffs if d.known]
    if not check.diffs:
        lines = ["Report check: every computed value agrees with the printed one."]
    elif not check.unknown:
        lines = [
            f"Report check: {len(check.diffs)} node(s) differ from the printed values, "
            "all known (the study's known_differences):"
        ]
    else:
        lines = [
            f"Report check: {len(check.diffs)} node(s) differ from the printed values, "
            f"{check.unknown} of them not known (DIFF in the report check column; "
            "--check fails on them)" + (", and known:" if known else ".")
        ]
    lines += [f"  {names[d.id]}: {d.known}" for d in known]
    if check.stale_known:
        lines.append(
            "In known_differences but not differing (the mark can go): "
            + ", ".join(names[i] for i in check.stale_known)
            + "."
        )
    return lines


def sweep_text(s, markdown: bool = False) -> str:
    u = s.rollups[0].budget.unit_rad
    elements = s.rollups[0].budget.elements
    headers = [f"{s.parameter} ({s.unit})", "total"] + [e.id for e in elements]
    rows = [
        [f"{v:.6g}", f"{ro.total.sigma_rad / u:.3f}"]
        + [f"{ro.node(e.id).sigma_rad / u:.3f}" for e in elements]
        for v, ro in zip(s.values, s.rollups, strict=True)
    ]
    out = [
        f"Sweep of {s.parameter}:",
        (markdown_table if markdown else text_table)(headers, rows, "r" * len(headers)),
    ]
    if s.crossings:
        for c in s.crossings:
            node = s.rollups[0].node(c.node_id)
            limit = (
                s.rollups[0].budget.requirement_rad if c.node_id == "total" else node.allocation_rad
            )
            out.append(
                f"  {node.name if c.node_id != 'total' else 'Total'} {c.direction} its "
                f"{c.limit} ({limit / u:.2f}) at {s.parameter} = {c.at:.4g} {s.unit}"
            )
    else:
        out.append("  No allocation or requirement is crossed over this range.")
    return "\n".join(out)


def csv_text_of(r) -> str:
    u = r.budget.unit_rad
    unit = r.budget.unit

    def g(v):
        return "" if v is None else f"{v / u:.6g}"

    headers = [
        "id",
        "parent",
        "depth",
        "name",
        f"allocation_{unit}",
        f"sigma_{unit}",
        f"variance_{unit}2",
        "var_share_percent",
        f"margin_{unit}",
        f"headroom_{unit}",
        "over_allocation",
        "report_diffs",
        "known_difference",
        "basis",
    ]
    rows = [
        [
            n.id,
            n.parent or "",
            n.depth,
            n.name,
            g(n.allocation_rad),
            g(n.sigma_rad),
            f"{(n.sigma_rad / u) ** 2:.6g}",
            f"{100 * n.var_share:.4g}",
            g(n.margin_rad),
            g(n.headroom_rad),
            n.over_allocation,
            "; ".join(n.report_diffs),
            n.known_difference or "",
            n.basis,
        ]
        for n in (r.total, *r.nodes)
    ]
    return csv_text(headers, rows)


# --------------------------------------------------------------------------- figures

STYLES = ["-", "--", "-.", ":"]
MARKERS = ["o", "s", "^", "v", "D", "x", "+"]


def sweep_figure(s):
    """Total and element sigmas against the swept parameter, allocations dashed; every line
    has its own marker and style, so equal curves stay visible."""
    plt = pyplot()
    u = s.rollups[0].budget.unit_rad
    unit = s.rollups[0].budget.unit
    fig, ax = plt.subplots(figsize=(8, 5), dpi=110)
    ids = ["total"] + [e.id for e in s.rollups[0].budget.elements]
    every = max(1, len(s.values) // 12)
    for i, node_id in enumerate(ids):
        (line,) = ax.plot(
            s.values,
            [ro.node(node_id).sigma_rad / u for ro in s.rollups],
            lw=2.5 if node_id == "total" else 1.5,
            ls=STYLES[i % len(STYLES)],
            marker=MARKERS[i % len(MARKERS)],
            markevery=(i % every, every),
            ms=5,
            label=s.rollups[0].node(node_id).name,
        )
        limit = s.rollups[0].node(node_id).allocation_rad
        if limit is not None:
            ax.axhline(limit / u, ls="--", lw=0.8, color=line.get_color())
    # where a line meets its allocation, labelled; labels of crossings closer than a sixth of
    # the range step down so they do not overlap
    span = (max(s.values) - min(s.values)) or 1.0
    shown: list[float] = []
    for c in sorted(s.crossings, key=lambda c: c.at):
        ax.axvline(c.at, ls=":", color="grey", lw=0.8)
        row = sum(1 for x in shown if abs(c.at - x) < span / 6)
        shown.append(c.at)
        ax.annotate(
            f"{s.rollups[0].node(c.node_id).name} {c.limit}\nat {c.at:.3g} {s.unit}",
            (c.at, 1.0),
            xycoords=("data", "axes fraction"),
            xytext=(3, -3 - 20 * row),
            textcoords="offset points",
            va="top",
            fontsize=7,
            color="dimgrey",
        )
    ax.set_xlabel(f"{s.parameter} ({s.unit})")
    ax.set_ylabel(f"1-sigma per axis ({unit})")
    ax.set_title(f"{s.rollups[0].budget.title}\nsweep of {s.parameter} (dashed: allocations)")
    ax.grid(alpha=0.3)
    ax.legend(fontsize=8)
    literal_texts(fig)
    fig.tight_layout()
    return fig


TREE_COLOURS = {
    "group": ("tab:blue", "group (its children combined)"),
    "source": ("tab:cyan", "source (a leaf)"),
    "over": ("tab:red", "over its allocation"),
}


def tree_figure(result):
    """The budget tree as horizontal bars: each node's sigma (groups darker than sources,
    labels indented by depth, red over its allocation) against its allocation (a tick), the
    total against the requirement; a legend says which is which."""
    from matplotlib.lines import Line2D
    from matplotlib.patches import Patch

    plt = pyplot()
    r = result.rollup
    u = r.budget.unit_rad
    nodes = [*r.nodes, r.total]
    fig, ax = plt.subplots(figsize=(9, 0.28 * len(nodes) + 1.6), dpi=110)
    y = list(range(len(nodes)))[::-1]
    shown = ["over" if n.over_allocation else "source" if n.is_leaf else "group" for n in nodes]
    ax.barh(
        y, [n.sigma_rad / u for n in nodes], color=[TREE_COLOURS[s][0] for s in shown], height=0.7
    )
    for yi, n in zip(y, nodes, strict=True):
        if n.allocation_rad is not None:
            ax.plot([n.allocation_rad / u] * 2, [yi - 0.4, yi + 0.4], color="black", lw=2)
    handles = [
        Patch(color=colour, label=label)
        for key, (colour, label) in TREE_COLOURS.items()
        if key in shown
    ]
    handles.append(
        Line2D(
            [],
            [],
            color="black",
            lw=2,
            marker="|",
            ls="none",
            ms=12,
            label="allocation (the requirement for the total)",
        )
    )
    ax.legend(handles=handles, loc="best", fontsize=8, framealpha=0.9)
    deepest = max(n.depth for n in nodes)  # labels are right-aligned: indent by
    labels = [
        "Total" if n.id == "total" else n.name + "      " * (deepest - n.depth) for n in nodes
    ]  # trailing space, top level in bold
    ax.set_yticks(y, labels, fontsize=7)
    for label, n in zip(ax.get_yticklabels(), nodes, strict=True):
        label.set_fontweight("bold" if n.depth == 0 or n.id == "total" else "normal")
    ax.set_xlabel(f"1-sigma per axis ({r.budget.unit})")
    ax.set_title(f"{result.title or result.study}: {result.mode}", fontsize=10)
    ax.grid(axis="x", alpha=0.3)
    literal_texts(fig)
    fig.tight_layout()
    return fig


def against_covariance_text(doc: dict) -> str:
    """A budget beside a covariance run (``kinds.budget.against``): per element its
    allocation, its sigma and what its sources do through the filter."""

    def cell(v):
        return "" if v is None else f"{v:.2f}"

    rows = [
        [
            "  " * r["depth"] + r["name"],
            cell(r["allocation_arcsec"]),
            cell(r["budget_sigma_arcsec"]),
            "not modelled"
            if r["through_filter_arcsec"] is None
            else cell(r["through_filter_arcsec"]),
        ]
        for r in doc["rows"]
    ]
    t = doc["total"]
    rows.append(
        [
            "not in the budget: " + ", ".join(doc["unmatched_sources"]),
            "",
            "",
            cell(doc["unmatched_arcsec"]),
        ]
    )
    rows.append(
        [
            "Total",
            cell(t["allocation_arcsec"]),
            cell(t["budget_sigma_arcsec"]),
            cell(t["through_filter_arcsec"]),
        ]
    )
    return (
        "Each budget element beside what its sources do through the filter (steady state, "
        "1 sigma per axis = RSS of 3 axes / sqrt 3; arcsec):\n"
        + text_table(["element", "alloc", "budget sigma", "through the filter"], rows, "lrrr")
    )
