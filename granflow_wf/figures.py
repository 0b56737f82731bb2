"""Figures, laid out for reading rather than for print: what the paper shows, and the checks."""
from __future__ import annotations

import functools
import json
import math
import textwrap
import threading
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
import pandas as pd  # noqa: E402
from matplotlib.collections import EllipseCollection  # noqa: E402

from . import atomic, build, paper  # noqa: E402
from .rundir import RunDir  # noqa: E402
from .analysis import couette  # noqa: E402
from .analysis.couette import snapshot  # noqa: E402
from .analysis.profiles import inside_packing  # noqa: E402
from .analysis.rheology import mu_of_I  # noqa: E402

ENGINE_STYLE = {"lammps": dict(color="C0", marker="o", label="LAMMPS (velocity Verlet)"),
                "liggghts": dict(color="C2", marker="^", label="LIGGGHTS 3.8 (velocity Verlet)"),
                "reference": dict(color="C3", marker="s", label="reference DEM (Gear)")}


#: pyplot and matplotlib's text layout are not thread-safe, and Snakemake runs the local rules'
#: `run:` blocks in threads of its own process, several at once, when it submits the other jobs
#: to a cluster (measured under the SLURM executor: three figure rules together, whatever
#: local-cores says, and mathtext raised ParseException). Every figure is drawn under this lock.
_PYPLOT = threading.RLock()


def _one_at_a_time(draw):
    @functools.wraps(draw)
    def locked(*args, **kwargs):
        with _PYPLOT:
            return draw(*args, **kwargs)

    return locked


def _save(fig, path: Path, data: pd.DataFrame, **kwargs) -> None:
    """The figure, and the data it draws as a CSV beside it (the same name, .csv)."""
    atomic.savefig(fig, path, **kwargs)
    atomic.to_csv(data, Path(path).with_suffix(".csv"))
    plt.close(fig)


@_one_at_a_time
def validation_profiles(profiles: dict[str, dict], path: Path, title: str) -> None:
    """V_x(y) and nu(y) of every engine overlaid, with their error bars."""
    fig, (ax_v, ax_n) = plt.subplots(1, 2, figsize=(9, 5), sharey=True)
    for engine, prof in profiles.items():
        y = prof["y"][0]
        style = ENGINE_STYLE[engine]
        ok = np.isfinite(prof["V_x"][0])
        ax_v.errorbar(prof["V_x"][0][ok], y[ok], xerr=prof["V_x"][1][ok], ms=4, lw=1, capsize=2, **style)
        ax_n.errorbar(prof["nu"][0], y, xerr=prof["nu"][1], ms=4, lw=1, capsize=2, **style)
    ax_v.set_xlabel(r"$V_x$ [$(gd)^{1/2}$]")
    ax_n.set_xlabel(r"area fraction $\nu$")
    ax_v.set_ylabel(r"$y$ [$d$] (bottom wall at 0)")
    ax_v.legend(loc="upper left", fontsize=8)
    top = max(p["y"][0][p["nu"][0] > 0.01].max() for p in profiles.values())
    ax_v.set_ylim(-1, top + 1)
    fig.suptitle(textwrap.fill(title, 110), fontsize=8)
    fig.tight_layout()
    data = pd.concat([pd.DataFrame(dict(engine=engine, y=prof["y"][0], V_x=prof["V_x"][0], V_x_err=prof["V_x"][1],
                                        nu=prof["nu"][0], nu_err=prof["nu"][1])) for engine, prof in profiles.items()])
    _save(fig, path, data, dpi=120)


