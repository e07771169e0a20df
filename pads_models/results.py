"""Typed results: dataclasses whose field names carry their units (``sigma_arcsec``,
``steady_state_rss_arcsec``).  Every kind's result derives its JSON (``to_dict``), its tables
(``tables``: the Parquet tables a saved run holds, as pandas DataFrames) and its figures from
these objects; the regression paths of ``expectations:`` are paths into ``to_dict()``.

A field marked ``internal()`` holds what rendering needs (arrays, the library's own objects
in SI units) and is left out of the JSON; ``optional()`` fields are left out while None.
"""

from __future__ import annotations

import dataclasses
import math
from typing import Any, ClassVar

INTERNAL = {"internal": True}
OPTIONAL = {"optional": True}


def internal(default: Any = None, **kwargs):
    """A field kept out of the JSON (rendering data, library objects)."""
    return dataclasses.field(
        default=default, repr=False, compare=False, metadata=INTERNAL, **kwargs
    )


def optional(default: Any = None):
    """A JSON key present only when its value is not None."""
    return dataclasses.field(default=default, metadata=OPTIONAL)


def to_jsonable(obj: Any) -> Any:
    """Plain JSON values of a result: dataclasses by field, numpy scalars and arrays as
    Python numbers and lists, non-finite floats as None."""
    if dataclasses.is_dataclass(obj) and not isinstance(obj, type):
        out = {}
        for f in dataclasses.fields(obj):
            if f.metadata.get("internal"):
                continue
            value = getattr(obj, f.name)
            if value is None and f.metadata.get("optional"):
                continue
            out[f.name] = to_jsonable(value)
        return out
    if isinstance(obj, dict):
        return {str(k): to_jsonable(v) for k, v in obj.items()}
    if isinstance(obj, (list, tuple)):
        return [to_jsonable(v) for v in obj]
    if isinstance(obj, float):
        return obj if math.isfinite(obj) else None
    if isinstance(obj, (str, int, bool)) or obj is None:
        return obj
    tolist = getattr(obj, "tolist", None)  # numpy scalars and arrays
    if tolist is not None:
        return to_jsonable(tolist())
    return str(obj)


def flatten(obj) -> dict:
    """Scalar leaves of a JSON document by dotted path: list items by index, or, in lists of
    mappings with ids (budget nodes), by the id alone (``gra.sigma_arcsec``; by the full path
    if another list already used that id).  Lists of numbers stay whole (one leaf)."""
    out: dict = {}

    def walk(node, prefix: str) -> None:
        if isinstance(node, dict):
            for key, value in node.items():
                walk(value, f"{prefix}{key}.")
        elif (
            isinstance(node, list) and node and all(isinstance(v, dict) and "id" in v for v in node)
        ):
            for v in node:
                taken = any(k.startswith(f"{v['id']}.") for k in out)
                walk(v, f"{prefix}{v['id']}." if taken else f"{v['id']}.")
        elif isinstance(node, list) and node and all(_number(v) or v is None for v in node):
            out[prefix[:-1]] = node
        elif isinstance(node, list):
            for i, v in enumerate(node):
                walk(v, f"{prefix}{i}.")
        else:
            out[prefix[:-1]] = node

    walk(obj, "")
    return out


def _number(v) -> bool:
    return isinstance(v, (int, float)) and not isinstance(v, bool)


def lookup(doc: dict, path: str):
    """A result by its dotted path: keys, list indices or ids of list items
    (``metrics.rss_after_update_arcsec.1``, ``tables.3-8.0.K_ft_lb_per_rad``), or a key of
    ``flatten`` (budget nodes by id alone: ``gra.sigma_arcsec``); None if there is none."""
    node = doc
    for seg in path.split("."):
        if isinstance(node, dict) and seg in node:
            node = node[seg]
        elif isinstance(node, list) and seg.isdigit() and int(seg) < len(node):
            node = node[int(seg)]
        elif isinstance(node, list) and any(
            isinstance(x, dict) and x.get("id") == seg for x in node
        ):
            node = next(x for x in node if isinstance(x, dict) and x.get("id") == seg)
        else:
            return flatten(doc).get(path)
    return node


class Result:
    """What every kind's result offers (the dataclass of a kind subclasses it).

    ``to_dict()`` is the object ``pads <command> --format json`` prints (less ``run_id``);
    ``tables()`` the tables a saved run stores; ``figure()`` the kind's main figure;
    ``text()`` the command's text output; ``summary()`` the headline values a run's manifest
    records (the columns of ``runs`` in ``pads query``)."""

    kind: ClassVar[str] = ""
    run_id: str | None = None  # set once the result is saved in a study database
    sink = None  # where its tables went: a MemorySink or the run's folder

    def to_dict(self) -> dict:
        return to_jsonable(self)

    def summary(self) -> dict:
        raise NotImplementedError

    def tables(self) -> dict:
        """{name: pandas.DataFrame}: the tables a saved run of this result holds (read back
        from the run when it was saved)."""
        from pathlib import Path

        if hasattr(self.sink, "frames"):
            return self.sink.frames()
        if isinstance(self.sink, Path):
            import pyarrow.parquet as pq

            return {
                p.stem: pq.read_table(p).to_pandas() for p in sorted(self.sink.glob("*.parquet"))
            }
        import pandas as pd

        return {name: pd.DataFrame(columns) for name, (columns, _) in self.table_columns().items()}

    def table_columns(self) -> dict[str, tuple[dict, dict]]:
        """{name: (columns, metadata)} of the tables a saved run holds."""
        return {}

    def figures(self) -> dict:
        """{file name: matplotlib Figure} of a saved run."""
        return {}

    def saved_figures(self) -> dict:
        """{file name: Figure} of the figures a saved run keeps (all of them by default)."""
        return self.figures()

    def figure(self):
        """The kind's main figure (a matplotlib Figure), or None if it has none."""
        figures = self.figures()
        return next(iter(figures.values()), None)

    def text(self, fmt: str = "table") -> str:
        raise NotImplementedError

    def write(self, sink) -> None:
        """Write the run's tables, figures and other files into a sink (a study-database run
        being written, or any ``RunFiles``)."""
        for name, (columns, metadata) in self.table_columns().items():
            sink.write_table(name, columns, metadata)
        if getattr(sink, "stores_files", True):
            save_figures(self.saved_figures(), sink)


def save_figures(figures: dict, sink) -> None:
    """PNG files of {name: Figure} into a sink, each figure closed afterwards."""
    if not figures:
        return
    import matplotlib.pyplot as plt

    for name, fig in figures.items():
        fig.savefig(sink.path(name))
        plt.close(fig)
