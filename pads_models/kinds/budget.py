"""The budget kind (Sec. 3.1, Tables 3-1 to 3-4): a ``pads-budget/1`` study rolled up, with
its report check, what-ifs (a parameter swept, elasticities of the total) and the typed
result.  Angles in arcsec, 1 sigma per axis, whatever the study's display unit."""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import TYPE_CHECKING

from pads_models.errors import PadsError, StudyError
from pads_models.results import Result, internal, optional
from pads_models.units import (
    ARCSEC_PER_RAD,
    UNITS,
    UnitError,
    kind_description,
    split_quantity,
    unit_kind,
)

if TYPE_CHECKING:
    from pads_models.analyses.budget import Budget, NodeResult, Rollup, Sweep
    from pads_models.study.loader import Study

MAX_SWEEP_POINTS = 10000
FORMAT = "pads-budget-result/1"


def _arcsec(rad: float | None) -> float | None:
    return None if rad is None else rad * ARCSEC_PER_RAD


@dataclass(frozen=True)
class BudgetNodeResult:
    """One node of the rolled-up tree (arcsec; ``var_share_percent`` of the total)."""

    id: str
    name: str
    sigma_arcsec: float
    computed_sigma_arcsec: float
    variance_arcsec2: float
    allocation_arcsec: float | None
    margin_arcsec: float | None
    headroom_arcsec: float | None
    var_share_percent: float
    over_allocation: bool
    suballocation_exceeded: bool
    report_diffs: list[str]
    known_difference: str | None  # the study's reason (known_differences), or None
    basis: str
    source: str
    note: str
    error_type: str | None
    children: list[BudgetNodeResult]
    provenance: str  # derived, model, given or group
    derivation: Derivation | None  # a hardware leaf's


@dataclass(frozen=True)
class Derivation:
    """How a hardware model derives a leaf: the model, the report section of its physics,
    its equation and its physical inputs as the system writes them (its numbers: the
    node's ``basis``)."""

    model: str
    section: str
    equation: str
    inputs: dict[str, str]


@dataclass(frozen=True)
class BudgetTotal:
    sigma_arcsec: float
    computed_sigma_arcsec: float
    allocation_arcsec: float | None  # the requirement, which the margins use
    allocations_rss_arcsec: float | None  # RSS of the element allocations
    requirement_met: bool | None
    margin_arcsec: float | None
    headroom_arcsec: float | None
    fraction_of_requirement: float | None


@dataclass(frozen=True)
class ErrorTypeShare:
    type: str
    sigma_arcsec: float
    var_share_percent: float


@dataclass(frozen=True)
class ReportDiff:
    id: str
    diffs: list[str]
    known: str | None  # its reason in known_differences: shown, not a failure


@dataclass(frozen=True)
class ReportCheck:
    """Computed values against the report's printed ones (off while overrides apply).
    ``unknown`` counts the differences the study's ``known_differences`` do not explain
    (what ``--check`` fails on); ``stale_known`` lists the nodes listed there that do not
    differ."""

    enabled: bool
    diffs: list[ReportDiff]
    unknown: int
    stale_known: list[str]


@dataclass(frozen=True)
class Contributor:
    id: str
    name: str
    sigma_arcsec: float
    var_share_percent: float
    total_without_arcsec: float


@dataclass(frozen=True)
class Elasticity:
    value: str  # the parameter as the study writes it ("5 min")
    elasticity: float  # d ln(total sigma) / d ln(parameter)


@dataclass(frozen=True)
class PhysicalElasticity:
    input: str  # system.PATH.KEY
    value: str  # as a system file writes it
    elasticity: float  # d ln(total sigma) / d ln(input)


@dataclass(frozen=True)
class Crossing:
    id: str
    limit: str  # "allocation" or "requirement"
    at: float  # in the sweep's unit
    direction: str


@dataclass(frozen=True)
class BudgetSweep:
    """The total and each element over a swept parameter, and where limits are crossed."""

    parameter: str
    unit: str
    values: list[float]
    sigma_arcsec: dict[str, list[float]]
    crossings: list[Crossing]


