"""The stress curves: P_xy against U (Fig. 2), P_xy against the local shear rate at fixed local
P_yy (Fig. 5), and mu = P_xy/P_yy against the inertial number I, from the analysed Couette runs.

Inputs are each run's params.json, summary.json and profiles.csv (``granflow analyze``).
"""
from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pandas as pd
from scipy.optimize import curve_fit

from .. import atomic, paper
from ..rundir import RunDir
from .profiles import inside_packing

#: the local P_yy of a flow-curve point lies within this of its target, mg/d: one layer of
#: grains weighs (L/d) m g over L = 1 mg/d, so the band spans about one layer either side
P_YY_BAND = 1.0
#: local points for mu(I) come from bins that flow at least this fast, (g/d)^1/2
MIN_SHEAR_RATE = 0.05
#: a flow-curve point flows when its mean local shear rate exceeds this, (g/d)^1/2: the static
#: points sit at |gamma_dot| < 0.1, the flowing ones at 0.9 and above (measured)
FLOWING_CURVE_POINT = 0.3


def _load(run_dir: Path) -> tuple[dict, dict]:
    """A Couette run's parameters and its summary.json."""
    run = RunDir(run_dir)
    return run.record["params"], run.json(run.geometry.OUTPUTS[-1])


def stress_vs_U(run_dirs: list[Path]) -> pd.DataFrame:
    """One row a run: its parameters and its steady wall stresses, h and boundary numbers."""
    rows = []
    for d in run_dirs:
        p, s = _load(d)
        row = dict(run=Path(d).name, **{k: p[k] for k in ("e", "P_ext", "U", "d_w", "N", "L", "t_shear", "seed")})
        for key in ("Pxy_top", "Pxy_bottom", "Pyy_top", "h", "dilatancy", "gamma_c", "y_b", "flowing_layers",
                    "V_static", "top_slip"):
            v = s.get(key) or {}
            row[key], row[f"{key}_err"] = v.get("value"), v.get("error")
        row["t_steady"] = s["t_steady"]
        rows.append(row)
    return pd.DataFrame(rows).sort_values(["e", "P_ext", "U"]).reset_index(drop=True)


