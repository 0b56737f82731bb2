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
  study's own protocols (``chute._ramps``, ``chute._bracket``), and their difference.

Every number is a mean over the realisations with its standard error, or the chute's bracket.
"""
from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pandas as pd

from .. import atomic
from ..rundir import RunDir
from . import chute, rheology
from .profiles import inside_packing
from .stats import over_realisations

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
    p, s = run.record["params"], run.json(run.geometry.OUTPUTS[-1])
    profile, smoothed = (pd.read_csv(run.dir / name) for name in run.geometry.OUTPUTS[:2])

    def value(key):
        v = (s.get(key) or {}).get("value")
        return math.nan if v is None else float(v)
    return dict(run=run.dir.name, delta=_delta(run), seed=p["seed"], U=p["U"], P_ext=p["P_ext"], e=p["e"],
                t_shear=p["t_shear"], boundary=math.isfinite(value("y_b")),
                **{k: value(k) for k in ("y_b", "gamma_c", "flowing_layers", "h", "Pxy_top", "top_slip", "V_static")},
                steady=bool((s.get("stationarity") or {}).get("steady")),
                **shear_zone(profile, smoothed, p["U"]), **pxx_enhancement(smoothed))


#: the Fig. 4 point's numbers in the table, each a mean over the realisations with its error
POINT = ("gamma_c", "flowing_layers", "decay_length", "nu_width", "pxx_enhancement", "pxx_peak_z", "h", "Pxy_top", "top_slip")


def _angles(group: pd.DataFrame) -> dict:
    """theta_m and theta_r at one δ by the study's own protocols, and their difference."""
    ramps, fixed = group[group.kind == "theta_m"], group[group.moving.notna()]
    m = chute._ramps(ramps, "angles") if len(ramps) else dict(value=math.nan, error=math.nan)
    r = chute._bracket(fixed, "moving") if len(fixed) else dict(value=math.nan, error=math.nan, detail="")
    return dict(theta_m=m["value"], theta_m_err=m["error"], theta_r=r["value"], theta_r_err=r["error"],
                theta_r_detail=r["detail"], theta_r_base_locks=r.get("base_locks"), theta_gap=m["value"] - r["value"],
                theta_gap_err=math.hypot(m["error"], r["error"]))


def tables(run_dirs: list[Path]) -> tuple[pd.DataFrame, pd.DataFrame]:
    """(runs, the table): every Couette run; one row a δ."""
    runs = [RunDir(d) for d in run_dirs]
    couette_runs = [r for r in runs if r.geometry.geometry == "couette"]
    chute_runs = [r for r in runs if r.geometry.geometry == "chute"]
    rows = pd.DataFrame([couette_row(r.dir) for r in couette_runs], columns=None if couette_runs else ["delta"])
    angles = pd.DataFrame([dict(r.json(r.geometry.OUTPUTS[0]), delta=_delta(r)) for r in chute_runs],
                          columns=None if chute_runs else ["delta"])
    for column in ("kind", "moving"):  # a ramp's summary has a kind, a fixed angle's a moving
        if column not in angles:
            angles[column] = None
    table = []
    for delta in sorted(set(rows.delta) | set(angles.delta)):
        out = dict(delta=delta)
        g = rows[rows.delta == delta]
        if len(g):
            point = g[g.U == g.U.max()]
            out.update(U=point.U.iloc[0], realisations=len(point), boundaries=f"{int(point.boundary.sum())}/{len(point)}",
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
        a = angles[angles.delta == delta]
        if len(a):
            out.update(_angles(a))
        table.append(out)
    return rows, pd.DataFrame(table)


def write(run_dirs: list[Path], table: Path, figure: Path) -> pd.DataFrame:
    """tables/polydisperse.csv (one row a δ), polydisperse_runs.csv beside it, and the figure."""
    from .. import figures

    runs, t = tables(run_dirs)
    table = Path(table)
    atomic.to_csv(t, table)
    atomic.to_csv(runs, table.with_name(table.stem + "_runs.csv"))
    # the profiles drawn: each δ's first realisation at its highest U
    couette_dirs = {d.name: d for d in map(Path, run_dirs) if RunDir(d).geometry.geometry == "couette"}
    profiles = {}
    for delta, g in runs.sort_values("seed").groupby("delta"):
        shown = RunDir(couette_dirs[g[g.U == g.U.max()].run.iloc[0]])
        profiles[delta] = tuple(pd.read_csv(shown.dir / f) for f in shown.geometry.OUTPUTS[:2])
    figures.polydisperse(runs, t, profiles, figure)
    return t