@_one_at_a_time
def fig4(table, paper, summary: dict, path: Path, title: str) -> None:
    """Fig. 4: profiles normal to the wall of (a) nu, (b) V_x, (c) P_xx, P_yy, P_xy, with error
    bands; the exact line-integral profiles as lines, the paper's smoothed bins dashed."""
    fig, axes = plt.subplots(3, 1, figsize=(7, 9), sharex=True)
    inside = table.nu > 0.02
    y_max = table.y[inside].max() + 1
    band = dict(alpha=0.25, lw=0)

    ax = axes[0]
    ax.plot(table.y, table.nu, color="k", lw=1, label="bins of 0.25 d (disks cut by the bins)")
    ax.fill_between(table.y, table.nu - table.nu_err, table.nu + table.nu_err, color="k", **band)
    ax.plot(paper.y, paper.nu, color="C1", ls="--", lw=1.2, label=r"paper: centres, Gaussian $\sigma$ = 0.5 d")
    ax.set_ylabel(r"$\nu$")
    ax.legend(fontsize=7, loc="lower left")

    ax = axes[1]
    ok = np.isfinite(table.V_x)
    ax.plot(table.y[ok], table.V_x[ok], color="C0", lw=1.2)
    ax.fill_between(table.y[ok], (table.V_x - table.V_x_err)[ok], (table.V_x + table.V_x_err)[ok], color="C0", **band)
    ax.set_ylabel(r"$V_x$ [$(gd)^{1/2}$]")
    g = summary.get("gamma_c", {})
    if g.get("value") is not None and np.isfinite(g["value"]):
        y_b = summary["y_b"]["value"]
        for a in axes:
            a.axvline(y_b, color="0.5", ls=":", lw=1)
        ax.text(0.02, 0.9, rf"$\dot\gamma_c$ = {g['value']:.2f} ± {g['error']:.2f} (statistical) "
                rf"± {g.get('systematic', math.nan):.2f} (layers fitted) $(g/d)^{{1/2}}$, "
                rf"boundary at y = {y_b:.1f} d", transform=ax.transAxes, fontsize=8, va="top")
        if "y_c" in table:
            # the layers (peaks of the centres' density) and the line through the first flowing
            # ones that gives gamma_c and y_b
            packed = inside_packing(table.nu)
            heights, speeds = couette.layers(table.y_c[packed].to_numpy(), table.rho[packed].to_numpy(),
                                             table.V_x[packed].to_numpy(), float(table.y[1] - table.y[0]))
            ax.plot(heights, speeds, "o", ms=3, color="C1", label="layers (peaks of the centres' density)")
            above = heights[heights > y_b][: couette.BOUNDARY_LAYERS]
            if len(above):
                line = np.array([y_b, above[-1]])
                ax.plot(line, g["value"] * (line - y_b), color="k", lw=1,
                        label=f"fit through the first {couette.BOUNDARY_LAYERS} flowing layers")
            ax.legend(fontsize=7, loc="center left")

    ax = axes[2]
    for comp, color in (("xx", "C2"), ("yy", "C3"), ("xy", "C4")):
        v, e = table[f"P_{comp}"], table[f"P_{comp}_err"]
        ax.plot(table.y, v, color=color, lw=1, label=rf"$P_{{{comp}}}$ exact (line integral)")
        ax.fill_between(table.y, v - e, v + e, color=color, **band)
        ax.plot(paper.y, paper[f"P_{comp}"], color=color, ls="--", lw=1, label=rf"$P_{{{comp}}}$ paper's bins")
    ax.set_ylabel(r"$P$ [$mg/d$]")
    ax.set_xlabel(r"$y$ [$d$] (bottom wall at 0)")
    ax.legend(fontsize=7, ncol=2, loc="upper right")
    ax.set_xlim(-0.5, y_max)
    # the exact P_xx spikes at every crystal row (to several times the smoothed values): the axis
    # follows the smoothed profiles, so that P_yy and P_xy keep their shape, and the spikes are cut
    smooth_top = np.nanmax([paper[f"P_{c}"].max() for c in ("xx", "yy", "xy")])
    exact_top = np.nanmax([table[f"P_{c}"].max() for c in ("yy", "xy")])
    ax.set_ylim(0, 1.3 * max(smooth_top, exact_top))
    if table.P_xx.max() > 1.3 * max(smooth_top, exact_top):
        ax.text(0.02, 0.95, f"exact $P_{{xx}}$ cut at the top (it reaches {table.P_xx.max():.0f})",
                transform=ax.transAxes, fontsize=7, va="top")
    for a, letter in zip(axes, "abc"):
        a.text(-0.1, 1.0, f"({letter})", transform=a.transAxes, fontsize=10, va="top")
    fig.suptitle(textwrap.fill(title, 90), fontsize=9)
    fig.tight_layout()
    smoothed = paper.rename(columns={c: f"{c}_paper_bins" for c in paper.columns if c != "y"})
    data = pd.merge_asof(table.sort_values("y"), smoothed.sort_values("y"), on="y", direction="nearest")
    _save(fig, path, data, dpi=130)