def flatness(curve: pd.DataFrame) -> dict:
    """How much P_xy changes across the upper half of a curve's U values: a straight-line fit of
    P_xy against U there, weighted by the errors, gives the relative change from the lowest to
    the highest of those U, with its error. Without dilation (Bagnold) P_xy ~ U^2 would change
    by (U_max/U_lo)^2 - 1. The drop at small U is P_xy at the smallest U over the mean of the
    upper half."""
    c = curve.sort_values("U")
    upper = c.iloc[len(c) // 2:]
    u_lo, u_hi = upper.U.min(), upper.U.max()
    w = 1 / np.maximum(upper.Pxy_top_err.to_numpy(), 1e-9)
    coef, cov = np.polyfit(upper.U, upper.Pxy_top, 1, w=w, cov="unscaled")
    p_lo = coef[0] * u_lo + coef[1]
    change = coef[0] * (u_hi - u_lo) / p_lo
    plateau = np.average(upper.Pxy_top, weights=w**2)
    plateau_err = 1 / np.sqrt(np.sum(w**2))
    low = c.iloc[0]
    drop = low.Pxy_top / plateau
    drop_err = drop * math.hypot(low.Pxy_top_err / low.Pxy_top, plateau_err / plateau)
    return dict(U_lo=float(u_lo), U_hi=float(u_hi), relative_change=float(change),
                relative_change_err=float(math.sqrt(cov[0, 0]) * (u_hi - u_lo) / p_lo),
                bagnold_change=float((u_hi / u_lo) ** 2 - 1), plateau=float(plateau), plateau_err=float(plateau_err),
                U_min=float(low.U), drop_ratio=float(drop), drop_ratio_err=float(drop_err))


def flow_curves(run_dirs: list[Path], targets=paper.FIG5_P_YY, band: float = P_YY_BAND) -> pd.DataFrame:
    """Fig. 5's points: in each run, the bins whose local P_yy lies within ``band`` of a target,
    averaged into one point of (gamma_dot, P_xy) with errors."""
    rows = []
    for d in run_dirs:
        p, _ = _load(d)
        prof = pd.read_csv(Path(d) / "profiles.csv")
        prof = prof[inside_packing(prof.nu)]
        for target in targets:
            sel = prof[(prof.P_yy - target).abs() <= band].dropna(subset=["gamma_dot", "P_xy"])
            if sel.empty:
                continue
            n = len(sel)
            rows.append(dict(run=Path(d).name, e=p["e"], P_ext=p["P_ext"], U=p["U"], P_yy_target=target,
                             P_yy=sel.P_yy.mean(), gamma_dot=sel.gamma_dot.mean(),
                             gamma_dot_spread=sel.gamma_dot.std(ddof=1) if n > 1 else math.nan,
                             P_xy=sel.P_xy.mean(), P_xy_err=float(np.sqrt(np.sum(sel.P_xy_err**2)) / n),
                             y_lo=sel.y.min(), y_hi=sel.y.max(), n_bins=n))
    return pd.DataFrame(rows)


LOCAL_COLUMNS = ["run", "e", "P_ext", "U", "y", "I", "mu", "mu_err", "gamma_dot", "P_xy", "P_yy"]


def local_points(run_dirs: list[Path]) -> pd.DataFrame:
    """Every flowing bin of every run: mu = P_xy/P_yy and I, with the run's parameters.

    Flowing means above the run's phase boundary. Runs without one (the top wall slides over a
    static packing at small U) and the static crystal, where V_x's noise is no shear rate, give
    no points; nor do the bins within one d_w of the top wall, whose grains the wall drags."""
    frames = []
    for d in run_dirs:
        p, s = _load(d)
        y_b = (s.get("y_b") or {}).get("value")
        if y_b is None:
            continue
        prof = pd.read_csv(Path(d) / "profiles.csv")
        y_wall = s["h"]["value"] - p["d_w"] / 2 - p["d_w"]
        prof = prof[inside_packing(prof.nu) & (prof.y > y_b) & (prof.y < y_wall) & (prof.gamma_dot > MIN_SHEAR_RATE)
                    & (prof.P_yy > 0)].copy()
        prof["mu_err"] = prof.mu * np.hypot(prof.P_xy_err / prof.P_xy, prof.P_yy_err / prof.P_yy)
        for k in ("e", "P_ext", "U"):
            prof[k] = p[k]
        prof["run"] = Path(d).name
        frames.append(prof[LOCAL_COLUMNS])
    return pd.concat(frames, ignore_index=True) if frames else pd.DataFrame(columns=LOCAL_COLUMNS)


def mu_of_I(I, mu_s, mu_2, I_0):
    """mu(I) = mu_s + (mu_2 - mu_s) / (1 + I_0 / I) (GDR MiDi 2004; Jop, Forterre & Pouliquen 2006)."""
    return mu_s + (mu_2 - mu_s) / (1 + I_0 / I)


def fit_mu_of_I(points: pd.DataFrame) -> dict:
    points = points.astype({c: float for c in ("I", "mu", "mu_err")})
    ok = np.isfinite(points.mu) & np.isfinite(points.I) & (points.mu_err > 0) & np.isfinite(points.mu_err)
    pts = points[ok]
    if len(pts) <= 3:
        raise ValueError(f"{len(pts)} flowing bins are too few to fit mu(I)")
    popt, pcov = curve_fit(mu_of_I, pts.I, pts.mu, p0=(0.25, 0.6, 0.3), sigma=pts.mu_err, absolute_sigma=False,
                           maxfev=20000)
    err = np.sqrt(np.diag(pcov))
    return dict(mu_s=float(popt[0]), mu_s_err=float(err[0]), mu_2=float(popt[1]), mu_2_err=float(err[1]),
                I_0=float(popt[2]), I_0_err=float(err[2]), n_points=int(len(pts)),
                tan_theta_r_paper=float(math.tan(math.radians(paper.THETA_R_STRESS))))


def write_tables(run_dirs: list[Path], out_dir: Path) -> dict:
    """results/tables/: stress_vs_U.csv, flow_curves.csv, mu_I_points.csv and rheology.json."""
    out_dir = Path(out_dir)
    out_dir.mkdir(parents=True, exist_ok=True)
    table = stress_vs_U(run_dirs)
    atomic.to_csv(table, out_dir / "stress_vs_U.csv")
    summary = {"curves": []}
    for (e, P, d_w), curve in table.groupby(["e", "P_ext", "d_w"]):
        if curve.U.nunique() >= 4:
            summary["curves"].append(dict(e=e, P_ext=P, d_w=d_w, n_U=int(curve.U.nunique()), **flatness(curve)))
    flow = flow_curves([d for d in run_dirs if _load(d)[0]["e"] == paper.FIG5_E])
    atomic.to_csv(flow, out_dir / "flow_curves.csv")
    # the lowest shear rate at which each flow curve still flows: its gamma_c, read off the points
    summary["flow_curve_gamma_c"] = []
    for target, c in flow.groupby("P_yy_target"):
        flowing = c[c.gamma_dot > FLOWING_CURVE_POINT]
        if len(flowing):
            low = flowing.loc[flowing.gamma_dot.idxmin()]
            summary["flow_curve_gamma_c"].append(dict(P_yy=float(target), gamma_c=float(low.gamma_dot),
                                                      spread=float(low.gamma_dot_spread), run=low.run,
                                                      n_flowing=int(len(flowing)), n_static=int(len(c) - len(flowing))))
    points = local_points(run_dirs)
    atomic.to_csv(points, out_dir / "mu_I_points.csv")
    try:
        summary["mu_I_fit"] = fit_mu_of_I(points)
    except (RuntimeError, ValueError) as err:  # too few points to fit, e.g. in the smoke profile
        summary["mu_I_fit"] = {"error": str(err)}
    atomic.write_json(out_dir / "rheology.json", summary)
    return summary
