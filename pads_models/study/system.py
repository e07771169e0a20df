"""System files (``schema: pads-system/1``): the hardware of one design, read once and given
to a study of any kind.

A study names its system with ``system: FILE|builtin:NAME`` (``--system`` on the command
line replaces it).  The loader (``loader.read_system``) reads the system (merging its
``base:`` chain, every key of the file over its base's, mappings key by key), validates it
(``SystemSpec``) and puts the resolved system document in place of the name, so a run's
recorded study carries the values it ran on.  A study then reads the system two ways:

- *sections*: each system section whose name is a section of the study's schema (a
  simulation's ``vehicle``, ``gyro``, ``tracker`` and ``flight``; an availability study's
  ``tracker``; a flight-software study's ``processor``) supplies the keys that section's
  schema has, beneath what the study writes there (the study's own value wins; ``null``
  in the study removes a system value, so the schema's default applies);
- *references*: ``$system.SECTION.KEY`` anywhere a ``$parameter`` may stand (a parameter's
  value included) is that value of the system, as the system file writes it (its unit).
"""

from __future__ import annotations

import copy
import re
import typing
from collections.abc import Callable, Mapping
from dataclasses import dataclass, field

from pydantic import BaseModel

from pads_models.errors import StudyError

SCHEMA = "pads-system/1"
SYSTEM_REF = re.compile(r"^\$system\.([A-Za-z0-9_.]+)$")
HEADER = ("schema", "title", "description", "derived")


@dataclass(frozen=True)
class System:
    """A validated system: ``source`` as named (``builtin:NAME`` or the path given),
    ``document`` the resolved system (base merged, values as written, a ``derived`` value
    as its model derived it), ``model`` the typed ``SystemSpec`` (SI units), ``sha256`` the
    document's, ``derived`` the basis of each value the system wrote as ``derived``."""

    source: str
    document: dict
    model: BaseModel
    sha256: str
    derived: Mapping[str, str] = field(default_factory=dict)  # {path: basis} of `derived`

    def value(self, path: str):
        """The value at the dotted ``path`` (``gyro.scale_factor``) as the system file (or its
        base) writes it, with its unit; KeyError if it writes none there."""
        node = self.document
        for key in path.split("."):
            if not isinstance(node, dict) or key not in node or key in HEADER:
                raise KeyError(path)
            node = node[key]
        return copy.deepcopy(node)


def merge(base: dict, over: dict, drop_nulls: bool = True) -> dict:
    """``over`` merged into ``base``: mappings key by key, any other value replaced; a None
    (``null``) in ``over`` removes the key (with ``drop_nulls``) or replaces it."""
    out = copy.deepcopy(base)
    for key, value in over.items():
        if value is None and drop_nulls:
            out.pop(key, None)
        elif isinstance(value, dict) and isinstance(out.get(key), dict):
            out[key] = merge(out[key], value, drop_nulls)
        else:
            out[key] = copy.deepcopy(value)
    return out


DERIVED = "derived"  # a simulation parameter the hardware models derive


def derive_simulation(doc: dict, validate: Callable) -> tuple[dict, dict[str, str]]:
    """The system document with each simulation parameter it writes as ``derived``
    (``hardware.leaves.SIMULATION``) replaced by the RSS of its leaves as the hardware
    models derive them from the system's physical inputs (``validate`` checks a document),
    and {path: basis} of them.  The document records them in its ``derived`` header, each
    with the value written, so a resolved system read again derives them again from its
    inputs as they are then (a what-if on a physical input moves them), unless the value was
    changed since (an override of the parameter itself wins)."""
    from pads_models.hardware import leaves
    from pads_models.units import ARCSEC_PER_RAD

    record = doc.get(DERIVED)
    if record is not None and not (
        isinstance(record, dict)
        and set(record) <= set(leaves.SIMULATION)
        and all(isinstance(v, dict) and isinstance(v.get("value"), str) for v in record.values())
    ):
        return doc, {}  # not pads' record: the schema refuses it, naming its key
    record = record or {}
    paths = [
        p
        for p in leaves.SIMULATION
        if value_at(doc, p) == DERIVED or (p in record and value_at(doc, p) == record[p]["value"])
    ]
    out = copy.deepcopy(doc)
    out.pop(DERIVED, None)
    if not paths:
        return out, {}
    for path in paths:
        _set(out, path, None)
    model = validate(out)
    written, derived = {}, {}
    for path in paths:
        value, derived[path] = leaves.simulation_value(path, model)
        written[path] = {"value": f"{value * ARCSEC_PER_RAD!r} arcsec", "basis": derived[path]}
        _set(out, path, written[path]["value"])
    out[DERIVED] = written
    return out, derived


def value_at(doc: dict, path: str):
    """The value at the dotted ``path`` of a system document, or None where it writes none."""
    node = doc
    for key in path.split("."):
        if not isinstance(node, dict) or key not in node:
            return None
        node = node[key]
    return node


def _set(doc: dict, path: str, value) -> None:
    *parents, last = path.split(".")
    node = doc
    for key in parents:
        node = node[key]
    if value is None:
        node.pop(last, None)
    else:
        node[last] = value


# --------------------------------------------------------------------------- a study's system


def sections_for(schema_cls: type[BaseModel], system: System) -> dict:
    """{section: {key: value}} of the system that a study of ``schema_cls`` takes: each
    system section that is a section of the study, restricted to the keys it has."""
    out = {}
    for name in system.document:
        info = schema_cls.model_fields.get(name)
        section = system.document[name]
        if name in HEADER or info is None or not isinstance(section, dict):
            continue
        models = [t for t in (info.annotation, *typing.get_args(info.annotation)) if _is_model(t)]
        if not models:
            continue
        fields = models[0].model_fields
        keys = {f.alias or k for k, f in fields.items()}
        taken = {k: v for k, v in section.items() if k in keys}
        if taken:
            out[name] = copy.deepcopy(taken)
    return out


def _is_model(tp) -> bool:
    return isinstance(tp, type) and issubclass(tp, BaseModel)


def system_value(system: System | None, path: str, file: str, where: str, line=None):
    """The value of a ``$system.PATH`` reference."""
    if system is None:
        raise StudyError(
            file,
            f"'$system.{path}' needs a system (give the study system: FILE|builtin:NAME, "
            "or --system)",
            where,
            line,
        )
    try:
        return system.value(path)
    except KeyError:
        raise StudyError(
            file,
            f"its system writes no '{path}' (write it there, or base the system on "
            "builtin:systems/pads_1977, which writes every value)",
            where,
            line,
        ) from None
