"""The Couette cell against the paper: Fig. 4's boundary (the critical shear rate, the flowing
layers, P_xx's enhancement), the dilatancy of Figs. 1(a, b), Fig. 2's flat curves and their drop
at small U, how the critical shear rate moves with the load and with e, Fig. 5's jump, mu(I),
and the stress route to theta_r. Each row's preconditions are the walls' slips and the
steadiness of its runs."""
from __future__ import annotations

import dataclasses
import math

import numpy as np
import pandas as pd

from ... import paper
from ...analysis import stats
from ...analysis.profiles import inside_packing
from ...analysis.verdicts import (
    AGREES,
    BEYOND,
    DISAGREES,
    Row,
    combined_dof,
    compare,
    finite,
    interval,
    named,
    over_thresholds,
    statement,
)
from ...rundir import RunDir
from .analysis import bottom_holds, top_grips
from .rheology import STATE, state_of


def walls(row) -> list[tuple[str, bool]]:
    """A Couette state point's preconditions, over all its realisations: the bottom wall holds,
    the top wall grips, every realisation is steady."""
    v, slip, U = row.V_static_max_abs, row.top_slip_max, row.U
    return [(f"bottom wall holds at U = {U:g} (|V_static| ≤ {v:.3f})", bottom_holds(v, U)),
            (f"top wall grips (top slip {slip / U:.2f} U)", top_grips(slip, U)),
            ("steady", bool(row.steady))]


def walls_over(points: pd.DataFrame) -> list[tuple[str, bool]]:
    """The preconditions of a row that rests on several state points (a curve's upper half): each
    of ``walls``' three, over all of them, naming the U at which it fails."""
    checks = [[ok for _, ok in walls(r)] for r in points.itertuples()]
    span = f"U = {points.U.min():g}–{points.U.max():g}"
    out = []
    for i, name in enumerate(("bottom wall holds", "top wall grips", "steady")):
        failing = [f"{r.U:g}" for r, ok in zip(points.itertuples(), checks) if not ok[i]]
        out.append((f"{name} at {span}" + (f" (not at U = {', '.join(failing)})" if failing else ""), not failing))
    return out


def state(stress: pd.DataFrame, p) -> pd.Series | None:
    """The stress table's row of the state point of the run ``p``."""
    match = stress[(stress[list(STATE)] == pd.Series(state_of(p))).all(axis=1)]
    return match.iloc[0] if len(match) else None


def _kind(row, key: str) -> tuple[str, int]:
    """Where the error of ``key`` at a state point comes from, as a row says it, and how many
    realisations the point has; the realisations' spread or their block errors, whichever is
    larger (rheology.stress_vs_U)."""
    n = int(row.n_realisations)
    if row[f"{key}_err_from"] == stats.FROM_REALISATIONS:
        return "realisations", n
    return ("blocks" if n == 1 else f"block errors of {n} realisations (more than their spread)"), n


def _dof(row, key: str) -> float:
    """The degrees of freedom of the error of ``key``: n - 1 from n realisations, N_BLOCKS - 1
    from blocks."""
    n = int(row.n_realisations) if row[f"{key}_err_from"] == stats.FROM_REALISATIONS else stats.N_BLOCKS
    return max(n - 1, 1)


def rows(fig4: RunDir, fig1_U: list[float], stress: pd.DataFrame, rheology: dict, flow: pd.DataFrame) -> list[Row]:
    """The Couette cell's rows, in the summary's order: Fig. 4's boundary, the dilatancy, Fig. 2,
    the critical shear rate's trends, Fig. 5 and mu(I). ``stress`` is the stress table (a row a
    state point), ``rheology`` the curves' flatness and the mu(I) fit, ``flow`` Fig. 5's points."""
    p4 = fig4.params
    return (boundary_rows(state(stress, p4)) + dilatancy_rows(stress[stress.d_w == p4.d_w], fig1_U)
            + fig2_rows([c for c in rheology["curves"] if c["d_w"] == p4.d_w], stress)
            + trend_rows(stress, p4) + fig5_rows(flow) + fig5_plateau_rows(flow)
            + mu_of_I_rows(rheology.get("mu_I_fit")))


