"""The chute (Fig. 1c): the static yield angle theta_m, the angle of repose theta_r, and steady
free-surface flow.

The series (chute.dat) holds, per window: the angle theta, the grains' mean V_x, the mean V_x
of the surface layer (within two diameters of the highest grain) and of the base (within two
diameters of the wall), the kinetic energy per grain, the height of the centre of mass, and the
grains' stress on the bottom wall.

- A raise of theta (theta < theta_end) gives theta_m: the angle at which the surface's V_x
  first exceeds a threshold v_c and stays above it.
- A lowering (theta > theta_end), from a flowing pile, gives the angle at which the mean V_x
  last falls below v_c for good. A flow started above theta_m carries so much momentum that
  this lags far behind the angle (docs/results.md), so the study takes theta_r from fixed
  angles instead:
- A fixed angle, reached from a flowing start, either keeps flowing or stops (both the mean V_x
  and the surface layer's fall below v_c): theta_r lies between the highest angle at which it
  stops and the lowest at which it flows. A flowing run also gives the profiles of V_x and nu
  against depth, the Bagnold form, and the force balance P_xy/P_yy = tan(theta) in the bulk.

The criteria are measured velocities; each is reported for several thresholds, so that how
much the answer depends on v_c is shown, not assumed.
"""
from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pandas as pd
from scipy.optimize import curve_fit

from .. import atomic, paper
from ..rundir import RunDir
from . import stats
from .profiles import PlanarProfiles
#: flow thresholds on V_x, (gd)^1/2; the middle one is the headline value
THRESHOLDS = (0.05, 0.1, 0.2)
V_C = 0.1
#: the base locks when the base layer (the two layers on the wall) moves at less than this
#: fraction of the surface layer. A pile of 22 d that shears as Bagnold's v ∝ 1 - (1 - y/h)^(3/2)
#: down to the wall with no slip moves its lowest two layers at about 0.09 of its surface; a
#: plug that slides on the wall moves them at 0.5-1 (measured)
BASE_LOCKS = 0.2
#: a pile at rest has a locked base when its base layer moves slower than this, (gd)^1/2
BASE_AT_REST = 0.02


def base_locks(v_base: float, v_surface: float) -> bool:
    """The base layer stays with the wall: it lags the surface layer by BASE_LOCKS, or, in a
    pile at rest, it is at rest too."""
    if v_surface < V_C:
        return bool(abs(v_base) < BASE_AT_REST)
    return bool(v_base < BASE_LOCKS * v_surface)


def base_layer(summary) -> dict:
    """A fixed-angle run's final base and surface layers (from its chute.json, or a row of
    them): their V_x, the base's over the surface's where the pile flows, and whether the base
    locks."""
    v_base, v_surface = summary["Vx_base_final"], summary["Vx_base_final"] + summary["shear_final"]
    return dict(V_base=v_base, V_surface=v_surface, base_ratio=v_base / v_surface if v_surface > V_C else math.nan,
                base_locks=base_locks(v_base, v_surface))


#: a flow onset must last this long above v_c; an arrest must last to the end of the run
HOLD = 1.0
#: a fixed-angle run's final state: the means over this last part of it
T_FINAL = 10.0


def _crossing(t: np.ndarray, theta: np.ndarray, x: np.ndarray, v_c: float, rising: bool) -> float:
    """The angle at which ``x`` crosses v_c (upwards and stays above for HOLD when ``rising``;
    downwards for good otherwise), interpolated linearly between windows; NaN if it never does."""
    above = x > v_c
    if rising:
        window = max(1, int(round(HOLD / np.median(np.diff(t)))))
        for i in range(1, len(x) - window + 1):
            if above[i:i + window].all() and not above[i - 1]:
                w = (v_c - x[i - 1]) / (x[i] - x[i - 1])
                return float(theta[i - 1] + w * (theta[i] - theta[i - 1]))
        return math.nan
    if above[-1] or not above.any():
        return math.nan
    i = int(np.nonzero(above)[0][-1])  # the last window above: motion ceases after it
    w = (x[i] - v_c) / (x[i] - x[i + 1])
    return float(theta[i] + w * (theta[i + 1] - theta[i]))


