"""The vertical channel's analysis: the steady flow's momentum balance on the walls (the two walls
together carry the grains' whole weight along x, N m g / L), and the profiles across the channel,
which carry the same balance plane by plane."""
from __future__ import annotations

import math

import matplotlib.pyplot as plt
import numpy as np
import pandas as pd

from ... import atomic, model
from ...analysis import plotting, stats
from ...analysis.profiles import PlanarProfiles


def write(run) -> dict:
    """``granflow analyze``: the momentum balance (channel.json), the profiles
    (channel_profiles.csv) and the figure (channel.png)."""
    summary, table = balance(run)
    atomic.to_csv(table, run.output("profiles"))
    atomic.write_json(run.output("summary"), summary)
    plot(summary, table, run.output("figure"))
    return summary


def headline(s: dict) -> str:
    """The line ``granflow analyze`` prints: the flow and the walls' share of the weight."""
    return (f"steady from t = {s['t_steady']:.1f}: V_x = {s['Vx_mean']:.3g} (slope {s['Vx_slope']:+.2g} ± "
            f"{s['Vx_slope_err']:.2g}); the walls carry {s['walls_Pxy']:.4g} ± {s['walls_Pxy_err']:.2g} mg/d "
            f"of the weight {s['weight']:.4g} mg/d ({s['balance_z']:+.1f} σ)")


def balance(run) -> tuple[dict, pd.DataFrame]:
    """The flow after its transient (MSER on V_x): is it steady (the slope of V_x(t), with its
    error), do the walls carry the weight (their P_xy against N m g / L, with block errors),
    and the profiles of nu, V_x and the stresses across the channel."""
    p, d = run.params, run.derived
    s = run.series()
    flow = s[s.t > d["t_flow0"]].reset_index(drop=True)
    t_steady = float(flow.t.iloc[stats.mser_start(flow.Vx.to_numpy())])
    steady = flow[flow.t > t_steady]
    slope, cov = np.polyfit(steady.t, steady.Vx, 1, cov=True)
    walls, walls_err = (float(x) for x in stats.mean_sem((steady.Pxy_bottom + steady.Pxy_top).to_numpy()))
    weight = p.N * model.M * model.G / p.L
    first = int(np.searchsorted(run.frame_steps() * p.dt, t_steady))
    prof = PlanarProfiles(run.universe()).run(start=first).results
    table = pd.DataFrame({k: prof[k] for k in ("y", "nu", "nu_err", "V_x", "V_x_err", "P_xy", "P_xy_err",
                                               "P_yy", "P_yy_err", "P_xx", "P_xx_err")})
    summary = dict(run=run.dir.name, e=p.e, H=p.H, N=p.N, L=p.L, t_steady=t_steady,
                   t_averaged=float(steady.t.iloc[-1] - t_steady), n_frames=int(prof.n_frames),
                   Vx_mean=float(steady.Vx.mean()), Vx_slope=float(slope[0]), Vx_slope_err=float(math.sqrt(cov[0, 0])),
                   weight=weight, walls_Pxy=walls, walls_Pxy_err=walls_err,
                   Pxy_bottom=float(steady.Pxy_bottom.mean()), Pxy_top=float(steady.Pxy_top.mean()),
                   balance_z=(walls - weight) / walls_err if walls_err > 0 else math.nan)
    return summary, table


@plotting.one_at_a_time
def plot(summary: dict, table: pd.DataFrame, path) -> None:
    """V_x and nu across the channel, and the shear stress against the weight that each plane
    carries: in a steady flow P_xy(y) falls by the weight of the grains between two planes."""
    fig, (ax_v, ax_n, ax_p) = plt.subplots(1, 3, figsize=(11, 4.5), sharey=True)
    ok = table.V_x.notna()
    ax_v.errorbar(table.V_x[ok], table.y[ok], xerr=table.V_x_err[ok], color="C0", lw=1, capsize=1)
    ax_n.plot(table.nu, table.y, color="k", lw=1)
    ax_p.errorbar(table.P_xy, table.y, xerr=table.P_xy_err, color="C4", lw=1, capsize=1, label="$P_{xy}$ (exact)")
    # the weight per area of the grains below each plane, from the profile: P_xy falls by it
    below = np.concatenate([[0.0], np.cumsum(table.nu.to_numpy()[:-1] * np.diff(table.y))]) * model.RHO_GRAIN * model.G
    ax_p.plot(summary["Pxy_bottom"] - below, table.y, color="0.4", ls="--", lw=1,
              label="bottom wall's $P_{xy}$ less the weight below")
    ax_v.set_xlabel(r"$V_x$ [$(gd)^{1/2}$]")
    ax_n.set_xlabel(r"$\nu$")
    ax_p.set_xlabel(r"$P_{xy}$ [$mg/d$]")
    ax_v.set_ylabel(r"$y$ [$d$] (bottom wall at 0)")
    ax_p.legend(fontsize=7)
    fig.suptitle(f"Vertical channel, e = {summary['e']:g}, H = {summary['H']:g} d, N = {summary['N']}: steady from "
                 f"t = {summary['t_steady']:.1f}; the walls carry {summary['walls_Pxy']:.3g} ± "
                 f"{summary['walls_Pxy_err']:.2g} of the weight {summary['weight']:.3g} mg/d", fontsize=9)
    fig.tight_layout()
    atomic.savefig(fig, path, dpi=120)
    plt.close(fig)