@_one_at_a_time
def snapshots(frames: list[dict], path: Path) -> None:
    """Figs. 1a/b: instantaneous configurations, disks to scale; the walls grey, the grains
    coloured by V_x/U. Same scale for every panel, so that the dilation shows."""
    height = max(f["xy"][:, 1].max() + f["d"].max() for f in frames)
    width = 3.6
    fig, axes = plt.subplots(1, len(frames), figsize=(width * len(frames) + 1.2, width * height / frames[0]["L"] + 0.9),
                             squeeze=False)
    axes = axes[0]
    for ax, f, letter in zip(axes, frames, "abcdefgh"):
        grain = build.is_grain(f["type"])
        for mask, colors in ((~grain, np.where(f["type"][~grain] == build.FIXED_WALL, "0.55", "0.25")),):
            ax.add_collection(EllipseCollection(f["d"][mask], f["d"][mask], 0, units="xy", offsets=f["xy"][mask],
                                                transOffset=ax.transData, facecolors=colors, edgecolors="none"))
        coll = EllipseCollection(f["d"][grain], f["d"][grain], 0, units="xy", offsets=f["xy"][grain],
                                 transOffset=ax.transData, cmap="viridis", edgecolors="none")
        coll.set_array(f["vx"][grain] / f["vscale"])
        coll.set_clim(0, 1)
        ax.add_collection(coll)
        ax.set_xlim(0, f["L"])
        ax.set_ylim(-f["d"].max(), height)
        ax.set_aspect("equal")
        ax.set_xticks([])
        ax.set_title(textwrap.fill(f"({letter}) {f['title']}", 50), fontsize=9)
    fig.colorbar(coll, ax=axes.tolist(), label=frames[0]["vlabel"], shrink=0.6)
    data = pd.concat([pd.DataFrame(dict(panel=k, type=f["type"], x=f["xy"][:, 0], y=f["xy"][:, 1], d=f["d"], vx=f["vx"],
                                        colour=f["vx"] / f["vscale"])) for k, f in enumerate(frames)])
    _save(fig, path, data, dpi=130, bbox_inches="tight")


@_one_at_a_time
def fig4_from_run(run_dir: Path, path: Path) -> None:
    """Fig. 4 from a run that ``granflow analyze`` has reduced."""
    run = RunDir(run_dir)
    p = run.record["params"]
    profiles, smoothed, numbers = run.geometry.OUTPUTS
    summary = run.json(numbers)
    title = (f"Fig. 4: U = {p['U']:g} (gd)^1/2, P_ext = {p['P_ext']:g} mg/d, e = {p['e']:g}, d_w/d = {p['d_w']:g}, "
             f"N = {p['N']}; averaged over {summary['averaged_time']:.0f} (d/g)^1/2 of steady shear "
             f"({summary['n_frames']} frames), errors from 10 blocks")
    fig4(pd.read_csv(run / profiles), pd.read_csv(run / smoothed), summary, path, title)


@_one_at_a_time
def fig1_from_runs(run_dirs: list[Path], path: Path) -> None:
    """Figs. 1a/b (Couette) or 1c (chute) from the last frames of runs."""
    snapshots([snapshot(RunDir(d)) for d in run_dirs], path)


