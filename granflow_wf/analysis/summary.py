"""The study against the paper: each of its numbers next to ours, with a verdict a referee accepts.

Reads what the other reductions wrote (the tables, the validation of the collisions, the runs
of Figs. 1, 3 and 4) and writes ``summary.csv``, one row a comparison, and ``summary.md``
rendered from it. Which rows of the tables are compared follows from the runs that the config's
``figures`` names: the Fig. 4 system's wall, shear and load, the U of Figs. 1(a, b), and the
wall of Fig. 1(c).

The verdicts:

- a number: z = |ours − paper| / σ_c with σ_c = sqrt(σ_paper² + σ_ours²); **agrees** for
  z ≤ 2, **tension** for 2 < z ≤ 3, **disagrees** for z > 3. σ_paper is the paper's stated
  uncertainty, or the reading error declared in ``paper.py`` where it writes "about";
  σ_ours is the standard error from independent realisations where the state point has two or
  more, else from blocks of one run (the row says which, and over how many realisations);
- a claim ("flat at large U", "h grows with U"): an interval test. Our number's 90% interval
  (Student's t) lies inside the region the claim allows: **agrees**; entirely outside it:
  **disagrees**; across its edge: **tension**. The region is declared in ``paper.py``;
- **not comparable**: a precondition fails (a wall slides, the run is not steady). The row still
  shows our number and its z;
- **no result**: we have no number (no phase boundary, no run).

Nothing is left out because it disagrees.
"""
from __future__ import annotations

import json
import math
from dataclasses import asdict, dataclass
from pathlib import Path

import numpy as np
import pandas as pd
from scipy import stats as _scipy_stats

from .. import atomic, paper
from ..rundir import RunDir
from . import chute, couette
from .profiles import inside_packing
from .rheology import STATE

AGREES, TENSION, DISAGREES, NOT_COMPARABLE, MISSING = "agrees", "tension", "disagrees", "not comparable", "no result"
VERDICTS = (AGREES, TENSION, DISAGREES, NOT_COMPARABLE, MISSING)
#: z = |Δ| / σ_c up to which a number agrees, and beyond which it disagrees
AGREE_Z, DISAGREE_Z = 2.0, 3.0
#: the coverage of the interval that a claim's test asks for
INTERVAL = 0.90


@dataclass
class Row:
    """One comparison: the columns of summary.csv."""

    what: str
    paper: float | str
    paper_error: float | None
    ours: float | str | None
    ours_error: float | None
    error_kind: str
    realisations: int | None
    z: float | None
    verdict: str
    test: str
    preconditions: str = ""
    #: words beside our number: what it is, or why it is missing
    note: str = ""


def verdict_of(z: float) -> str:
    return AGREES if z <= AGREE_Z else TENSION if z <= DISAGREE_Z else DISAGREES


def _finite(x) -> bool:
    return x is not None and isinstance(x, (int, float)) and math.isfinite(x)


def _checked(preconditions: list[tuple[str, bool]]) -> tuple[str, bool]:
    """The preconditions as text (each with ✓ or ✗), and whether all hold."""
    text = "; ".join(f"{name} {'✓' if ok else '✗'}" for name, ok in preconditions)
    return text, all(ok for _, ok in preconditions)


def compare(what: str, value, error, ref: float, ref_err: float, *, error_kind: str = "",
            realisations: int | None = None, preconditions: list[tuple[str, bool]] = (), note: str = "") -> Row:
    """A number against the paper's, by z = |Δ| / σ_c."""
    pre, ok = _checked(list(preconditions))
    if not _finite(value):
        return Row(what, ref, ref_err, None, None, error_kind, realisations, None, MISSING, "", pre, note)
    error = float(error) if _finite(error) else 0.0
    sigma = math.hypot(error, ref_err)
    z = abs(value - ref) / sigma if sigma > 0 else (0.0 if value == ref else math.inf)
    test = f"|Δ| = {abs(value - ref):.3g} = {z:.1f} σ_c (z ≤ {AGREE_Z:g} agrees, > {DISAGREE_Z:g} disagrees)"
    return Row(what, ref, ref_err, float(value), error, error_kind, realisations, z,
               verdict_of(z) if ok else NOT_COMPARABLE, test, pre, note)


