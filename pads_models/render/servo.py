"""Servo results shown: the Tables 3-8/3-9 text, the anomaly, bending and synthesis
summaries, the Parquet tables and Figures 3-9, 3-11 and 3-13."""

from __future__ import annotations

import math

import numpy as np

from pads_models.units import ARCSEC_PER_RAD, FT_LB_IN_N_M

from .tables import literal_texts, pyplot, text_table


def _a(rad):
    return None if rad is None else rad * ARCSEC_PER_RAD


def table_columns(result) -> dict:
    """The run's tables: Tables 3-8/3-9 rows, their transients (10 ms), the leakage cases,
    the bending options and the synthesised gains."""
    r = result.raw
    out = {}
    if "tables" in r:
        rows = [(t.rate_gain_N_m_s / FT_LB_IN_N_M, row) for t in r["tables"] for row in t.rows]
        out["tables"] = (
            {
                "KT_ft_lb_s_per_rad": [kt for kt, _ in rows],
                "wn_rad_per_s": [row.natural_frequency_rad_per_s for _, row in rows],
                "K_ft_lb_per_rad": [
                    row.gains.position_gain_N_m_per_rad / FT_LB_IN_N_M for _, row in rows
                ],
                "K_KI_ft_lb_per_rad_per_s": [
                    row.gains.torque_gain_N_m_per_rad_per_s / FT_LB_IN_N_M for _, row in rows
                ],
                "transient_formula_arcsec": [_a(row.transient_formula_rad) for _, row in rows],
                "transient_sim_arcsec": [_a(row.transient_sim_rad) for _, row in rows],
                "limit_cycle": [row.limit_cycle.kind for _, row in rows],
                "limit_cycle_arcsec": [_a(row.limit_cycle.amplitude_rad) for _, row in rows],
            },
            {},
        )
        every = 10  # 10 ms for the stored histories
        kts, wns, times, errs = [], [], [], []
        for t in r["tables"]:
            for row, e in zip(t.rows, t.run.error_rad, strict=True):
                keep = np.isfinite(e[::every])
                kts += [t.rate_gain_N_m_s / FT_LB_IN_N_M] * int(keep.sum())
                wns += [row.natural_frequency_rad_per_s] * int(keep.sum())
                times.append(t.run.time_s[::every][keep])
                errs.append(e[::every][keep] * ARCSEC_PER_RAD)
        out["transients"] = (
            {
                "KT_ft_lb_s_per_rad": kts,
                "wn_rad_per_s": wns,
                "time_s": np.concatenate(times),
                "error_arcsec": np.concatenate(errs),
            },
            {},
        )
    if "leakage" in r:
        lk = r["leakage"]
        out["leakage"] = (
            {
                "leakage_ft_lb_per_rad": [kl / FT_LB_IN_N_M for kl in lk.leakages_N_m_per_rad],
                "peak_arcsec": [_a(p) for p in lk.peak_error_rad],
                "max_difference_arcsec": [_a(d) for d in lk.max_difference_rad],
            },
            {},
        )
    if "bending" in r:
        b = r["bending"]
        out["bending"] = (
            {
                "case": [x.case.id for x in b],
                "gimbal": [x.case.gimbal for x in b],
                "bandwidth_rad_per_s": [x.case.bandwidth_rad_per_s for x in b],
                "gain_at_pole_db": [x.gain_at_pole_db for x in b],
                "gain_margin_db": [x.gain_margin_db for x in b],
                "phase_margin_deg": [x.phase_margin_deg for x in b],
                "closed_loop_stable": [x.closed_loop_stable for x in b],
                "verdict": [x.verdict for x in b],
            },
            {},
        )
    if "synthesis" in r:
        from pads_models.analyses.servo.synthesis import VARIABLE_UNITS

        names = list(VARIABLE_UNITS)
        gims = list(r["synthesis"])
        out["synthesis"] = (
            {
                "gimbal": [g for g in gims for _ in names],
                "name": names * len(gims),
                "unit": [VARIABLE_UNITS[n] for n in names] * len(gims),
                "value": [r["synthesis"][g]["design"].values[n] for g in gims for n in names],
            },
            {},
        )
    return out