@_one_at_a_time
def fig2(tables_dir: Path, path: Path) -> None:
    """Fig. 2: the wall's steady shear stress against U, one curve per (e, P_ext), with errors;
    the gamma_dot^2 (Bagnold) growth that a cell without dilation would show, for contrast."""
    t = pd.read_csv(Path(tables_dir) / "stress_vs_U.csv")
    summary = json.loads((Path(tables_dir) / "rheology.json").read_text())
    fig, ax = plt.subplots(figsize=(7, 5))
    top = t.Pxy_top.max() + t.Pxy_top_err.max()
    walls, loads = sorted(t.d_w.unique()), sorted(t.P_ext.unique())
    markers = dict(zip(sorted(t.e.unique()), "osD^v"))
    for k, ((e, P, d_w), c) in enumerate(t.groupby(["e", "P_ext", "d_w"])):
        c = c.sort_values("U")
        wall = rf", $d_w/d$ = {d_w:g}" if len(walls) > 1 else ""
        ax.errorbar(c.U, c.Pxy_top, yerr=c.Pxy_top_err, marker=markers[e], ms=5, capsize=2, lw=1, color=f"C{k}",
                    mfc=f"C{k}" if P == loads[-1] else "white", label=rf"e = {e:g}, $P_{{ext}}$ = {P:g} mg/d{wall}")
        for s in summary["curves"]:
            if (s["e"], s["P_ext"], s["d_w"]) == (e, P, d_w):
                # the U^2 guide, up to where it leaves the axes
                u = np.linspace(s["U_lo"], min(s["U_hi"], s["U_lo"] * np.sqrt(1.4 * top / s["plateau"])), 30)
                ax.plot(u, s["plateau"] * (u / s["U_lo"]) ** 2, color=f"C{k}", ls=":", lw=0.8)
    ax.plot([], [], color="0.4", ls=":", lw=0.8, label=r"$\propto U^2$ from the plateau at the upper half's lowest U (no dilation)")
    ax.set_xscale("log")
    ax.set_xlabel(r"$U$ [$(gd)^{1/2}$]")
    ax.set_ylabel(r"$P_{xy}$ on the top wall [$mg/d$]")
    ax.set_ylim(0, 1.4 * top)
    ax.legend(fontsize=8, loc="upper left")
    grains = ", ".join(f"{n:g}" for n in sorted(t.N.unique()))
    ax.set_title(rf"Fig. 2: shear stress against U, $d_w/d$ = {', '.join(f'{w:g}' for w in walls)}, {grains} grains "
                 "(constant-U ensemble)", fontsize=9)
    fig.tight_layout()
    _save(fig, path, t[["e", "P_ext", "d_w", "U", "Pxy_top", "Pxy_top_err", "n_realisations", "error_kind"]], dpi=130)


@_one_at_a_time
def fig5(tables_dir: Path, path: Path) -> None:
    """Fig. 5: P_xy against the local shear rate at fixed local P_yy, e = paper.FIG5_E, with the static
    yield P_xy = P_yy tan(theta_m) at gamma_dot = 0 (theta_m the paper's 32 degrees until our
    chute measures it)."""
    t = pd.read_csv(Path(tables_dir) / "flow_curves.csv")
    fig, ax = plt.subplots(figsize=(7, 5))
    for k, target in enumerate(paper.FIG5_P_YY):
        c = t[t.P_yy_target == target].sort_values("gamma_dot")
        # the horizontal bars are the spread of gamma_dot over the band's bins, not an error: thin
        ax.errorbar(c.gamma_dot, c.P_xy, xerr=c.gamma_dot_spread, fmt="none", elinewidth=0.6, alpha=0.35,
                    color=f"C{k}")
        ax.errorbar(c.gamma_dot, c.P_xy, yerr=c.P_xy_err, fmt="o", ms=4, capsize=2, color=f"C{k}",
                    label=rf"$P_{{yy}}$ = {target:g} ± 1 mg/d")
        ax.plot([0], [target * np.tan(np.radians(paper.THETA_M))], marker="*", ms=12, color=f"C{k}", ls="none")
    ax.plot([], [], marker="*", ms=10, color="0.4", ls="none",
            label=rf"static yield $P_{{yy}}\tan\theta_m$, $\theta_m$ = {paper.THETA_M:g}° (the paper's)")
    ax.set_xlabel(r"local $\dot\gamma$ [$(g/d)^{1/2}$]")
    ax.set_ylabel(r"local $P_{xy}$ [$mg/d$]")
    ax.set_xlim(-0.1, None)
    ax.set_ylim(0, None)
    ax.legend(fontsize=8)
    ax.set_title(f"Fig. 5: flow curves at fixed local normal stress, e = {paper.FIG5_E:g}\n(light horizontal bars: "
                 "the spread of the local shear rate over the band)", fontsize=8)
    fig.tight_layout()
    _save(fig, path, t, dpi=130)