def interval(what: str, paper_words: str, value, error, lo: float, hi: float, *, dof: float = math.inf,
             error_kind: str = "", realisations: int | None = None, preconditions: list[tuple[str, bool]] = (),
             region: str = "", note: str = "") -> Row:
    """A claim as an interval test: ours ± t σ (INTERVAL coverage, ``dof`` degrees of freedom)
    inside [lo, hi] agrees, entirely outside disagrees, across an edge is in tension."""
    pre, ok = _checked(list(preconditions))
    if not _finite(value):
        return Row(what, paper_words, None, None, None, error_kind, realisations, None, MISSING, region, pre, note)
    error = float(error) if _finite(error) else 0.0
    half = float(_scipy_stats.t.ppf(0.5 + INTERVAL / 2, dof)) * error
    a, b = value - half, value + half
    verdict = AGREES if lo <= a and b <= hi else DISAGREES if b < lo or a > hi else TENSION
    test = f"{INTERVAL:.0%} interval [{a:.3g}, {b:.3g}] against {region or f'[{lo:g}, {hi:g}]'}"
    return Row(what, paper_words, None, float(value), error, error_kind, realisations, None,
               verdict if ok else NOT_COMPARABLE, test, pre, note)


def statement(what: str, paper_words: str, ours: str, holds: bool | None, test: str,
              preconditions: list[tuple[str, bool]] = (), error_kind: str = "", realisations: int | None = None) -> Row:
    """A claim tested by counting (no error bar): it holds, or it does not."""
    pre, ok = _checked(list(preconditions))
    verdict = MISSING if holds is None else NOT_COMPARABLE if not ok else AGREES if holds else DISAGREES
    return Row(what, paper_words, None, ours, None, error_kind, realisations, None, verdict, test, pre)


def walls(row) -> list[tuple[str, bool]]:
    """A Couette state point's preconditions, over all its realisations: the bottom wall holds,
    the top wall grips, every realisation is steady."""
    v, slip, U = row.V_static_max_abs, row.top_slip_max, row.U
    return [(f"bottom wall holds at U = {U:g} (|V_static| ≤ {v:.3f})", couette.bottom_holds(v, U)),
            (f"top wall grips (top slip {slip / U:.2f} U)", couette.top_grips(slip, U)),
            ("steady", bool(row.steady))]


def _state(stress: pd.DataFrame, p) -> pd.Series | None:
    """The stress table's row of the state point of the run ``p``."""
    match = stress[(stress[list(STATE)] == pd.Series({k: getattr(p, k) for k in STATE})).all(axis=1)]
    return match.iloc[0] if len(match) else None


def _kind(row) -> tuple[str, int]:
    return row.error_kind, int(row.n_realisations)


def _restitution(collisions: pd.DataFrame) -> list[Row]:
    rows = []
    head_on = collisions[(collisions.target == "grain") & (collisions.case == "head-on") & (collisions.dt == "paper dt")]
    for gamma_n, e in paper.RESTITUTION.items():
        r = head_on[head_on.e == e]
        value = float(r.e_lammps.iloc[0]) if len(r) else None
        rows.append(compare(f"restitution of γ_n = {gamma_n:g}, head-on (LAMMPS, paper's dt)", value, None, e,
                            paper.RESTITUTION_ERR, error_kind="exact"))
    return rows


