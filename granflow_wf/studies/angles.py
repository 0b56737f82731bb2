"""The angles table: the chute's theta_m (raised angles, extrapolated to a zero ramp rate) and
theta_r (fixed angles), with the stress route to theta_r at the Couette cell's phase boundary
beside them, each against the paper's value.

A study across two geometries: the chute's angles and the Couette cell's stress route answer the
same question of the paper, the angle of repose.
"""
from __future__ import annotations

import math
from pathlib import Path

import matplotlib.pyplot as plt
import numpy as np
import pandas as pd

from .. import paper
from ..analysis import plotting
from ..geometries.chute.analysis import (
    MOTION_CEASES,
    PILE_SHEARS,
    SHEAR_CEASES,
    SURFACE_MOVES,
    THRESHOLDS,
    V_C,
    base_layer,
)
from ..geometries.couette import figures as couette_figures
from ..rundir import RunDir


def _threshold_spreads(runs_angles) -> list[float]:
    """Each run's half spread of its angle over the thresholds (its angles by threshold)."""
    return [0.5 * (max(v) - min(v)) for a in runs_angles if len(v := [x for x in a.values() if math.isfinite(x)])]


def at_zero_rate(group: pd.DataFrame, key: str) -> dict:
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
    thresholds = _threshold_spreads(group[key])
    if len(main) == 0:
        return dict(value=math.nan, error=math.nan, stat_error=math.nan, sys_error=math.nan, n=len(group))
    slowest = main[rates == rates.min()].mean()
    threshold = float(np.mean(thresholds)) if thresholds else 0.0
    value, stat, extrapolation = _extrapolate(rates, main, slowest)
    # the line's form is assumed: in the square root of the rate too (a creep-like approach to the
    # static angle), whose value at 0 the summary shows beside the linear one
    value_sqrt, stat_sqrt, extrapolation_sqrt = _extrapolate(np.sqrt(rates), main, slowest)
    parts = [x for x in (stat, extrapolation, threshold) if math.isfinite(x)]
    by_rate = pd.Series(main).groupby(rates)
    detail = "; ".join(f"{r:+.3g} deg/(d/g)^1/2: {m.mean():.2f}"
                       + (f" ± {m.std(ddof=1) / np.sqrt(len(m)):.2f} (n = {len(m)})"
                                                                   if len(m) > 1 else "")
                       for r, m in sorted(by_rate, reverse=True))
    detail += (f"; at rate 0: {value:.2f} (statistical {stat:.2f}, extrapolation {extrapolation:.2f}, "
               f"thresholds {threshold:.2f})")
    parts_sqrt = [x for x in (stat_sqrt, extrapolation_sqrt, threshold) if math.isfinite(x)]
    return dict(value=float(value), error=float(np.sqrt(np.sum(np.square(parts)))), stat_error=stat,
                sys_error=math.hypot(extrapolation, threshold), n=len(group), detail=detail,
                realisations=int(by_rate.size().min()), value_sqrt=float(value_sqrt),
                error_sqrt=float(np.sqrt(np.sum(np.square(parts_sqrt)))))


def _extrapolate(x: np.ndarray, angles: np.ndarray, slowest: float) -> tuple[float, float, float]:
    """A straight line through the angles against x (the rate, or a function of it), read at
    x = 0: its value, its standard error from the scatter about it, and the extrapolation from
    the slowest rate's mean (a systematic error). With one rate, the mean and its spread."""
    if len(set(x)) < 2:
        return float(angles.mean()), float(angles.std(ddof=1) / np.sqrt(len(angles))) if len(angles) > 1 else \
            math.nan, 0.0
    if len(angles) > 2:
        (_, value), cov = np.polyfit(x, angles, 1, cov=True)
        stat = float(np.sqrt(cov[1, 1]))
    else:
        (_, value), stat = np.polyfit(x, angles, 1), math.nan
    return float(value), stat, float(abs(value - slowest))


def at_each_rate(group: pd.DataFrame, key: str) -> list[dict]:
    """A ramp's angle at each ramp rate tried (at v_c), before any extrapolation: the mean over
    the realisations at that rate, its standard error with two or more, else half the spread
    over the thresholds (the ``at_zero_rate`` line is drawn through these)."""
    out = []
    for rate, runs in group.groupby(group.rate.abs()):
        found = [a for a in runs[key] if math.isfinite(a[f"{V_C:g}"])]
        if not found:
            continue
        main = np.array([a[f"{V_C:g}"] for a in found])
        error = float(main.std(ddof=1) / np.sqrt(len(main))) if len(main) > 1 else float(
            np.mean(_threshold_spreads(found)))
        out.append(dict(rate=float(rate), value=float(main.mean()), error=error, n=len(main), realisations=len(main),
                        detail=f"at {rate:g} deg/(d/g)^1/2, {len(main)} run{'s' * (len(main) > 1)}"))
    return out