def ramp(run: RunDir | Path) -> dict:
    """theta_m (raise) or theta_r (lowering) of a ramp run, for each threshold."""
    run = RunDir.of(run)
    p, d = run.record["params"], run.derived
    s = run.series()
    s = s[s.t > d["t_ramp0"]]
    raising = run.params.protocol == "raise"
    column = "Vx_surface" if raising else "Vx"
    t, theta, x = (s[c].to_numpy() for c in ("t", "theta", column))
    angles = {f"{v:g}": _crossing(t, theta, x, v, rising=raising) for v in THRESHOLDS}
    out = dict(run=run.dir.name, e=p["e"], d_w=p["d_w"], kind="theta_m" if raising else "theta_r",
               rate=d["ramp_rate"], criterion=f"{column} crosses v_c", angles=angles, angle=angles[f"{V_C:g}"])
    if raising:
        # how the flow starts: sliding on the wall as a block (the base moves), or shearing
        # inside the pile (the surface runs ahead of the base)
        shear = (s.Vx_surface - s.Vx_base).to_numpy()
        out["angles_base_slides"] = {f"{v:g}": _crossing(t, theta, s.Vx_base.to_numpy(), v, rising=True)
                                     for v in THRESHOLDS}
        out["angles_pile_shears"] = {f"{v:g}": _crossing(t, theta, shear, v, rising=True) for v in THRESHOLDS}
    return out


def bagnold(depth_from_surface: np.ndarray, h: float, v_s: float, a: float) -> np.ndarray:
    """Bagnold's profile of a steady chute flow, v(y) = v_s - a (h - y)^{3/2}, with y the height
    above the base and h the surface: v is proportional to h^{3/2} - (h - y)^{3/2} when v(0) = 0."""
    return v_s - a * np.clip(depth_from_surface, 0, None) ** 1.5