def figures(result) -> dict:
    r = result.raw
    out = {}
    if "tables" in r:
        out["figure_3_9.png"] = transients_figure(r["tables"], r["base_rate_rad_per_s"])
    if "leakage" in r:
        out["figure_3_11.png"] = leakage_figure(r["leakage"])
    if "bending" in r:
        out["figure_3_13.png"] = gain_phase_figure(r["bending_model"], r["bending"])
    return out


def _label(lc) -> str:
    return (
        f"LC {lc.amplitude_rad * ARCSEC_PER_RAD:.0f} arcsec"
        if lc.kind == "limit_cycle"
        else lc.kind
    )


def transients_figure(tables, base_rate_rad_per_s: float):
    """Figure 3-9: friction-reversal error against time, one curve per natural frequency,
    scaled by the formula (e_max, and the locked time e_max/wD) so that the curves overlay."""
    plt = pyplot()
    fig, axes = plt.subplots(1, len(tables), figsize=(6 * len(tables), 4.5), dpi=110, squeeze=False)
    for ax, t in zip(axes[0], tables, strict=True):
        for row, e in zip(t.rows, t.run.error_rad, strict=True):
            ok = np.isfinite(e)
            e_max = row.transient_formula_rad
            label = (
                f"wn = {row.natural_frequency_rad_per_s:g} rad/s: e_max {_a(e_max):.0f}, "
                f"sim {_a(row.transient_sim_rad):.0f} arcsec ({_label(row.limit_cycle)})"
            )
            ax.plot(
                t.run.time_s[ok] * base_rate_rad_per_s / e_max, e[ok] / e_max, label=label, lw=1.2
            )
        ax.set_xlim(0, 4)
        ax.set_ylim(-1.5, 1.5)
        ax.set_title(f"KT = {t.rate_gain_N_m_s / FT_LB_IN_N_M:g} ft-lb/(rad/s)")
        ax.set_xlabel("time after the rate reversal / locked time e_max/wD")
        ax.set_ylabel("error / e_max (formula)")
        ax.grid(alpha=0.3)
        ax.legend(fontsize=7, loc="lower right")
    fig.suptitle("Figure 3-9: transient after a friction reversal, scaled by the formula")
    literal_texts(fig)
    fig.tight_layout()
    return fig


def leakage_figure(lk):
    """Figure 3-11: the transient with differentiator leakage, and its change."""
    plt = pyplot()
    fig, (ax, diff) = plt.subplots(2, 1, figsize=(8, 7), dpi=110, sharex=True, layout="constrained")
    labels = ["no leakage"] + [
        f"KL = {kl / FT_LB_IN_N_M:g} ft-lb/rad" for kl in lk.leakages_N_m_per_rad
    ]
    reference = lk.run.error_rad[0]
    for i, (e, label) in enumerate(zip(lk.run.error_rad, labels, strict=True)):
        ok = np.isfinite(e)
        ax.plot(lk.run.time_s[ok], e[ok] * ARCSEC_PER_RAD, label=label, lw=1.2)
        if i:
            diff.plot(
                lk.run.time_s[ok],
                (e[ok] - reference[ok]) * ARCSEC_PER_RAD,
                label=label,
                lw=1.2,
                color=f"C{i}",
            )
    ax.set_ylabel("tracking error (arcsec)")
    ax.set_title("Figure 3-11: response with gimbal position leakage in the rate loop")
    diff.set_ylabel("change from no leakage (arcsec)")
    diff.set_xlabel("time after the rate reversal (s)")
    for a in (ax, diff):
        a.grid(alpha=0.3)
        a.legend(fontsize=8)
    return literal_texts(fig)


def gain_phase_figure(model, results):
    """Figure 3-13: gain-phase plot of the gimbal rate loop with bending."""
    from pads_models.analyses.servo.bending import gain_phase, rate_loop

    plt = pyplot()
    resonances = [model.zero_rad_per_s, model.inner_pole_rad_per_s, model.outer_pole_rad_per_s]
    omega = np.sort(
        np.concatenate(
            [np.logspace(1, 5, 3000)]
            + [w * (1 + np.linspace(-30, 30, 1201) * model.damping_ratio) for w in resonances]
        )
    )
    fig, ax = plt.subplots(figsize=(8, 6), dpi=110)
    for b in results:
        gain, phase = gain_phase(rate_loop(model, b.case), omega)
        ax.plot(phase, gain, lw=1.2, label=f"{b.case.id} ({b.verdict})")
    ax.plot([-180, -540], [0, 0], "k+", ms=14, mew=2)
    ax.axhline(0, color="grey", lw=0.6)
    ax.set_xlabel("phase (deg)")
    ax.set_ylabel("gain (dB)")
    ax.set_ylim(-80, 60)
    ax.set_title("Figure 3-13: gain-phase, gimbal rate loop with bending")
    ax.grid(alpha=0.3)
    ax.legend(fontsize=7)
    literal_texts(fig)
    fig.tight_layout()
    return fig


