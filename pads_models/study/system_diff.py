"""Which hardware values differ between systems: two or more ``pads-system/1`` files, or the
systems that runs recorded (``pads compare``).

Values are compared as validated (SI), so ``0.1 arcsec`` and ``0.10 arcsec`` are the same
value, and shown as the files write them (a value a file leaves at its default is shown
as the default, marked ``(default)``, in the unit another file writes it in, else in SI).
"""

from __future__ import annotations

from pads_models.errors import PadsError
from pads_models.study.loader import read_system, validated
from pads_models.study.system import SCHEMA, System, value_at


def _leaves(value, path: str = "") -> dict:
    """{dotted path: value} of every value of a nested mapping (lists are values)."""
    if isinstance(value, dict):
        out = {}
        for key, item in value.items():
            out.update(_leaves(item, f"{path}.{key}" if path else str(key)))
        return out
    return {path: value}


def differences(systems: list[System]) -> list[dict]:
    """[{"key": "gyro.scale_factor", "values": [...]}] of every value that differs, in the
    order of the schema; each value as its file writes it."""
    header = {"schema_", "title", "description", "derived"}  # a derived value: its key's row
    si = [_leaves(s.model.model_dump(by_alias=True, exclude=header)) for s in systems]
    keys = list(dict.fromkeys(k for leaves in si for k in leaves))
    rows = []
    for key in keys:
        values = [leaves.get(key) for leaves in si]
        if any(v != values[0] for v in values[1:]):
            written = [value_at(s.document, key) for s in systems]
            shown = [
                _shown(s, key, w) if w is not None else f"{_in_unit_of(v, written)} (default)"
                for s, w, v in zip(systems, written, values, strict=True)
            ]
            rows.append({"key": key, "values": shown})
    return rows


def _shown(system: System, key: str, written):
    """A value as its file writes it; one the system derived, as "derived (0.5276 arcsec)"."""
    from pads_models.units import split_quantity

    if key not in system.derived:
        return written
    number, unit = split_quantity(written)
    return f"derived ({number:.4g} {unit})"


def _in_unit_of(value, written: list):
    """A default (SI) value in the unit of the first value another file writes for the same
    key ("5.5 deg": 0.1745 -> "10 deg"; a list element by element); as it is otherwise."""
    from pads_models.units import UnitError, convert, split_quantity, unit_kind

    sample = next((w for w in written if w is not None), None)
    if isinstance(sample, list) and isinstance(value, (list, tuple)):
        sample = next((x for x in sample if isinstance(x, str)), None)
        if sample is not None:
            return [_in_unit_of(x, [sample]) for x in value]
    if not isinstance(sample, str) or not isinstance(value, (int, float)):
        return repr(value)
    try:
        unit = split_quantity(sample)[1]
    except UnitError:
        return repr(value)
    kind = unit_kind(unit)
    return f"{convert(value, kind, unit):.6g} {unit}" if kind else repr(value)


def compare_systems(names: list[str]) -> dict:
    """The systems ``names`` (files, relative to the working folder, or ``builtin:NAME``)
    and the values that differ between them."""
    if len(names) < 2:
        raise PadsError("compare needs at least two systems")
    systems = [read_system(n, "compare", None, "") for n in names]
    return {
        "systems": [s.source for s in systems],
        "titles": [s.document.get("title", "") for s in systems],
        "sha256": [s.sha256 for s in systems],
        "differences": differences(systems),
    }


def recorded_differences(manifests: list[dict]) -> list[dict] | None:
    """The hardware differences of runs by the systems their manifests record; None if
    no run recorded one; a run without a system shows its values as missing."""
    recorded = [m.get("system") for m in manifests]
    recorded = [
        r if isinstance(r, dict) and isinstance(r.get("values"), dict) else None for r in recorded
    ]
    if not any(recorded):
        return None
    systems = [
        validated({"schema": SCHEMA, **r["values"]}, str(r.get("source", "run")))
        if r
        else validated({"schema": SCHEMA}, "(none)")
        for r in recorded
    ]
    rows = differences(systems)
    for i, r in enumerate(recorded):
        if not r:
            for row in rows:
                row["values"][i] = "(no system)"
    return rows


def looks_like_systems(names) -> bool:
    """Whether ``pads compare``'s arguments name system files rather than runs."""
    return all(str(n).startswith("builtin:") or str(n).endswith((".yaml", ".yml")) for n in names)