def _couette(fig4: RunDir, fig1_U: list[float], stress: pd.DataFrame, rheology: dict, flow: pd.DataFrame) -> list[Row]:
    p4 = fig4.params
    at4 = _state(stress, p4)
    rows = []
    if at4 is not None:
        kind, n = _kind(at4)
        # the statistical error and the systematic one of the number of layers fitted, in quadrature
        err = math.hypot(at4.gamma_c_err, at4.gamma_c_sys) if _finite(at4.gamma_c_sys) else at4.gamma_c_err
        rows.append(compare("critical shear rate γ̇_c, Fig. 4 system ((g/d)^1/2)", at4.gamma_c, err, paper.GAMMA_C,
                            paper.GAMMA_C_ERR, error_kind=f"{kind} + layers fitted", realisations=n,
                            preconditions=walls(at4),
                            note=f"statistical {at4.gamma_c_err:.2f}, layers fitted {at4.gamma_c_sys:.2f}"))
        lo, hi = paper.FLOWING_LAYERS
        rows.append(interval("flowing layers over the static assembly, Fig. 4 system", f"{lo}–{hi}",
                             at4.flowing_layers, at4.flowing_layers_err, lo, hi, dof=max(n - 1, 1) if n > 1 else math.inf,
                             error_kind=kind, realisations=n, preconditions=walls(at4)))
    # dilatancy: the wall spacing of the two states of Figs. 1(a, b) "increases rapidly" with U
    u_lo, u_hi = min(fig1_U), max(fig1_U)
    for (e, P), c in stress[stress.d_w == p4.d_w].groupby(["e", "P_ext"]):
        c = c.drop_duplicates("U").set_index("U")
        if u_lo == u_hi or not {u_lo, u_hi} <= set(c.index):
            continue
        rise = c.h[u_hi] - c.h[u_lo]
        err = math.hypot(c.h_err[u_hi], c.h_err[u_lo])
        n = int(min(c.n_realisations[u_hi], c.n_realisations[u_lo]))
        rows.append(interval(f"dilatancy: h grows with U, Figs. 1(a, b) (e = {e:g}, P_ext = {P:g})",
                             "increases rapidly with U", rise, err, 0.0, math.inf, error_kind=c.error_kind[u_hi],
                             realisations=n, region="(0, ∞): h grows",
                             note=f"h({u_hi:g}) − h({u_lo:g}) in d, h({u_lo:g}) = {c.h[u_lo]:.2f} d"))
    for c in (c for c in rheology["curves"] if c["d_w"] == p4.d_w):
        where = f"e = {c['e']:g}, P_ext = {c['P_ext']:g}"
        curve = stress[(stress.e == c["e"]) & (stress.P_ext == c["P_ext"]) & (stress.d_w == c["d_w"])]
        upper = curve[curve.U >= c["U_lo"]]
        held = [(f"the walls hold and grip at U = {c['U_lo']:g}–{c['U_hi']:g}",
                 all(all(ok for _, ok in walls(r)) for r in upper.itertuples()))]
        # flat: P_xy ∝ U^α over the upper half, |α| below the bound declared in paper.py
        span = math.log(c["U_hi"] / c["U_lo"])
        alpha = math.log1p(c["relative_change"]) / span
        alpha_err = c["relative_change_err"] / ((1 + c["relative_change"]) * span)
        rows.append(interval(f"Fig. 2: P_xy flat at large U ({where})", "flat (no γ̇² growth)", alpha, alpha_err,
                             -paper.FLAT_EXPONENT, paper.FLAT_EXPONENT, error_kind="fit over the upper half",
                             preconditions=held, region=f"|α| < {paper.FLAT_EXPONENT:g} (Bagnold's γ̇²: α = 2)",
                             note=f"α of P_xy ∝ U^α from U = {c['U_lo']:g} to {c['U_hi']:g}"))
        smallest = curve[curve.U == c["U_min"]]
        rows.append(interval(f"Fig. 2: drastic drop at small U ({where})", "drastic drop", c["drop_ratio"],
                             c["drop_ratio_err"], 0.0, paper.DRASTIC_DROP, error_kind="blocks",
                             preconditions=walls(smallest.iloc[0]) if len(smallest) else [],
                             region=f"P_xy(U = {c['U_min']:g}) / plateau < {paper.DRASTIC_DROP:g}"))
    # the critical shear rate grows with P_ext and falls with e: from the lowest other load (the
    # lowest other e) of the sweep to the Fig. 4 system's, at its wall and the sweep's top U
    at = stress[(stress.U == stress.U.max()) & (stress.d_w == p4.d_w)].set_index(["e", "P_ext"])
    b = (p4.e, p4.P_ext)
    loads = sorted(P for e, P in at.index if e == p4.e and P != p4.P_ext)
    restitutions = sorted(e for e, P in at.index if P == p4.P_ext and e != p4.e)
    trends = ([(f"γ̇_c grows with P_ext (e = {p4.e:g}, P_ext {loads[0]:g} → {p4.P_ext:g})", (p4.e, loads[0]), +1)]
              if loads else [])
    trends += ([(f"γ̇_c falls with e (P_ext = {p4.P_ext:g}, e {restitutions[0]:g} → {p4.e:g})",
                 (restitutions[0], p4.P_ext), -1)] if restitutions else [])
    for label, a, sign in trends:
        if b in at.index:
            ra, rb = at.loc[[a]].iloc[0], at.loc[[b]].iloc[0]
            d, s = sign * (rb.gamma_c - ra.gamma_c), math.hypot(rb.gamma_c_err, ra.gamma_c_err)
            rows.append(interval(label + f", U = {stress.U.max():g}", "yes", d, s, 0.0, math.inf,
                                 error_kind=rb.error_kind if ra.error_kind == rb.error_kind
                                 else f"{ra.error_kind} + {rb.error_kind}",
                                 realisations=int(min(ra.n_realisations, rb.n_realisations)),
                                 preconditions=walls(ra) + walls(rb), region="(0, ∞): the paper's sign",
                                 note=f"the change in the paper's direction, {ra.gamma_c:.2f} → {rb.gamma_c:.2f}"))
    for target, c in flow.groupby("P_yy_target"):
        static, flowing = c[c.phase == "static"], c[c.phase == "flowing"]
        ours = (f"{len(static)} static points, |γ̇| ≤ {static.gamma_dot.abs().max():.2f}; {len(flowing)} flowing, "
                f"γ̇ ≥ {flowing.gamma_dot.min():.2f}" if len(static) and len(flowing) else
                f"{len(static)} static and {len(flowing)} flowing points")
        rows.append(statement(f"Fig. 5: at P_yy = {target:g}, γ̇ jumps from γ̇_c to 0", "a discontinuous jump", ours,
                              bool(len(static) and len(flowing)
                                   and flowing.gamma_dot.min() > 3 * static.gamma_dot.abs().max()),
                              "static and flowing points, and the slowest flowing γ̇ > 3 × the fastest static |γ̇|"))
    fit = rheology.get("mu_I_fit")
    if fit and "mu_s" in fit:
        tan = math.tan(math.radians(paper.THETA_R_STRESS))
        tan_err = math.tan(math.radians(paper.THETA_R_STRESS + paper.THETA_R_STRESS_ERR)) - tan
        rows.append(compare("μ(I) fit: μ_s against tan θ_r (beyond the paper)", fit["mu_s"], fit["mu_s_err"], tan,
                            tan_err, error_kind=f"bootstrap over {fit.get('n_runs', '?')} runs"))
    return rows


