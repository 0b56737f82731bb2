"""The rotating drum's analysis: the free surface's angle, frame by frame, and its mean in steady
rotation (the dynamic angle of repose); and the torque balance about the axis.

The series (drum.dat) holds, per window: the drum's angle, the grains' centre-of-mass angle about
the axis, the torque of the grains on the drum (from the wall grains' forces, T_drum, and their
own torques about their centres, T_spin), gravity's torque on the grains and their angular
momentum L_z about the axis. Newton's second law for the grains about the axis is

    dL_z/dt = -(T_drum + T_spin) + T_gravity,

and in steady rotation L_z does not grow, so the drum's torque on the grains balances
gravity's on average.

**The surface.** In each frame, the grains that belong to the pile (two or more grains within
touching reach: a grain in flight over it has none or one) are binned into columns one grain
wide along x; the top of the highest grain in each column traces the free surface. A straight
line through the middle SURFACE_SPAN of it (its ends bend along the drum's wall) gives the
surface's angle. This measures the surface itself, where the grains flow, and works at any
fill; the principal axis of the pile's positions, reported beside it as a check, is the
surface's direction only for a flat surface on a circular segment, and it weighs the whole pile
rather than the surface.
"""
from __future__ import annotations

import math

import matplotlib.pyplot as plt
import numpy as np
import pandas as pd
from matplotlib.collections import EllipseCollection
from scipy.spatial import cKDTree

from ... import atomic, build
from ...analysis import plotting, stats
from ...rundir import RunDir

#: the width of the surface's columns, in grain diameters of the largest grain
SURFACE_BIN = 1.0
#: the middle fraction of the surface's extent along x that the line is fitted through
SURFACE_SPAN = 0.6
#: a grain belongs to the pile when this many other grains are within touching reach
PILE_NEIGHBOURS = 2
#: touching reach: centres within this many times the sum of radii (Eq. (1)'s overlaps are
#: well below 1% of d; a grain resting in the pile touches its neighbours, one in flight does not)
REACH = 1.05
#: the fewest columns that a surface is fitted through
MIN_COLUMNS = 3


def write(run: RunDir) -> dict:
    """``granflow analyze``: drum.json, the surface's angle frame by frame (drum_surface.csv)
    and the figure drum.png (with drum.csv, the data it draws)."""
    run = RunDir.of(run)
    summary, surface, series = analyze(run)
    atomic.to_csv(surface, run.output("surface"))
    atomic.write_json(run.output("summary"), summary)
    plot(run, summary, surface, series, run.output("figure"))
    return summary


def headline(s: dict) -> str:
    """The line ``granflow analyze`` prints: the angle of repose and the torque balance."""
    return (f"steady from t = {s['t_steady']:.1f}: the surface stands at {s['angle']:.2f} ± {s['angle_err']:.2f} "
            f"degrees (principal axis {s['angle_principal']:.2f}); the drum's torque on the grains "
            f"{s['T_drum_on_grains']:.4g} ± {s['T_drum_on_grains_err']:.2g} against gravity's "
            f"{s['T_gravity']:.4g} ± {s['T_gravity_err']:.2g}; balance {s['balance']:+.3g} ± {s['balance_err']:.2g} "
            f"(t = {s['balance_t']:+.2f}, {s['balance_dof']} dof)")


# ---- the surface -----------------------------------------------------------------------------
def pile(xy: np.ndarray, d: np.ndarray) -> np.ndarray:
    """Which grains belong to the pile: PILE_NEIGHBOURS or more grains within touching reach."""
    pairs = cKDTree(xy).query_pairs(r=REACH * d.max(), output_type="ndarray")
    i, j = pairs.T if len(pairs) else (np.zeros(0, int), np.zeros(0, int))
    touching = np.hypot(*(xy[i] - xy[j]).T) <= REACH * (d[i] + d[j]) / 2
    counts = np.bincount(np.concatenate([i[touching], j[touching]]), minlength=len(xy))
    return counts >= PILE_NEIGHBOURS


