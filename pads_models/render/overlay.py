"""Overlay plots of several runs of one kind, from their stored Parquet tables (for
``pads compare``)."""

from __future__ import annotations

from .tables import literal_texts
from .tables import pyplot as _pyplot


def _table(entry, name: str, columns=None):
    import pyarrow.parquet as pq  # ParquetFile: read_table would import pyarrow.dataset

    return pq.ParquetFile(entry.path / f"{name}.parquet").read(columns).to_pydict()


def _label(entry) -> str:
    """A run in a legend: the end of its id, its study, its overrides (paths as ``shown``)."""
    from pads_models.study.builtin import shown_in

    m = entry.manifest
    sets = " ".join(shown_in(o) for o in m["overrides"])
    return f"{entry.run_id[-8:]} {m['study']}" + (f" ({sets})" if sets else "")


FLIGHT_TITLES = {  # flight-software analyses other than sizing: (x label, y label, title, y scale)
    "roundoff": (
        "case",
        "largest attitude error vs float64 (arcsec)",
        "round-off (Figure 5-4)",
        "log",
    ),
    "commutation": (
        "Level-1 period (s)",
        "drift of the attitude error (arcsec/hr)",
        "commutation (Figure 5-5)",
        "log",
    ),
}


def _analysis(entry) -> str:
    """A flight-software run's analysis (sizing before the option existed)."""
    return (entry.manifest.get("options") or {}).get("analysis", "sizing")


def _flight_analysis(ax, e, color, analysis: str) -> None:
    """Round-off: each case's largest error; commutation: drift against the period per
    motion.  Runs of another analysis than the first run's are left out."""
    if _analysis(e) != analysis:
        return
    if analysis == "roundoff":
        t = _table(e, "roundoff")
        ax.plot(range(len(t["label"])), t["error_max_arcsec"], "o", color=color, label=_label(e))
        ax.set_xticks(range(len(t["label"])), t["label"], rotation=70, fontsize=5)
    else:
        t = _table(e, "commutation")
        for motion, style in (("limit_cycle", ":"), ("coning", "-")):
            rows = [j for j, m in enumerate(t["motion"]) if m == motion]
            if rows:
                ax.plot(
                    [t["level1_period_s"][j] for j in rows],
                    [t["drift_arcsec_per_hr"][j] for j in rows],
                    style,
                    marker="o",
                    color=color,
                    label=f"{_label(e)}: {motion.replace('_', ' ')}",
                )


def overlay(kind: str, entries: list, path: str) -> None:
    """One PNG overlaying the runs (``overlay_figure``)."""
    import matplotlib.pyplot as plt

    fig = overlay_figure(kind, entries)
    fig.savefig(path)
    plt.close(fig)