def _pxx_enhancement(fig4: dict, profile: pd.DataFrame) -> Row:
    """Fig. 4c in the paper's protocol (bins by centre, Gaussian of 0.5 d): P_xx's peak within
    1.5 d below the boundary against the crystal's middle (3 d above the wall to 3 d below the
    boundary). The exact profile is no test here: it spikes at every crystal row."""
    y_b = (fig4.get("y_b") or {}).get("value")
    what, paper_words = "P_xx enhanced near the phase boundary (Fig. 4c, the paper's smoothed bins)", "enhanced"
    if not _finite(y_b):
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


def _stickslip(s: pd.Series) -> list[Row]:
    """Fig. 3 from the transition table's row of its state point: the slips of all its
    realisations pooled, the stuck fraction over the realisations."""
    n = int(s.realisations)
    holds = bool(s.n_slips >= 3 * n and s.n_slips_after_stick == s.n_slips and _finite(s.rise_sem)
                 and s.rise_mean > 2 * s.rise_sem and s.collapse_mean < -2 * s.collapse_sem)
    ours = (f"{s.n_slips} slips ({s.n_slips_after_stick} after a stick), period {_pm(s.period_mean, s.period_std, 1)}; "
            f"rise {_pm(s.rise_mean, s.rise_sem, 3)} d, collapse {_pm(s.collapse_mean, s.collapse_sem, 3)} d; "
            f"stuck {_pm(s.stuck_fraction, s.stuck_fraction_err)} of the time" if s.n_slips else "no slips")
    return [statement(f"Fig. 3: stick-slip at U_sp = {s.U_sp:g}; the wall rises while sliding, collapses when sticking",
                      "periodic slips; rise, then collapse", ours, holds,
                      "≥ 3 slips a realisation, each after a stick; rise > 2 s.e. and collapse < −2 s.e. "
                      "(s.e. over the slips of all realisations)",
                      error_kind="realisations" if n > 1 else "slips of one run", realisations=n)]


