"""The Couette cell's figures: Fig. 4 (profiles), Figs. 1(a, b) (snapshots), Fig. 2 (the wall's
shear stress against U), Fig. 5 (flow curves) and mu(I), laid out for reading rather than for
print."""
from __future__ import annotations

import json
import math
import textwrap
from pathlib import Path

import matplotlib.pyplot as plt
import numpy as np
import pandas as pd

from ... import build, paper
from ...analysis import plotting
from ...analysis.profiles import inside_packing
from ...rundir import RunDir
from . import analysis as couette
from . import compare
from .rheology import TABLES, mu_of_I


@plotting.one_at_a_time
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
    # the paper's smoothed bins lead: they are what the rows compare (the P_xx enhancement); the
    # exact profiles, faint, spike at every crystal row
    for comp, color in (("xx", "C2"), ("yy", "C3"), ("xy", "C4")):
        ax.plot(paper.y, paper[f"P_{comp}"], color=color, lw=1.8, label=rf"$P_{{{comp}}}$, the paper's bins")
        ax.fill_between(paper.y, paper[f"P_{comp}"] - paper[f"P_{comp}_err"],
                        paper[f"P_{comp}"] + paper[f"P_{comp}_err"], color=color, **band)
        ax.plot(table.y, table[f"P_{comp}"], color=color, lw=0.6, alpha=0.35,
                label=rf"$P_{{{comp}}}$ exact (line integral)")
    ax.set_ylabel(r"$P$ [$mg/d$]")
    ax.set_xlabel(r"$y$ [$d$] (bottom wall at 0)")
    ax.legend(fontsize=7, ncol=2, loc="upper right")
    ax.set_xlim(-0.5, y_max)
    # the exact P_xx spikes at every crystal row (to several times the smoothed values): the axis
    # follows the smoothed profiles, so that P_yy and P_xy keep their shape, and the spikes are cut
    smooth_top = np.nanmax([paper[f"P_{c}"].max() for c in ("xx", "yy", "xy")])
    ax.set_ylim(0, 1.4 * smooth_top)
    cut = np.nanmax([table[f"P_{c}"].max() for c in ("xx", "yy", "xy")])
    if cut > 1.4 * smooth_top:
        ax.set_title(f"the axis follows the paper's bins, which the summary compares: the exact profiles are cut "
                     f"(they reach {cut:.0f})", fontsize=7, loc="right")
    for a, letter in zip(axes, "abc"):
        a.text(-0.1, 1.0, f"({letter})", transform=a.transAxes, fontsize=10, va="top")
    fig.suptitle(textwrap.fill(title, 90), fontsize=9)
    fig.tight_layout()
    smoothed = paper.rename(columns={c: f"{c}_paper_bins" for c in paper.columns if c != "y"})
    data = pd.merge_asof(table.sort_values("y"), smoothed.sort_values("y"), on="y", direction="nearest")
    plotting.save(fig, path, data, dpi=130)


@plotting.one_at_a_time
def fig4_from_run(run_dir: Path, path: Path) -> None:
    """Fig. 4 from a run that ``granflow analyze`` has reduced."""
    run = RunDir(run_dir)
    p = run.params
    summary = run.summary()
    title = (f"Fig. 4: U = {p.U:g} (gd)^1/2, P_ext = {p.P_ext:g} mg/d, e = {p.e:g}, d_w/d = {p.d_w:g}, "
             f"N = {p.N}; averaged over {summary['averaged_time']:.0f} (d/g)^1/2 of steady shear "
             f"({summary['n_frames']} frames), errors from 10 blocks")
    fig4(pd.read_csv(run.output("profiles")), pd.read_csv(run.output("profiles_paper")), summary, path, title)


def snapshot(run: RunDir | Path) -> dict:
    """The last frame of a run, for Figs. 1(a, b): the grains coloured by v_x/U, titled with U
    and the wall spacing h."""
    run = RunDir.of(run)
    f = plotting.last_frame(run)
    h = f["xy"][f["type"] == build.TOP_WALL, 1].mean() - f["bottom"]
    return dict(f, vscale=run.params.U, vlabel=r"$v_x / U$",
                title=f"U = {run.params.U:g} $(gd)^{{1/2}}$, h = {h:.1f} d")


@plotting.one_at_a_time
def fig1_from_runs(run_dirs: list[Path], path: Path) -> None:
    """Figs. 1(a, b) from the last frames of runs."""
    plotting.snapshots([snapshot(d) for d in run_dirs], path)


