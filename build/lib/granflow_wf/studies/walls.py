"""The wall study: does a wall design hold, grip and lock, by slip criteria alone?

Eq. (1) has no static friction, so only the wall grains' geometry can hold a crystal on a wall.
Each design (the wall grains' diameter d_w, the gap between them, a seeded jitter along x and
offset along y; a top wall of its own; a pre-shear that prepares the packing) runs at Couette
state points and chute angles, in independent realisations.
A design is judged on slip, never on whether the paper's numbers come out:

- the bottom wall holds: the static assembly's |V_static| < 0.02 (gd)^1/2 and < 0.01 U
  (``couette.bottom_holds``);
- the top wall grips: the grains beside it lag behind U by less than 0.3 U
  (``couette.top_grips``); at small U this says that the slip sits inside the grains, not at
  the wall;
- the chute base locks: the base layer (the two layers on the wall) moves at less than
  ``chute.BASE_LOCKS`` of the surface layer, or, where the pile has stopped, at less than 0.02
  (``chute.base_locks``).
"""
from __future__ import annotations

from pathlib import Path

import matplotlib.pyplot as plt
import numpy as np
import pandas as pd

from .. import atomic
from ..analysis import plotting
from ..analysis.stats import over_realisations
from ..geometries.chute.analysis import BASE_LOCKS, base_layer
from ..geometries.couette.analysis import BOTTOM_HOLDS, TOP_GRIPS, bottom_holds, top_grips
from ..rundir import RunDir

#: the study's table (a row a design at a state point)
TABLE = "walls.csv"

#: what tells two designs apart: the bottom wall's; the top wall's, and the pre-shear that
#: prepares the packing. A chute's base is its design's bottom wall: its runs count with the
#: cells whose top wall is the bottom one's, without a pre-shear
DESIGN = ["d_w", "wall_gap", "wall_jitter", "wall_offset", "top_d_w", "top_wall_gap", "top_layers", "U_pre", "t_pre"]


def design_label(row) -> str:
    label = f"d_w = {row['d_w']:g}, gap {row['wall_gap']:.2g}"
    if row["wall_jitter"]:
        label += f", jitter ±{row['wall_jitter']:g}"
    if row["wall_offset"]:
        label += f", offset ±{row['wall_offset']:g}"
    top = (row["top_d_w"], row["top_wall_gap"], row["top_layers"])
    if top != (row["d_w"], row["wall_gap"], 1):
        label += f"; top d_w = {top[0]:g}, gap {top[1]:.2g}" + (f", {top[2]} layers" if top[2] > 1 else "")
    if row["t_pre"]:
        label += f"; pre-sheared at U = {row['U_pre']:g} for {row['t_pre']:g}"
    return label


def run_row(run_dir: Path) -> dict:
    """One run of the wall study: its design, state point and slips."""
    run = RunDir(run_dir)
    p = run.params
    geometry = run.geometry.geometry
    row = dict(run=run.dir.name, geometry=geometry, seed=p.seed, e=p.e, d_w=p.d_w,
               wall_gap=run.derived["wall_gap"], wall_jitter=p.wall_jitter, wall_offset=p.wall_offset,
               top_d_w=p.d_w, top_wall_gap=run.derived["wall_gap"], top_layers=1, U_pre=0.0, t_pre=0.0)
    if geometry == "couette":
        top_d_w, _, _, layers = p.row(1)
        row.update(top_d_w=top_d_w, top_wall_gap=run.derived["top_wall_gap"], top_layers=layers,
                   U_pre=p.U_pre, t_pre=p.t_pre)
        s = run.summary()
        U, v_static, top_slip = p.U, s["V_static"]["value"], s["top_slip"]["value"]
        row.update(P_ext=p.P_ext, U=U, bottom_slip=v_static / U, top_slip=top_slip / U,
                   holds=bottom_holds(v_static, U), grips=top_grips(top_slip, U))
    else:
        c = run.summary()
        base = base_layer(c)
        row.update(theta=c["theta"], V_base=base["V_base"], V_surface=base["V_surface"],
                   base_ratio=base["base_ratio"], locks=base["base_locks"])
    row["design"] = design_label(row)
    return row


def tables(run_dirs: list[Path]) -> tuple[pd.DataFrame, pd.DataFrame, pd.DataFrame]:
    """(runs, state points, designs): every run; each design at each state point over its
    realisations (mean and standard error of the slips, how many held); each design's verdict."""
    runs = pd.DataFrame([run_row(Path(d)) for d in run_dirs])
    points = []
    for geometry, point in (("couette", ["e", "P_ext", "U"]), ("chute", ["e", "theta"])):
        sub = runs[runs.geometry == geometry] if len(runs) else runs
        for key, g in sub.groupby(["design", *DESIGN, *point], sort=True):
            row = dict(zip(["design", *DESIGN, *point], key), geometry=geometry, realisations=len(g))
            checks = ("bottom_slip", "top_slip") if geometry == "couette" else ("base_ratio",)
            for name in checks:
                row[name], row[f"{name}_err"] = over_realisations(g[name])
            for crit in (("holds", "grips") if geometry == "couette" else ("locks",)):
                row[crit] = f"{int(g[crit].sum())}/{len(g)}"
            points.append(row)
    points = pd.DataFrame(points)
    designs = []
    for key, g in runs.groupby(["design", *DESIGN], sort=True):
        row = dict(zip(["design", *DESIGN], key))
        for crit, geometry in (("holds", "couette"), ("grips", "couette"), ("locks", "chute")):
            sub = g[g.geometry == geometry]
            row[crit] = f"{int(sub[crit].sum())}/{len(sub)}" if len(sub) else ""
        judged = [g[g.geometry == geo][crit] for crit, geo in (("holds", "couette"), ("grips", "couette"),
                                                                ("locks", "chute"))]
        row["passes"] = bool(all(j.all() for j in judged if len(j)))
        designs.append(row)
    return runs, points, pd.DataFrame(designs)


def write(run_dirs: list[Path], table: Path, figure: Path) -> pd.DataFrame:
    """tables/walls.csv (state points), walls_runs.csv and walls_designs.csv beside it, and the figure."""
    runs, points, designs = tables(run_dirs)
    table = Path(table)
    atomic.to_csv(points, table)
    atomic.to_csv(runs, table.with_name(table.stem + "_runs.csv"))
    atomic.to_csv(designs, table.with_name(table.stem + "_designs.csv"))
    draw(points, figure)
    return designs


@plotting.one_at_a_time
def draw(points: pd.DataFrame, path: Path) -> None:
    """The wall study: each design's slip against the criterion it is judged by, realisation
    means with their standard errors. Couette: the bottom wall's |V_static|/U and the top wall's
    lag over U, against U; chute: the base layer's V_x over the surface layer's, against theta."""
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
    plotting.save(fig, path, points, dpi=130)