def boundary_rows(at4) -> list[Row]:
    """The Fig. 4 system's critical shear rate and its flowing layers (``at4``: its row of the
    stress table, or None)."""
    if at4 is None:
        return []
    kind, n = _kind(at4, "gamma_c")
    # the statistical error and the systematic one of the number of layers fitted, in quadrature
    sys = at4.gamma_c_sys if finite(at4.gamma_c_sys) else 0.0
    err = math.hypot(at4.gamma_c_err, sys)
    dof = combined_dof([(at4.gamma_c_err, _dof(at4, "gamma_c")), (sys, math.inf)])
    lo, hi = paper.FLOWING_LAYERS
    layers_kind = _kind(at4, "flowing_layers")[0]
    return [compare(named("critical shear rate γ̇_c, Fig. 4 system ((g/d)^1/2)", at4), at4.gamma_c, err, paper.GAMMA_C,
                    paper.GAMMA_C_ERR, error_kind=f"{kind} + layers fitted", realisations=n,
                    preconditions=walls(at4), sensitivity_err=paper.READING_SENSITIVITY * paper.GAMMA_C, dof=dof,
                    note=f"statistical {at4.gamma_c_err:.2f}, layers fitted {at4.gamma_c_sys:.2f}"),
            interval(named("flowing layers over the static assembly, Fig. 4 system", at4), f"{lo}–{hi}",
                     at4.flowing_layers, at4.flowing_layers_err, lo, hi, dof=_dof(at4, "flowing_layers"),
                     error_kind=layers_kind, realisations=n, preconditions=walls(at4))]


def dilatancy_rows(stress: pd.DataFrame, fig1_U: list[float]) -> list[Row]:
    """The wall spacing of the two states of Figs. 1(a, b) "increases rapidly" with U: h at the
    higher U less h at the lower, at each e and P_ext that has both."""
    out = []
    u_lo, u_hi = min(fig1_U), max(fig1_U)
    for (e, P), point in stress.groupby(["e", "P_ext"]):
        h = point.drop_duplicates("U").set_index("U")
        if u_lo == u_hi or not {u_lo, u_hi} <= set(h.index):
            continue
        n = int(min(h.n_realisations[u_hi], h.n_realisations[u_lo]))
        kinds = {_kind(h.loc[u], "h")[0] for u in (u_lo, u_hi)}
        out.append(interval(named(f"dilatancy: h grows with U, Figs. 1(a, b) (e = {e:g}, P_ext = {P:g})", h.iloc[0]),
                            "increases rapidly with U", h.h[u_hi] - h.h[u_lo], math.hypot(h.h_err[u_hi], h.h_err[u_lo]),
                            0.0, math.inf, dof=min(_dof(h.loc[u], "h") for u in (u_lo, u_hi)),
                            error_kind=" + ".join(sorted(kinds)), realisations=n,
                            region="(0, ∞): h grows",
                            note=f"h({u_hi:g}) − h({u_lo:g}) in d, h({u_lo:g}) = {h.h[u_lo]:.2f} d"))
    return out


def fig2_rows(curves: list[dict], stress: pd.DataFrame) -> list[Row]:
    """Fig. 2, a pair of rows a curve: P_xy flat at large U (P_xy ∝ U^α over the upper half, |α|
    below the bound declared in paper.py), and its drastic drop at the smallest U."""
    out = []
    for c in curves:
        where = f"e = {c['e']:g}, P_ext = {c['P_ext']:g}"
        curve = stress[(stress.e == c["e"]) & (stress.P_ext == c["P_ext"]) & (stress.d_w == c["d_w"])]
        upper = curve[curve.U >= c["U_lo"]]
        held = walls_over(upper)
        span = math.log(c["U_hi"] / c["U_lo"])
        alpha = math.log1p(c["relative_change"]) / span
        alpha_err = c["relative_change_err"] / ((1 + c["relative_change"]) * span)
        flat = {t: interval("", "", alpha, alpha_err, -t, t).unconditioned for t in paper.FLAT_EXPONENT_RANGE}
        out.append(dataclasses.replace(
            interval(named(f"Fig. 2: P_xy flat at large U ({where})", curve.iloc[0]), "flat (no γ̇² growth)", alpha,
                     alpha_err,
                     -paper.FLAT_EXPONENT, paper.FLAT_EXPONENT, error_kind="fit over the upper half",
                     preconditions=held, region=f"|α| < {paper.FLAT_EXPONENT:g} (Bagnold's γ̇²: α = 2)",
                     note=f"α of P_xy ∝ U^α from U = {c['U_lo']:g} to {c['U_hi']:g}"),
            thresholds=over_thresholds("|α| bound", flat)))
        smallest = curve[curve.U == c["U_min"]]
        drop = {t: interval("", "", c["drop_ratio"], c["drop_ratio_err"], 0.0, t).unconditioned
                for t in paper.DRASTIC_DROP_RANGE}
        out.append(dataclasses.replace(
            interval(named(f"Fig. 2: drastic drop at small U ({where})", curve.iloc[0]), "drastic drop",
                     c["drop_ratio"], c["drop_ratio_err"], 0.0, paper.DRASTIC_DROP, error_kind="blocks",
                     preconditions=walls(smallest.iloc[0]) if len(smallest) else [],
                     region=f"P_xy(U = {c['U_min']:g}) / plateau < {paper.DRASTIC_DROP:g}"),
            thresholds=over_thresholds("drop bound", drop)))
    return out


