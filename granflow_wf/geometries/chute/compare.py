"""The chute against the paper: theta_m (raised angles, the surface moves, extrapolated to a zero
ramp rate) and theta_r by the chute route (fixed angles, motion ceases) on the wall of Fig. 1(c),
from the angles table."""
from __future__ import annotations

import dataclasses
import math

import pandas as pd

from ... import paper
from ...analysis import stats
from ...analysis.verdicts import NOT_COMPARABLE, Row, checked, compare, over_thresholds, statement, verdict_of
from ...rundir import RunDir
from . import analysis as chute


def rows(angles: pd.DataFrame, fig1c: RunDir | None) -> list[Row]:
    """theta_m by the surface criterion, and the chute's theta_r from fixed angles on the wall of
    Fig. 1(c), from the angles table."""
    out = []
    wall = (fig1c.params.d_w, fig1c.derived["wall_gap"]) if fig1c is not None else None
    for r in angles.itertuples():
        if r.quantity == "theta_m" and r.protocol == "raise" and r.criterion == chute.SURFACE_MOVES:
            n = int(r.realisations) if pd.notna(r.realisations) else 1
            kind = "realisations + extrapolation to rate 0" if n > 1 else "extrapolation to rate 0 + thresholds"
            row = compare(f"θ_m, e = {r.e:g} ({r.route})", r.value, r.error, r.paper, r.paper_error,
                          error_kind=kind, realisations=n,
                          note=f"statistical {r.stat_error:.2f}, systematic {r.sys_error:.2f}; in √rate: "
                               f"{r.value_sqrt:.2f} ± {r.error_sqrt:.2f}")
            # the extrapolation's form is assumed: the verdict in the square root of the rate beside it
            in_sqrt = compare("", r.value_sqrt, r.error_sqrt, r.paper, r.paper_error).unconditioned
            out.append(dataclasses.replace(row, thresholds=over_thresholds(
                "the extrapolation to rate 0,", {"linear": row.unconditioned, "in √rate": in_sqrt})))
        elif (r.quantity == "theta_r" and r.protocol == "fixed" and r.criterion == chute.MOTION_CEASES
              and wall is not None and r.d_w == wall[0] and math.isclose(r.wall_gap, wall[1])):
            what = f"θ_r, chute route, e = {r.e:g} ({r.route})"
            # the slowest flow must shear down to the wall: a plug sliding on it measures the wall
            base = [(f"the base locks at the lowest flowing angle (V_base/V_surface = {r.base_ratio:.2f}, "
                     f"< {chute.BASE_LOCKS:g})", bool(r.base_locks))] if pd.notna(r.base_locks) else []
            if not math.isfinite(r.value) and math.isfinite(r.lowest_tried):
                # an upper bound: theta_r lies below the lowest angle tried, where it still flowed;
                # z is how far the paper's value lies above it, in the paper's errors
                z = max(0.0, r.paper - r.lowest_tried) / r.paper_error
                pre, ok = checked(base)
                out.append(Row(what, r.paper, r.paper_error, r.lowest_tried, None, "upper bound", 1, z,
                                verdict_of(z) if ok else NOT_COMPARABLE,
                                f"ours < {r.lowest_tried:g}, {z:.1f} σ_paper below the paper's value", pre,
                                note=f"below {r.lowest_tried:g} degrees, the lowest angle tried",
                                unconditioned=verdict_of(z)))
            else:
                out.append(compare(what, r.value, r.error, r.paper, r.paper_error, error_kind="bracket", realisations=1,
                                    preconditions=base))
    return out


def steady_flow_rows(runs: list[RunDir]) -> list[Row]:
    """Fig. 1(c): steady flow at the paper's angle and e, on each wall the study has a fixed
    angle at: moving at its end (the mean V_x or the surface layer's above v_c) and neither
    slowing down nor speeding up (V_x's slope over the averaged second half within
    stats.critical_z of its error)."""
    out = []
    for run in runs:
        p, s = run.params, run.summary()
        if p.protocol != "fixed" or p.theta_end != paper.FIG1C_THETA or p.e != paper.FIG1C_E:
            continue
        moving = bool(s["moving"][f"{chute.V_C:g}"])
        bound = stats.critical_z(1, dof=math.inf)
        level = abs(s["Vx_slope"]) <= bound * s["Vx_slope_err"]
        ours = (f"V_x = {s['Vx_final']:.2f}, surface layer {s['Vx_surface_final']:.2f} (gd)^1/2 at the end; dV_x/dt = "
                f"{s['Vx_slope']:+.4f} ± {s['Vx_slope_err']:.4f} over the last {s['t_averaged']:.0f} (d/g)^1/2")
        out.append(statement(f"Fig. 1(c): steady flow at θ = {p.theta_end:g}°, e = {p.e:g} (wall d_w = {p.d_w:g}, "
                             f"gaps {run.derived['wall_gap']:.2g} d)", "steady-state flow", ours, moving and level,
                             f"moving at the end (V_x or the surface layer's > {chute.V_C:g}) and |dV_x/dt| ≤ "
                             f"{bound:.2f} of its error", realisations=1))
    return out


def flow_start_rows(runs: list[RunDir]) -> list[Row]:
    """Where θ_m's flow starts: "flow initiated at the free surface". In a raise, the pile
    starts to shear inside (its surface layer runs v_c ahead of its base) before its base slides
    on the wall (the base layer faster than v_c), or the base never slides; a pile whose base
    slides first moved as a block on the wall. Over every raise of an e on a wall."""
    ramps = [(run.params, run.summary()) for run in runs if run.params.protocol == "raise"]
    out = []
    for (e, d_w), group in pd.DataFrame([dict(e=p.e, d_w=p.d_w, s=s) for p, s in ramps]).groupby(["e", "d_w"]) \
            if ramps else []:
        first = []
        for s in group.s:
            shears, slides = s["angles_pile_shears"][f"{chute.V_C:g}"], s["angles_base_slides"][f"{chute.V_C:g}"]
            first.append((shears, slides, math.isfinite(shears) and not (math.isfinite(slides) and slides <= shears)))
        at_surface = sum(ok for *_, ok in first)
        shown = "; ".join(f"shears at {a:.1f}°, base slides at " + (f"{b:.1f}°" if math.isfinite(b) else "none")
                          for a, b, _ in first)
        out.append(statement(f"θ_m: the flow starts at the free surface, e = {e:g} (chute raised, wall d_w = {d_w:g})",
                             "flow initiated at the free surface", f"{at_surface} of {len(first)} raises: {shown}",
                             at_surface == len(first),
                             f"in every raise the pile shears (surface − base > {chute.V_C:g}) before its base slides "
                             f"(base > {chute.V_C:g}), or the base never slides", realisations=len(first)))
    return out