def _stickslip_edge(transition: pd.DataFrame, U_pre: float, k_sp: float, curve: dict | None,
                    stress: pd.DataFrame) -> list[Row]:
    """Where stick-slip ends against where the constant-U curve of the same cell turns flat: the
    paper has stick-slip for U_sp in the decreasing region and uniform sliding in the flat one.
    Both are brackets between two tried speeds; the claim holds when they overlap. Only the runs
    of the Fig. 3 cell's start (U_pre) and spring (k_sp) count: the others probe the drive."""
    what = "Fig. 3 cell: stick-slip where P_xy(U) decreases, uniform sliding where it is flat"
    words = "stick-slip below the flat region, uniform sliding in it"
    t = transition[(transition.U_pre == U_pre) & (transition.k_sp == k_sp)].sort_values("U_sp")
    sticks = (t.stick_slip_runs / t.realisations >= 0.5).to_numpy()
    if curve is None or not sticks.any() or sticks.all() or not _finite(curve["edge"]):
        return [statement(what, words, "no constant-U curve of the cell, or no end of stick-slip in the speeds tried",
                          None, "")]
    last = int(np.nonzero(sticks)[0].max())
    lo, hi = float(t.U_sp.iloc[last]), float(t.U_sp.iloc[last + 1]) if last + 1 < len(t) else math.inf
    e_lo, e_hi = curve["edge_below"], curve["edge"]
    at = stress[(stress.e == curve["e"]) & (stress.P_ext == curve["P_ext"]) & (stress.d_w == curve["d_w"])
                & (stress.U == e_hi)]
    ours = (f"stick-slip up to U_sp = {lo:g}, none at {hi:g}; P_xy ∝ U^α with |α| < {paper.FLAT_EXPONENT:g} "
            f"from U = {e_hi:g} up, not from {e_lo:g}")
    if "reach" in t and last + 1 < len(t) and _finite(t.reach.iloc[last]) and _finite(t.reach.iloc[last + 1]):
        # what ends it: the sliding wall comes to rest only by a fluctuation of its velocity
        ours += (f"; to rest the sliding wall must slow by {t.reach.iloc[last]:.1f} σ of its velocity at {lo:g}, "
                 f"by {t.reach.iloc[last + 1]:.1f} σ at {hi:g}")
    overlap = max(lo, e_lo if _finite(e_lo) else -math.inf) < min(hi, e_hi)
    return [statement(what, words, ours, bool(overlap), "the end of stick-slip, (U_sp where it sticks, where it "
                      "does not], overlaps the start of the flat region, (U below it, U in it]",
                      preconditions=walls(at.iloc[0]) if len(at) else [])]