@dataclass
class BudgetResult(Result):
    """A rolled-up budget.  ``rollup`` (radians) and ``swept`` are the library's objects,
    from which the text, tables and figures are drawn."""

    kind = "budget"

    format: str
    title: str
    study: str
    unit: str
    sigma_level: int
    mode: str  # "computed" or "as-reported"
    combine: str
    requirement_arcsec: float | None
    total: BudgetTotal
    unallocated_reserve_arcsec: float | None
    by_error_type: list[ErrorTypeShare]
    bias_linear_total_arcsec: float | None
    elements: list[BudgetNodeResult]
    report_check: ReportCheck
    top_contributors: list[Contributor]
    elasticities: dict[str, Elasticity]
    physical_elasticities: list[PhysicalElasticity]  # largest first
    overrides: list[str]
    sweep: BudgetSweep | None = optional()
    reported: bool = internal(True)  # whether the study carries printed values
    rollup: Rollup = internal()
    swept: Sweep | None = internal()

    def summary(self) -> dict:
        check = self.report_check
        return {
            "total_sigma_arcsec": self.total.sigma_arcsec,
            "requirement_arcsec": self.requirement_arcsec,
            "requirement_met": self.total.requirement_met,
            "report_diffs": check.unknown,
            "known_report_diffs": len(check.diffs) - check.unknown,
            "mode": self.mode,
            "over_allocation": self.over_allocation,
            "read_from_cache": self.read_from_cache,
        }

    @property
    def read_from_cache(self) -> list[str]:
        """The nodes whose values were read from the user's cache, not computed: recorded in
        the manifest's summary and said in the text, not in the JSON, which is the same bit
        for bit either way (``pads plot`` compares it with the stored one)."""
        return [n.id for n in self.rollup.nodes if n.from_cache]

    @property
    def over_allocation(self) -> bool:
        return any(n.over_allocation for n in self.rollup.nodes)

    def table_columns(self) -> dict:
        from pads_models.render import budget as render

        tables = {"tree": (render.tree_columns(self.rollup), {"mode": self.mode})}
        if self.swept:
            tables["sweep"] = (
                render.sweep_columns(self.swept),
                {"parameter": self.swept.parameter, "unit": self.swept.unit},
            )
        return tables

    def figures(self) -> dict:
        from pads_models.render import budget as render

        figures = {"budget_tree.png": render.tree_figure(self)}
        if self.swept:
            figures["sweep.png"] = render.sweep_figure(self.swept)
        return figures

    def saved_figures(self) -> dict:
        """A saved run keeps the sweep plot (the tree is drawn on demand: `pads plot`)."""
        from pads_models.render import budget as render

        return {"sweep.png": render.sweep_figure(self.swept)} if self.swept else {}

    def text(self, fmt: str = "table") -> str:
        from pads_models.render import budget as render

        if fmt == "csv":
            return render.csv_text_of(self.rollup)
        return render.text(self, markdown=fmt == "markdown")


# --------------------------------------------------------------------------- running


def library_budget(study: Study) -> Budget:
    """The library budget of a validated study; a leaf whose model fails is a one-line
    error naming the study."""
    try:
        return study.model.to_budget(study.references)
    except ValueError as exc:
        sets = (
            f" (with {', '.join(o.origin for o in study.typed_overrides)})"
            if study.typed_overrides
            else ""
        )
        raise StudyError(study.file, f"{exc}{sets}") from None


def run(
    study: Study,
    sink=None,
    *,
    execution=None,
    progress=None,
    as_reported: bool = False,
    sweep_spec: str | None = None,
    top: int = 6,
) -> BudgetResult:
    """Roll up a budget study (and sweep a parameter: ``sweep_spec`` is
    ``NAME=START:STOP:N`` such as ``update_interval=1 min:20 min:20``).  ``as_reported``
    reproduces the printed numbers, so it takes no what-if (overrides or a sweep)."""
    from pads_models.analyses.budget import rollup

    if as_reported and (study.what_if or sweep_spec):
        raise PadsError(
            "--as-reported reproduces the report's printed numbers, which no "
            "--set, --system or --sweep can move: run the what-if without it"
        )
    if isinstance(top, bool) or not isinstance(top, int) or top < 0:
        raise PadsError(f"top: expected a whole number of at least 0, got {top!r}")
    budget = library_budget(study)
    result = rollup(budget, as_reported, check_report=not study.what_if)
    swept = run_sweep(budget, sweep_spec, as_reported) if sweep_spec else None
    out = build_result(study, result, top, parameter_elasticities(study, budget), swept)
    if sink is not None:
        out.write(sink)
    return out