def surface_line(xy: np.ndarray, d: np.ndarray) -> tuple[float, float, np.ndarray]:
    """The free surface of one frame's grains: the slope and intercept of a straight line
    through the tops of the middle SURFACE_SPAN of its columns, and those tops (x, y). NaN
    where too few columns are left (or no grain is in the pile: a frame of a drum still filling)."""
    if len(d) == 0:
        return math.nan, math.nan, np.empty((0, 2))
    width = SURFACE_BIN * d.max()
    column = np.floor(xy[:, 0] / width).astype(int)
    top = xy[:, 1] + d / 2
    tops = pd.DataFrame(dict(column=column, x=xy[:, 0], top=top)).sort_values("top").groupby("column").last()
    lo, hi = tops.x.min(), tops.x.max()
    middle = tops[(tops.x - (lo + hi) / 2).abs() <= SURFACE_SPAN * (hi - lo) / 2]
    if len(middle) < MIN_COLUMNS:
        return math.nan, math.nan, middle[["x", "top"]].to_numpy()
    slope, intercept = np.polyfit(middle.x, middle.top, 1)
    return float(slope), float(intercept), middle[["x", "top"]].to_numpy()


def principal_angle(xy: np.ndarray) -> float:
    """The angle (radians, in (-pi/2, pi/2]) of the major principal axis of the positions."""
    w, v = np.linalg.eigh(np.cov(xy.T))
    ax, ay = v[:, np.argmax(w)]
    angle = math.atan2(ay, ax)
    return angle - math.pi if angle > math.pi / 2 else angle + math.pi if angle <= -math.pi / 2 else angle


def surface(run: RunDir) -> pd.DataFrame:
    """The surface's angle in every frame of the dump, in degrees: positive when the surface
    rises the way the drum's bottom moves (along +x for omega > 0), as a pile dragged up by the
    wall does; and the principal axis's angle, by the same sign."""
    p = run.params
    sense = -1.0 if p.omega < 0 else 1.0
    u = run.universe()
    grain = build.is_grain(u.atoms.types.astype(int))
    centre = np.array([run.layout["xc"], run.layout["yc"]])
    rows = []
    for ts in u.trajectory:
        xy = u.atoms.positions[grain, :2].astype(float) + run.origin - centre
        d = 2 * ts.data["radius"][grain].astype(float)
        inside = pile(xy, d)
        slope, intercept, tops = surface_line(xy[inside], d[inside])
        rows.append(dict(step=int(ts.data["step"]), t=float(ts.data["time"]),
                         angle=sense * math.degrees(math.atan(slope)),
                         angle_principal=sense * math.degrees(principal_angle(xy[inside])),
                         intercept=intercept, columns=len(tops), pile=int(inside.sum())))
    return pd.DataFrame(rows)


# ---- the torque balance ----------------------------------------------------------------------
def torque_balance(series: pd.DataFrame, n_blocks: int = stats.N_BLOCKS) -> dict:
    """The torques about the axis over the steady windows of the series, each mean with its
    error from ``n_blocks`` blocks, and the balance: in each block, the drum's torque on the
    grains plus gravity's, less the growth of L_z across the block (from the window before it to
    its last window, whose means are taken over the same samples as the torques'). Its mean over
    the blocks is zero when Newton's law holds; its error comes from their spread, with
    n_blocks - 1 degrees of freedom. Without T_spin (the wall grains' own torques) the same
    balance is reported too: it shows what the drum's torque would miss."""
    on_grains = -(series.T_drum + series.T_spin).to_numpy()
    gravity = series.T_gravity.to_numpy()
    L, t = series.L_z.to_numpy(), series.t.to_numpy()
    size = (len(series) - 1) // n_blocks
    if size < 1:
        raise stats.TooShort(f"{len(series)} windows cannot fill {n_blocks} blocks")
    edges = 1 + size * np.arange(n_blocks + 1)  # block b: windows edges[b] .. edges[b + 1] - 1

    def per_block(x):
        return np.array([x[a:b].mean() for a, b in zip(edges[:-1], edges[1:], strict=True)])

    growth = np.array([(L[b - 1] - L[a - 1]) / (t[b - 1] - t[a - 1])
                       for a, b in zip(edges[:-1], edges[1:], strict=True)])
    residual = per_block(on_grains + gravity) - growth
    no_spin = per_block(-series.T_drum.to_numpy() + gravity) - growth

    def mean_err(x):
        return float(x.mean()), float(x.std(ddof=1) / math.sqrt(len(x)))

    out = {}
    for name, x in (("T_drum_on_grains", per_block(on_grains)), ("T_spin", per_block(-series.T_spin.to_numpy())),
                    ("T_gravity", per_block(gravity)), ("dL_dt", growth), ("sum", per_block(on_grains + gravity)),
                    ("balance", residual), ("balance_no_spin", no_spin)):
        out[name], out[f"{name}_err"] = mean_err(x)
    out.update(balance_t=out["balance"] / out["balance_err"], balance_no_spin_t=out["balance_no_spin"]
               / out["balance_no_spin_err"], sum_t=out["sum"] / out["sum_err"], balance_dof=n_blocks - 1,
               blocks=n_blocks, block_time=float(t[edges[1] - 1] - t[edges[0] - 1]))
    return out


