"""The ``pads-budget/1`` study schema (Sec. 3.1 error budget) and its conversion to the
library's ``pads_models.analyses.budget.Budget``.

Node kinds: a group (``children``), a direct leaf (``sigma``) or a parameterised leaf
(``model`` plus that model's parameters; one class per entry of ``SOURCE_MODELS``, generated
so the library's registry is the single statement of each model's parameters) or a leaf of a
registry error source (``model: error_source``, ``error_source: NAME``: the budget formula the
source declares, of its parameters as the study's system gives them).  Bare numbers
for ``sigma`` and ``allocation`` are in the study's ``output_unit``.
"""

from __future__ import annotations

import math
import re
from functools import reduce
from typing import Annotated, Literal, Union

from pydantic import (
    BeforeValidator,
    Discriminator,
    Field,
    StringConstraints,
    Tag,
    ValidationInfo,
    create_model,
    field_validator,
    model_validator,
)
from pydantic_core import PydanticCustomError

from pads_models.analyses.budget import (
    ERROR_SOURCE,
    MAX_SIGMA_RAD,
    REQUIRED,
    SOURCE_MODELS,
    Budget,
    BudgetNode,
    Printed,
    budget_source,
    error_source_sigma,
)
from pads_models.hardware import leaves
from pads_models.units import UNITS, UnitError, parse_quantity

from .common import Identifier, NonNegative, Quantity, StrictModel, StudyHeader, decimals_of

AngleUnit = Literal[tuple(u for u in UNITS["angle"])]  # type: ignore[valid-type]


def _sigma(value, info: ValidationInfo):
    """A 1-sigma angle: a bare number is in the study's output unit."""
    unit = (info.context or {}).get("unit", "arcsec")
    if isinstance(value, bool):
        raise ValueError(f"expected a 1-sigma angle, got {value!r}")
    try:
        value = float(value)  # a bare number YAML 1.1 left as text ('1e-1')
    except (TypeError, ValueError):
        pass
    try:
        rad = (
            parse_quantity(value, "angle")
            if isinstance(value, str)
            else float(value) * UNITS["angle"][unit]
        )
    except (UnitError, TypeError, ValueError):
        raise ValueError(
            f"expected a 1-sigma angle (a number in {unit}, or e.g. '0.5 arcsec'), got {value!r}"
        ) from None
    if not math.isfinite(rad) or rad < 0:
        raise ValueError(f"expected a finite, non-negative sigma, got {value!r}")
    if rad > MAX_SIGMA_RAD:
        raise ValueError(f"expected a sigma of at most 180 deg, got {value!r}")
    return rad


Sigma = Annotated[float, BeforeValidator(_sigma)]


def _printed(value, info: ValidationInfo):
    """A number as printed in the source document, with the tolerance of its digits."""
    if isinstance(value, bool) or not isinstance(value, (int, float)):
        raise ValueError(f"expected a number as printed in the source, got {value!r}")
    if not math.isfinite(value) or value < 0:
        raise ValueError(f"expected a finite, non-negative printed value, got {value!r}")
    return Printed(float(value), 0.5 * 10.0 ** -decimals_of(value))


PrintedValue = Annotated[Printed, BeforeValidator(_printed)]


def _divisor(value):
    if isinstance(value, str):
        m = re.fullmatch(r"\s*sqrt\(\s*([0-9.]+)\s*\)\s*", value)
        if not m:
            raise ValueError(f"expected a number or 'sqrt(N)', got {value!r}")
        value = math.sqrt(float(m.group(1)))
    if isinstance(value, bool) or not isinstance(value, (int, float)) or not value > 0:
        raise ValueError(f"expected a positive number or 'sqrt(N)', got {value!r}")
    return float(value)


Divisor = Annotated[float, BeforeValidator(_divisor)]


KnownDifference = Annotated[
    str, StringConstraints(strip_whitespace=True, min_length=1, max_length=1000)
]


class Reported(StrictModel):
    """Values printed in the source document (output unit; var in unit^2)."""

    sigma: PrintedValue | None = None
    var: PrintedValue | None = None


class ReportedTotal(StrictModel):
    sigma: PrintedValue | None = None
    allocation: PrintedValue | None = None


class NodeBase(StrictModel):
    id: Identifier
    name: str
    allocation: Sigma | None = None
    type: Literal["bias", "random", "periodic", "drift"] | None = None
    source: str = ""
    note: str = ""
    reported: Reported | None = None


