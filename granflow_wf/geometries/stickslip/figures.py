"""The stick-slip cell's figures: Fig. 3 (the spring's force, the wall's displacement and its
height against time) and the transition (stick-slip against the stage velocity)."""
from __future__ import annotations

import textwrap
from pathlib import Path

import matplotlib.pyplot as plt
import pandas as pd

from ...analysis import plotting
from ...rundir import RunDir
from . import analysis as stickslip


@plotting.one_at_a_time
def fig3(run_dir: Path, path: Path, contrast: Path | None = None, window: float = 120.0) -> None:
    """Fig. 3: (a) the spring's force per unit length f, (b) the wall displacement X_w (the
    stage dashed), (c) the wall spacing h, over the last ``window`` of the drive at U_sp; each
    detected slip shaded. ``contrast``: a second run (another protocol) drawn in grey."""
    summary, ev, s = stickslip.analyze(RunDir(run_dir))
    s = s[s.t > s.t.iloc[-1] - window]
    fig, axes = plt.subplots(3, 1, figsize=(8, 8), sharex=True)
    columns = (("f", r"$f$ [$mg/d$]"), ("X_w", r"$X_w$ [$d$]"), ("h", r"$h$ [$d$]"))
    if contrast is not None:
        _, _, c = stickslip.analyze(RunDir(contrast))
        c = c[(c.t >= s.t.iloc[0]) & (c.t <= s.t.iloc[-1])]
        label = _protocol(contrast)
        for ax, (col, _) in zip(axes, columns):
            ax.plot(c.t, c[col] - (c[col].iloc[0] - s[col].iloc[0] if col == "X_w" else 0), color="0.6", lw=1,
                    label=label + (" (shifted to the same start)" if col == "X_w" else ""))
    for ax, (col, label) in zip(axes, columns):
        ax.plot(s.t, s[col], color="k", lw=1, label=_protocol(run_dir))
        ax.set_ylabel(label)
        for _, e in ev[(ev.t_trough > s.t.iloc[0])].iterrows():
            ax.axvspan(e.t_peak, e.t_trough, color="C3", alpha=0.15, lw=0)
    axes[1].plot(s.t, s.x_stage, color="C0", ls="--", lw=1, label="stage")
    axes[0].legend(fontsize=7, loc="upper left")
    axes[1].legend(fontsize=7, loc="upper left")
    axes[2].set_xlabel(r"$t$ [$(d/g)^{1/2}$]")
    for a, letter in zip(axes, "abc"):
        a.text(-0.1, 1.0, f"({letter})", transform=a.transAxes, fontsize=10, va="top")
    st = summary
    def pm(name, fmt=".2f"):
        x = st[name]
        return "n/a" if x["mean"] is None else f"{x['mean']:{fmt}} ± {x['std'] or 0:{fmt}}"
    fig.suptitle(textwrap.fill(
        f"Fig. 3: U_sp = {st['U_sp']:g} (gd)^1/2, k_sp = {st['k_sp']:g} mg/d, P_ext = {st['P_ext']:g} mg/d, "
        f"e = {st['e']:g}. {st['n_slips']} slips (shaded) in {st['t_analysed']:.0f} (d/g)^1/2: "
        f"period {pm('period', '.1f')}, "
        f"force drop {pm('force_drop')} mg/d, slip {pm('slip_distance', '.1f')} d, rise {pm('rise', '.3f')} d, "
        f"collapse {pm('collapse', '.3f')} d (mean ± spread)", 100), fontsize=8)
    fig.tight_layout()
    plotting.save(fig, path, s[["t", "f", "X_w", "x_stage", "h"]], dpi=130)


def _protocol(run_dir: Path) -> str:
    p = RunDir(run_dir).params
    if p.t_pre > 0:
        return f"pre-sheared at U = {p.U_pre:g} for {p.t_pre:g} (d/g)^1/2"
    return "from the settled crystal"


#: the widest reach (spreads of the sliding velocity) drawn in the stick-slip figure's panel (e)
REACH_DRAWN = 8.0


def transition(run_dirs: list[str], table_path: str, figure_path: str) -> None:
    """The transition's table (``stickslip.write_transition``) and its figure, from these runs
    (each once)."""
    stickslip_transition(stickslip.write_transition(sorted(set(run_dirs)), table_path), figure_path)