def analyze(run: RunDir) -> tuple[dict, pd.DataFrame, pd.DataFrame]:
    """The steady state (after the transient of both the grains' centre-of-mass angle in the
    series and the surface's angle in the frames, by MSER), the surface's mean angle there
    with its error from its correlation time (and from blocks), and the torque balance."""
    p, d = run.params, run.derived
    s = run.series()
    turning = s[s.step > d["settle_steps"]].reset_index(drop=True)
    frames = surface(run)
    fitted = frames[frames.angle.notna()].reset_index(drop=True)
    t_series = float(turning.t.iloc[stats.mser_start(turning.theta_cm.to_numpy())])
    t_frames = float(fitted.t.iloc[stats.mser_start(fitted.angle.to_numpy())])
    t_steady = max(t_series, t_frames)
    steady_frames = fitted[fitted.t >= t_steady]
    angle = stats.correlated_sem(steady_frames.angle.to_numpy())
    angle_blocks = stats.mean_sem(steady_frames.angle.to_numpy())
    principal = stats.correlated_sem(steady_frames.angle_principal.to_numpy())
    steady = turning[turning.t >= t_steady].reset_index(drop=True)
    balance = torque_balance(steady)
    frames["steady"] = frames.t >= t_steady
    summary = dict(
        run=run.dir.name, e=p.e, N=p.N, R=p.R, d_w=p.d_w, omega=p.omega, rim_speed=d["rim_speed"],
        froude=d["froude"], area_fraction=d["area_fraction"], n_wall=d["n_wall"],
        t_steady=t_steady, t_steady_series=t_series, t_steady_frames=t_frames,
        t_averaged=float(steady.t.iloc[-1] - t_steady), n_frames=len(steady_frames),
        angle=angle["mean"], angle_err=angle["sem"], angle_tau_frames=angle["tau"], angle_trusted=angle["trusted"],
        angle_block_err=float(angle_blocks[1]), angle_principal=principal["mean"], angle_principal_err=principal["sem"],
        theta_cm=float(np.degrees(steady.theta_cm.mean())),
        # the drum's measured angle against the prescribed omega (t - t_turn0), over the turning
        # windows (t is the window's mean time, as the angle is its mean angle)
        drum_angle_deviation=float(np.abs(turning.theta - p.omega * (turning.t - d["t_turn0"])).max()),
        **balance,
    )
    return summary, frames, s