def numeric_parameters(study: Study, budget: Budget) -> dict[str, tuple[float, str]]:
    """{name: (SI value, text as written)} of the study's parameters that the budget uses
    as non-zero quantities."""
    out = {}
    for name, value in (study.document.get("parameters") or {}).items():
        try:
            number, unit = split_quantity(str(value))
            kind = budget.input_kind(name)
        except (UnitError, ValueError):
            continue
        if number != 0 and unit in UNITS[kind]:
            out[name] = (number * UNITS[kind][unit], f"{number:g} {unit}".rstrip())
    return out


def parameter_elasticities(study: Study, budget: Budget) -> dict[str, Elasticity]:
    """d ln(total) / d ln(p) for each numeric parameter, at its current value."""
    from pads_models.analyses.budget import elasticity

    return {
        name: Elasticity(text, elasticity(lambda v, n=name: budget.with_input(n, v), si))
        for name, (si, text) in numeric_parameters(study, budget).items()
    }


def physical_elasticities(r: Rollup) -> list[PhysicalElasticity]:
    """The elasticity of the total to each physical input of the hardware leaves, largest
    first (``analyses.budget.physical_elasticities``)."""
    from pads_models.analyses.budget import physical_elasticities as of

    values = {k: v for _, n in r.budget.walk() for k, v in n.input_values().items()}
    found = of(r.budget, r)
    return [
        PhysicalElasticity(key, values[key], e)
        for key, e in sorted(found.items(), key=lambda kv: (-abs(kv[1]), kv[0]))
    ]


def parse_sweep(spec: str) -> tuple[str, str, list[float]]:
    """'update_interval=1 min:20 min:20' -> ('update_interval', 'min', [1.0, ..., 20.0])."""
    name, sep, rng = spec.partition("=")
    parts = rng.rsplit(":", 2)
    if not sep or not name.strip() or len(parts) != 3:
        raise PadsError(f"--sweep expects NAME=START:STOP:N, got {spec!r}")
    name = name.strip()
    try:
        (start, unit), (stop, stop_unit) = split_quantity(parts[0]), split_quantity(parts[1])
        n = int(parts[2])
    except (UnitError, ValueError):
        raise PadsError(
            f"--sweep {name}: expected START:STOP:N such as '1 min:20 min:20', got {rng!r}"
        ) from None
    if stop_unit != unit:
        kind = unit_kind(unit)
        if kind is None or stop_unit not in UNITS[kind]:
            raise PadsError(
                f"--sweep {name}: START and STOP need units of one kind, got "
                f"'{unit}' and '{stop_unit}'"
            )
        stop = stop * UNITS[kind][stop_unit] / UNITS[kind][unit]
    if n < 2 or n > MAX_SWEEP_POINTS:
        raise PadsError(f"--sweep {name}: N must be between 2 and {MAX_SWEEP_POINTS}, got {n}")
    if start == stop:
        raise PadsError(f"--sweep {name}: START and STOP are equal")
    return name, unit, [start + (stop - start) * i / (n - 1) for i in range(n)]


def run_sweep(budget: Budget, spec: str, as_reported: bool) -> Sweep:
    """The budget over a swept parameter; the points are typed values set on the library
    budget (``Budget.with_input``), each checked by the model it feeds."""
    from pads_models.analyses.budget import sweep

    name, unit, values = parse_sweep(spec)
    try:
        kind = budget.input_kind(name)
    except ValueError as exc:
        raise PadsError(f"--sweep {name}: {exc}") from None
    table = UNITS.get(kind, {"": 1.0})  # a count: a bare number
    if unit not in table:
        other = unit_kind(unit)
        what = f" ('{unit}' is {kind_description(other).split(' (')[0]} unit)" if other else ""
        expected = kind_description(kind) if kind in UNITS else "a bare whole number"
        raise PadsError(f"--sweep {name}: expected {expected}, got '{values[0]:g} {unit}'{what}")
    factor = table[unit]

    def make(value: float):
        return budget.with_input(name, value * factor)

    for value in (values[0], values[-1]):  # the ends, before sweeping
        try:
            make(value)
        except ValueError as exc:
            raise PadsError(f"--sweep {name} = {value:g} {unit}: {exc}") from None
    try:
        return sweep(make, name, unit, values, as_reported=as_reported)
    except ValueError as exc:
        raise PadsError(f"--sweep {name}: {exc}") from None


# --------------------------------------------------------------------------- the result


def _derivation(node) -> Derivation | None:
    from pads_models.hardware import leaves

    if node.leaf is None:
        return None
    leaf = leaves.LEAVES[node.leaf]
    return Derivation(leaf.model, leaf.section, node.equation, node.input_values())