def trend_rows(stress: pd.DataFrame, p4) -> list[Row]:
    """The critical shear rate grows with P_ext and falls with e: from the lowest other load (the
    lowest other e) of the sweep to the Fig. 4 system's (``p4``), at its wall and the sweep's top U."""
    top_U = stress.U.max()
    at = stress[(stress.U == top_U) & (stress.d_w == p4.d_w)].set_index(["e", "P_ext"])
    fig4_point = (p4.e, p4.P_ext)
    if fig4_point not in at.index:
        return []
    loads = sorted(P for e, P in at.index if e == p4.e and P != p4.P_ext)
    restitutions = sorted(e for e, P in at.index if P == p4.P_ext and e != p4.e)
    trends = ([(f"γ̇_c grows with P_ext (e = {p4.e:g}, P_ext {loads[0]:g} → {p4.P_ext:g})", (p4.e, loads[0]), +1)]
              if loads else [])
    trends += ([(f"γ̇_c falls with e (P_ext = {p4.P_ext:g}, e {restitutions[0]:g} → {p4.e:g})",
                 (restitutions[0], p4.P_ext), -1)] if restitutions else [])
    out = []
    rb = at.loc[[fig4_point]].iloc[0]
    for label, other, sign in trends:
        ra = at.loc[[other]].iloc[0]
        change, error = sign * (rb.gamma_c - ra.gamma_c), math.hypot(rb.gamma_c_err, ra.gamma_c_err)
        kind = " + ".join(sorted({_kind(r, "gamma_c")[0] for r in (ra, rb)}))
        out.append(interval(named(label + f", U = {top_U:g}", rb), "yes", change, error, 0.0, math.inf, error_kind=kind,
                            dof=min(_dof(r, "gamma_c") for r in (ra, rb)),
                            realisations=int(min(ra.n_realisations, rb.n_realisations)),
                            preconditions=walls(ra) + walls(rb), region="(0, ∞): the paper's sign",
                            note=f"the change in the paper's direction, {ra.gamma_c:.2f} → {rb.gamma_c:.2f}"))
    return out


#: Fig. 5's jump: the slowest flowing point's gamma_dot must clear the fastest static |gamma_dot|
#: by this many times the shear rate's resolution there (the larger of that point's spread over
#: neighbouring layers and the static points' largest |gamma_dot|); judged over JUMP_RANGE too
JUMP = 3.0
JUMP_RANGE = (2.0, 3.0, 5.0)


