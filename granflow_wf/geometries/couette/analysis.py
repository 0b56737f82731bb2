"""Numbers derived from a Couette run's profiles (Fig. 4): the local shear rate, the phase
boundary between the flowing and the static region, the critical shear rate gamma_c at which
the shear rate jumps to zero, the number of flowing layers, the stresses at the boundary, the
dilatancy, and the inertial number I and friction mu = P_xy/P_yy across the cell.

Every number is computed on the whole steady state and on each block of frames; its error is
the standard error of the block values.
"""
from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pandas as pd

from ... import atomic, build, model
from ...analysis import stats, wall
from ...analysis.profiles import MIN_LAYER_SPACING, PlanarProfiles, grain_momentum, inside_packing, layers
from ...rundir import RunDir

#: a bin flows when its V_x exceeds this, in (gd)^1/2: well above the static crystal's noise
#: (|V_x| <= 0.05 measured) and well below the first flowing bin's (gamma_c x bin width)
FLOW_THRESHOLD = 0.1
#: gamma_c is the slope of the layers' V_x against their heights over this many flowing layers
#: just above the boundary. The flowing grains stay layered there and each layer slides nearly
#: as a whole, so a straight line through 0.25-d bins saw a staircase: its slope moved from 1.05
#: to 1.51 as its height went from 1 d to 3 d (measured at the Fig. 4 point)
BOUNDARY_LAYERS = 3
#: the other reasonable numbers of layers: half the spread of gamma_c over all of them is its
#: systematic error
BOUNDARY_LAYER_FITS = (2, 3, 4)
#: a static region must be at least this tall for there to be a boundary, in d
MIN_STATIC = 1.0
#: the bottom wall holds the static assembly when |V_static| is below both, (gd)^1/2 and a
#: fraction of U; the top wall grips when the grains beside it lag behind U by less than this
#: fraction of U
BOTTOM_HOLDS = (0.02, 0.01)
TOP_GRIPS = 0.3


def bottom_holds(v_static: float, U: float) -> bool:
    absolute, relative = BOTTOM_HOLDS
    return bool(abs(v_static) < absolute and abs(v_static) < relative * U)


def top_grips(top_slip: float, U: float) -> bool:
    return bool(top_slip < TOP_GRIPS * U)




def shear_rate(y: np.ndarray, v_x: np.ndarray, nu: np.ndarray) -> np.ndarray:
    """The local shear rate dV_x/dy (central differences) inside the packing. In the crystal
    some thin bins hold no grain centre (between its rows); V_x is interpolated across them."""
    inside = inside_packing(nu)
    known = inside & np.isfinite(v_x)
    out = np.full_like(v_x, np.nan)
    if known.sum() >= 2:
        filled = np.interp(y, y[known], v_x[known])
        out[inside] = np.gradient(filled, y)[inside]
    return out


def first_flowing(speeds: np.ndarray) -> int:
    """The index of the lowest layer of the flowing region, the run of layers at the top of the
    packing whose V_x exceeds FLOW_THRESHOLD: one above the highest layer that does not (0 when
    every layer flows, len(speeds) when the top layer does not)."""
    static = np.nonzero(~(np.asarray(speeds) > FLOW_THRESHOLD))[0]
    return int(static[-1]) + 1 if len(static) else 0