@_one_at_a_time
def fig_mu_I(tables_dir: Path, path: Path) -> None:
    """mu = P_xy/P_yy against the inertial number for every flowing bin of every run, and the
    fit mu(I) = mu_s + (mu_2 - mu_s)/(1 + I_0/I)."""
    pts = pd.read_csv(Path(tables_dir) / "mu_I_points.csv")
    fit = json.loads((Path(tables_dir) / "rheology.json").read_text())["mu_I_fit"]
    fig, ax = plt.subplots(figsize=(7, 5))
    for k, ((e, P), c) in enumerate(pts.groupby(["e", "P_ext"])):
        ax.scatter(c.I, c.mu, s=6, alpha=0.5, color=f"C{k}", label=rf"e = {e:g}, $P_{{ext}}$ = {P:g}")
    if "mu_s" in fit:
        i = np.logspace(np.log10(max(pts.I.min(), 1e-3)), np.log10(pts.I.max()), 100)
        ax.plot(i, mu_of_I(i, fit["mu_s"], fit["mu_2"], fit["I_0"]), color="k",
                label=rf"fit: $\mu_s$ = {fit['mu_s']:.3f} ± {fit['mu_s_err']:.3f}, $\mu_2$ = {fit['mu_2']:.2f}, "
                      rf"$I_0$ = {fit['I_0']:.2f}")
        ax.axhline(fit["tan_theta_r_paper"], color="0.5", ls="--", lw=1, label=r"tan 15° (paper's $\theta_r$)")
    ax.set_xscale("log")
    ax.set_xlabel(r"$I = \dot\gamma d / (P_{yy}/\rho)^{1/2}$")
    ax.set_ylabel(r"$\mu = P_{xy}/P_{yy}$")
    ax.set_ylim(0, 1.0)
    ax.legend(fontsize=7)
    ax.set_title(r"Beyond the paper: $\mu(I)$ from the local profiles of every Couette run", fontsize=9)
    fig.tight_layout()
    _save(fig, path, pts, dpi=130)


@_one_at_a_time
def stress_figures(tables_dir: Path, fig2_path: Path, fig5_path: Path, mu_i_path: Path) -> None:
    """Figs. 2 and 5 and mu(I), from the tables of ``rheology.write_tables``."""
    fig2(tables_dir, fig2_path)
    fig5(tables_dir, fig5_path)
    fig_mu_I(tables_dir, mu_i_path)


@_one_at_a_time
def fig3(run_dir: Path, path: Path, contrast: Path | None = None, window: float = 120.0) -> None:
    """Fig. 3: (a) the spring's force per unit length f, (b) the wall displacement X_w (the
    stage dashed), (c) the wall spacing h, over the last ``window`` of the drive at U_sp; each
    detected slip shaded. ``contrast``: a second run (another protocol) drawn in grey."""
    from .analysis import stickslip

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
        f"e = {st['e']:g}. {st['n_slips']} slips (shaded) in {st['t_analysed']:.0f} (d/g)^1/2: period {pm('period', '.1f')}, "
        f"force drop {pm('force_drop')} mg/d, slip {pm('slip_distance', '.1f')} d, rise {pm('rise', '.3f')} d, "
        f"collapse {pm('collapse', '.3f')} d (mean ± spread)", 100), fontsize=8)
    fig.tight_layout()
    _save(fig, path, s[["t", "f", "X_w", "x_stage", "h"]], dpi=130)