def steady(run: RunDir | Path, t_steady: float | None = None, margin: float = 3.0) -> tuple[dict, pd.DataFrame]:
    """A fixed-angle run: is it steady, its profiles over the second half, the Bagnold fit and
    the force balance P_xy/P_yy = tan(theta) in the bulk, ``margin`` away from the wall and the
    surface."""
    run = RunDir.of(run)
    p, d = run.record["params"], run.derived
    s = run.series()
    end = s.t.iloc[-1]
    t0 = t_steady if t_steady is not None else d["t_tilt0"] + 0.5 * (end - d["t_tilt0"])
    late = s[s.t > t0]
    # steady means no net acceleration over the averaged part: the slope of V_x(t), with its error
    slope, cov = np.polyfit(late.t, late.Vx, 1, cov=True)
    tan = math.tan(math.radians(p["theta_end"]))
    wall_ratio = stats.mean_sem((late.Pxy_bottom / late.Pyy_bottom).to_numpy())
    u = run.universe()
    start = int(np.searchsorted(run.frame_steps() * p["dt"], t0))
    prof = PlanarProfiles(u).run(start=start)
    r = prof.results
    table = pd.DataFrame({k: r[k] for k in ("y", "nu", "nu_err", "V_x", "V_x_err", "P_xx", "P_yy", "P_yy_err",
                                            "P_xy", "P_xy_err")})
    # the free surface: where nu falls through half its bulk value
    inside = table.nu > 0.5 * table.nu[table.y > 0.5].max()
    h = float(table.y[inside].max())
    bulk = (table.y > margin) & (table.y < h - margin) & (table.P_yy > 0)
    ratio = table.P_xy[bulk] / table.P_yy[bulk]
    # the force balance bin by bin, with the profiles' block errors
    z = (table.P_xy - tan * table.P_yy)[bulk] / np.hypot(table.P_xy_err, tan * table.P_yy_err)[bulk]
    final = s[s.t > end - T_FINAL]
    # the final state against each threshold: moving (the mean V_x, or the surface layer's: at
    # rest on average, a pile can still roll its top row), and shearing rather than sliding on
    # the wall as a block (surface against base)
    v_final, surface_final = float(final.Vx.mean()), float(final.Vx_surface.mean())
    shear_final = float((final.Vx_surface - final.Vx_base).mean())
    out = dict(run=run.dir.name, e=p["e"], d_w=p["d_w"], wall_gap=d["wall_gap"], theta=p["theta_end"],
               tan_theta=tan, Vx_final=v_final, Vx_base_final=float(final.Vx_base.mean()),
               Vx_surface_final=surface_final, shear_final=shear_final,
               moving={f"{v:g}": max(v_final, surface_final) > v for v in THRESHOLDS},
               shearing={f"{v:g}": shear_final > v for v in THRESHOLDS},
               t_averaged=float(end - t0), Vx_mean=float(late.Vx.mean()), Vx_slope=float(slope[0]),
               Vx_slope_err=float(math.sqrt(cov[0, 0])), flowing=bool(v_final > V_C),
               wall_Pxy_over_Pyy=[float(x) for x in wall_ratio], surface=h,
               bulk_Pxy_over_Pyy=float(ratio.mean()) if len(ratio) else None,
               bulk_Pxy_over_Pyy_spread=float(ratio.std()) if len(ratio) > 1 else None, bulk_margin=margin,
               bulk_balance_max_abs_z=float(np.abs(z).max()) if len(z) else None, bulk_bins=int(bulk.sum()),
               n_frames=int(prof.n_frames))
    flowing = table.V_x.notna() & (table.y > 0.5) & (table.y < h)
    if out["flowing"] and flowing.sum() > 5:
        y, v = table.y[flowing].to_numpy(), table.V_x[flowing].to_numpy()
        (v_s, a), _ = curve_fit(lambda y, v_s, a: bagnold(h - y, h, v_s, a), y, v, p0=(v.max(), v.max() / h ** 1.5))
        fit = bagnold(h - y, h, v_s, a)
        out.update(bagnold_v_s=float(v_s), bagnold_a=float(a),
                   bagnold_rms=float(np.sqrt(np.mean((v - fit) ** 2))), bagnold_v_at_base=float(v_s - a * h ** 1.5))
        table["V_bagnold"] = bagnold(h - table.y, h, v_s, a).where(flowing)
    return out, table


#: a fixed-angle run's profiles, beside its chute.json (a ramp has none)
PROFILES = "chute_profiles.csv"


def write(run: RunDir | Path) -> dict:
    """``granflow analyze``: chute.json, and a fixed-angle run's profiles (see Chute.protocol)."""
    run = RunDir.of(run)
    if run.params.protocol == "fixed":
        out, table = steady(run)
        atomic.to_csv(table, run / PROFILES)
    else:
        out = ramp(run)
        (run / PROFILES).unlink(missing_ok=True)
    atomic.write_json(run / run.geometry.OUTPUTS[0], out)
    return out