@plotting.one_at_a_time
def fig2(tables_dir: Path, path: Path) -> None:
    """Fig. 2: the wall's steady shear stress against U, one curve per (e, P_ext), with errors;
    the gamma_dot^2 (Bagnold) growth that a cell without dilation would show, for contrast."""
    t = pd.read_csv(Path(tables_dir) / TABLES["stress"])
    summary = json.loads((Path(tables_dir) / TABLES["summary"]).read_text())
    fig, ax = plt.subplots(figsize=(7, 5))
    top = t.Pxy_top.max() + t.Pxy_top_err.max()
    walls, loads = sorted(t.d_w.unique()), sorted(t.P_ext.unique())
    markers = dict(zip(sorted(t.e.unique()), "osD^v"))
    for k, ((e, P, d_w), c) in enumerate(t.groupby(["e", "P_ext", "d_w"])):
        c = c.sort_values("U")
        wall = rf", $d_w/d$ = {d_w:g}" if len(walls) > 1 else ""
        ax.errorbar(c.U, c.Pxy_top, yerr=c.Pxy_top_err, marker=markers[e], ms=5, capsize=2, lw=1, color=f"C{k}",
                    mfc=f"C{k}" if P == loads[-1] else "white", label=rf"e = {e:g}, $P_{{ext}}$ = {P:g} mg/d{wall}")
        failed = c[[not all(ok for _, ok in compare.walls(r)) for r in c.itertuples()]]
        ax.plot(failed.U, failed.Pxy_top, "x", ms=9, mew=1.4, color="0.15", zorder=5)
        for s in summary["curves"]:
            if (s["e"], s["P_ext"], s["d_w"]) == (e, P, d_w):
                # the U^2 guide, up to where it leaves the axes
                u = np.linspace(s["U_lo"], min(s["U_hi"], s["U_lo"] * np.sqrt(1.4 * top / s["plateau"])), 30)
                ax.plot(u, s["plateau"] * (u / s["U_lo"]) ** 2, color=f"C{k}", ls=":", lw=0.8)
    ax.plot([], [], color="0.4", ls=":", lw=0.8,
            label=r"$\propto U^2$ from the plateau at the upper half's lowest U (no dilation)")
    ax.plot([], [], "x", ms=9, mew=1.4, color="0.15",
            label="a wall slips or a run is not steady there (not compared)")
    ax.set_xscale("log")
    ax.set_xlabel(r"$U$ [$(gd)^{1/2}$]")
    ax.set_ylabel(r"$P_{xy}$ on the top wall [$mg/d$]")
    ax.set_ylim(0, 1.4 * top)
    ax.legend(fontsize=8, loc="upper left")
    grains = ", ".join(f"{n:g}" for n in sorted(t.N.unique()))
    ax.set_title(rf"Fig. 2: shear stress against U, $d_w/d$ = {', '.join(f'{w:g}' for w in walls)}, {grains} grains "
                 "(constant-U ensemble)", fontsize=9)
    fig.tight_layout()
    columns = ["e", "P_ext", "d_w", "U", "Pxy_top", "Pxy_top_err", "n_realisations", "Pxy_top_err_from"]
    data = t[columns].assign(compared=[all(ok for _, ok in compare.walls(r)) for r in t.itertuples()])
    plotting.save(fig, path, data, dpi=130)


@plotting.one_at_a_time
def fig5(tables_dir: Path, path: Path, theta_m: tuple[float, float] | None = None) -> None:
    """Fig. 5: P_xy against the local shear rate at fixed local P_yy, e = paper.FIG5_E, with the static
    yield P_xy = P_yy tan(theta_m) at gamma_dot = 0: ``theta_m`` is ours (value, error) from the
    chute, or the paper's 32 degrees in a profile without one, as the legend says."""
    t = pd.read_csv(Path(tables_dir) / TABLES["flow"])
    (angle, angle_err), whose = (theta_m, "ours, from the chute") if theta_m else (
        (paper.THETA_M, paper.THETA_M_ERR), "the paper's: no chute in this profile")
    fig, ax = plt.subplots(figsize=(7, 5))
    for k, target in enumerate(paper.FIG5_P_YY):
        c = t[t.P_yy_target == target].sort_values("gamma_dot")
        # the horizontal bars are the spread of gamma_dot over the band's bins, not an error: thin
        ax.errorbar(c.gamma_dot, c.P_xy, xerr=c.gamma_dot_spread, fmt="none", elinewidth=0.6, alpha=0.35,
                    color=f"C{k}")
        ax.errorbar(c.gamma_dot, c.P_xy, yerr=c.P_xy_err, fmt="o", ms=4, capsize=2, color=f"C{k}",
                    label=rf"$P_{{yy}}$ = {target:g} ± 1 mg/d")
        yield_ = target * np.tan(np.radians(angle))
        spread = target * (np.tan(np.radians(angle + angle_err)) - np.tan(np.radians(angle - angle_err))) / 2
        ax.errorbar([0], [yield_], yerr=[spread], marker="*", ms=12, color=f"C{k}", ls="none", capsize=3)
    ax.plot([], [], marker="*", ms=10, color="0.4", ls="none",
            label=rf"static yield $P_{{yy}}\tan\theta_m$, $\theta_m$ = {angle:.1f} ± {angle_err:.1f}° ({whose})")
    ax.set_xlabel(r"local $\dot\gamma$ [$(g/d)^{1/2}$]")
    ax.set_ylabel(r"local $P_{xy}$ [$mg/d$]")
    ax.set_xlim(-0.1, None)
    ax.set_ylim(0, None)
    ax.legend(fontsize=8)
    ax.set_title(f"Fig. 5: flow curves at fixed local normal stress, e = {paper.FIG5_E:g}\n(light horizontal bars: "
                 "the spread of the local shear rate over the band)", fontsize=8)
    fig.tight_layout()
    plotting.save(fig, path, t, dpi=130)


@plotting.one_at_a_time
def fig_mu_I(tables_dir: Path, path: Path) -> None:
    """mu = P_xy/P_yy against the inertial number for every flowing bin of every run, and the
    fit mu(I) = mu_s + (mu_2 - mu_s)/(1 + I_0/I)."""
    pts = pd.read_csv(Path(tables_dir) / TABLES["points"])
    fit = json.loads((Path(tables_dir) / TABLES["summary"]).read_text())["mu_I_fit"]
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
    plotting.save(fig, path, pts, dpi=130)


@plotting.one_at_a_time
def stress_figures(tables_dir: Path, fig2_path: Path, fig5_path: Path, mu_i_path: Path,
                   theta_m: tuple[float, float] | None = None) -> None:
    """Figs. 2 and 5 and mu(I), from the tables of ``rheology.write_tables``; ``theta_m``: the
    chute's, for Fig. 5's static yield."""
    fig2(tables_dir, fig2_path)
    fig5(tables_dir, fig5_path, theta_m)
    fig_mu_I(tables_dir, mu_i_path)
