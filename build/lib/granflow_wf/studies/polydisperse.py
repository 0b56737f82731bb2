"""The polydispersity study: do the paper's claims about crystals hold once the grains cannot
form one?

The paper explains its sharp phase boundary, the enhanced P_xx at that boundary (Fig. 4c) and
the gap between the static yield angle theta_m and the angle of repose theta_r by the
monodisperse disks' triangular arrays. The study runs the same cells with grains of unequal
size (``params.Walls.polydispersity`` δ: diameters in [1 − δ, 1 + δ]) and measures, against δ:

- at the Fig. 4 point (the study's highest U): how many realisations have a phase boundary,
  gamma_c and the flowing layers where they do; how sharp the shear zone's lower edge is, by
  measures that exist with or without a boundary (``shear_zone``): the decay length of V_x, and
  the width over which nu falls from the dense packing's to the flow's; the P_xx peak
  (``pxx_enhancement``);
- along the same P_ext's P_xy(U) curve: its flatness and its drop at small U
  (``rheology.flatness``);
- in the chute: theta_m (raised, extrapolated to a zero rate) and theta_r (fixed angles), the
  study's own protocols (``angles.at_zero_rate``, ``angles.bracket``), and their difference.

Every number is a mean over the realisations with its standard error, or the chute's bracket.
"""
from __future__ import annotations

import math
from pathlib import Path

import matplotlib.pyplot as plt
import numpy as np
import pandas as pd

from .. import atomic, paper
from ..analysis import plotting
from ..analysis.profiles import inside_packing
from ..analysis.stats import over_realisations
from ..geometries.couette import rheology
from ..rundir import RunDir
from . import angles

#: the study's table (one row a delta)
TABLE = "polydisperse.csv"

#: the shear zone's lower edge runs from V_x = EDGE[0] U up to EDGE[1] U: a decade of the
#: velocity, above the static crystal's noise (|V_x| <= 0.05, 0.0015 U at U = 33.5, measured)
EDGE = (0.01, 0.1)
#: the bulk, for the P_xx peak and nu's two ends: this far from either wall's grains, in d
CLEAR_OF_WALLS = 3.0
#: nu's two ends: the medians of the bulk's lowest and highest bands this tall, in d
NU_BAND = 5.0
#: a P_xx peak is there when it stands this many of its block errors above the bulk's median:
#: the usual bound for a local excess (the bulk holds about 20 independent smoothed bins, whose
#: largest exceeds 3 sigma by chance with a probability of about 3%)
PEAK_Z = 3.0


def _delta(run: RunDir) -> float:
    return float(run.params.polydispersity)


def _rise(y: np.ndarray, f: np.ndarray, level: float) -> float:
    """The lowest height above which ``f`` stays above ``level`` (f rises with y), interpolated
    in the last bin below; NaN when f ends below it."""
    below = np.nonzero(~(f > level))[0]
    if len(below) == 0:
        return float(y[0])
    k = below[-1]
    if k == len(f) - 1:
        return math.nan
    return float(y[k] + (level - f[k]) * (y[k + 1] - y[k]) / (f[k + 1] - f[k]))


def _bulk(smoothed: pd.DataFrame) -> pd.DataFrame:
    """The paper's smoothed bins inside the packing, CLEAR_OF_WALLS from either wall's grains."""
    filled = smoothed[inside_packing(smoothed.nu)]
    return filled[(filled.y >= filled.y.min() + CLEAR_OF_WALLS) & (filled.y <= filled.y.max() - CLEAR_OF_WALLS)]


def shear_zone(profile: pd.DataFrame, smoothed: pd.DataFrame, U: float) -> dict:
    """The sharpness of the shear zone's lower edge, defined with or without a phase boundary.

    ``decay_length``: V_x falls by a factor e over this many d below the flow,
    (y(EDGE[1] U) − y(EDGE[0] U)) / ln(EDGE[1]/EDGE[0]); a crystal's boundary takes about a
    layer for the decade, an exponential creep several d. ``nu_width``: the height over which
    the smoothed nu would fall from the dense packing's (the bulk's lowest NU_BAND) to the
    flow's (its highest) at its steepest slope; a step is narrow however far nu falls above it."""
    inside = profile[inside_packing(profile.nu)]
    y, v = inside.y.to_numpy(), inside.V_x.to_numpy()
    lo, hi = (_rise(y, v, a * U) for a in EDGE)
    bulk = _bulk(smoothed)
    decay = float((hi - lo) / math.log(EDGE[1] / EDGE[0]))
    if bulk.y.max() - bulk.y.min() < 2 * NU_BAND:  # no room for two bands apart (a small cell)
        return dict(decay_length=decay, nu_width=math.nan, nu_dense=math.nan, nu_flow=math.nan)
    dense = float(bulk[bulk.y <= bulk.y.min() + NU_BAND].nu.median())
    flow = float(bulk[bulk.y >= bulk.y.max() - NU_BAND].nu.median())
    steepest = float(np.max(-np.gradient(bulk.nu.to_numpy(), bulk.y.to_numpy())))
    return dict(decay_length=decay, nu_width=(dense - flow) / steepest,
                nu_dense=dense, nu_flow=flow)


def pxx_enhancement(smoothed: pd.DataFrame) -> dict:
    """Fig. 4c's peak, measured without a boundary to place it: the largest P_xx/P_yy in the
    bulk (the paper's smoothed bins) over its median there, minus one, and how many of its
    own block errors the peak stands above that median (``pxx_peak_z``). The ratio takes out
    P_yy's rise with depth under gravity, which P_xx shares. At the crystal's boundary P_xx/P_yy
    peaks at 3.4 ± 0.04 over a median of 1.4 (measured)."""
    bulk = _bulk(smoothed)
    ratio = bulk.P_xx / bulk.P_yy
    error = ratio * np.hypot(bulk.P_xx_err / bulk.P_xx, bulk.P_yy_err / bulk.P_yy)
    k, median = ratio.idxmax(), float(ratio.median())
    return dict(pxx_enhancement=float(ratio[k] / median - 1), pxx_peak_z=float((ratio[k] - median) / error[k]),
                pxx_peak_y=float(bulk.y[k]))