def boundary(y: np.ndarray, v_x: np.ndarray, nu: np.ndarray, rho: np.ndarray, y_c: np.ndarray,
             n_layers: int = BOUNDARY_LAYERS) -> tuple[float, float]:
    """(y_b, gamma_c): where the flowing region ends, and its shear rate there.

    The flowing region is the run of layers at the top of the packing whose V_x exceeds
    FLOW_THRESHOLD; gamma_c is the slope of a straight line through the V_x of its lowest
    ``n_layers`` layers against their heights, and y_b is where that line reaches V_x = 0."""
    inside = inside_packing(nu)
    heights, speeds = layers(y_c[inside], rho[inside], v_x[inside], y[1] - y[0])
    if len(heights) == 0:
        return math.nan, math.nan
    first = first_flowing(speeds)
    if first == len(heights) or first == 0 or heights[first - 1] - heights[0] < MIN_STATIC:
        return math.nan, math.nan  # nothing flows at the top, or nothing is static below
    if len(heights) - first < n_layers:
        return math.nan, math.nan  # too few flowing layers for this fit (the top layer slides)
    fit = slice(first, first + n_layers)
    slope, intercept = np.polyfit(heights[fit], speeds[fit], 1)
    y_b = -intercept / slope
    # the line reaches V_x = 0 within a layer of the top static layer and the first flowing one
    # (above it when that layer creeps and the profile curves); one that reaches it elsewhere
    # does not describe a boundary
    if slope <= 0 or not heights[first - 1] - MIN_LAYER_SPACING <= y_b <= heights[first] + MIN_LAYER_SPACING:
        return math.nan, math.nan
    return float(y_b), float(slope)


def flowing_layers(y_centres: np.ndarray, n_frames: int, y_b: float, L: float) -> float:
    """Layers of grains that flow: the grains above the boundary, per frame, over the number
    that fill one close-packed layer (L/d). It counts grains, so a dilated flow of 12 sparse
    layers and a dense one of 12 crowded layers both count 12."""
    return float(np.sum(y_centres > y_b) / n_frames / (L / model.D))


def _at(y, f, y0):
    return float(np.interp(y0, y, f))


def derived(y: np.ndarray, prof: dict) -> dict[str, float]:
    """The boundary numbers of one set of profiles (all frames, or one block)."""
    y_b, gamma_c = boundary(y, prof["V_x"], prof["nu"], prof["rho"], prof["y_c"])
    out = dict(y_b=y_b, gamma_c=gamma_c)
    if "P_xy" in prof and math.isfinite(y_b):
        for c in ("xx", "yy", "xy"):
            out[f"P_{c}_b"] = _at(y, prof[f"P_{c}"], y_b)
        out["mu_b"] = out["P_xy_b"] / out["P_yy_b"] if out["P_yy_b"] > 0 else math.nan
        out["theta_r_b_deg"] = math.degrees(math.atan(out["mu_b"]))
    return out