def _node(n: NodeResult, by_id: dict, budget: Budget) -> BudgetNodeResult:
    a = _arcsec
    return BudgetNodeResult(
        id=n.id,
        name=n.name,
        sigma_arcsec=a(n.sigma_rad),
        computed_sigma_arcsec=a(n.computed_sigma_rad),
        variance_arcsec2=a(n.sigma_rad) ** 2,
        allocation_arcsec=a(n.allocation_rad),
        margin_arcsec=a(n.margin_rad),
        headroom_arcsec=a(n.headroom_rad),
        var_share_percent=100 * n.var_share,
        over_allocation=n.over_allocation,
        suballocation_exceeded=n.suballocation_exceeded,
        report_diffs=list(n.report_diffs),
        known_difference=n.known_difference,
        basis=n.basis,
        source=n.source,
        note=n.note,
        error_type=n.error_type,
        children=[_node(by_id[c], by_id, budget) for c in n.children],
        provenance=n.provenance,
        derivation=_derivation(budget.node(n.id)),
    )


def has_printed_values(budget: Budget) -> bool:
    """Whether the study carries any value printed in a source document."""
    return budget.reported_total_sigma is not None or any(
        n.reported_sigma is not None or n.reported_var is not None for _, n in budget.walk()
    )


def build_result(
    study: Study, r: Rollup, top: int, elasticities: dict, swept: Sweep | None
) -> BudgetResult:
    a = _arcsec
    by_id = {n.id: n for n in r.nodes}
    t = r.total
    check_on = not study.what_if
    checked = (t, *r.nodes) if check_on else ()
    diffs = [
        ReportDiff(n.id, list(n.report_diffs), n.known_difference)
        for n in checked
        if n.report_diffs
    ]
    stale = [n.id for n in checked if n.known_difference and not n.report_diffs]
    req = r.budget.requirement_rad
    sweep_doc = None
    if swept:
        sweep_doc = BudgetSweep(
            parameter=swept.parameter,
            unit=swept.unit,
            values=list(swept.values),
            sigma_arcsec={
                node_id: [a(ro.node(node_id).sigma_rad) for ro in swept.rollups]
                for node_id in ["total"] + [e.id for e in r.budget.elements]
            },
            crossings=[Crossing(c.node_id, c.limit, c.at, c.direction) for c in swept.crossings],
        )
    return BudgetResult(
        format=FORMAT,
        title=study.model.title,
        study=study.name,
        unit="arcsec",
        sigma_level=1,
        mode="as-reported" if r.as_reported else "computed",
        combine=r.budget.combine,
        requirement_arcsec=a(req),
        total=BudgetTotal(
            sigma_arcsec=a(t.sigma_rad),
            computed_sigma_arcsec=a(t.computed_sigma_rad),
            allocation_arcsec=a(t.allocation_rad),
            allocations_rss_arcsec=a(t.children_allocation_rad),
            requirement_met=r.requirement_met,
            margin_arcsec=a(t.margin_rad),
            headroom_arcsec=a(t.headroom_rad),
            fraction_of_requirement=t.sigma_rad / req if req else None,
        ),
        unallocated_reserve_arcsec=a(r.unallocated_reserve_rad),
        by_error_type=[
            ErrorTypeShare(k, a(s), 100 * s**2 / t.sigma_rad**2 if t.sigma_rad else 0.0)
            for k, s in r.by_error_type().items()
        ],
        bias_linear_total_arcsec=a(r.bias_linear_total_rad),
        elements=[_node(by_id[e.id], by_id, r.budget) for e in r.budget.elements],
        report_check=ReportCheck(check_on, diffs, sum(d.known is None for d in diffs), stale),
        top_contributors=[
            Contributor(n.id, n.name, a(n.sigma_rad), 100 * n.var_share, a(without))
            for n, without in r.top_contributors(top)
        ],
        elasticities=elasticities,
        physical_elasticities=physical_elasticities(r),
        overrides=list(study.overrides),
        sweep=sweep_doc,
        reported=has_printed_values(r.budget),
        rollup=r,
        swept=swept,
    )


NODE_KEYS = {"id", "name", "allocation", "type", "source", "note", "reported", "model", "divisor"}


