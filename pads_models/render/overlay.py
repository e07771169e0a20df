"""Overlay plots of several runs of one kind, from their stored Parquet tables (for
``pads compare`` and ``pads report``): the figure's frame and the helpers each kind's
``overlay(ax, entries)`` draws with (``Kind.overlay_figure``)."""

from __future__ import annotations

from .tables import literal_texts
from .tables import pyplot as _pyplot


def table(entry, name: str, columns=None) -> dict:
    """A stored run's Parquet table as {column: list}."""
    import pyarrow.parquet as pq  # ParquetFile: read_table would import pyarrow.dataset

    return pq.ParquetFile(entry.path / f"{name}.parquet").read(columns).to_pydict()


def label(entry) -> str:
    """A run in a legend: the end of its id, its study, its overrides (paths as ``shown``)."""
    from pads_models.data import shown_in

    m = entry.manifest
    sets = " ".join(shown_in(o) for o in m["overrides"])
    return f"{entry.run_id[-8:]} {m['study']}" + (f" ({sets})" if sets else "")


def offset(i: int, n: int) -> tuple[float, float]:
    """(offset, width) of the bar of run ``i`` of ``n`` side by side around each position."""
    width = 0.8 / n
    return (i - (n - 1) / 2) * width, width


def axes(ax, xlabel: str, ylabel: str, title: str, yscale: str, xscale: str = "linear") -> str:
    """The labels and scales of an overlay's axes; the title, for ``figure``.  A scale is
    set only if it is not linear (setting one resets the axis' tick labels: the sizing's
    function names were lost so)."""
    ax.set_xlabel(xlabel)
    ax.set_ylabel(ylabel)
    for scale, set_scale in ((yscale, ax.set_yscale), (xscale, ax.set_xscale)):
        if scale != "linear":
            set_scale(scale)
    return title


def figure(draw, entries: list):
    """One matplotlib Figure overlaying the runs: ``draw(ax, entries)`` (a kind's
    ``overlay``) draws them and returns the title; one run is named in it."""
    plt = _pyplot()
    fig, ax = plt.subplots(figsize=(9, 5), dpi=110)
    title = draw(ax, entries)
    ax.set_title(
        f"{title}: {len(entries)} runs" if len(entries) > 1 else f"{title}: {label(entries[0])}",
        fontsize=10,
    )
    ax.grid(alpha=0.3)
    ax.legend(fontsize=7)
    literal_texts(fig)
    fig.tight_layout()
    return fig