def _protocol(run_dir: Path) -> str:
    p = RunDir(run_dir).record["params"]
    if p.get("t_pre", 0) > 0:
        return f"pre-sheared at U = {p['U_pre']:g} for {p['t_pre']:g} (d/g)^1/2"
    return "from the settled crystal"


#: the widest reach (spreads of the sliding velocity) drawn in the stick-slip figure's panel (e)
REACH_DRAWN = 8.0


@_one_at_a_time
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
        label = ("from the settled crystal" if pre == 0 else f"pre-sheared at U = {pre:g}") + rf", $k_{{sp}}$ = {k_sp:g}"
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
    ax_s.legend(fontsize=8)
    fig.suptitle("Stick-slip against the stage velocity\n(error bars: standard error over the realisations in (a), "
                 "(c), (d) and (e), spread over the falls of f in (b))", fontsize=9)
    fig.tight_layout()
    _save(fig, path, table, dpi=130)


@_one_at_a_time
def chute_profiles(run_dirs: list[Path], path: Path, e: float, d_w: float, wall_gap: float, theta: list[float]) -> None:
    """Chute flow at fixed angles ``theta`` on one wall (d_w, wall_gap), one e: V_x against height
    with Bagnold's form, the packing fraction, and P_xy/P_yy against tan(theta) (the force
    balance in the bulk)."""
    from .analysis import chute

    steady = []
    for run in map(RunDir, run_dirs):
        s = run.json(run.geometry.OUTPUTS[0])
        if ("moving" in s and s["e"] == e and s["d_w"] == d_w and s["theta"] in theta
                and abs(s["wall_gap"] - wall_gap) < 1e-9):
            steady.append((s, pd.read_csv(run / chute.PROFILES)))
    fig, (ax_v, ax_n, ax_r) = plt.subplots(1, 3, figsize=(12, 5), sharey=True)
    for k, (s, t) in enumerate(sorted(steady, key=lambda x: x[0]["theta"])):
        c = f"C{k}"
        trend = s["Vx_slope"] / s["Vx_slope_err"] if s["Vx_slope_err"] else 0.0
        state = "stopped" if not s["flowing"] else ("accelerating" if trend > 3 and s["Vx_slope"] > 0.01 else "steady")
        label = rf"$\theta$ = {s['theta']:g}° ({state}; bulk max |z| = {s['bulk_balance_max_abs_z']:.1f})"
        ok = t.V_x.notna()
        ax_v.plot(t.V_x[ok], t.y[ok], color=c, lw=1.2, label=label)
        if "V_bagnold" in t:
            ax_v.plot(t.V_bagnold, t.y, color=c, ls="--", lw=1)
        ax_n.plot(t.nu, t.y, color=c, lw=1)
        bulk = (t.y > s["bulk_margin"]) & (t.y < s["surface"] - s["bulk_margin"]) & (t.P_yy > 0)
        ax_r.plot((t.P_xy / t.P_yy)[bulk], t.y[bulk], color=c, lw=1)
        ax_r.axvline(s["tan_theta"], color=c, ls=":", lw=1)
    if steady:
        ax_v.set_ylim(-1, max(st["surface"] for st, _ in steady) + 6)
    ax_v.set_xlabel(r"$V_x$ [$(gd)^{1/2}$] (dashed: Bagnold, $v_s - a(h-y)^{3/2}$)")
    ax_v.set_ylabel(r"$y$ [$d$] above the wall")
    ax_n.set_xlabel(r"$\nu$")
    ax_r.set_xlabel(r"$P_{xy}/P_{yy}$ in the bulk (dotted: tan $\theta$)")
    ax_v.legend(fontsize=7)
    fig.suptitle(f"Chute flow at fixed angles, e = {e:g}, d_w = {d_w:g} wall (gaps {wall_gap:g} d): profiles over the second half of "
                 "each run; the exact stress profiles against the force balance P_xy/P_yy = tan(theta)", fontsize=9)
    fig.tight_layout()
    data = pd.concat([t.assign(theta=st["theta"]) for st, t in steady]) if steady else pd.DataFrame()
    _save(fig, path, data, dpi=130)


