"""The stress curves: P_xy against U (Fig. 2), P_xy against the local shear rate at fixed local
P_yy (Fig. 5), and mu = P_xy/P_yy against the inertial number I, from the analysed Couette runs.

Inputs are each run's params.json, summary.json and profiles.csv (``granflow analyze``).
"""
from __future__ import annotations

import json
import math
from pathlib import Path

import numpy as np
import pandas as pd
from scipy.optimize import curve_fit

from ... import atomic, model, paper
from ...analysis import stats
from ...analysis.profiles import inside_packing
from ...rundir import RunDir
from . import analysis as couette

#: the tables ``write_tables`` writes, by what they hold: a row a state point (over its
#: realisations), a row a run, Fig. 5's points, every flowing bin for mu(I), and the curves'
#: flatness, the flow curves' gamma_c and the mu(I) fit
TABLES = {"stress": "stress_vs_U.csv", "runs": "stress_vs_U_runs.csv", "flow": "flow_curves.csv",
          "points": "mu_I_points.csv", "summary": "rheology.json"}

#: the local P_yy of a flow-curve point lies within this of its target, mg/d: one layer of
#: grains weighs (L/d) m g over L = 1 mg/d, so the band spans about one layer either side
P_YY_BAND = 1.0
#: local points for mu(I) come from bins that flow at least this fast, (g/d)^1/2
MIN_SHEAR_RATE = 0.05


def _load(run_dir: Path):
    """A Couette run's parameters and its summary.json."""
    run = RunDir(run_dir)
    return run.params, run.summary()


#: what tells a state point apart: every parameter of the table but the seed, and the cell's walls
#: and protocol in words (``Cell.set_up``), which every row against the paper names
STATE = ("e", "P_ext", "U", "d_w", "N", "L", "t_shear", "cell")


def state_of(p) -> dict:
    """A run's state point: STATE's values of its parameters."""
    return {k: p.set_up() if k == "cell" else getattr(p, k) for k in STATE}
#: each run's steady numbers in the table, with their block errors
QUANTITIES = ("Pxy_top", "Pxy_bottom", "Pyy_top", "h", "dilatancy", "gamma_c", "y_b", "flowing_layers",
              "V_static", "top_slip", "theta_r_b_deg", "theta_r_balance_deg")
#: the numbers that exist only where the run has a phase boundary: the table counts them
AT_BOUNDARY = ("gamma_c", "y_b", "flowing_layers", "theta_r_b_deg", "theta_r_balance_deg")


def runs_table(run_dirs: list[Path]) -> pd.DataFrame:
    """One row a run: its parameters, its steady wall stresses, h and boundary numbers with
    their block errors, gamma_c's systematic error and whether the run was steady."""
    rows = []
    for d in run_dirs:
        p, s = _load(d)
        row = dict(run=Path(d).name, **state_of(p), seed=p.seed)
        for key in QUANTITIES:
            v = s.get(key) or {}
            row[key], row[f"{key}_err"] = v.get("value"), v.get("error")
        row["gamma_c_sys"] = (s.get("gamma_c") or {}).get("systematic")
        row["t_steady"] = s["t_steady"]
        row["steady"] = (s.get("stationarity") or {}).get("steady")
        rows.append(row)
    return pd.DataFrame(rows).sort_values(["e", "P_ext", "U", "seed"]).reset_index(drop=True)


def stress_vs_U(runs: pd.DataFrame) -> pd.DataFrame:
    """One row a state point, over its realisations (the runs that differ in the seed alone):
    each number's mean; its error ``_err``, the larger of the realisations' standard error and
    their block errors combined (``stats.over_runs``), and where it came from (``_err_from``:
    realisations or blocks); beside it ``_err_blocks``, the block errors combined. The walls'
    largest slips over the realisations, and whether every one was steady, are the
    preconditions of a comparison."""
    rows = []
    for state, g in runs.groupby(list(STATE), sort=False):
        row = dict(zip(STATE, state), run=g.run.iloc[0], n_realisations=len(g),
                   seeds=" ".join(str(s) for s in g.seed))
        for key in QUANTITIES:
            ok = g[g[key].notna()]
            values, blocks = ok[key].astype(float), ok[f"{key}_err"].astype(float)
            if len(ok):
                row[key], row[f"{key}_err"], _, row[f"{key}_err_from"] = (
                    v.item() for v in stats.over_runs(values.to_numpy(), blocks.to_numpy()))
                row[f"{key}_err_blocks"] = math.sqrt((blocks**2).sum()) / len(ok)
            else:
                row[key] = row[f"{key}_err"] = row[f"{key}_err_blocks"] = math.nan
                row[f"{key}_err_from"] = ""
            if key in AT_BOUNDARY:
                row[f"{key}_n"] = len(ok)
        row["gamma_c_sys"] = g.gamma_c_sys.astype(float).mean()
        row["V_static_max_abs"] = g.V_static.abs().max()
        row["top_slip_max"] = g.top_slip.max()
        row["steady"] = bool(g.steady.fillna(False).all())
        row["t_steady"] = g.t_steady.mean()
        rows.append(row)
    return pd.DataFrame(rows).sort_values(["e", "P_ext", "U"]).reset_index(drop=True)