def fig5_rows(flow: pd.DataFrame) -> list[Row]:
    """Fig. 5, a row a flow curve: the local shear rate jumps from gamma_c to 0 (static and
    flowing points, and nothing in between: the gap between the slowest flowing point and the
    fastest static one is many times the shear rate's resolution)."""
    out = []
    for target, points in flow.groupby("P_yy_target"):
        static, flowing = points[points.phase == "static"], points[points.phase == "flowing"]
        if not (len(static) and len(flowing)):
            out.append(statement(named(f"Fig. 5: at P_yy = {target:g}, γ̇ jumps from γ̇_c to 0", points),
                                 "a discontinuous jump",
                                 f"{len(static)} static and {len(flowing)} flowing points", False,
                                 "static and flowing points"))
            continue
        slowest = flowing.loc[flowing.gamma_dot.idxmin()]
        fastest_static = float(static.gamma_dot.abs().max())
        spread = float(slowest.gamma_dot_spread) if finite(slowest.gamma_dot_spread) else 0.0
        resolution = max(spread, fastest_static)
        gap = float(slowest.gamma_dot) - fastest_static
        ours = (f"{len(static)} static points, |γ̇| ≤ {fastest_static:.2f}; {len(flowing)} flowing, γ̇ ≥ "
                f"{slowest.gamma_dot:.2f} (spread {spread:.2f}): a gap of {gap / resolution:.1f} resolutions")
        out.append(dataclasses.replace(
            statement(named(f"Fig. 5: at P_yy = {target:g}, γ̇ jumps from γ̇_c to 0", points), "a discontinuous jump",
                      ours,
                      bool(gap > JUMP * resolution),
                      f"static and flowing points, the gap from the fastest static |γ̇| to the slowest flowing γ̇ > "
                      f"{JUMP:g} × the resolution (that point's spread, or the static |γ̇|, the larger)"),
            thresholds=over_thresholds("resolutions", {k: AGREES if gap > k * resolution else DISAGREES
                                                             for k in JUMP_RANGE})))
    return out


def fig5_plateau_rows(flow: pd.DataFrame) -> list[Row]:
    """Fig. 5 above gamma_c: "for gamma_dot > gamma_c, the shear stress is a constant" (P_xy ∝
    gamma_dot^beta over a curve's flowing points, |beta| below the flatness bound, over its
    range), and the curves' plateaus, one a P_yy, rise with P_yy (the mean P_xy of each curve's
    flowing points, its error from their spread: each point is a state point of its own)."""
    out, plateaus = [], {}
    for target, points in flow.groupby("P_yy_target"):
        flowing = points[(points.phase == "flowing") & (points.gamma_dot > 0) & (points.P_xy > 0)]
        if len(flowing) >= 2:
            plateaus[target] = (float(flowing.P_xy.mean()), float(flowing.P_xy.std(ddof=1) / math.sqrt(len(flowing))),
                                len(flowing))
        if len(flowing) < 3 or flowing.gamma_dot.nunique() < 3:
            continue
        (beta, _), cov = np.polyfit(np.log(flowing.gamma_dot), np.log(flowing.P_xy), 1, cov=True)
        beta_err = float(math.sqrt(cov[0, 0]))
        dof = len(flowing) - 2
        flat = {t: interval("", "", beta, beta_err, -t, t, dof=dof).unconditioned for t in paper.FLAT_EXPONENT_RANGE}
        out.append(dataclasses.replace(
            interval(named(f"Fig. 5: P_xy constant above γ̇_c at P_yy = {target:g}", points), "a constant",
                     float(beta), beta_err,
                     -paper.FLAT_EXPONENT, paper.FLAT_EXPONENT, dof=dof, error_kind="fit over the flowing points",
                     region=f"|β| < {paper.FLAT_EXPONENT:g}",
                     note=f"β of P_xy ∝ γ̇^β over {len(flowing)} flowing points, γ̇ = "
                          f"{flowing.gamma_dot.min():.2f}–{flowing.gamma_dot.max():.2f}"),
            thresholds=over_thresholds("|β| bound", flat)))
    ordered = sorted(plateaus)
    for lo, hi in zip(ordered, ordered[1:]):
        (a, sa, na), (b, sb, nb) = plateaus[lo], plateaus[hi]
        out.append(interval(named(f"Fig. 5: the plateau of P_xy rises with P_yy ({lo:g} → {hi:g})", flow),
                            "higher at higher P_yy",
                            b - a, math.hypot(sa, sb), 0.0, math.inf, dof=float(stats.welch_dof(sa, na, sb, nb)),
                            error_kind="the flowing points' spread", region="(0, ∞): the plateau rises",
                            note=f"plateaus {a:.2f} ± {sa:.2f} ({na} points) and {b:.2f} ± {sb:.2f} ({nb}) mg/d"))
    return out