def overlay_figure(kind: str, entries: list):
    """One matplotlib Figure overlaying the runs (one run: its figure from the stored
    tables, for ``pads report``): simulations, Figure 3-2 curves (mean RSS error and
    sqrt(trace) after each update); covariance analyses, the true and the filter's sigma;
    budgets, element sigmas side by side; availability,
    P(N); servo, the Table 3-8/3-9 simulated transients against the natural frequency;
    flight software, pads' adds/s per function (Table 5-1 sizing), each round-off case's
    largest error, or the commutation drift against the Level-1 period (the first run's
    analysis; runs of another are left out)."""
    import numpy as np

    plt = _pyplot()
    fig, ax = plt.subplots(figsize=(9, 5), dpi=110)
    for i, e in enumerate(entries):
        color = f"C{i % 10}"
        if kind == "simulation":
            names = ["t_s", "error_rss_arcsec", "sqrt_trace_arcsec"]
            u = _table(e, "updates", names)
            t, err, sig = (np.asarray(u[k], float) for k in names)
            times = np.unique(t)
            ax.plot(
                times / 60,
                [np.nanmean(err[t == x]) for x in times],
                color=color,
                marker=".",
                label=f"{_label(e)}: RSS error",
            )
            ax.plot(
                times / 60,
                [np.nanmean(sig[t == x]) for x in times],
                color=color,
                ls="--",
                label="sqrt(trace P_att)",
            )
        elif kind == "covariance":
            u = _table(e, "updates")
            t = np.asarray(u["t_s"], float) / 60
            ax.plot(
                t, u["true_rss_arcsec"], color=color, marker=".", label=f"{_label(e)}: true sigma"
            )
            ax.plot(t, u["filter_rss_arcsec"], color=color, ls="--", label="filter sigma")
        elif kind == "budget":
            tree = _table(e, "tree")
            top = [j for j, d in enumerate(tree["depth"]) if d == 0]
            names = [tree["name"][j] for j in top]
            width = 0.8 / len(entries)
            x = np.arange(len(top)) + (i - (len(entries) - 1) / 2) * width
            ax.bar(x, [tree["sigma_arcsec"][j] for j in top], width, color=color, label=_label(e))
            ax.set_xticks(np.arange(len(top)), names, rotation=15, fontsize=8)
        elif kind == "availability":
            h = _table(e, "histogram")
            width = 0.8 / len(entries)
            ax.bar(
                np.asarray(h["n"]) + (i - (len(entries) - 1) / 2) * width,
                h["fraction"],
                width,
                color=color,
                label=_label(e),
            )
        elif kind == "servo":
            tab = _table(e, "tables")
            wn = tab.get("wn_rad_per_s") or tab.get("wn_rad_s")  # before result format 2
            for kt in sorted(set(tab["KT_ft_lb_s_per_rad"])):
                rows = [j for j, k in enumerate(tab["KT_ft_lb_s_per_rad"]) if k == kt]
                ax.plot(
                    [wn[j] for j in rows],
                    [tab["transient_sim_arcsec"][j] for j in rows],
                    color=color,
                    marker="o",
                    ls="-" if kt == min(tab["KT_ft_lb_s_per_rad"]) else "--",
                    label=f"{_label(e)}: KT = {kt:g}",
                )
        elif kind == "flight-software" and _analysis(entries[0]) != "sizing":
            _flight_analysis(ax, e, color, _analysis(entries[0]))
        elif kind == "flight-software":
            if _analysis(e) != "sizing":
                continue
            s = _table(e, "sizing")
            height = 0.8 / len(entries)
            y = np.arange(len(s["function"])) + (i - (len(entries) - 1) / 2) * height
            ax.barh(
                y,
                s["adds_per_s"],
                height,
                color=color,
                label=f"{_label(e)}: {sum(s['adds_per_s']):,.0f} adds/s",
            )
            ax.set_yticks(np.arange(len(s["function"])), s["title"], fontsize=7)
    titles = {
        "simulation": ("time (min)", "arcsec", "Figure 3-2 curves", "log"),
        "covariance": (
            "time (min)",
            "1-sigma, RSS of 3 axes (arcsec)",
            "covariance analyses",
            "log",
        ),
        "budget": ("", "1-sigma per axis (arcsec)", "error budget elements", "linear"),
        "availability": ("number of available stars N", "P(N)", "Figure 3-1", "linear"),
        "servo": (
            "natural frequency wn (rad/s)",
            "simulated transient (arcsec)",
            "Tables 3-8 / 3-9",
            "log",
        ),
        "flight-software": (
            "pads' equivalent adds/s per function",
            "",
            "Table 5-1 sizing",
            "linear",
        ),
    }
    analysis = _analysis(entries[0]) if kind == "flight-software" else None
    if analysis in FLIGHT_TITLES:
        titles[kind] = FLIGHT_TITLES[analysis]
    xlabel, ylabel, title, scale = titles[kind]
    ax.set_xlabel(xlabel)
    ax.set_ylabel(ylabel)
    ax.set_yscale(scale)
    if kind == "servo" or analysis == "commutation":
        ax.set_xscale("log")
    if analysis == "sizing":
        ax.set_xscale("log")
        ax.invert_yaxis()
    ax.set_title(
        f"{title}: {len(entries)} runs" if len(entries) > 1 else f"{title}: {_label(entries[0])}",
        fontsize=10,
    )
    ax.grid(alpha=0.3)
    ax.legend(fontsize=7)
    literal_texts(fig)
    fig.tight_layout()
    return fig