def _ramps(group: pd.DataFrame, key: str) -> dict:
    """A ramp's angle at zero ramp rate: a straight line through every run's angle (at v_c)
    against its rate, read at rate 0. Its error has three parts, in quadrature: the line's
    standard error at 0 from the scatter of the realisations about it; the extrapolation itself
    (from the slowest rate to 0), a systematic error, since the line's form is assumed; and half
    the spread over the thresholds, run by run. With one rate, the mean at that rate, and the
    spread of its realisations."""
    rates = group.rate.abs().to_numpy()
    main = np.array([a[f"{V_C:g}"] for a in group[key]], float)
    ok = np.isfinite(main)
    rates, main = rates[ok], main[ok]
    thresholds = [0.5 * (max(v) - min(v)) for a in group[key] if len(v := [x for x in a.values() if math.isfinite(x)])]
    if len(main) == 0:
        return dict(value=math.nan, error=math.nan, stat_error=math.nan, sys_error=math.nan, n=len(group))
    slowest = main[rates == rates.min()].mean()
    if len(set(rates)) >= 2:
        if len(main) > 2:
            (_, value), cov = np.polyfit(rates, main, 1, cov=True)
            stat = float(np.sqrt(cov[1, 1]))
        else:
            (_, value), stat = np.polyfit(rates, main, 1), math.nan
        extrapolation = float(abs(value - slowest))
    else:
        value, extrapolation = float(main.mean()), 0.0
        stat = float(main.std(ddof=1) / np.sqrt(len(main))) if len(main) > 1 else math.nan
    threshold = float(np.mean(thresholds)) if thresholds else 0.0
    parts = [x for x in (stat, extrapolation, threshold) if math.isfinite(x)]
    by_rate = pd.Series(main).groupby(rates)
    detail = "; ".join(f"{r:+.3g} deg/(d/g)^1/2: {m.mean():.2f}" + (f" ± {m.std(ddof=1) / np.sqrt(len(m)):.2f} (n = {len(m)})"
                                                                   if len(m) > 1 else "")
                       for r, m in sorted(by_rate, reverse=True))
    detail += (f"; at rate 0: {value:.2f} (statistical {stat:.2f}, extrapolation {extrapolation:.2f}, "
               f"thresholds {threshold:.2f})")
    return dict(value=float(value), error=float(np.sqrt(np.sum(np.square(parts)))), stat_error=stat,
                sys_error=math.hypot(extrapolation, threshold), n=len(group), detail=detail,
                realisations=int(by_rate.size().min()))


def _bracket(group: pd.DataFrame, key: str) -> dict:
    """theta_r from fixed angles: between the highest angle that stops and the lowest that keeps
    going, at v_c = 0.1; the uncertainty is half that gap, widened to the bracket's spread over
    the thresholds. Angles that contradict each other (a stop above a flow) widen it too. With no
    stop, ``lowest_tried`` bounds theta_r from above."""
    def split(v):  # the runs that go on, and the angles that stop, at threshold v
        on = group[[m[f"{v:g}"] for m in group[key]]]
        return on.sort_values("theta"), sorted(group[[not m[f"{v:g}"] for m in group[key]]].theta)

    def bounds(v):
        on, stopped = split(v)
        return (max(stopped) if stopped else math.nan, on.theta.min() if len(on) else math.nan)
    lo, hi = bounds(V_C)
    every = [b for v in THRESHOLDS for b in bounds(v) if math.isfinite(b)]
    value = 0.5 * (lo + hi)
    error = 0.5 * (max(every) - min(every)) if every else math.nan
    going, stops = split(V_C)
    detail = (f"stops at {', '.join(f'{t:g}' for t in stops) or 'none'}; "
              f"goes on at {', '.join(f'{t:g}' for t in going.theta) or 'none'}")
    if not stops:
        detail = f"below {going.theta.min():g} degrees (the lowest tried): " + detail
    ratio, locks = math.nan, None
    if len(going):
        # is the slowest flow still dying out? its V_x and the trend of V_x over the second half
        r = going.iloc[0]
        detail += (f"; at {r.theta:g}: V_x = {r.Vx_final:.2f}, dV_x/dt = {r.Vx_slope:+.4f} ± {r.Vx_slope_err:.4f} "
                   f"(gd)^1/2 per (d/g)^1/2")
        # does the slowest flow shear down to the wall, or slide on it as a plug?
        base = base_layer(going.iloc[0])
        ratio, locks = base["base_ratio"], base["base_locks"]
    return dict(value=value, error=error, n=len(group), detail=detail,
                lowest_tried=float(going.theta.min()) if not stops and len(going) else math.nan,
                base_ratio=ratio, base_locks=locks)


PAPER = {**{("theta_m", e): (paper.THETA_M, paper.THETA_M_ERR) for e in paper.THETA_R_CHUTE},
         **{("theta_r", e): v for e, v in paper.THETA_R_CHUTE.items()}}
#: the columns of the angles table: what, by which protocol and criterion, on which wall or at
#: which state point (the summary selects rows by these values), and the result
ANGLE_COLUMNS = ["quantity", "e", "protocol", "criterion", "d_w", "wall_gap", "U", "P_ext", "run", "route",
                 "value", "error", "stat_error", "sys_error", "n", "realisations", "lowest_tried", "base_ratio",
                 "base_locks", "detail", "paper", "paper_error", "agrees"]