class Group(NodeBase):
    children: list[Node] = Field(min_length=1)
    combine: Literal["rss", "linear"] | None = None


class DirectLeaf(NodeBase):
    sigma: Sigma


class OffsetTerm(StrictModel):
    gain: float
    offset: Quantity("voltage", minimum=0)


_PARAM_TYPES = {
    "number": NonNegative,
    "count": Annotated[int, Field(ge=1)],
    "flag": bool,
    "word_bits": Annotated[int, Field(ge=8, le=64)],
    "cycles": Annotated[int, Field(ge=0)],
    "offset_terms": Annotated[list[OffsetTerm], Field(min_length=1)],
}


def _param_type(param):
    if param.kind == "choice":
        return Literal[param.choices]
    if param.kind in _PARAM_TYPES:
        return _PARAM_TYPES[param.kind]
    if param.positive:
        return Quantity(param.kind, positive=True)
    return Quantity(param.kind, minimum=None if param.kind == "magnitude" else 0)


def _leaf_class(spec):
    fields = {"model": (Literal[spec.name], ...), "divisor": (Divisor, 1.0)}
    for name, param in spec.params.items():
        typ = _param_type(param)
        fields[name] = (typ, ...) if param.default is REQUIRED else (typ | None, None)

    def check_alternatives(self):
        if spec.alternatives:
            given = [g for g in spec.alternatives if all(getattr(self, k) is not None for k in g)]
            partial = [k for g in spec.alternatives for k in g if getattr(self, k) is not None]
            if len(given) != 1 or sum(map(len, given)) != len(partial):
                options = " or ".join("+".join(f"'{k}'" for k in g) for g in spec.alternatives)
                raise ValueError(f"model '{spec.name}' needs exactly one of {options}")
        return self

    return create_model(
        f"Leaf_{spec.name}",
        __base__=NodeBase,
        __doc__=spec.doc,
        __validators__={"alternatives": model_validator(mode="after")(check_alternatives)},
        **fields,
    )


LEAF_CLASSES = {name: _leaf_class(spec) for name, spec in SOURCE_MODELS.items()}


class ErrorSourceLeaf(NodeBase):
    """A leaf of a registry error source: the budget formula it declares, of its parameters
    as the study's system gives them (``ssu_adc_quantization``: ``tracker.adc_bits``,
    ``tracker.linear_range``)."""

    model: Literal[ERROR_SOURCE]
    error_source: str

    @field_validator("error_source")
    @classmethod
    def _declared(cls, name):
        budget_source(name)
        return name


HARDWARE = "hardware"  # a leaf a hardware model derives (pads_models.hardware.leaves)


class HardwareLeaf(NodeBase):
    """A leaf of Table 3-1 as the hardware model ``leaf`` derives it from the physical
    inputs of the study's system (``pads_models.hardware.leaves``)."""

    model: Literal[HARDWARE]
    leaf: str

    @field_validator("leaf")
    @classmethod
    def _known(cls, name):
        if name not in leaves.LEAVES:
            raise ValueError(
                f"unknown hardware leaf {name!r} (hardware leaves: {', '.join(leaves.LEAVES)})"
            )
        return name


MODELS = (*SOURCE_MODELS, ERROR_SOURCE, HARDWARE)
REGISTRY_TAG = "registry source"  # its union tag: not a key of the node (errors drop tags)
HARDWARE_TAG = "hardware leaf"


def _node_tag(value):
    if not isinstance(value, dict):
        return "direct"
    present = [k for k in ("children", "sigma", "model") if k in value]
    return (
        "group"
        if present == ["children"]
        else "direct"
        if present == ["sigma"]
        else REGISTRY_TAG
        if present == ["model"] and value["model"] == ERROR_SOURCE
        else HARDWARE_TAG
        if present == ["model"] and value["model"] == HARDWARE
        else value["model"]
        if present == ["model"]
        else None
    )


def _check_node_form(value):
    if not isinstance(value, dict):
        raise PydanticCustomError(
            "node", "expected a mapping with id, name and one of 'children', 'sigma' or 'model'"
        )
    present = [k for k in ("children", "sigma", "model") if k in value]
    if len(present) != 1:
        raise PydanticCustomError(
            "node",
            "a node needs exactly one of 'children', 'sigma' or 'model' (found "
            + (", ".join(f"'{k}'" for k in present) or "none")
            + ")",
        )
    if present == ["model"] and value["model"] not in MODELS:
        raise PydanticCustomError(
            "node", f"unknown model {value['model']!r} (models: {', '.join(MODELS)})"
        )
    return value


