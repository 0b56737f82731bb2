"""Figures, laid out for reading rather than for print: what the paper shows, and the checks."""
from __future__ import annotations

import textwrap
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

ENGINE_STYLE = {"lammps": dict(color="C0", marker="o", label="LAMMPS (velocity Verlet)"),
                "reference": dict(color="C3", marker="s", label="reference DEM (Gear)")}


def validation_profiles(profiles: dict[str, dict], path: Path, title: str) -> None:
    """V_x(y) and nu(y) of both engines overlaid, with their error bars."""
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
    fig.savefig(path, dpi=120)
    plt.close(fig)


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
        ax.text(0.02, 0.9, rf"$\dot\gamma_c$ = {g['value']:.2f} ± {g['error']:.2f} $(g/d)^{{1/2}}$, "
                rf"boundary at y = {y_b:.1f} d", transform=ax.transAxes, fontsize=8, va="top")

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
    ax.set_ylim(0, None)
    for a, letter in zip(axes, "abc"):
        a.text(-0.1, 1.0, f"({letter})", transform=a.transAxes, fontsize=10, va="top")
    fig.suptitle(textwrap.fill(title, 90), fontsize=9)
    fig.tight_layout()
    fig.savefig(path, dpi=130)
    plt.close(fig)


def snapshots(frames: list[dict], path: Path) -> None:
    """Figs. 1a/b: instantaneous configurations, disks to scale; the walls grey, the grains
    coloured by V_x/U. Same scale for every panel, so that the dilation shows."""
    from matplotlib.collections import EllipseCollection

    height = max(f["xy"][:, 1].max() + f["d"].max() for f in frames)
    fig, axes = plt.subplots(1, len(frames), figsize=(4.2 * len(frames), 4.2 * height / frames[0]["L"] + 1.0))
    axes = np.atleast_1d(axes)
    for ax, f, letter in zip(axes, frames, "abcdefgh"):
        grain = f["type"] == 1
        for mask, colors in ((~grain, np.where(f["type"][~grain] == 2, "0.55", "0.25")),):
            ax.add_collection(EllipseCollection(f["d"][mask], f["d"][mask], 0, units="xy", offsets=f["xy"][mask],
                                                transOffset=ax.transData, facecolors=colors, edgecolors="none"))
        coll = EllipseCollection(f["d"][grain], f["d"][grain], 0, units="xy", offsets=f["xy"][grain],
                                 transOffset=ax.transData, cmap="viridis", edgecolors="none")
        coll.set_array(f["vx"][grain] / f["U"])
        coll.set_clim(0, 1)
        ax.add_collection(coll)
        ax.set_xlim(0, f["L"])
        ax.set_ylim(-f["d"].max(), height)
        ax.set_aspect("equal")
        ax.set_xticks([])
        ax.set_title(f"({letter}) U = {f['U']:g} $(gd)^{{1/2}}$, h = {f['h']:.1f} d", fontsize=9)
    fig.colorbar(coll, ax=axes.tolist(), label=r"$v_x / U$", shrink=0.6)
    fig.savefig(path, dpi=130)
    plt.close(fig)


def fig4_from_run(run_dir: Path, path: Path) -> None:
    """Fig. 4 from a run that ``granflow analyze`` has reduced."""
    import json

    import pandas as pd

    run_dir = Path(run_dir)
    p = json.loads((run_dir / "params.json").read_text())["params"]
    summary = json.loads((run_dir / "summary.json").read_text())
    title = (f"Fig. 4: U = {p['U']:g} (gd)^1/2, P_ext = {p['P_ext']:g} mg/d, e = {p['e']:g}, d_w/d = {p['d_w']:g}, "
             f"N = {p['N']}; averaged over {summary['averaged_time']:.0f} (d/g)^1/2 of steady shear "
             f"({summary['n_frames']} frames), errors from 10 blocks")
    fig4(pd.read_csv(run_dir / "profiles.csv"), pd.read_csv(run_dir / "profiles_paper.csv"), summary, path, title)


def fig1_from_runs(run_dirs: list[Path], path: Path) -> None:
    """Figs. 1a/b from the last frames of Couette runs."""
    from .analysis.couette import snapshot

    snapshots([snapshot(Path(d)) for d in run_dirs], path)