@_one_at_a_time
def walls(points: pd.DataFrame, path: Path) -> None:
    """The wall study: each design's slip against the criterion it is judged by, realisation
    means with their standard errors. Couette: the bottom wall's |V_static|/U and the top wall's
    lag over U, against U; chute: the base layer's V_x over the surface layer's, against theta."""
    from .analysis.couette import BOTTOM_HOLDS, TOP_GRIPS
    from .analysis.chute import BASE_LOCKS

    fig, axes = plt.subplots(1, 3, figsize=(13, 4.2))
    colours = {d: f"C{k}" for k, d in enumerate(sorted(points.design.unique()))}
    couette = points[points.geometry == "couette"]
    markers = {point: m for point, m in zip(sorted(set(zip(couette.e, couette.P_ext))), "osD^v<>")}
    for (design, e, P), g in couette.groupby(["design", "e", "P_ext"]):
        g = g.sort_values("U")
        style = dict(color=colours[design], marker=markers[(e, P)], ms=4, capsize=2, lw=0.8)
        axes[0].errorbar(g.U, g.bottom_slip.abs(), yerr=g.bottom_slip_err, **style)
        axes[1].errorbar(g.U, g.top_slip, yerr=g.top_slip_err, **style)
    # holds below both bounds: |V_static| < 0.01 U, and < 0.02 (gd)^1/2, which is 0.02/U here
    u = np.geomspace(couette.U.min(), couette.U.max(), 30) if len(couette) else np.array([1.0])
    axes[0].plot(u, np.minimum(BOTTOM_HOLDS[1], BOTTOM_HOLDS[0] / u), color="0.3", ls="--", lw=0.8)
    axes[0].set(xscale="log", yscale="log", xlabel=r"$U$ [$(gd)^{1/2}$]", ylabel=r"$|V_{static}|/U$",
                title="Couette bottom wall: holds below the line", )
    axes[1].axhline(TOP_GRIPS, color="0.3", ls="--", lw=0.8)
    axes[1].set(xscale="log", ylim=(-0.05, 1.1), xlabel=r"$U$ [$(gd)^{1/2}$]",
                ylabel=r"$(U - V_x^{top})/U$", title="Couette top wall: grips below the line")
    chute = points[points.geometry == "chute"]
    for design, g in chute.groupby("design"):
        g = g.sort_values("theta")
        axes[2].errorbar(g.theta, g.base_ratio, yerr=g.base_ratio_err, color=colours[design], marker="o", ms=4,
                         capsize=2, lw=0.8)
    axes[2].axhline(BASE_LOCKS, color="0.3", ls="--", lw=0.8)
    axes[2].set(ylim=(-0.05, 1.1), xlabel=r"$\theta$ [degrees]", ylabel=r"$V_x^{base}/V_x^{surface}$",
                title="chute base: locks below the line (flowing piles)")
    for design, c in colours.items():
        axes[2].plot([], [], color=c, label=design)
    for (e, P), m in markers.items():
        axes[1].plot([], [], color="0.4", marker=m, ls="", label=rf"e = {e:g}, $P_{{ext}}$ = {P:g}")
    axes[2].legend(fontsize=7, loc="upper right")
    axes[1].legend(fontsize=7, loc="upper right")
    for ax in axes:
        ax.title.set_fontsize(9)
    fig.suptitle("Wall designs against the slip criteria (means over realisations, standard errors)", fontsize=10)
    fig.tight_layout()
    _save(fig, path, points, dpi=130)