def analyze(run: RunDir | Path, bin_width: float = 0.25) -> tuple[pd.DataFrame, dict, pd.DataFrame]:
    """Profiles and summary of a Couette run after its automatically detected steady start."""
    run = RunDir.of(run)
    u = run.universe()
    p = run.params
    series = run.series()
    shear = series[series.t > p.t_settle]
    # the transient ends when the wall height, the shear stress and the grains' momentum are all
    # stationary: at U = 33.5 the momentum levels off 40-65 (d/g)^1/2 after h and P_xy do
    t_frames, momentum = grain_momentum(u)
    sheared = t_frames > p.t_settle
    starts = [shear.t.iloc[stats.mser_start(shear[c].to_numpy())] for c in ("h", "Pxy_top")]
    starts.append(t_frames[sheared][stats.mser_start(momentum[sheared])])
    # the deck dumps from the end of a pre-shear on, so t_steady, never before the momentum's
    # start, never lets the pre-shear at U_pre into the steady state at U
    t_steady = float(max(starts))
    first = int(np.searchsorted(t_frames, t_steady))
    prof = PlanarProfiles(u, bin_width=bin_width).run(start=first).results
    y = prof.y

    whole = derived(y, prof)
    blocks = [derived(y, b) for b in prof.blocks]
    # a run with a stopping rule records where it stopped, and why (granflow_wf.stopping)
    stopped = run.result().get("stopping")
    t_end = stopped["t"] if stopped else p.t_settle + p.t_shear
    summary = {"U": p.U, "t_steady": t_steady, "n_frames": int(prof.n_frames),
               "averaged_time": float(t_end - t_steady)}
    if stopped:
        summary["stopping"] = stopped
    for key, value in whole.items():
        vals = np.array([b.get(key, math.nan) for b in blocks], float)
        vals = vals[np.isfinite(vals)]
        err = float(vals.std(ddof=1) / np.sqrt(len(vals))) if len(vals) > 1 else math.nan
        summary[key] = {"value": value, "error": err}

    wall_steady = wall.summary(series, t_steady)
    settle = series[(series.t > 0.8 * p.t_settle) & (series.t <= p.t_settle)]
    summary["h"] = dict(zip(("value", "error"), wall_steady["h"]))
    summary["h_static"] = {"value": float(settle.h.mean()), "error": float(settle.h.std(ddof=1) / np.sqrt(len(settle)))}
    summary["dilatancy"] = {"value": summary["h"]["value"] - summary["h_static"]["value"],
                            "error": float(np.hypot(summary["h"]["error"], summary["h_static"]["error"]))}
    for key in ("Pxy_top", "Pxy_bottom", "Pyy_top"):
        summary[key] = dict(zip(("value", "error"), wall_steady[key]))
    # slip at the walls: the static assembly's V_x over its lowest 3 d (0 when the bottom wall
    # holds it), and how far the grains next to the top wall lag behind U
    filled = np.nonzero(inside_packing(prof.nu) & np.isfinite(prof.V_x) & np.isfinite(prof.V_x_err))[0]
    low = filled[y[filled] < y[filled[0]] + 3.0]
    high = filled[y[filled] > y[filled[-1]] - 1.0]
    for key, idx, ref in (("V_static", low, 0.0), ("top_slip", high, p.U)):
        summary[key] = {"value": float(ref - np.average(prof.V_x[idx], weights=prof.nu[idx])) * (1 if ref else -1),
                        "error": float(np.sqrt(np.sum((prof.V_x_err[idx] * prof.nu[idx]) ** 2)) / prof.nu[idx].sum())}
    if math.isfinite(whole["y_b"]):
        grains = u.select_atoms(build.GRAINS)
        frames = [grains.positions[:, 1] + run.origin[1] for _ in u.trajectory[first:]]
        centres = np.concatenate(frames)
        # the boundary's error carries over: the count at y_b -/+ its error
        n = prof.n_frames
        layers = [flowing_layers(centres, n, whole["y_b"] + k * summary["y_b"]["error"], p.L) for k in (-1, 0, 1)]
        summary["flowing_layers"] = {"value": layers[1], "error": abs(layers[0] - layers[2]) / 2}
        _block_numbers(blocks, frames, series, t_frames[first:], p.L)

    if math.isfinite(whole["gamma_c"]):
        # how much the number of layers fitted moves gamma_c: a systematic error beside the
        # statistical one
        by_layers = {str(n): boundary(y, prof.V_x, prof.nu, prof.rho, prof.y_c, n)[1] for n in BOUNDARY_LAYER_FITS}
        found = [g for g in by_layers.values() if math.isfinite(g)]
        summary["gamma_c"].update(systematic=0.5 * (max(found) - min(found)), by_layers=by_layers)
    summary["theta_r_balance_deg"] = _theta_r_balance(summary)
    summary["stationarity"] = stationarity(series[series.t > t_steady], t_frames[first:], momentum[first:], blocks)

    gd = shear_rate(y, prof.V_x, prof.nu)
    table = pd.DataFrame(dict(y=y, nu=prof.nu, nu_err=prof.nu_err, rho=prof.rho, y_c=prof.y_c, V_x=prof.V_x,
                              V_x_err=prof.V_x_err, gamma_dot=gd))
    for c in ("xx", "yy", "xy"):
        for part in ("", "_kinetic", "_contact"):
            table[f"P_{c}{part}"] = prof[f"P_{c}{part}"]
            table[f"P_{c}{part}_err"] = prof[f"P_{c}{part}_err"]
    with np.errstate(invalid="ignore", divide="ignore"):
        table["mu"] = prof.P_xy / prof.P_yy
        table["I"] = np.abs(gd) * model.D / np.sqrt(prof.P_yy / model.RHO_GRAIN)
    paper = pd.DataFrame(dict(y=prof.paper.y, nu=prof.paper.nu, P_xx=prof.paper.P_xx, P_yy=prof.paper.P_yy,
                              P_xy=prof.paper.P_xy, P_xx_err=prof.paper.P_xx_err, P_yy_err=prof.paper.P_yy_err,
                              P_xy_err=prof.paper.P_xy_err, nu_err=prof.paper.nu_err))
    return table, summary, paper