def flatness(curve: pd.DataFrame) -> dict:
    """How much P_xy changes across the upper half of a curve's U values: a straight-line fit of
    P_xy against U there, weighted by the errors, gives the relative change from the lowest to
    the highest of those U, with its error. Without dilation (Bagnold) P_xy ~ U^2 would change
    by (U_max/U_lo)^2 - 1. The drop at small U is P_xy at the smallest U over the mean of the
    upper half. The flat region starts between ``edge_below`` and ``edge``: ``edge`` is the lowest
    U above which P_xy ∝ U^α holds with |α| < paper.FLAT_EXPONENT between every two neighbouring
    U (the flatness test's bound, applied locally), ``edge_below`` the U before it."""
    # one point a U: where two runs share it (the Fig. 4 runs beside the sweep's), the longer one
    c = curve.sort_values(["U", "t_shear"] if "t_shear" in curve else "U").drop_duplicates("U", keep="last")
    upper = c.iloc[len(c) // 2:]
    u_lo, u_hi = upper.U.min(), upper.U.max()
    w = 1 / np.maximum(upper.Pxy_top_err.to_numpy(), 1e-9)
    coef, cov = np.polyfit(upper.U, upper.Pxy_top, 1, w=w, cov="unscaled")
    p_lo = coef[0] * u_lo + coef[1]
    change = coef[0] * (u_hi - u_lo) / p_lo
    plateau = np.average(upper.Pxy_top, weights=w**2)
    plateau_err = 1 / np.sqrt(np.sum(w**2))
    low = c.iloc[0]
    edge_below, edge = _edge(c, paper.FLAT_EXPONENT)
    drop = low.Pxy_top / plateau
    drop_err = drop * math.hypot(low.Pxy_top_err / low.Pxy_top, plateau_err / plateau)
    return dict(U_lo=float(u_lo), U_hi=float(u_hi), relative_change=float(change),
                relative_change_err=float(math.sqrt(cov[0, 0]) * (u_hi - u_lo) / p_lo),
                bagnold_change=float((u_hi / u_lo) ** 2 - 1), plateau=float(plateau), plateau_err=float(plateau_err),
                U_min=float(low.U), drop_ratio=float(drop), drop_ratio_err=float(drop_err),
                edge=edge, edge_below=edge_below,
                edges={f"{t:g}": _edge(c, t) for t in paper.FLAT_EXPONENT_RANGE})


def _edge(c: pd.DataFrame, exponent: float) -> tuple[float, float]:
    """Where the flat region of a curve (a point a U, in order) starts, at this bound on the
    local exponent: (the U before it, the lowest U above which every step's |alpha| < exponent)."""
    with np.errstate(invalid="ignore", divide="ignore"):
        local = np.diff(np.log(c.Pxy_top.to_numpy())) / np.diff(np.log(c.U.to_numpy()))
    steep = np.nonzero(~(np.abs(local) < exponent))[0]
    first = int(steep[-1]) + 1 if len(steep) else 0
    edge = float(c.U.iloc[first]) if first < len(c) - 1 else math.nan
    edge_below = float(c.U.iloc[first - 1]) if 0 < first < len(c) - 1 else math.nan
    return edge_below, edge


def below_top_wall(run_dir: Path, s: dict) -> float:
    """The height below which the grains are bulk: one d below the top wall grains' lower edge.
    The grains above it touch the wall, which drags them (at small U that layer slides with the
    wall over the static crystal): a boundary layer, not the bulk's rheology."""
    return s["h"]["value"] - RunDir(run_dir).params.top_diameter / 2 - model.D


def flow_curves(run_dirs: list[Path], targets=paper.FIG5_P_YY, band: float = P_YY_BAND) -> pd.DataFrame:
    """Fig. 5's points: in each run, the layers of grains (``couette.layers``) whose local P_yy
    lies within ``band`` of a target give one point: gamma_dot is the slope of their V_x against
    their heights (two layers at least; each layer slides nearly as a whole, so the bins' own
    gradient swings with the layering), its spread that of the slopes between neighbouring
    layers; P_xy and P_yy are the means over the bins between them.

    A point measures one state: a band never holds both the top static layer and the first
    flowing one (``couette.first_flowing``); each side of that step that holds two layers of the
    band gives its own point (the slope from a static layer to a flowing one is neither branch
    of the flow curve, and at small U that step is a single layer sliding over the crystal). The
    layers the top wall drags (``below_top_wall``) are left out, as from mu(I)."""
    rows = []
    for d in run_dirs:
        p, s = _load(d)
        prof = pd.read_csv(RunDir(d).output("profiles"))
        prof = prof[inside_packing(prof.nu)]
        heights, speeds = couette.layers(prof.y_c.to_numpy(), prof.rho.to_numpy(), prof.V_x.to_numpy(),
                                         float(prof.y.iloc[1] - prof.y.iloc[0]))
        flowing = np.arange(len(heights)) >= couette.first_flowing(speeds)
        bulk = heights < below_top_wall(d, s)
        heights, speeds, flowing = heights[bulk], speeds[bulk], flowing[bulk]
        p_yy = np.interp(heights, prof.y, prof.P_yy)
        for target in targets:
            for phase, side in (("static", ~flowing), ("flowing", flowing)):
                near = side & (np.abs(p_yy - target) <= band)
                if near.sum() < 2:
                    continue
                h, v = heights[near], speeds[near]
                pairs = np.diff(v) / np.diff(h)
                sel = prof[(prof.y >= h.min()) & (prof.y <= h.max())].dropna(subset=["P_xy"])
                n = len(sel)
                rows.append(dict(run=Path(d).name, e=p.e, P_ext=p.P_ext, U=p.U, P_yy_target=target,
                                 P_yy=sel.P_yy.mean(), gamma_dot=float(np.polyfit(h, v, 1)[0]),
                                 gamma_dot_spread=float(pairs.std(ddof=1)) if len(pairs) > 1 else math.nan,
                                 P_xy=sel.P_xy.mean(), P_xy_err=float(np.sqrt(np.sum(sel.P_xy_err**2)) / n),
                                 y_lo=float(h.min()), y_hi=float(h.max()), n_layers=int(near.sum()),
                                 phase=phase, cell=p.set_up()))
    return pd.DataFrame(rows)


LOCAL_COLUMNS = ["run", "e", "P_ext", "U", "y", "I", "mu", "mu_err", "gamma_dot", "P_xy", "P_yy"]


#: the fields that set a run's length or its outputs but not its trajectory: two runs equal in all
#: else are one trajectory up to the shorter one's end (a run of 80 is the first 80 of one of 120)
NOT_TRAJECTORY = ("t_shear", "t_dump", "t_restart")


def one_trajectory_each(run_dirs: list[Path]) -> list[Path]:
    """The runs, each trajectory once: of runs that differ only in NOT_TRAJECTORY, the longest.
    Fig. 5's points and mu(I)'s bootstrap over runs would otherwise count the first 80 of a
    trajectory twice, as if two realisations had agreed."""
    longest: dict[str, tuple[float, Path]] = {}
    for d in run_dirs:
        p = RunDir(d).params
        key = json.dumps({k: v for k, v in p.identity().items() if k not in NOT_TRAJECTORY}, sort_keys=True)
        if key not in longest or p.t_shear > longest[key][0]:
            longest[key] = (p.t_shear, Path(d))
    kept = {d for _, d in longest.values()}
    return [Path(d) for d in run_dirs if Path(d) in kept]


def local_points(run_dirs: list[Path]) -> pd.DataFrame:
    """Every flowing bin of every run: mu = P_xy/P_yy and I, with the run's parameters.

    Flowing means above the run's phase boundary. Runs without one (the top wall slides over a
    static packing at small U) and the static crystal, where V_x's noise is no shear rate, give
    no points; nor do the grains that touch the top wall (``below_top_wall``)."""
    frames = []
    for d in run_dirs:
        p, s = _load(d)
        y_b = (s.get("y_b") or {}).get("value")
        if y_b is None:
            continue
        prof = pd.read_csv(RunDir(d).output("profiles"))
        prof = prof[inside_packing(prof.nu) & (prof.y > y_b) & (prof.y < below_top_wall(d, s))
                    & (prof.gamma_dot > MIN_SHEAR_RATE)
                    & (prof.P_yy > 0)].copy()
        prof["mu_err"] = prof.mu * np.hypot(prof.P_xy_err / prof.P_xy, prof.P_yy_err / prof.P_yy)
        for k in ("e", "P_ext", "U"):
            prof[k] = getattr(p, k)
        prof["run"] = Path(d).name
        frames.append(prof[LOCAL_COLUMNS])
    return pd.concat(frames, ignore_index=True) if frames else pd.DataFrame(columns=LOCAL_COLUMNS)


def mu_of_I(I, mu_s, mu_2, I_0):  # noqa: E741 -- the inertial number I, in the literature's letter
    """mu(I) = mu_s + (mu_2 - mu_s) / (1 + I_0 / I) (GDR MiDi 2004; Jop, Forterre & Pouliquen 2006)."""
    return mu_s + (mu_2 - mu_s) / (1 + I_0 / I)


#: resamples of the runs for the errors of the mu(I) fit
BOOTSTRAP = 200


def _fit(pts: pd.DataFrame):
    popt, pcov = curve_fit(mu_of_I, pts.I, pts.mu, p0=(0.25, 0.6, 0.3), sigma=pts.mu_err, absolute_sigma=False,
                           maxfev=20000)
    return popt, np.sqrt(np.diag(pcov))


def fit_mu_of_I(points: pd.DataFrame, resamples: int = BOOTSTRAP) -> dict:
    """mu(I) through every flowing bin of every run. The bins of one run are correlated (they
    share its trajectory), so the errors come from a bootstrap over the runs, each resample a
    draw of the runs with replacement, not from the fit's covariance over the bins (given
    beside, as ``_err_fit``)."""
    points = points.astype({c: float for c in ("I", "mu", "mu_err")})
    ok = np.isfinite(points.mu) & np.isfinite(points.I) & (points.mu_err > 0) & np.isfinite(points.mu_err)
    pts = points[ok]
    if len(pts) <= 3:
        raise ValueError(f"{len(pts)} flowing bins are too few to fit mu(I)")
    popt, err = _fit(pts)
    by_run = {run: g for run, g in pts.groupby("run")}
    names = list(by_run)
    rng = np.random.default_rng(0)
    draws = []
    for _ in range(resamples if len(names) > 2 else 0):
        sample = pd.concat([by_run[n] for n in rng.choice(names, len(names))])
        try:
            draws.append(_fit(sample)[0])
        except (RuntimeError, ValueError):  # a resample the fit does not converge on is left out
            continue
    boot = np.std(draws, axis=0, ddof=1) if len(draws) > 2 else np.full(3, math.nan)
    out = dict(n_points=int(len(pts)), n_runs=len(names), n_resamples=len(draws),
               tan_theta_r_paper=float(math.tan(math.radians(paper.THETA_R_STRESS))))
    for k, name in enumerate(("mu_s", "mu_2", "I_0")):
        out.update({name: float(popt[k]), f"{name}_err": float(boot[k]), f"{name}_err_fit": float(err[k])})
    return out


def write_tables(run_dirs: list[Path], out_dir: Path) -> dict:
    """The ``TABLES`` in ``out_dir``: stress_vs_U.csv (a row a state point, over its realisations),
    stress_vs_U_runs.csv (a row a run), flow_curves.csv, mu_I_points.csv and rheology.json."""
    out_dir = Path(out_dir)
    out_dir.mkdir(parents=True, exist_ok=True)
    runs = runs_table(run_dirs)
    atomic.to_csv(runs, out_dir / TABLES["runs"])
    table = stress_vs_U(runs)
    atomic.to_csv(table, out_dir / TABLES["stress"])
    summary = {"curves": []}
    for (e, P, d_w), curve in table.groupby(["e", "P_ext", "d_w"]):
        if curve.U.nunique() >= 4:
            summary["curves"].append(dict(e=e, P_ext=P, d_w=d_w, n_U=int(curve.U.nunique()), **flatness(curve)))
    distinct = one_trajectory_each(run_dirs)
    flow = flow_curves([d for d in distinct if _load(d)[0].e == paper.FIG5_E])
    atomic.to_csv(flow, out_dir / TABLES["flow"])
    # the lowest shear rate at which each flow curve still flows: its gamma_c, read off the points
    summary["flow_curve_gamma_c"] = []
    for target, c in flow.groupby("P_yy_target"):
        flowing = c[c.phase == "flowing"]
        if len(flowing):
            low = flowing.loc[flowing.gamma_dot.idxmin()]
            summary["flow_curve_gamma_c"].append(dict(P_yy=float(target), gamma_c=float(low.gamma_dot),
                                                      spread=float(low.gamma_dot_spread), run=low.run,
                                                      n_flowing=int(len(flowing)), n_static=int(len(c) - len(flowing))))
    points = local_points(distinct)
    atomic.to_csv(points, out_dir / TABLES["points"])
    try:
        summary["mu_I_fit"] = fit_mu_of_I(points)
    except (RuntimeError, ValueError) as err:  # too few points to fit, e.g. in the smoke profile
        summary["mu_I_fit"] = {"error": str(err)}
    atomic.write_json(out_dir / TABLES["summary"], summary)
    return summary
