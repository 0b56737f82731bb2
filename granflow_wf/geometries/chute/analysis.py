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

from ... import atomic
from ...analysis import stats
from ...analysis.profiles import PlanarProfiles
from ...rundir import RunDir
from .params import Chute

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


#: criteria, as the angles table names them
SURFACE_MOVES, PILE_SHEARS = "the surface moves", "the pile shears (surface runs ahead of base)"
MOTION_CEASES, SHEAR_CEASES = "motion ceases", "shear ceases"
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
    p, d = run.params, run.derived
    s = run.series()
    s = s[s.t > d["t_ramp0"]]
    raising = run.params.protocol == "raise"
    column = "Vx_surface" if raising else "Vx"
    t, theta, x = (s[c].to_numpy() for c in ("t", "theta", column))
    angles = {f"{v:g}": _crossing(t, theta, x, v, rising=raising) for v in THRESHOLDS}
    out = dict(run=run.dir.name, e=p.e, d_w=p.d_w, kind="theta_m" if raising else "theta_r",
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
    p, d = run.params, run.derived
    s = run.series()
    end = s.t.iloc[-1]
    t0 = t_steady if t_steady is not None else d["t_tilt0"] + 0.5 * (end - d["t_tilt0"])
    late = s[s.t > t0]
    # steady means no net acceleration over the averaged part: the slope of V_x(t), with its error
    slope, cov = np.polyfit(late.t, late.Vx, 1, cov=True)
    tan = math.tan(math.radians(p.theta_end))
    wall_ratio = stats.mean_sem((late.Pxy_bottom / late.Pyy_bottom).to_numpy())
    u = run.universe()
    start = int(np.searchsorted(run.frame_steps() * p.dt, t0))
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
    out = dict(run=run.dir.name, e=p.e, d_w=p.d_w, wall_gap=d["wall_gap"], theta=p.theta_end,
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
PROFILES = Chute.SOMETIMES[0]


def write(run: RunDir | Path) -> dict:
    """``granflow analyze``: chute.json, and a fixed-angle run's profiles (see Chute.protocol)."""
    run = RunDir.of(run)
    if run.params.protocol == "fixed":
        out, table = steady(run)
        atomic.to_csv(table, run / PROFILES)
    else:
        out = ramp(run)
        (run / PROFILES).unlink(missing_ok=True)
    atomic.write_json(run.output("summary"), out)
    return out


def headline(result: dict) -> str:
    """The line ``granflow analyze`` prints: the chute's numbers."""
    return ", ".join(f"{k} = {v}" for k, v in result.items() if not isinstance(v, (list, dict)))
