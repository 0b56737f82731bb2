"""The chute's figures: Fig. 1(c) (a snapshot of the flowing pile) and the profiles of chute flow
at fixed angles."""
from __future__ import annotations

from pathlib import Path

import matplotlib.pyplot as plt
import numpy as np
import pandas as pd

from ... import build
from ...analysis import plotting
from ...rundir import RunDir
from . import analysis as chute


def snapshot(run: RunDir | Path) -> dict:
    """The last frame of a run, for Fig. 1(c): the grains coloured by v_x over the fastest grain's,
    titled with the angle and the height of the surface."""
    run = RunDir.of(run)
    f = plotting.last_frame(run)
    grains = build.is_grain(f["type"])
    scale = float(np.abs(f["vx"][grains]).max())
    title = (f"chute, theta = {run.params.theta_end:g} deg, surface at y = "
             f"{f['xy'][grains, 1].max() - f['bottom']:.1f} d, v_max = {scale:.2g} $(gd)^{{1/2}}$")
    return dict(f, vscale=scale, vlabel=r"$v_x / v_{max}$", title=title)


@plotting.one_at_a_time
def fig1c(run_dirs: list[Path], path: Path) -> None:
    """Fig. 1(c) from the last frames of runs."""
    plotting.snapshots([snapshot(d) for d in run_dirs], path)


@plotting.one_at_a_time
def chute_profiles(run_dirs: list[Path], path: Path, e: float, d_w: float, wall_gap: float, theta: list[float]) -> None:
    """Chute flow at fixed angles ``theta`` on one wall (d_w, wall_gap), one e: V_x against height
    with Bagnold's form, the packing fraction, and P_xy/P_yy against tan(theta) (the force
    balance in the bulk)."""
    steady = []
    for run in map(RunDir, run_dirs):
        s = run.summary()
        if ("moving" in s and s["e"] == e and s["d_w"] == d_w and s["theta"] in theta
                and abs(s["wall_gap"] - wall_gap) < 1e-9):
            steady.append((s, pd.read_csv(run / chute.PROFILES)))
    # a selection that matches no run would draw nothing and say nothing
    missing = sorted(set(theta) - {s["theta"] for s, _ in steady})
    if missing:
        held = ", ".join(f"{s['theta']:g}" for s, _ in steady) or "none"
        raise ValueError(f"figures.chute_profiles: theta = {', '.join(f'{t:g}' for t in missing)} selects no "
                         f"fixed-angle run at e = {e:g}, d_w = {d_w:g}, wall_gap = {wall_gap:g} (those runs hold "
                         f"theta = {held})")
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
    fig.suptitle(f"Chute flow at fixed angles, e = {e:g}, d_w = {d_w:g} wall (gaps {wall_gap:g} d): profiles over the "
                 "second half of "
                 "each run; the exact stress profiles against the force balance P_xy/P_yy = tan(theta)", fontsize=9)
    fig.tight_layout()
    data = pd.concat([t.assign(theta=st["theta"]) for st, t in steady]) if steady else pd.DataFrame()
    plotting.save(fig, path, data, dpi=130)