# --------------------------------------------------------------------------- text


def _f(x, digits=1) -> str:
    if x is None:
        return "-"
    if isinstance(x, str):
        return x
    if not math.isfinite(x):
        return "inf"
    return f"{x:.{digits}f}"


def _reported(text: str) -> str:
    """' (report: ...)' when the study records what the report prints."""
    return f" (report: {text})" if text else ""


def _limit_cycle(row) -> str:
    return _f(row.limit_cycle_arcsec) if row.limit_cycle == "limit_cycle" else row.limit_cycle


def text(result) -> str:
    out = [
        (result.title or result.study)
        + (f"  [with {' '.join(result.overrides)}]" if result.overrides else "")
    ]
    a = result.assumptions
    for table in result.friction_tables or ():
        out += [
            "",
            f"Table {table.id}: with gimbal rate feedback, KT = "
            f"{table.KT_ft_lb_s_per_rad:g} ft-lb/(rad/s), KR = "
            f"1/{1 / table.KR_s:.0f} s  [transients in arcsec]",
        ]
        out.append(
            text_table(
                [
                    "wn",
                    "KI",
                    "K",
                    "K KI",
                    "formula",
                    "report",
                    "sim",
                    "refined",
                    "limit cycle",
                    "report",
                    "linear PM",
                ],
                [
                    [
                        _f(r.wn_rad_per_s, 0),
                        _f(r.KI_per_s, 0),
                        _f(r.K_ft_lb_per_rad, 0),
                        _f(r.K_KI_ft_lb_per_rad_per_s, 0),
                        _f(r.transient_formula_arcsec),
                        _f(r.reported_transient_arcsec, 0),
                        _f(r.transient_sim_arcsec),
                        _f(r.transient_refined_arcsec),
                        _limit_cycle(r),
                        _f(r.reported_limit_cycle, 0),
                        _f(r.linear_phase_margin_deg),
                    ]
                    for r in table.rows
                ],
                "rrrrrrrrrrr",
            )
        )
    if result.friction_tables:
        out.append(
            f"  limit-cycle amplitudes depend on the assumed lead ratio "
            f"{a.lead_ratio} (loop.lead_ratio); the none/LC/unstable pattern does not"
        )
        out += ["", "Sec. 3.3.1 designs compared (KT of the first table):"]
        out.append(
            text_table(
                ["wn", "no-RF K KI", "no-RF e_max", "no-RF stable", "RF K KI", "RF e_max"],
                [
                    [
                        _f(c.wn_rad_per_s, 0),
                        f"{c.without_K_KI_ft_lb_per_rad_per_s:.3g}",
                        _f(c.without_transient_arcsec),
                        "yes" if c.without_stable else "no",
                        _f(c.with_K_KI_ft_lb_per_rad_per_s, 0),
                        _f(c.with_transient_arcsec),
                    ]
                    for c in result.design_comparison
                ],
                "rrrrrr",
            )
        )
    if result.anomalies:
        an = result.anomalies
        out += [
            "",
            "Sec. 3.3.2 anomalies:",
            f"  leakage (Figure 3-11): reference peak "
            f"{an.leakage_reference_peak_arcsec:.2f} arcsec",
        ]
        for lk in an.leakage:
            out.append(
                f"    KL = {lk.leakage_ft_lb_per_rad:g} ft-lb/rad (KL/KT = "
                f"{lk.corner_rad_per_s:.2g} rad/s): peak {lk.peak_arcsec:.2f}, "
                f"largest change {lk.max_difference_arcsec:.3g} arcsec"
            )
        rp, sp = an.ripple, an.spikes
        out.append(
            f"  carrier ripple: fundamental {rp.fundamental_arcsec:.0f} arcsec, "
            f"attenuation {rp.attenuation_db:.1f} dB, jitter "
            f"{rp.jitter_arcsec:.2g} arcsec{_reported(rp.reported)}"
        )
        out.append(
            f"  quadrant spikes: {sp.displacement_arcsec:.2f} arcsec at the slew rate, "
            f"{sp.max_displacement_arcsec:.2f} torque-limited, "
            f"{sp.steady_displacement_arcsec:.3f} at the limit-cycle rate; "
            f"velocity kick {100 * sp.velocity_kick_ratio:.1f} %{_reported(sp.reported)}"
        )
    if result.bending:
        b = result.bending
        out += [
            "",
            f"Bending (Sec. 3.3.2): inner pole {b.inner_pole_rad_per_s:.0f} rad/s, "
            f"outer pole {b.outer_pole_rad_per_s:.0f}, zero {b.zero_rad_per_s:.0f}, "
            f"damping {b.damping_ratio:g}{_reported(b.reported)}",
        ]
        out.append(
            text_table(
                [
                    "case",
                    "gimbal",
                    "BW",
                    "gain@pole dB",
                    "GM dB",
                    "at rad/s",
                    "PM deg",
                    "at rad/s",
                    "verdict",
                ],
                [
                    [
                        c.id,
                        c.gimbal,
                        _f(c.bandwidth_rad_per_s, 0),
                        _f(c.gain_at_pole_db),
                        _f(c.gain_margin_db),
                        _f(c.gain_margin_rad_per_s, 0),
                        _f(c.phase_margin_deg),
                        _f(c.phase_margin_rad_per_s, 0),
                        c.verdict,
                    ]
                    for c in b.cases
                ],
                "llrrrrrrl",
            )
        )
    for g, gd in (result.gimbals or {}).items():
        out += [
            "",
            f"Sec. 3.3.3 synthesis, {g} gimbal (I = {gd.inertia_ft_lb_s2:g} "
            f"ft-lb-s^2), objective {result.objective}: IPOPT {gd.status} in "
            f"{gd.iterations} iterations",
        ]
        out.append("  " + "  ".join(f"{k} = {v:.5g} {gd.units[k]}" for k, v in gd.gains.items()))
        out.append(
            f"  wn = {gd.natural_frequency_rad_per_s:.4g} rad/s, BWT = "
            f"{gd.rate_loop_bandwidth_rad_per_s:.4g} rad/s; rate gain "
            f"{gd.rate_gain_ft_lb_s_per_rad:.4g} ft-lb/(rad/s), K "
            f"{gd.position_gain_ft_lb_per_rad:.4g} ft-lb/rad"
        )
        out.append(
            "  residuals: "
            + "  ".join(f"({k}) {r:.1e}" for k, r in gd.residuals.items())
            + f"   max {gd.residuals_max:.1e}"
        )
        out.append(f"  active limits: {', '.join(gd.active_inequalities) or 'none'}")
        out.append(
            f"  linear margins: PM {gd.phase_margin_deg:.1f} deg at "
            f"{gd.crossover_rad_per_s:.1f} rad/s, GM {gd.gain_margin_db:.1f} dB; "
            f"friction transient e_max {gd.transient_error_arcsec:.1f} arcsec"
        )
        v = gd.verification
        out.append(
            f"  simulation: reversal peak {v.reversal_peak_arcsec:.1f} arcsec "
            f"(formula {v.reversal_predicted_arcsec:.1f}), then "
            f"{v.reversal_steady}; slew {v.slew_peak_rate_deg_per_s:.3f} deg/s "
            f"(RL2), stops {v.slew_final_error_arcsec:.0f} arcsec short (friction "
            f"dead band {v.slew_dead_band_arcsec:.0f}); track-mode limit "
            f"{v.track_peak_rate_deg_per_s:.3f} deg/s (equations "
            f"{v.track_predicted_rate_deg_per_s:.3f}), settles to "
            f"{v.track_final_error_arcsec:.2g} arcsec"
        )
    if result.requirements:  # one a line
        out += ["", "Requirements:"] + [
            f"  {c.gimbal} {c.requirement} {_f(c.value)} (limit {_f(c.limit)}): "
            f"{'met' if c.met else 'NOT MET'}"
            for c in result.requirements
        ]
    return "\n".join(out)