def _theta_r_balance(s: dict) -> dict:
    """The stress route to theta_r from momentum balance alone: in a steady cell P_xy is the same
    at every height, the top wall's traction, and P_yy at the boundary is the top wall's load
    plus the weight of the grains above the boundary, one mg/d for each flowing layer (a layer
    is L/d grains of weight m g over the length L)."""
    if "flowing_layers" not in s:
        return {"value": None, "error": None}
    pxy, pyy, layers = (s[k]["value"] for k in ("Pxy_top", "Pyy_top", "flowing_layers"))
    e_xy, e_yy, e_layers = (s[k]["error"] for k in ("Pxy_top", "Pyy_top", "flowing_layers"))
    p_yy_b = pyy + layers * model.M * model.G / model.D
    mu = pxy / p_yy_b
    mu_err = mu * math.hypot(e_xy / pxy, math.hypot(e_yy, e_layers) / p_yy_b)
    return {"value": math.degrees(math.atan(mu)), "error": math.degrees(mu_err / (1 + mu * mu)),
            "P_yy_b": p_yy_b}


def _block_numbers(blocks: list[dict], frames: list[np.ndarray], series: pd.DataFrame, t_frames: np.ndarray,
                   L: float) -> None:
    """The reported numbers that the blocks' profiles alone do not give, block by block (the
    frames of a block as the profiles cut them): the flowing layers above the block's own
    boundary, and theta_r by momentum balance from the wall series over the block's time."""
    size = len(frames) // len(blocks)
    for k, b in enumerate(blocks):
        if not math.isfinite(b.get("y_b", math.nan)):
            continue
        mine = frames[k * size:(k + 1) * size]
        b["flowing_layers"] = flowing_layers(np.concatenate(mine), len(mine), b["y_b"], L)
        t0, t1 = t_frames[k * size], t_frames[(k + 1) * size - 1]
        during = series[(series.t >= t0) & (series.t <= t1)]
        if len(during):
            walls = {key: {"value": float(during[key].mean()), "error": 0.0} for key in ("Pxy_top", "Pyy_top")}
            layers = {"value": b["flowing_layers"], "error": 0.0}
            b["theta_r_balance_deg"] = _theta_r_balance({**walls, "flowing_layers": layers})["value"]


#: the reported numbers whose first and second halves of the steady state must agree: a slow
#: drift of the boundary can pass the momentum's and h's slopes (one run at U = 33.5 gave
#: gamma_c 1.56 +- 0.06 over 170 of shear and 1.38 +- 0.03 over 520, both steady by those)
HALVES = ("gamma_c", "y_b", "flowing_layers", "theta_r_balance_deg")


def stationarity(steady: pd.DataFrame, t_frames: np.ndarray, momentum: np.ndarray, blocks: list[dict]) -> dict:
    """Does anything drift over the averaged window? The slope of the grains' x momentum (from
    the averaged frames, at times ``t_frames``) and of h (from the series), each with its error
    and as the drift over the window relative to the mean; and for each reported number of
    HALVES, its mean over the first half of the blocks against the second half's. Steady when
    each slope and each difference is within the bound that any of them exceeds by chance with
    probability stats.STEADY_ALPHA (Student's t, Bonferroni over all of them; a difference's
    degrees of freedom by Welch)."""
    slopes = {"momentum_x": (t_frames, momentum), "h": (steady.t.to_numpy(), steady.h.to_numpy())}
    halves = {}
    for key in HALVES:
        x = np.array([b.get(key, math.nan) for b in blocks], float)
        parts = [h[np.isfinite(h)] for h in np.array_split(x, 2)]
        if all(len(h) >= 2 for h in parts):
            halves[key] = parts
    n_checks = len(slopes) + len(halves)
    window = float(t_frames[-1] - t_frames[0])
    bound = stats.critical_z(n_checks, dof=stats.N_BLOCKS - 2, alpha=stats.STEADY_ALPHA)
    out = {}
    for name, (t, x) in slopes.items():
        slope, err = stats.trend(t, x, min(stats.N_BLOCKS, len(x)))
        out[name] = dict(slope=slope, error=err, drift=slope * window / abs(float(np.mean(x))),
                         steady=bool(abs(slope) <= bound * err))
    for name, (a, b) in halves.items():
        sa, sb = a.std(ddof=1) / np.sqrt(len(a)), b.std(ddof=1) / np.sqrt(len(b))
        difference, err = float(b.mean() - a.mean()), float(np.hypot(sa, sb))
        dof = float(stats.welch_dof(sa, len(a), sb, len(b))) if err > 0 else math.inf
        limit = stats.critical_z(n_checks, dof=dof, alpha=stats.STEADY_ALPHA)
        out[name] = dict(first=float(a.mean()), second=float(b.mean()), difference=difference, error=err,
                         limit=limit, drift=difference / abs(float(np.mean(np.r_[a, b]))),
                         steady=bool(abs(difference) <= limit * err))
    out["steady"] = all(v["steady"] for v in out.values())
    out["bound"] = bound
    out["window"] = window
    return out