def bracket(group: pd.DataFrame, key: str) -> dict:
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


#: the angles table
TABLE = "angles.csv"

PAPER = {**{("theta_m", e): (paper.THETA_M, paper.THETA_M_ERR) for e in paper.THETA_R_CHUTE},
         **{("theta_r", e): v for e, v in paper.THETA_R_CHUTE.items()}}
#: the columns of the angles table: what, by which protocol and criterion, on which wall or at
#: which state point (the summary selects rows by these values), and the result
ANGLE_COLUMNS = ["quantity", "e", "protocol", "criterion", "d_w", "wall_gap", "U", "P_ext", "run", "route", "rate",
                 "value", "error", "stat_error", "sys_error", "value_sqrt", "error_sqrt", "n", "realisations",
                 "lowest_tried", "base_ratio", "base_locks", "detail", "paper", "paper_error", "agrees"]
STRESS_AT_BOUNDARY = "P_xy/P_yy at the phase boundary"


def angles_table(chute_runs: list[Path], couette_runs: list[Path]) -> pd.DataFrame:
    """theta_m and theta_r for each e and route, with uncertainties and the paper's values.

    Ramps: extrapolated to a zero ramp rate, see ``at_zero_rate``. Fixed angles: see ``bracket``.
    Stress route: tan theta_r = P_xy/P_yy at the Couette phase boundary, from every analysed
    Couette run that has one, with its error."""
    rows = []
    runs = [RunDir(r) for r in chute_runs]
    summaries = [run.summary() | dict(wall_gap=run.derived["wall_gap"]) for run in runs]
    ramps = [r for r in summaries if "kind" in r]
    for (kind, e, d_w, gap), group in (pd.DataFrame(ramps).groupby(["kind", "e", "d_w", "wall_gap"]) if ramps else []):
        protocol = "raise" if kind == "theta_m" else "lower"
        criteria = [("angles", SURFACE_MOVES if kind == "theta_m" else MOTION_CEASES)]
        if kind == "theta_m":
            criteria.append(("angles_pile_shears", PILE_SHEARS))
        for key, criterion in criteria:
            rows.append(dict(quantity=kind, e=e, protocol=protocol, criterion=criterion, d_w=d_w, wall_gap=gap,
                             route=f"chute, {'raised' if kind == 'theta_m' else 'lowered'}: {criterion}, "
                                   f"extrapolated to a zero ramp rate; wall d_w = {d_w:g}, gaps {gap:.2g} d",
                             **at_zero_rate(group, key), paper=PAPER[(kind, e)][0], paper_error=PAPER[(kind, e)][1]))
            # the angle at each finite rate, as measured (no extrapolation, no comparison)
            rows += [dict(quantity=kind, e=e, protocol=f"{protocol} at a rate", criterion=criterion, d_w=d_w,
                          wall_gap=gap, route=f"chute, {protocol} at {r['rate']:g} deg/(d/g)^1/2: {criterion}", **r)
                     for r in at_each_rate(group, key)]
    fixed = pd.DataFrame([r for r in summaries if "moving" in r])
    for (e, d_w, gap), group in fixed.groupby(["e", "d_w", "wall_gap"]) if not fixed.empty else []:
        for criterion, key in ((MOTION_CEASES, "moving"), (SHEAR_CEASES, "shearing")):
            rows.append(dict(quantity="theta_r", e=e, protocol="fixed", criterion=criterion, d_w=d_w, wall_gap=gap,
                             route=f"chute, fixed angles, {criterion}; wall d_w = {d_w:g}, gaps {gap:.2g} d",
                             **bracket(group, key), paper=PAPER[("theta_r", e)][0],
                             paper_error=PAPER[("theta_r", e)][1]))
    for run in map(RunDir, couette_runs):
        th = run.summary().get("theta_r_b_deg") or {}
        if th.get("value") is None or not math.isfinite(th["value"]):
            continue
        p = run.params
        known = p.e == paper.THETA_R_STRESS_E
        rows.append(dict(quantity="theta_r", e=p.e, protocol="couette", criterion=STRESS_AT_BOUNDARY,
                         d_w=p.d_w, wall_gap=run.derived["wall_gap"], U=p.U, P_ext=p.P_ext, run=run.dir.name,
                         route=f"stress at the Couette boundary, U = {p.U:g}, P_ext = {p.P_ext:g}",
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


def theta_m(table: pd.DataFrame, e: float) -> tuple[float, float] | None:
    """Our theta_m at ``e`` (raised until the surface moves, extrapolated to a zero rate) and
    its error, from the angles table; None when the table has none."""
    row = table[(table.quantity == "theta_m") & (table.protocol == "raise") & (table.criterion == SURFACE_MOVES)
                & (table.e == e)]
    if row.empty or not math.isfinite(row.value.iloc[0]):
        return None
    return float(row.value.iloc[0]), float(row.error.iloc[0])


@plotting.one_at_a_time
def figure(table: pd.DataFrame, chute_runs: list[Path], path: Path) -> None:
    """The angles: (a) theta_m against the ramp rate at each e, the runs' angles when the surface
    moves, with the straight lines in the rate and in its square root that extrapolate them to
    rate 0; (b) theta_r's brackets: each fixed angle's final mean V_x (filled: still moving,
    open: at rest, at v_c), the bracket between the highest angle that stops and the lowest that
    goes on, and the paper's theta_r with its error."""
    fig, (ax_m, ax_r) = plt.subplots(1, 2, figsize=(11, 4.5))
    rates = table[(table.quantity == "theta_m") & (table.protocol == "raise at a rate")
                  & (table.criterion == SURFACE_MOVES)]
    for k, (e, g) in enumerate(rates.groupby("e")):
        c = f"C{k}"
        ax_m.errorbar(g.rate, g.value, yerr=g.error, fmt="o", color=c, capsize=3, label=f"e = {e:g}")
        if g.rate.nunique() >= 2:
            x = np.linspace(0, g.rate.max(), 50)
            for f, ls in ((lambda r: r, "-"), (np.sqrt, "--")):
                slope, at0 = np.polyfit(f(g.rate), g.value, 1)
                ax_m.plot(x, at0 + slope * f(x), color=c, ls=ls, lw=1)
    ax_m.plot([], [], color="0.4", lw=1, label="linear in the rate")
    ax_m.plot([], [], color="0.4", ls="--", lw=1, label="linear in √rate")
    ax_m.axhspan(paper.THETA_M - paper.THETA_M_ERR, paper.THETA_M + paper.THETA_M_ERR, color="0.85",
                 label=rf"the paper: $\theta_m$ = {paper.THETA_M:g} ± {paper.THETA_M_ERR:g}°")
    ax_m.set_xlim(left=0)
    ax_m.set_xlabel(r"ramp rate [deg/$(d/g)^{1/2}$]")
    ax_m.set_ylabel(r"$\theta$ when the surface moves [deg]")
    ax_m.set_title(r"(a) $\theta_m$ against the ramp rate", fontsize=9, loc="left")
    ax_m.legend(fontsize=7)
    fixed = pd.DataFrame([RunDir(d).summary() for d in chute_runs if RunDir(d).params.protocol == "fixed"])
    data = [rates.assign(panel="a")]
    if not fixed.empty:
        for k, (e, g) in enumerate(fixed.groupby("e")):
            c = f"C{k}"
            moving = np.array([m[f"{V_C:g}"] for m in g.moving])
            ax_r.plot(g.theta[moving], g.Vx_final[moving], "o", color=c, label=f"e = {e:g}: moving")
            ax_r.plot(g.theta[~moving], g.Vx_final[~moving], "o", mfc="white", color=c, label=f"e = {e:g}: at rest")
            b = table[(table.quantity == "theta_r") & (table.protocol == "fixed") & (table.criterion == MOTION_CEASES)
                      & (table.e == e)]
            for r in b.itertuples():
                if math.isfinite(r.value):
                    ax_r.axvspan(r.value - r.error, r.value + r.error, color=c, alpha=0.15)
            ref, ref_err = paper.THETA_R_CHUTE.get(e, (math.nan, math.nan))
            ax_r.errorbar([ref], [V_C], xerr=[ref_err], fmt="*", ms=10, color=c, capsize=3,
                          label=rf"the paper's $\theta_r$ at e = {e:g}")
        ax_r.axhline(V_C, color="0.5", ls=":", lw=1, label=f"$v_c$ = {V_C:g}")
        data.append(fixed[["e", "theta", "Vx_final"]].assign(panel="b"))
    ax_r.set_yscale("symlog", linthresh=0.01)
    ax_r.set_xlabel(r"fixed angle $\theta$ [deg]")
    ax_r.set_ylabel(r"final mean $V_x$ [$(gd)^{1/2}$]")
    ax_r.set_title(r"(b) $\theta_r$: the fixed angles, shaded: the bracket", fontsize=9, loc="left")
    ax_r.legend(fontsize=7)
    fig.tight_layout()
    plotting.save(fig, path, pd.concat(data, ignore_index=True), dpi=130)


def stress_figures(tables: list[str], outputs, angles_table: list[str]) -> None:
    """Figs. 2 and 5 and mu(I) from the Couette tables (the stress_figures rule's ``tables``
    files and ``outputs``), Fig. 5's static yield at our theta_m from the angles table when the
    study has a chute (``angles_table``: its file, or none)."""
    theta = theta_m(pd.read_csv(angles_table[0]), paper.FIG5_E) if angles_table else None
    couette_figures.stress_figures(Path(tables[0]).parent, outputs.fig2, outputs.fig5, outputs.mu_I, theta)