Node = Annotated[
    Union[
        tuple(
            Annotated[cls, Tag(tag)]
            for tag, cls in [
                ("group", Group),
                ("direct", DirectLeaf),
                (REGISTRY_TAG, ErrorSourceLeaf),
                (HARDWARE_TAG, HardwareLeaf),
                *LEAF_CLASSES.items(),
            ]
        )
    ],
    Discriminator(_node_tag),
    BeforeValidator(_check_node_form),
]
Group.model_rebuild()


# a budget of each tracker type's tree (a ``model: error_source`` leaf of the type's source)
TRACKER_BUDGETS = {
    "gimballed": "builtin:budget/pads_baseline",
    "strapdown": "builtin:budget/modern_smallsat",
}
STRAPDOWN_KEYS = ("tracker.type", "tracker.strapdown", "tracker.boresight", "tracker.outer_axis")
GIMBALLED_SECTIONS = ("tracker.", "sensor_electronics.", "reference_block.")


def _tree_tracker(path: tuple, value: str) -> str | None:
    """The tracker type a node's value is of: a registry source's (an ``error_source`` leaf),
    or a ``$system`` key's (the gimballed tracker's sections, ``tracker.strapdown``)."""
    from pads_models import sources

    from ..system import SYSTEM_REF

    if path[-1] == "error_source" and value in sources.BY_NAME:
        return sources.BY_NAME[value].tracker_type
    if path[-1] == "leaf" and value in leaves.LEAVES:
        return leaves.LEAVES[value].tracker_type
    key = (m := SYSTEM_REF.match(value)) and m.group(1) + "."
    if not key:
        return None
    if key.startswith("tracker.strapdown."):
        return "strapdown"
    if key.startswith(GIMBALLED_SECTIONS) and not key.startswith(
        tuple(k + "." for k in STRAPDOWN_KEYS)
    ):
        return "gimballed"
    return None


def _strings(obj, path: tuple):
    if isinstance(obj, dict):
        for k, v in obj.items():
            yield from _strings(v, path + (k,))
    elif isinstance(obj, list):
        for i, v in enumerate(obj):
            yield from _strings(v, path + (i,))
    elif isinstance(obj, str):
        yield path, obj


def tracker_mismatch(doc: dict, system) -> tuple[tuple, str] | None:
    """(key path, message) where a budget document's tree is the other tracker type's than
    its ``system``'s: an ``error_source`` leaf of the other tracker's registry source, or a
    ``$system`` reference to its values (a strapdown system has no SSU or Inductosyn, a
    gimballed one no frame); None if it is not."""
    tracker = system.model.tracker.type
    for key in ("parameters", "elements"):
        for path, value in _strings(doc.get(key), (key,)):
            other = _tree_tracker(path, value)
            if other in (None, tracker):
                continue
            what = {"error_source": "error source", "leaf": "hardware leaf"}.get(path[-1], "value")
            return path, (
                f"{value} is a {other} tracker's {what} and the study's system has a "
                f"{tracker} tracker: this budget is a {other} tracker's tree (use a {tracker} "
                f"tracker's budget, e.g. {TRACKER_BUDGETS[tracker]})"
            )
    return None