def write(run: RunDir | Path) -> dict:
    """``granflow analyze``: the Couette geometry's OUTPUTS, profiles.csv, profiles_paper.csv and
    summary.json, in the run directory."""
    run = RunDir.of(run)
    table, summary, paper = analyze(run)
    atomic.to_csv(table, run.output("profiles"))
    atomic.to_csv(paper, run.output("profiles_paper"))
    atomic.write_json(run.output("summary"), _finite(summary))
    return summary


def headline(s: dict) -> str:
    """The line ``granflow analyze`` prints: the boundary and wall numbers, and why one may be missing."""
    def show(key):
        v = s.get(key)
        if not v or v["value"] is None or not math.isfinite(v["value"]):
            return f"{key} = none"
        err = "" if v["error"] is None or not math.isfinite(v["error"]) else f" ± {v['error']:.2g}"
        return f"{key} = {v['value']:.4g}{err}"

    line = f"steady from t = {s['t_steady']:.1f} (d/g)^1/2; " + "; ".join(
        show(k) for k in ("gamma_c", "y_b", "flowing_layers", "h", "dilatancy", "Pxy_top", "P_xy_b", "P_yy_b"))
    line += " (gamma_c in (g/d)^1/2, y_b and h in d, stresses in mg/d)"
    # why a number may be missing, or not mean what it says: the walls, and the steady state
    notes = [f"the bottom wall lets the static assembly slide (V_static = {s['V_static']['value']:.2f} (gd)^1/2)"
             if not bottom_holds(s["V_static"]["value"], s["U"]) else "",
             f"the top wall slips over the grains (top_slip = {s['top_slip']['value']:.2f} (gd)^1/2)"
             if not top_grips(s["top_slip"]["value"], s["U"]) else "",
             "" if (s.get("stationarity") or {}).get("steady", True) else
             "not steady: " + ", ".join(f"{k} drifts by {v['drift']:+.0%}" for k, v in s["stationarity"].items()
                                        if isinstance(v, dict) and not v["steady"])]
    notes = [n for n in notes if n]
    rule = s.get("stopping")
    if rule:
        said = [f"{c} ± {v['sem']:.2g} (target {v['target']:g}, n_eff {v['n_eff']:.0f}"
                f"{'' if v['trusted'] else ', too few for its correlation time'})"
                for c, v in rule["observables"].items()]
        said += [f"{c} drifts" for c, v in rule["drift"].items() if not v["steady"]]
        line += (f"\nstopping rule: {'stopped' if rule['reached'] else 'not reached, sheared to the cap'} at "
                 f"t = {rule['t']:.1f}: {'; '.join(said)}")
    return line + ("\nnote: " + "; ".join(notes) if notes else "")


def _finite(x):
    """NaN (no boundary, no error) as JSON null."""
    if isinstance(x, dict):
        return {k: _finite(v) for k, v in x.items()}
    return None if isinstance(x, float) and not math.isfinite(x) else x