def after_overrides(doc: dict, paths: set[tuple]) -> None:
    """A leaf whose ``model`` an override changed drops the inputs of its old model that the
    new one does not take (unless an override set them too): ``--set x.model=... --set
    x.arw=...`` then needs no ``x.rate=null``."""
    from pads_models.analyses.budget import SOURCE_MODELS

    for path in paths:
        if not path or path[-1] != "model":
            continue
        node = doc
        for key in path[:-1]:
            node = node[key]
        model = SOURCE_MODELS.get(node.get("model")) if isinstance(node, dict) else None
        if model is None:
            continue  # the schema says what is wrong
        for key in [
            k
            for k in node
            if k not in NODE_KEYS and k not in model.params and path[:-1] + (k,) not in paths
        ]:
            del node[key]


# --------------------------------------------------------------------------- stored runs


def overlay(ax, entries: list) -> str:
    """Stored runs overlaid (``Kind.overlay_figure``): the element sigmas side by side."""
    import numpy as np

    from pads_models.render.overlay import axes, label, offset, table

    for i, e in enumerate(entries):
        tree = table(e, "tree")
        top = [j for j, d in enumerate(tree["depth"]) if d == 0]
        dx, width = offset(i, len(entries))
        ax.bar(
            np.arange(len(top)) + dx,
            [tree["sigma_arcsec"][j] for j in top],
            width,
            color=f"C{i % 10}",
            label=label(e),
        )
        ax.set_xticks(np.arange(len(top)), [tree["name"][j] for j in top], rotation=15, fontsize=8)
    return axes(ax, "", "1-sigma per axis (arcsec)", "error budget elements", "linear")


def requirement_rows(result: dict) -> list[list]:
    """[requirement, value, limit, verdict] rows of a stored result (``pads report``)."""
    total = result.get("total") or {}
    return [
        [
            "total 1-sigma per axis (arcsec)",
            total.get("sigma_arcsec"),
            result.get("requirement_arcsec"),
            total.get("requirement_met"),
        ]
    ]


def against(other: str, budget: dict, covariance: dict) -> dict:
    """A stored budget result beside a stored result of ``other``, the covariance kind
    (``Kind.beside``; ``pads compare BUDGET COVARIANCE``): the budget's tree (Table 3-1:
    allocations and hand-summed sigmas) beside the covariance run's steady-state
    contributions through the filter, node by node (issue 12): each source counts at the
    budget element it maps to (``budget_id``) and in every ancestor; the covariance is an
    RSS of three axes, shown per axis as RSS / sqrt(3) to compare with the budget's 1 sigma
    per axis; None where no source of the simulation maps to the element or below it (not
    modelled).  Sources mapping to no element of the tree are listed apart."""
    by_id: dict[str, float] = {}
    for c in covariance["contributions"]:
        by_id[c["budget_id"] or ""] = (
            by_id.get(c["budget_id"] or "", 0.0) + c["steady_state_rss_arcsec"] ** 2 / 3.0
        )
    rows, matched = [], set()

    def walk(node: dict, depth: int) -> float:
        row = {
            "id": node["id"],
            "name": node["name"],
            "depth": depth,
            "allocation_arcsec": node.get("allocation_arcsec"),
            "budget_sigma_arcsec": node["sigma_arcsec"],
        }
        rows.append(row)  # in the tree's order, parents first
        first = len(matched)
        if node["id"] in by_id:
            matched.add(node["id"])
        var = by_id.get(node["id"], 0.0) + sum(
            walk(c, depth + 1) for c in node.get("children") or []
        )
        modelled = len(matched) > first  # some source maps here or below
        row["through_filter_arcsec"] = math.sqrt(var) if modelled else None
        return var

    total = sum(walk(element, 0) for element in budget["elements"])
    unmatched = sorted(
        {c["source"] for c in covariance["contributions"] if (c["budget_id"] or "") not in matched}
    )
    rest = sum(
        c["steady_state_rss_arcsec"] ** 2 / 3.0
        for c in covariance["contributions"]
        if c["source"] in unmatched
    )
    return {
        "rows": rows,
        "unmatched_sources": unmatched,
        "unmatched_arcsec": math.sqrt(rest),
        "total": {
            "allocation_arcsec": budget["total"].get("allocation_arcsec"),
            "budget_sigma_arcsec": budget["total"]["sigma_arcsec"],
            "through_filter_arcsec": math.sqrt(total + rest),
            "covariance_true_rss_arcsec": covariance["steady_state"]["true_rss_arcsec"],
        },
    }


def against_text(other: str, doc: dict) -> str:
    """``against``'s document as a table."""
    from pads_models.render.budget import against_covariance_text

    return against_covariance_text(doc)


RESULT = BudgetResult