@_one_at_a_time
def polydisperse(runs: pd.DataFrame, table: pd.DataFrame, profiles: dict, path: Path) -> None:
    """The polydispersity study: at the Fig. 4 point, one realisation's V_x/U, nu and
    P_xx/P_yy against y for each δ (``profiles``: δ -> (profiles.csv, profiles_paper.csv)); the
    wall's P_xy against U; the shear zone's sharpness and the P_xx peak against δ; theta_m and
    theta_r against δ. Means over realisations with their standard errors."""
    fig, axes = plt.subplots(2, 3, figsize=(13, 7.5))
    colours = {d: plt.cm.viridis(k / max(1, len(profiles) - 1) * 0.85) for k, d in enumerate(sorted(profiles))}
    for delta, (profile, smoothed) in sorted(profiles.items()):
        style = dict(color=colours[delta], lw=1, label=rf"$\delta$ = {delta:g}")
        inside, filled = profile[inside_packing(profile.nu)], smoothed[inside_packing(smoothed.nu)]
        U = runs[runs.delta == delta].U.max()
        # a log scale shows the creep; the static crystal's noise (and its sign) sits at the floor
        axes[0, 0].plot(np.clip(inside.V_x / U, 1e-4, None), inside.y, **style)
        axes[0, 1].plot(filled.nu, filled.y, **style)
        axes[0, 2].plot(filled.P_xx / filled.P_yy, filled.y, **style)
    axes[0, 0].set(xscale="log", xlim=(1e-4, 1.5), xlabel=r"$V_x/U$ (floor at $10^{-4}$)", ylabel=r"$y$ [$d$]",
                   title="velocity (one realisation each, Fig. 4 point)")
    axes[0, 1].set(xlabel=r"$\nu$ (smoothed, 0.5 d)", title="area fraction")
    axes[0, 2].set(xlabel=r"$P_{xx}/P_{yy}$ (smoothed, 0.5 d)", title="Fig. 4c: the P_xx peak")
    axes[0, 0].legend(fontsize=8)
    for delta, g in runs.groupby("delta"):
        curve = g.groupby("U").Pxy_top.agg(["mean", "std", "count"]).reset_index()
        err = (curve["std"] / np.sqrt(curve["count"])).fillna(0)
        axes[1, 0].errorbar(curve.U, curve["mean"], yerr=err, color=colours.get(delta, "0.5"), marker="o", ms=4,
                            capsize=2, lw=0.8, label=rf"$\delta$ = {delta:g}")
    axes[1, 0].set(xscale="log", xlabel=r"$U$ [$(gd)^{1/2}$]", ylabel=r"$P_{xy}$ on the top wall [$mg/d$]",
                   title="Fig. 2: the wall's shear stress")
    t = table.sort_values("delta")
    for key, label, marker in (("decay_length", r"$V_x$ decay length [$d$]", "o"),
                               ("nu_width", r"$\nu$ width [$d$]", "s"),
                               ("pxx_enhancement", r"$P_{xx}/P_{yy}$ peak over median $- 1$", "D")):
        if key in t:
            axes[1, 1].errorbar(t.delta, t[key], yerr=t[f"{key}_err"].fillna(0), marker=marker, ms=5, capsize=2,
                                lw=0.8, label=label)
    axes[1, 1].set(xlabel=r"polydispersity $\delta$", title="sharpness of the boundary, and the P_xx peak")
    axes[1, 1].legend(fontsize=8)
    for key, label, marker in (("theta_m", r"$\theta_m$ (raised, rate $\to$ 0)", "^"),
                               ("theta_r", r"$\theta_r$ (fixed angles)", "v")):
        if key in t:
            axes[1, 2].errorbar(t.delta, t[key], yerr=t[f"{key}_err"].fillna(0), marker=marker, ms=6, capsize=3,
                                lw=0.8, label=label)
    axes[1, 2].axhline(paper.THETA_M, color="0.6", ls=":", lw=0.8, label=r"the paper's $\theta_m$ (monodisperse)")
    axes[1, 2].set(xlabel=r"polydispersity $\delta$", ylabel=r"angle [degrees]", title="chute: the two angles")
    axes[1, 2].legend(fontsize=8)
    for ax in axes.flat:
        ax.title.set_fontsize(9)
    fig.suptitle("Grains of unequal size (diameters uniform in [1 - δ, 1 + δ]): e = 0.92; Couette at the Fig. 4 "
                 "point, chute on the touching d_w = 1 wall", fontsize=10)
    fig.tight_layout()
    _save(fig, path, table, dpi=130)