# ---- the figure ------------------------------------------------------------------------------
@plotting.one_at_a_time
def plot(run: RunDir, summary: dict, frames: pd.DataFrame, series: pd.DataFrame, path) -> None:
    """The last frame (disks to scale, the drum grey, the grains coloured by their speed over
    the rim's, the fitted surface drawn through them), the surface's angle against time and the
    torques about the axis against time."""
    p = run.params
    f = plotting.last_frame(run)
    centre = np.array([run.layout["xc"], run.layout["yc"]])
    xy = f["xy"] - centre
    grain = build.is_grain(f["type"])
    rim = abs(p.omega * p.R) if p.omega else 1.0
    speed = np.hypot(f["vx"], f["vy"]) / rim
    fig, (ax_s, ax_a, ax_t) = plt.subplots(1, 3, figsize=(14, 4.6), gridspec_kw=dict(width_ratios=[1, 1.3, 1.3]))
    ax_s.add_collection(EllipseCollection(f["d"][~grain], f["d"][~grain], 0, units="xy", offsets=xy[~grain],
                                          transOffset=ax_s.transData, facecolors="0.55", edgecolors="none"))
    coll = EllipseCollection(f["d"][grain], f["d"][grain], 0, units="xy", offsets=xy[grain], transOffset=ax_s.transData,
                             cmap="viridis", edgecolors="none")
    coll.set_array(speed[grain])
    coll.set_clim(0, 1)
    ax_s.add_collection(coll)
    last = frames.iloc[-1]
    half = p.R + p.d_w
    slope = math.tan(math.radians(last.angle)) * (-1.0 if p.omega < 0 else 1.0)
    line_x = np.array([-0.6 * p.R, 0.6 * p.R])
    if math.isfinite(slope):
        ax_s.plot(line_x, last.intercept + slope * line_x, color="C3", lw=1.2, label=f"surface, {last.angle:.1f}°")
        ax_s.legend(fontsize=7, loc="upper left")
    ax_s.set_xlim(-half, half)
    ax_s.set_ylim(-half, half)
    ax_s.set_aspect("equal")
    ax_s.set_title(f"t = {last.t:.1f}", fontsize=9)
    fig.colorbar(coll, ax=ax_s, label=r"speed / $\omega R$", shrink=0.7)

    ax_a.plot(frames.t, frames.angle, color="C0", lw=0.8, label="surface (line through the column tops)")
    ax_a.plot(frames.t, frames.angle_principal, color="0.6", lw=0.8, label="principal axis of the pile")
    ax_a.axvline(summary["t_steady"], color="k", ls=":", lw=0.8)
    ax_a.axhspan(summary["angle"] - summary["angle_err"], summary["angle"] + summary["angle_err"], color="C0",
                 alpha=0.2)
    ax_a.set_xlabel(r"$t$ [$(d/g)^{1/2}$]")
    ax_a.set_ylabel("angle [degrees]")
    ax_a.legend(fontsize=7)

    turning = series[series.step > run.derived["settle_steps"]]
    on_grains = -(turning.T_drum + turning.T_spin)
    rate = np.gradient(turning.L_z.to_numpy(), turning.t.to_numpy())
    ax_t.plot(turning.t, on_grains, color="C1", lw=0.7, label="drum on the grains")
    ax_t.plot(turning.t, -turning.T_gravity, color="C2", lw=0.7, label="minus gravity's")
    ax_t.plot(turning.t, rate, color="0.5", lw=0.5, label=r"$dL_z/dt$")
    ax_t.axvline(summary["t_steady"], color="k", ls=":", lw=0.8)
    ax_t.set_xlabel(r"$t$ [$(d/g)^{1/2}$]")
    ax_t.set_ylabel(r"torque about the axis [$mgd$]")
    ax_t.legend(fontsize=7)
    fig.suptitle(f"Rotating drum, R = {p.R:g} d, N = {p.N}, omega = {p.omega:g} (Fr = {summary['froude']:.2g}): the "
                 f"surface at {summary['angle']:.1f} ± {summary['angle_err']:.1f}°; torque balance "
                 f"{summary['balance']:+.2g} ± {summary['balance_err']:.2g} mgd", fontsize=9)
    fig.tight_layout()
    data = pd.concat([
        pd.DataFrame(dict(panel="snapshot", type=f["type"], x=xy[:, 0], y=xy[:, 1], d=f["d"], colour=speed)),
        pd.DataFrame(dict(panel="angle", t=frames.t, angle=frames.angle, angle_principal=frames.angle_principal)),
        pd.DataFrame(dict(panel="torques", t=turning.t, T_drum_on_grains=on_grains, minus_T_gravity=-turning.T_gravity,
                          dL_dt=rate)),
    ], ignore_index=True)
    plotting.save(fig, path, data, dpi=120)