def _angles(angles: pd.DataFrame, fig4: RunDir, fig1c: RunDir | None, stress: pd.DataFrame) -> list[Row]:
    """theta_m by the surface criterion; the chute's theta_r from fixed angles on the wall of
    Fig. 1(c); the stress route at the Fig. 4 state point (the paper gives it for one e), from
    the stress at the boundary and from momentum balance."""
    rows = []
    wall = (fig1c.params.d_w, fig1c.derived["wall_gap"]) if fig1c is not None else None
    for r in angles.itertuples():
        if r.quantity == "theta_m" and r.criterion == chute.SURFACE_MOVES:
            n = int(r.realisations) if pd.notna(r.realisations) else 1
            kind = "realisations + extrapolation to rate 0" if n > 1 else "extrapolation to rate 0 + thresholds"
            rows.append(compare(f"θ_m, e = {r.e:g} ({r.route})", r.value, r.error, r.paper, r.paper_error,
                                error_kind=kind, realisations=n,
                                note=f"statistical {r.stat_error:.2f}, systematic {r.sys_error:.2f}"))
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
                pre, ok = _checked(base)
                rows.append(Row(what, r.paper, r.paper_error, r.lowest_tried, None, "upper bound", 1, z,
                                verdict_of(z) if ok else NOT_COMPARABLE,
                                f"ours < {r.lowest_tried:g}, {z:.1f} σ_paper below the paper's value", pre,
                                note=f"below {r.lowest_tried:g} degrees, the lowest angle tried"))
            else:
                rows.append(compare(what, r.value, r.error, r.paper, r.paper_error, error_kind="bracket", realisations=1,
                                    preconditions=base))
    at4 = _state(stress, fig4.params)
    if at4 is not None and fig4.params.e == paper.THETA_R_STRESS_E:
        kind, n = _kind(at4)
        where = f"U = {fig4.params.U:g}, P_ext = {fig4.params.P_ext:g}"
        for key, how in (("theta_r_b_deg", "P_xy/P_yy of the stress profiles at the boundary"),
                         ("theta_r_balance_deg", "momentum balance: the wall's P_xy over its load plus the weight above")):
            if key in at4:
                rows.append(compare(f"θ_r, stress route, e = {fig4.params.e:g}, {where} ({how})", at4[key],
                                    at4[f"{key}_err"], paper.THETA_R_STRESS, paper.THETA_R_STRESS_ERR,
                                    error_kind=kind, realisations=n, preconditions=walls(at4)))
    return rows


def build(tables: Path, collisions: Path, fig4: Path, fig1: list[Path], fig1c: list[Path],
          fig3: list[Path]) -> list[Row]:
    """The rows, from the tables' directory, the collisions table and the runs of the figures."""
    tables, fig4 = Path(tables), RunDir(fig4)
    stress = pd.read_csv(tables / "stress_vs_U.csv")
    rows = _restitution(pd.read_csv(collisions))
    fig1_U = [RunDir(d).params.U for d in fig1]
    rows += _couette(fig4, fig1_U, stress, json.loads((tables / "rheology.json").read_text()),
                     pd.read_csv(tables / "flow_curves.csv"))
    rows.append(_pxx_enhancement(fig4.json(fig4.geometry.OUTPUTS[-1]), pd.read_csv(fig4 / fig4.geometry.OUTPUTS[1])))
    if fig3:
        run = RunDir(fig3[0])
        s, cell = run.json(run.geometry.OUTPUTS[0]), run.params
        t = pd.read_csv(tables / "stickslip_transition.csv")
        rows += _stickslip(t[(t.U_sp == s["U_sp"]) & (t.U_pre == s["U_pre"]) & (t.k_sp == s["k_sp"])].iloc[0])
        curves = [c for c in json.loads((tables / "rheology.json").read_text())["curves"]
                  if (c["e"], c["P_ext"], c["d_w"]) == (cell.e, cell.P_ext, cell.d_w)]
        rows += _stickslip_edge(t, s["U_pre"], s["k_sp"], curves[0] if curves else None, stress)
    if (tables / "angles.csv").exists():
        rows += _angles(pd.read_csv(tables / "angles.csv"), fig4, RunDir(fig1c[0]) if fig1c else None, stress)
    if (tables / "polydisperse.csv").exists():
        rows += _polydisperse(pd.read_csv(tables / "polydisperse.csv"))
    return rows


