"""Runs side by side (``pads compare``): the results and summaries that differ, with the
differences and relative changes against the first run, and what their studies change."""

from __future__ import annotations

import math

from pads_models.results import flatten
from pads_models.units import UNITS, UnitError, split_quantity, unit_kind


def _number(v) -> bool:
    return isinstance(v, (int, float)) and not isinstance(v, bool) and math.isfinite(v)


def _numbers(v) -> bool:
    return isinstance(v, list) and bool(v) and all(_number(x) or x is None for x in v)


def compare_documents(docs: list[dict], show_all: bool = False, first: tuple = ()) -> list[dict]:
    """Rows {key, values, diff, rel} of the leaves that differ between the documents (all of
    them with ``show_all``), the ``first`` keys leading, each key once; differences are
    against the first document.  A list of numbers is one leaf; its difference is taken
    element by element when the lengths agree.  Run ids, formats, titles, overrides and what
    a run read from the cache are not results, and are left out."""
    flat = [flatten(d) for d in docs]
    keys = list(
        dict.fromkeys(
            [k for k in first if any(k in f for f in flat)] + [k for f in flat for k in f]
        )
    )
    rows, seen = [], set()
    for key in keys:
        if key in ("run_id", "format", "overrides", "read_from_cache") or key.startswith(
            ("overrides.", "title", "read_from_cache.")
        ):
            continue
        values = [f.get(key) for f in flat]
        leaf = (key.rsplit(".", 1)[-1], repr(values))
        if leaf in seen:  # the same result under a summary and a full path
            continue
        seen.add(leaf)
        same = all(v == values[0] for v in values)
        if same and not show_all:
            continue
        base = values[0]
        diff, rel = [], []
        for v in values[1:]:
            if _number(v) and _number(base):
                diff.append(v - base)
                rel.append((v - base) / abs(base) if base else None)
            elif _numbers(v) and _numbers(base) and len(v) == len(base):
                d = [
                    None if a is None or b is None else b - a for a, b in zip(base, v, strict=True)
                ]
                diff.append(d)
                rel.append(None)
            else:
                diff.append(None)
                rel.append(None)
        rows.append({"key": key, "values": values, "diff": diff, "rel": rel})
    return rows


def _as_quantity(value) -> tuple:
    """A parameter's value as something equal for equal quantities ('10 min', '600 s')."""
    if isinstance(value, str):
        try:
            number, unit = split_quantity(value)
        except UnitError:
            return ("text", value.strip())
        kind = unit_kind(unit)
        if kind is not None:
            return (kind, float(f"{number * UNITS[kind][unit]:.12g}"))
        value = number if not unit else value
    if isinstance(value, (int, float)) and not isinstance(value, bool):
        return ("number", float(f"{value:.12g}"))
    return ("text", repr(value))


def parameter_differences(studies: list[dict]) -> list[dict]:
    """The parameters (``parameters:``) every study sets, to values that differ as
    quantities ('10 min' is not '5 min', but is '600 s'): rows {name, values}, one value
    per study as written."""
    sections = [s.get("parameters") if isinstance(s, dict) else None for s in studies]
    if not sections or not all(isinstance(p, dict) for p in sections):
        return []
    return [
        {"name": name, "values": [p[name] for p in sections]}
        for name in sections[0]
        if all(name in p for p in sections) and len({_as_quantity(p[name]) for p in sections}) > 1
    ]


def brief(value) -> str:
    """A value as a person reads it in a table: numbers to 6 digits, a short list of numbers
    whole, a long one as its min / mean / max."""
    if value is None:
        return "-"
    if isinstance(value, float):
        return f"{value:.6g}"
    if _numbers(value):
        nums = [x for x in value if x is not None]
        if len(value) <= 4:
            return "[" + ", ".join("-" if x is None else f"{x:.4g}" for x in value) + "]"
        if not nums:
            return f"[{len(value)} empty values]"
        return (
            f"[{len(value)} values: min {min(nums):.4g}, mean {sum(nums) / len(nums):.4g}, "
            f"max {max(nums):.4g}]"
        )
    return str(value)