class BudgetStudy(StudyHeader):
    """A ``pads-budget/1`` study file."""

    output_unit: AngleUnit = "arcsec"
    sigma_level: Literal[1] = 1
    combine: Literal["rss", "linear"] = "rss"
    requirement: Quantity("angle", positive=True) | None = None
    elements: list[Node] = Field(min_length=1)
    reported_total: ReportedTotal | None = None
    known_differences: dict[str, KnownDifference | None] = Field(default_factory=dict)

    @staticmethod
    def system_mismatch(doc: dict, system) -> tuple[tuple, str] | None:
        """Where the document, before its references are resolved, does not fit its system
        (``tracker_mismatch``): (key path, message), or None."""
        return tracker_mismatch(doc, system)

    @model_validator(mode="before")
    @classmethod
    def _unit_context(cls, data, info: ValidationInfo):
        if isinstance(data, dict) and info.context is not None:
            unit = data.get("output_unit", "arcsec")
            info.context["unit"] = unit if unit in UNITS["angle"] else "arcsec"
        return data

    @field_validator("elements")
    @classmethod
    def _unique_ids(cls, elements):
        seen = set()

        def visit(node):
            if node.id in seen or node.id == "total":
                raise ValueError(
                    f"duplicate node id '{node.id}'"
                    if node.id in seen
                    else "'total' is reserved for the budget total"
                )
            seen.add(node.id)
            for child in getattr(node, "children", ()):
                visit(child)

        for node in elements:
            visit(node)
        return elements

    @field_validator("known_differences")
    @classmethod
    def _known_nodes(cls, known, info: ValidationInfo):
        """Each key names a node of the budget (or ``total``); null unmarks a node that a
        ``base:`` marked."""
        ids = {"total"}

        def visit(node):
            ids.add(node.id)
            for child in getattr(node, "children", ()):
                visit(child)

        for node in info.data.get("elements") or ():
            visit(node)
        unknown = sorted({k for k, v in known.items() if v is not None} - ids)  # null unmarks
        if unknown:
            raise ValueError(f"'{unknown[0]}' is not a node of the budget (its ids, or 'total')")
        return {k: v for k, v in known.items() if v is not None}

    def to_budget(self, references: dict | None = None) -> Budget:
        """The library object of a validated study; ``references`` ({key path: parameter name},
        ``Study.references``) records which inputs a study parameter sets, for what-ifs; the
        study's system gives the parameters of its ``error_source`` leaves.  A leaf whose model
        fails raises ValueError naming the node."""
        from .system import SystemSpec

        references = references or {}
        system = None if self.system is None else SystemSpec.model_validate(self.system)

        def refs_at(path: tuple) -> dict[str, str]:
            return {
                p[-1]: name
                for p, name in references.items()
                if len(p) == len(path) + 1 and p[:-1] == path
            }

        def convert_node(node, inherited: str, path: tuple) -> BudgetNode:
            rep = node.reported or Reported()
            common = dict(
                id=node.id,
                name=node.name,
                allocation_rad=node.allocation,
                reported_sigma=rep.sigma,
                reported_var=rep.var,
                known_difference=self.known_differences.get(node.id),
                source=node.source,
                note=node.note,
                error_type=node.type,
                references=refs_at(path),
            )
            if isinstance(node, Group):
                rule = node.combine or inherited
                return BudgetNode(
                    children=tuple(
                        convert_node(c, rule, path + ("children", i))
                        for i, c in enumerate(node.children)
                    ),
                    combine=rule,
                    basis=rule.upper(),
                    **common,
                )
            if isinstance(node, DirectLeaf):
                return BudgetNode(sigma_rad=node.sigma, basis="given", **common)
            if isinstance(node, ErrorSourceLeaf):
                if system is None:
                    raise ValueError(
                        f"node '{node.id}' ({ERROR_SOURCE}): {node.error_source} reads its "
                        "parameters from the study's system (give the study system: "
                        "FILE|builtin:NAME, or --system)"
                    )
                values = tuple(
                    reduce(getattr, key.split("."), system)
                    for key in budget_source(node.error_source).budget_study_keys
                )
                sigma, basis = error_source_sigma(node.error_source, values)
                return BudgetNode(sigma_rad=sigma, basis=basis, **common)
            if isinstance(node, HardwareLeaf):
                if system is None:
                    raise ValueError(
                        f"node '{node.id}' ({HARDWARE}): {node.leaf} is derived from the "
                        "physical inputs of the study's system (give the study system: "
                        "FILE|builtin:NAME, or --system)"
                    )
                designs = leaves.designs_of(system, leaves.LEAVES[node.leaf])
                return BudgetNode(leaf=node.leaf, designs=designs, **common)
            spec = SOURCE_MODELS[node.model]
            params = {k: getattr(node, k) for k in spec.params if getattr(node, k) is not None}
            if "terms" in params:
                params["terms"] = [{"gain": t.gain, "offset": t.offset} for t in params["terms"]]
            return BudgetNode(model=node.model, params=params, divisor=node.divisor, **common)

        total = self.reported_total or ReportedTotal()
        return Budget(
            title=self.title,
            elements=tuple(
                convert_node(e, self.combine, ("elements", i)) for i, e in enumerate(self.elements)
            ),
            requirement_rad=self.requirement,
            combine=self.combine,
            unit=self.output_unit,
            reported_total_sigma=total.sigma,
            reported_total_allocation=total.allocation,
            reported_total_known=self.known_differences.get("total"),
        )