def couette_row(run_dir: Path) -> dict:
    """One Couette run: its δ and state point, its boundary numbers, and the shear zone's."""
    run = RunDir(run_dir)
    p, s = run.params, run.summary()
    profile, smoothed = (pd.read_csv(run.output(key)) for key in ("profiles", "profiles_paper"))

    def value(key):
        v = (s.get(key) or {}).get("value")
        return math.nan if v is None else float(v)
    return dict(run=run.dir.name, delta=_delta(run), seed=p.seed, U=p.U, P_ext=p.P_ext, e=p.e,
                t_shear=p.t_shear, boundary=math.isfinite(value("y_b")),
                **{k: value(k) for k in ("y_b", "gamma_c", "flowing_layers", "h", "Pxy_top", "top_slip", "V_static")},
                steady=bool((s.get("stationarity") or {}).get("steady")),
                **shear_zone(profile, smoothed, p.U), **pxx_enhancement(smoothed))


#: the Fig. 4 point's numbers in the table, each a mean over the realisations with its error
POINT = ("gamma_c", "flowing_layers", "decay_length", "nu_width", "pxx_enhancement", "pxx_peak_z", "h", "Pxy_top",
         "top_slip")


def _angles(group: pd.DataFrame) -> dict:
    """theta_m and theta_r at one δ by the study's own protocols, and their difference."""
    ramps, fixed = group[group.kind == "theta_m"], group[group.moving.notna()]
    m = angles.at_zero_rate(ramps, "angles") if len(ramps) else dict(value=math.nan, error=math.nan)
    r = angles.bracket(fixed, "moving") if len(fixed) else dict(value=math.nan, error=math.nan, detail="")
    return dict(theta_m=m["value"], theta_m_err=m["error"], theta_r=r["value"], theta_r_err=r["error"],
                theta_r_detail=r["detail"], theta_r_base_locks=r.get("base_locks"), theta_gap=m["value"] - r["value"],
                theta_gap_err=math.hypot(m["error"], r["error"]))


def tables(run_dirs: list[Path]) -> tuple[pd.DataFrame, pd.DataFrame]:
    """(runs, the table): every Couette run; one row a δ."""
    runs = [RunDir(d) for d in run_dirs]
    couette_runs = [r for r in runs if r.geometry.geometry == "couette"]
    chute_runs = [r for r in runs if r.geometry.geometry == "chute"]
    rows = pd.DataFrame([couette_row(r.dir) for r in couette_runs], columns=None if couette_runs else ["delta"])
    chute = pd.DataFrame([dict(r.summary(), delta=_delta(r)) for r in chute_runs],
                         columns=None if chute_runs else ["delta"])
    for column in ("kind", "moving"):  # a ramp's summary has a kind, a fixed angle's a moving
        if column not in chute:
            chute[column] = None
    table = []
    for delta in sorted(set(rows.delta) | set(chute.delta)):
        out = dict(delta=delta)
        g = rows[rows.delta == delta]
        if len(g):
            point = g[g.U == g.U.max()]
            out.update(U=point.U.iloc[0], realisations=len(point),
                       boundaries=f"{int(point.boundary.sum())}/{len(point)}",
                       steady=f"{int(point.steady.sum())}/{len(point)}")
            for key in POINT:
                out[key], out[f"{key}_err"] = over_realisations(point[key])
            # whether a peak stands out in every realisation, or in none
            out.update(pxx_peak_z_min=point.pxx_peak_z.min(), pxx_peak_z_max=point.pxx_peak_z.max())
            curve = rheology.stress_vs_U(rheology.runs_table([couette_runs[k].dir for k in g.index]))
            if curve.U.nunique() >= 3:
                flat = rheology.flatness(curve)
                out.update(flat_change=flat["relative_change"], flat_change_err=flat["relative_change_err"],
                           flat_U=f"{flat['U_lo']:g}-{flat['U_hi']:g}", drop_ratio=flat["drop_ratio"],
                           drop_ratio_err=flat["drop_ratio_err"], drop_U=flat["U_min"])
        a = chute[chute.delta == delta]
        if len(a):
            out.update(_angles(a))
        table.append(out)
    return rows, pd.DataFrame(table)


def write(run_dirs: list[Path], table: Path, figure: Path) -> pd.DataFrame:
    """tables/polydisperse.csv (one row a δ), polydisperse_runs.csv beside it, and the figure."""
    runs, t = tables(run_dirs)
    table = Path(table)
    atomic.to_csv(t, table)
    atomic.to_csv(runs, table.with_name(table.stem + "_runs.csv"))
    # the profiles drawn: each δ's first realisation at its highest U
    couette_dirs = {d.name: d for d in map(Path, run_dirs) if RunDir(d).geometry.geometry == "couette"}
    profiles = {}
    for delta, g in runs.sort_values("seed").groupby("delta"):
        shown = RunDir(couette_dirs[g[g.U == g.U.max()].run.iloc[0]])
        profiles[delta] = tuple(pd.read_csv(shown.output(key)) for key in ("profiles", "profiles_paper"))
    draw(runs, t, profiles, figure)
    return t


@plotting.one_at_a_time
def draw(runs: pd.DataFrame, table: pd.DataFrame, profiles: dict, path: Path) -> None:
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
    plotting.save(fig, path, table, dpi=130)