def _polydisperse(table: pd.DataFrame) -> list[Row]:
    """Beyond the paper: its two claims about crystals, at the widest size spread δ_max against
    δ = 0 (the polydispersity study). Without a crystal there is no static assembly for the
    bottom wall to hold, so the Couette row's preconditions are the top wall's grip and
    steadiness; the chute's, that its base locks under the slowest flow."""
    from .polydisperse import PEAK_Z

    mono, wide = table[table.delta == 0], table[table.delta == table.delta.max()]
    if mono.empty or wide.empty or wide.delta.iloc[0] == 0:
        return []
    m, w = mono.iloc[0], wide.iloc[0]
    rows = []
    if _finite(m.get("pxx_enhancement")) and _finite(w.get("pxx_enhancement")):
        pre = [(f"δ = {r.delta:g}: top wall grips (top slip {r.top_slip / r.U:.2f} U)", couette.top_grips(r.top_slip, r.U))
               for r in (m, w)]
        pre += [(f"δ = {r.delta:g}: steady {r.steady}", r.steady.split("/")[0] == r.steady.split("/")[1]) for r in (m, w)]
        ours = (f"P_xx/P_yy peak over its median − 1: {_pm(w.pxx_enhancement, w.pxx_enhancement_err)} at "
                f"δ = {w.delta:g}, against {_pm(m.pxx_enhancement, m.pxx_enhancement_err)} at δ = 0; the peak stands "
                f"{w.pxx_peak_z_min:.1f}–{w.pxx_peak_z_max:.1f} block errors above the median at δ = {w.delta:g}, "
                f"{m.pxx_peak_z_min:.0f}–{m.pxx_peak_z_max:.0f} at δ = 0")
        rows.append(statement("beyond the paper: the P_xx enhancement disappears with polydispersity (Fig. 4 point)",
                              "not observed in polydisperse assemblies", ours,
                              bool(w.pxx_peak_z_max < PEAK_Z <= m.pxx_peak_z_min),
                              f"no realisation at δ = {w.delta:g} has a peak {PEAK_Z:g} block errors above the bulk's "
                              "median, and every one at δ = 0 has", pre, "realisations", int(w.realisations)))
    if _finite(m.get("theta_gap")) and _finite(w.get("theta_gap")):
        shrink, err = m.theta_gap - w.theta_gap, math.hypot(m.theta_gap_err, w.theta_gap_err)
        pre = [(f"δ = {r.delta:g}: the chute base locks under the slowest flow", r.theta_r_base_locks in (True, "True"))
               for r in (m, w)]
        rows.append(interval("beyond the paper: θ_m − θ_r shrinks with polydispersity (degrees)",
                             "crystals' static yield well above their dynamic yield", shrink, err, 0.0, math.inf,
                             error_kind="ramps extrapolated to rate 0, brackets of fixed angles", preconditions=pre,
                             region="(0, ∞): smaller at the widest spread",
                             note=f"θ_m − θ_r = {_pm(w.theta_gap, w.theta_gap_err, 1)} at δ = {w.delta:g} "
                                  f"(θ_m {_pm(w.theta_m, w.theta_m_err, 1)}, θ_r {_pm(w.theta_r, w.theta_r_err, 1)}), "
                                  f"{_pm(m.theta_gap, m.theta_gap_err, 1)} at δ = 0 (θ_m {_pm(m.theta_m, m.theta_m_err, 1)}, "
                                  f"θ_r {_pm(m.theta_r, m.theta_r_err, 1)})"))
    return rows