def mu_of_I_rows(fit: dict | None) -> list[Row]:
    """Beyond the paper: mu(I)'s static friction mu_s against tan theta_r of the stress route."""
    if not fit or "mu_s" not in fit:
        return []
    tan = math.tan(math.radians(paper.THETA_R_STRESS))
    tan_err = math.tan(math.radians(paper.THETA_R_STRESS + paper.THETA_R_STRESS_ERR)) - tan
    tan_sensitivity = math.tan(math.radians(paper.THETA_R_STRESS * (1 + paper.READING_SENSITIVITY))) - tan
    return [compare("μ(I) fit: μ_s against tan θ_r", fit["mu_s"], fit["mu_s_err"], tan,
                    tan_err, error_kind=f"bootstrap over {fit.get('n_runs', '?')} runs", kind=BEYOND,
                    sensitivity_err=tan_sensitivity)]


def pxx_enhancement(fig4: dict, profile: pd.DataFrame) -> Row:
    """Fig. 4c in the paper's protocol (bins by centre, Gaussian of 0.5 d): P_xx's peak within
    1.5 d below the boundary against the crystal's middle (3 d above the wall to 3 d below the
    boundary). The exact profile is no test here: it spikes at every crystal row."""
    y_b = (fig4.get("y_b") or {}).get("value")
    what, paper_words = "P_xx enhanced near the phase boundary (Fig. 4c, the paper's smoothed bins)", "enhanced"
    if not finite(y_b):
        return statement(what, paper_words, "no phase boundary", None, "")
    filled = profile[inside_packing(profile.nu)]
    near = filled[(filled.y >= y_b - 1.5) & (filled.y <= y_b + 0.5)]
    crystal = filled[(filled.y >= filled.y.min() + 3) & (filled.y <= y_b - 3)]
    if near.empty or crystal.empty:
        return statement(what, paper_words, "too few bins", None, "")
    peak = near.loc[near.P_xx.idxmax()]
    middle = float(crystal.P_xx.median())
    return interval(what, paper_words, float(peak.P_xx - middle), float(peak.P_xx_err), 0.0, math.inf,
                    error_kind="blocks", realisations=1, region="(0, ∞): a peak above the crystal",
                    note=f"peak {peak.P_xx:.0f} mg/d at y = {peak.y:.1f} d (y_b = {y_b:.1f}) over the crystal's "
                         f"median {middle:.0f} ({crystal.y.min():.0f}–{crystal.y.max():.0f} d)")


#: the stress route's two estimators: the profiles at the boundary, and momentum balance
STRESS_ROUTES = (("theta_r_b_deg", "P_xy/P_yy of the stress profiles at the boundary"),
                 ("theta_r_balance_deg", "momentum balance: the wall's P_xy over its load plus the weight above"))


def stress_route(fig4: RunDir, stress: pd.DataFrame) -> list[Row]:
    """theta_r by the stress route at the Fig. 4 state point, from the stress profiles at the
    boundary and from momentum balance: against the paper's stress route at the e it gives it
    for, and at the other e against its chute route there, which the paper finds "in good
    agreement" with the stress route (the longest runs of the point at that e)."""
    out = []
    p4 = fig4.params
    for e in sorted(paper.THETA_R_CHUTE, reverse=True):
        if e == paper.THETA_R_STRESS_E:
            at = state(stress, p4) if e == p4.e else None
            ref, ref_err, sensitivity, against = (paper.THETA_R_STRESS, paper.THETA_R_STRESS_ERR,
                                                  paper.READING_SENSITIVITY * paper.THETA_R_STRESS, "")
        else:
            same = stress[(stress.e == e) & (stress.P_ext == p4.P_ext) & (stress.U == p4.U) & (stress.d_w == p4.d_w)]
            at = same.sort_values("t_shear").iloc[-1] if len(same) else None
            (ref, ref_err), sensitivity = paper.THETA_R_CHUTE[e], None
            against = " against the paper's chute route"
        if at is None:
            continue
        where = f"U = {p4.U:g}, P_ext = {p4.P_ext:g}"
        for key, how in STRESS_ROUTES:
            if key in at:
                out.append(compare(named(f"θ_r, stress route, e = {e:g}, {where} ({how}){against}", at), at[key],
                                   at[f"{key}_err"], ref, ref_err, error_kind=_kind(at, key)[0],
                                   realisations=int(at.n_realisations), preconditions=walls(at), dof=_dof(at, key),
                                   sensitivity_err=sensitivity))
    return out
