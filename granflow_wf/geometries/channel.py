"""A vertical channel (Poiseuille) flow: grains fall along the periodic x under gravity between two
rigid walls of frozen grains, at y = 0 and y = H.

Not in the paper: the example of a geometry added the way docs/extending.md tells, with this
module, templates/channel.lmp.j2 and config entries, and no other file changed.

In a steady flow nothing accelerates, so the two walls together carry the grains' whole weight
along x: P_xy on the bottom wall plus P_xy on the top wall equals N m g / L. ``analyze`` tests
that, and gives the velocity profile across the channel and the stress profiles, which carry
the same momentum balance plane by plane.
"""
from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any, ClassVar

import numpy as np
import pandas as pd

from .. import atomic, build, model
from ..params import ParamError, Walls, _f


@dataclass(frozen=True)
class Channel(Walls):
    """A vertical channel: gravity along the periodic x between two fixed rough walls H apart."""

    geometry: ClassVar[str] = "channel"
    name_keys: ClassVar[tuple[str, ...]] = ("e", "H")
    # the grains rest between the walls, without gravity, before the flow: runs that differ in
    # the flow's length alone share that packing
    PROTOCOL: ClassVar[dict[str, Any]] = {"t_run": 0.0}
    packing_keys: ClassVar[tuple[str, ...]] = ("N",)
    #: per window: the grains' mean V_x and kinetic energy, and their stresses on both walls
    SERIES: ClassVar[tuple[str, ...]] = ("channel.dat",)
    OUTPUTS: ClassVar[tuple[str, ...]] = ("channel.json", "channel_profiles.csv", "channel.png")

    H: float = _f(40.0, "spacing of the two walls' centre lines", lo=0.0, lo_open=True, unit="d")
    t_settle: float = _f(1.0, "rest between the walls, without gravity, before the flow", lo=0.0,
                         unit="(d/g)^1/2")
    t_run: float = _f(50.0, "time with gravity along x (0: rest only)", lo=0.0, unit="(d/g)^1/2")

    def __post_init__(self):
        super().__post_init__()
        packed = build.cell(self, top=True).info["y_top0"]
        if self.H < packed:
            raise ParamError(f"H = {self.H:g} is not allowed: the {self.N} grains' triangular array needs the "
                             f"walls at least {packed:.3g} d apart (N = {self.N}, L = {self.L:g}, d_w = {self.d_w:g})")

    def configuration(self) -> build.Configuration:
        """The packed cell (build.cell), its top wall moved up to y = H: the grains start as a
        crystal on the bottom wall and spread across the channel as they fall."""
        c = build.cell(self, top=True)
        c.x[c.type == build.TOP_WALL, 1] = self.H
        c.info.update(y_top0=self.H, y_max=self.H + self.d_w)
        c.box = (c.box[0], c.box[1], c.box[2], self.H + self.d_w)
        return c

    def species(self) -> dict[int, dict]:
        return build.species(("bottom wall", self.d_w, model.M), ("top wall", self.d_w, model.M, "fixed"),
                             grain=self.grain_sizes)

    def derived(self) -> dict[str, Any]:
        out = super().derived()
        out.update(run_steps=self.steps(self.t_run) if self.t_run > 0 else 0, t_flow0=out["settle_steps"] * self.dt)
        return out

    @classmethod
    def analyze(cls, run) -> dict:
        """The steady flow's momentum balance on the walls, and the profiles across the channel."""
        summary, table = balance(run)
        numbers, profiles, figure = cls.OUTPUTS
        atomic.to_csv(table, run / profiles)
        atomic.write_json(run / numbers, summary)
        plot(summary, table, run / figure)
        return summary

    @classmethod
    def headline(cls, s: dict) -> str:
        return (f"steady from t = {s['t_steady']:.1f}: V_x = {s['Vx_mean']:.3g} (slope {s['Vx_slope']:+.2g} ± "
                f"{s['Vx_slope_err']:.2g}); the walls carry {s['walls_Pxy']:.4g} ± {s['walls_Pxy_err']:.2g} mg/d "
                f"of the weight {s['weight']:.4g} mg/d ({s['balance_z']:+.1f} σ)")


def balance(run) -> tuple[dict, pd.DataFrame]:
    """The flow after its transient (MSER on V_x): is it steady (the slope of V_x(t), with its
    error), do the walls carry the weight (their P_xy against N m g / L, with block errors),
    and the profiles of nu, V_x and the stresses across the channel."""
    from ..analysis import stats
    from ..analysis.profiles import PlanarProfiles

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


def plot(summary: dict, table: pd.DataFrame, path) -> None:
    """V_x and nu across the channel, and the shear stress against the weight that each plane
    carries: in a steady flow P_xy(y) falls by the weight of the grains between two planes."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, (ax_v, ax_n, ax_p) = plt.subplots(1, 3, figsize=(11, 4.5), sharey=True)
    ok = table.V_x.notna()
    ax_v.errorbar(table.V_x[ok], table.y[ok], xerr=table.V_x_err[ok], color="C0", lw=1, capsize=1)
    ax_n.plot(table.nu, table.y, color="k", lw=1)
    ax_p.errorbar(table.P_xy, table.y, xerr=table.P_xy_err, color="C4", lw=1, capsize=1, label="$P_{xy}$ (exact)")
    from ..analysis.couette import RHO_GRAIN

    # the weight per area of the grains below each plane, from the profile: P_xy falls by it
    below = np.concatenate([[0.0], np.cumsum(table.nu.to_numpy()[:-1] * np.diff(table.y))]) * RHO_GRAIN * model.G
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