def _pm(value, error, digits=2) -> str:
    if not _finite(value):
        return "—"
    if not _finite(error) or error == 0:
        return f"{value:.{digits}f}"
    return f"{value:.{digits}f} ± {error:.{digits}f}"


def _shown(value, error) -> str:
    """A number with its error to the error's second significant digit."""
    if isinstance(value, str) or value is None:
        return value or "—"
    if not _finite(error) or error == 0:
        return f"{value:.4g}"
    digits = max(0, 1 - math.floor(math.log10(error)))
    return f"{value:.{digits}f} ± {error:.{digits}f}"


def markdown(table: pd.DataFrame, title: str) -> str:
    """summary.md from summary.csv's table."""
    words = ("error_kind", "test", "preconditions", "note")

    def cell(key, v):
        if isinstance(v, float) and math.isnan(v):
            return "" if key in words else None
        if key in ("paper", "ours"):  # a number, or words
            try:
                return float(v)
            except (TypeError, ValueError):
                return v
        return int(v) if key == "realisations" and v is not None else v

    rows = [Row(**{k: cell(k, v) for k, v in r.items()}) for r in table.to_dict("records")]
    counts = {v: sum(r.verdict == v for r in rows) for v in VERDICTS}
    lines = [f"# {title}", "",
             f"{len(rows)} comparisons: " + ", ".join(f"{counts[v]} {v}" for v in VERDICTS) + ".", "",
             f"A number: z = |ours − paper| / σ_c, σ_c = sqrt(σ_paper² + σ_ours²); it agrees for z ≤ {AGREE_Z:g}, is in "
             f"tension up to {DISAGREE_Z:g} and disagrees beyond. σ_paper is the paper's stated uncertainty, or a reading "
             "error declared in `granflow_wf/paper.py` where it writes \"about\". A claim: our "
             f"{INTERVAL:.0%} interval inside the region it allows agrees, outside it disagrees, across its edge is in "
             "tension. A row whose preconditions fail (✗: a wall slides, a run is not steady) is not comparable. "
             "The error column says where our error comes from: the spread of independent realisations (n of them), "
             "blocks of one run, a bracket of angles, or an exact number. Generated from summary.csv.",
             "", "| what | paper | ours | error from | z | verdict | test | preconditions |",
             "|---|---|---|---|---|---|---|---|"]
    for r in rows:
        ours = _shown(r.ours, r.ours_error) + (f" ({r.note})" if r.note else "")
        kind = r.error_kind + (f", n = {r.realisations}" if r.realisations and r.error_kind.startswith("realisations") else "")
        cells = (r.what, _shown(r.paper, r.paper_error), ours, kind, "" if r.z is None else f"{r.z:.1f}",
                 f"**{r.verdict}**", r.test or "", r.preconditions or "")
        lines.append("| " + " | ".join(str(c).replace("|", "\\|") for c in cells) + " |")
    return "\n".join(lines) + "\n"


def write(out_md: Path, tables: list[Path], collisions: Path, fig4: list[Path], fig1: list[Path],
          fig1c: list[Path], fig3: list[Path], title: str = "granflow against Thompson & Grest (1991)") -> list[Row]:
    """summary.csv and summary.md rendered from it, from the workflow's inputs: files of the
    tables and files inside the figures' runs (fig1c and fig3 may be empty, in a profile
    without a chute or stick-slip)."""
    def runs(files):
        return [Path(f).parent for f in files]

    rows = build(Path(tables[0]).parent, collisions, runs(fig4)[0], runs(fig1), runs(fig1c), runs(fig3))
    csv = Path(out_md).with_suffix(".csv")
    atomic.to_csv(pd.DataFrame([asdict(r) for r in rows]), csv)
    atomic.write_text(Path(out_md), markdown(pd.read_csv(csv, keep_default_na=False, na_values=[""]), title))
    return rows