@plotting.one_at_a_time
def stickslip_transition(table: pd.DataFrame, path: Path) -> None:
    """Stick-slip against the stage velocity, a curve a spring stiffness and start: (a) the
    fraction of the time the wall stands still, (b) the mean force drop of f's falls (filled:
    falls that follow a stick), (c) the spread of f relative to its mean, which needs no
    threshold, (d) how often the sliding wall comes to rest, against the Gaussian tail of its
    sliding fluctuations (``stickslip.rests``), and (e) the same rests against the reach, how
    many spreads of the sliding velocity a rest is, where every spring falls on one curve if
    the fluctuations decide. (a), (c), (d) and (e) are means over the realisations, with their
    standard errors; (b) pools their falls."""
    fig = plt.figure(figsize=(12, 10.5))
    grid = fig.add_gridspec(4, 2)
    ax_s = fig.add_subplot(grid[0, 0])
    ax_a, ax_b, ax_r = (fig.add_subplot(grid[i, 0], sharex=ax_s) for i in (1, 2, 3))
    ax_reach = fig.add_subplot(grid[1:3, 1])
    for k, ((k_sp, pre), t) in enumerate(table.groupby(["k_sp", "U_pre"])):
        start = "from the settled crystal" if pre == 0 else f"pre-sheared at U = {pre:g}"
        label = start + rf", $k_{{sp}}$ = {k_sp:g}"
        t, c = t.sort_values("U_sp"), f"C{k}"
        lo, hi = t.realisations.min(), t.realisations.max()
        label += f" ({lo:g} realisation{'s' if hi > 1 else ''})" if lo == hi else f" ({lo:g}–{hi:g} realisations)"
        ax_s.errorbar(t.U_sp, t.stuck_fraction, yerr=t.stuck_fraction_err.fillna(0), marker="o", color=c,
                      capsize=3, label=label)
        ax_a.errorbar(t.U_sp, t.force_drop_mean.fillna(0), yerr=t.force_drop_std.fillna(0), color=c, capsize=3, lw=1)
        sticks = t.n_slips_after_stick > 0
        ax_a.plot(t.U_sp[sticks], t.force_drop_mean[sticks], "o", color=c)
        ax_a.plot(t.U_sp[~sticks], t.force_drop_mean.fillna(0)[~sticks], "o", mfc="white", color=c)
        ax_b.errorbar(t.U_sp, t.f_relative_std, yerr=t.f_relative_std_err.fillna(0), marker="o", color=c, capsize=3)
        ax_r.errorbar(t.U_sp, t.rest_rate, yerr=t.rest_rate_err.fillna(0), marker="o", color=c, capsize=3)
        ax_r.plot(t.U_sp, t.rest_rate_gaussian, "o--", mfc="white", color=c, lw=1)
        ax_reach.errorbar(t.reach, t.rest_rate, xerr=t.reach_err.fillna(0), yerr=t.rest_rate_err.fillna(0), marker="o",
                          ls="none", color=c, capsize=3, label=label)
        ax_reach.plot(t.reach, t.rest_rate_gaussian, "o", mfc="white", color=c)
    ax_s.set_ylabel("time fraction the wall\nis stuck (V < 0.1 U_sp)")
    ax_a.set_ylabel("mean force drop [mg/d]\n(filled: after a stick)")
    ax_b.set_ylabel(r"std($f$) / mean($f$)")
    ax_r.set_ylabel("rests per $(d/g)^{1/2}$\n(open: Gaussian tail\nof the sliding)")
    ax_r.set_yscale("symlog", linthresh=1e-3)
    ax_r.set_ylim(bottom=0)
    ax_r.set_xlabel(r"$U_{sp}$ [$(gd)^{1/2}$]")
    ax_r.set_xscale("log")
    for ax in (ax_s, ax_a, ax_b):
        ax.tick_params(labelbottom=False)
    ax_reach.set_xlabel(r"reach: 0.9 $U_{sp}$ / σ of the sliding velocity")
    ax_reach.set_ylabel("rests per $(d/g)^{1/2}$ (open: Gaussian tail of the sliding)")
    ax_reach.set_yscale("symlog", linthresh=1e-3)
    ax_reach.set_ylim(bottom=0)
    # past 8 spreads there are no rests to see, and the fastest stages reach far beyond
    ax_reach.set_xlim(0, REACH_DRAWN)
    ax_reach.set_title(f"(e) rests against the reach (up to {REACH_DRAWN:g} drawn)", fontsize=9)
    for ax, title in zip((ax_s, ax_a, ax_b, ax_r), ("(a) the stuck fraction", "(b) the force drops",
                                                    "(c) the force's spread", "(d) how often the wall comes to rest")):
        ax.set_title(title, fontsize=9, loc="left")
    ax_s.legend(fontsize=8)
    fig.suptitle("Stick-slip against the stage velocity\n(error bars: standard error over the realisations in (a), "
                 "(c), (d) and (e), spread over the falls of f in (b))", fontsize=9)
    fig.tight_layout()
    plotting.save(fig, path, table, dpi=130)