#: criteria, as the table names them
SURFACE_MOVES, PILE_SHEARS = "the surface moves", "the pile shears (surface runs ahead of base)"
MOTION_CEASES, SHEAR_CEASES = "motion ceases", "shear ceases"
STRESS_AT_BOUNDARY = "P_xy/P_yy at the phase boundary"


def angles_table(chute_runs: list[Path], couette_runs: list[Path]) -> pd.DataFrame:
    """theta_m and theta_r for each e and route, with uncertainties and the paper's values.

    Ramps: extrapolated to a zero ramp rate, see ``_ramps``. Fixed angles: see ``_bracket``.
    Stress route: tan theta_r = P_xy/P_yy at the Couette phase boundary, from every analysed
    Couette run that has one, with its error."""
    rows = []
    runs = [RunDir(r) for r in chute_runs]
    summaries = [run.json(run.geometry.OUTPUTS[0]) | dict(wall_gap=run.derived["wall_gap"]) for run in runs]
    ramps = [r for r in summaries if "kind" in r]
    for (kind, e, d_w, gap), group in (pd.DataFrame(ramps).groupby(["kind", "e", "d_w", "wall_gap"]) if ramps else []):
        protocol = "raise" if kind == "theta_m" else "lower"
        criteria = [("angles", SURFACE_MOVES if kind == "theta_m" else MOTION_CEASES)]
        if kind == "theta_m":
            criteria.append(("angles_pile_shears", PILE_SHEARS))
        for key, criterion in criteria:
            rows.append(dict(quantity=kind, e=e, protocol=protocol, criterion=criterion, d_w=d_w, wall_gap=gap,
                             route=f"chute, {'raised' if kind == 'theta_m' else 'lowered'}: {criterion}, "
                                   "extrapolated to a zero ramp rate",
                             **_ramps(group, key), paper=PAPER[(kind, e)][0], paper_error=PAPER[(kind, e)][1]))
    fixed = pd.DataFrame([r for r in summaries if "moving" in r])
    for (e, d_w, gap), group in fixed.groupby(["e", "d_w", "wall_gap"]) if not fixed.empty else []:
        for criterion, key in ((MOTION_CEASES, "moving"), (SHEAR_CEASES, "shearing")):
            rows.append(dict(quantity="theta_r", e=e, protocol="fixed", criterion=criterion, d_w=d_w, wall_gap=gap,
                             route=f"chute, fixed angles, {criterion}; wall d_w = {d_w:g}, gaps {gap:.2g} d",
                             **_bracket(group, key), paper=PAPER[("theta_r", e)][0],
                             paper_error=PAPER[("theta_r", e)][1]))
    for run in map(RunDir, couette_runs):
        th = run.json(run.geometry.OUTPUTS[-1]).get("theta_r_b_deg") or {}
        if th.get("value") is None or not math.isfinite(th["value"]):
            continue
        p = run.record["params"]
        known = p["e"] == paper.THETA_R_STRESS_E
        rows.append(dict(quantity="theta_r", e=p["e"], protocol="couette", criterion=STRESS_AT_BOUNDARY,
                         d_w=p["d_w"], wall_gap=run.derived["wall_gap"], U=p["U"], P_ext=p["P_ext"], run=run.dir.name,
                         route=f"stress at the Couette boundary, U = {p['U']:g}, P_ext = {p['P_ext']:g}",
                         value=th["value"], error=th["error"], n=1, detail=run.dir.name,
                         paper=paper.THETA_R_STRESS if known else None,
                         paper_error=paper.THETA_R_STRESS_ERR if known else None))
    t = pd.DataFrame(rows, columns=ANGLE_COLUMNS)
    if not t.empty:
        diff = (t.value - t.paper).abs()
        bound = np.maximum(t.error.fillna(0), t.paper_error.fillna(0))
        # no verdict without a paper value or without our measurement
        t["agrees"] = np.where(t.paper.isna() | t.value.isna(), None, diff <= bound)
    return t
