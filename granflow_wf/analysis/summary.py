"""The study against the paper: each of its numbers next to ours, with a verdict.

Reads what the other reductions wrote (the tables, the validation of the collisions, the runs
of Figs. 1, 3 and 4) and writes ``summary.md`` and ``summary.csv``. Which rows of the tables
are compared follows from the runs that the config's ``figures`` names: the Fig. 4 system's
wall, shear and load, the U of Figs. 1(a, b), and the wall of Fig. 1(c). A number agrees
when ours lies within the paper's stated uncertainty or within ours, whichever is larger; the
distance in combined standard errors is given beside it. The paper's qualitative statements get
a test that is spelled out in the row. Nothing is left out because it disagrees: a missing
result is written as such.
"""
from __future__ import annotations

import json
import math
from dataclasses import asdict, dataclass
from pathlib import Path

import pandas as pd

from .. import atomic, paper
from ..rundir import RunDir
from . import chute
from .profiles import inside_packing
from .rheology import FLOWING_CURVE_POINT

AGREES, DISAGREES, MISSING = "agrees", "disagrees", "no result"


@dataclass
class Row:
    what: str
    paper: str
    ours: str
    verdict: str
    test: str


def _pm(value, error, digits=2) -> str:
    if value is None or not math.isfinite(value):
        return "—"
    if error is None or not math.isfinite(error) or error == 0:
        return f"{value:.{digits}f}"
    return f"{value:.{digits}f} ± {error:.{digits}f}"


def _measured(summary: dict, key: str) -> tuple[float, float]:
    """A boundary number and its error; nan where the run has none (e.g. no phase boundary)."""
    v = summary.get(key) or {}
    value, error = v.get("value"), v.get("error")
    return (math.nan if value is None else float(value)), (math.nan if error is None else float(error))


def compare(what: str, value, error, ref: float, ref_err: float, digits=2, note: str = "") -> Row:
    """A number against the paper's: agrees within max(paper's uncertainty, ours)."""
    paper_text = f"{ref:.{digits}f} ± {ref_err:.{digits}f}"
    if value is None or not math.isfinite(value):
        return Row(what, paper_text, note or "—", MISSING, "")
    error = error if error is not None and math.isfinite(error) else 0.0
    diff = abs(value - ref)
    sigma = math.hypot(error, ref_err)
    verdict = AGREES if diff <= max(error, ref_err) else DISAGREES
    test = f"|Δ| = {diff:.{digits}f} = {diff / sigma:.1f} σ" if sigma > 0 else f"|Δ| = {diff:.{digits}f}"
    return Row(what, paper_text, _pm(value, error, digits) + (f" ({note})" if note else ""), verdict, test)


def statement(what: str, paper_text: str, ours: str, holds: bool | None, test: str) -> Row:
    verdict = MISSING if holds is None else (AGREES if holds else DISAGREES)
    return Row(what, paper_text, ours, verdict, test)


def _restitution(collisions: pd.DataFrame) -> list[Row]:
    rows = []
    head_on = collisions[(collisions.target == "grain") & (collisions.case == "head-on") & (collisions.dt == "paper dt")]
    for gamma_n, e in paper.RESTITUTION.items():
        r = head_on[head_on.e == e]
        value = float(r.e_lammps.iloc[0]) if len(r) else None
        rows.append(compare(f"restitution of γ_n = {gamma_n:g}, head-on (LAMMPS, paper's dt)", value, None, e,
                            paper.RESTITUTION_ERR, digits=3))
    return rows


def _couette(fig4: RunDir, fig1_U: list[float], stress: pd.DataFrame, rheology: dict, flow: pd.DataFrame) -> list[Row]:
    f4 = fig4.json(fig4.geometry.OUTPUTS[-1])
    rows = [compare("critical shear rate γ̇_c, Fig. 4 system ((g/d)^1/2)", *_measured(f4, "gamma_c"),
                    paper.GAMMA_C, paper.GAMMA_C_ERR)]
    layers, layers_err = _measured(f4, "flowing_layers")
    lo, hi = paper.FLOWING_LAYERS
    rows.append(statement("flowing layers over the static assembly, Fig. 4 system", f"{lo}–{hi}",
                          _pm(layers, layers_err, 1),
                          None if not math.isfinite(layers) else lo - layers_err <= layers <= hi + layers_err,
                          f"inside {lo}–{hi}"))
    # dilatancy: the wall spacing of the two states of Figs. 1(a, b) "increases rapidly" with U
    p4 = fig4.params
    u_lo, u_hi = min(fig1_U), max(fig1_U)
    for (e, P), c in stress[stress.d_w == p4.d_w].groupby(["e", "P_ext"]):
        c = c.drop_duplicates("U").set_index("U")
        if u_lo == u_hi or not {u_lo, u_hi} <= set(c.index):
            continue
        rise = c.h[u_hi] - c.h[u_lo]
        err = math.hypot(c.h_err[u_hi], c.h_err[u_lo])
        rows.append(statement(f"dilatancy: h grows with U, Figs. 1(a, b) (e = {e:g}, P_ext = {P:g})",
                              "increases rapidly with U", f"h({u_hi:g}) − h({u_lo:g}) = {rise:+.2f} ± {err:.2f} d "
                              f"(h({u_lo:g}) = {c.h[u_lo]:.2f} d)", rise > 3 * err, f"h({u_hi:g}) − h({u_lo:g}) > 3σ"))
    for c in (c for c in rheology["curves"] if c["d_w"] == p4.d_w):
        where = f"e = {c['e']:g}, P_ext = {c['P_ext']:g}"
        change, change_err = c["relative_change"], c["relative_change_err"]
        rows.append(statement(f"Fig. 2: P_xy flat at large U ({where})", "flat (no γ̇² growth)",
                              f"{change:+.3f} ± {change_err:.3f} from U = {c['U_lo']:g} to {c['U_hi']:g} "
                              f"(γ̇² would give {c['bagnold_change']:+.1f})",
                              abs(change) <= 2 * change_err, "relative change within 2σ of 0"))
        rows.append(statement(f"Fig. 2: drastic drop at small U ({where})", "drastic drop",
                              f"P_xy(U = {c['U_min']:g}) / plateau = {c['drop_ratio']:.3f} ± {c['drop_ratio_err']:.3f}",
                              c["drop_ratio"] + 2 * c["drop_ratio_err"] < 0.5, "below half of the plateau by > 2σ"))
    # the critical shear rate grows with P_ext and falls with e: from the lowest other load (the
    # lowest other e) of the sweep to the Fig. 4 system's, at its wall and the sweep's top U
    at = stress[(stress.U == stress.U.max()) & (stress.d_w == p4.d_w)].set_index(["e", "P_ext"])
    b = (p4.e, p4.P_ext)
    loads = sorted(P for e, P in at.index if e == p4.e and P != p4.P_ext)
    restitutions = sorted(e for e, P in at.index if P == p4.P_ext and e != p4.e)
    trends = ([(f"γ̇_c grows with P_ext (e = {p4.e:g}, P_ext {loads[0]:g} → {p4.P_ext:g})", (p4.e, loads[0]))]
              if loads else [])
    trends += ([(f"γ̇_c falls with e (P_ext = {p4.P_ext:g}, e {restitutions[0]:g} → {p4.e:g})",
                 (restitutions[0], p4.P_ext))] if restitutions else [])
    for label, a in trends:
        if b in at.index:
            ra, rb = at.loc[[a]].iloc[0], at.loc[[b]].iloc[0]
            d, s = rb.gamma_c - ra.gamma_c, math.hypot(rb.gamma_c_err, ra.gamma_c_err)
            want = d > 0 if "grows" in label else d < 0
            rows.append(statement(label + f", U = {stress.U.max():g}", "yes",
                                  f"{_pm(ra.gamma_c, ra.gamma_c_err)} → {_pm(rb.gamma_c, rb.gamma_c_err)}",
                                  None if not math.isfinite(d) else bool(want and abs(d) > 2 * s),
                                  "the change has the paper's sign and exceeds 2σ"))
    for target, c in flow.groupby("P_yy_target"):
        static, flowing = c[c.gamma_dot < FLOWING_CURVE_POINT], c[c.gamma_dot >= FLOWING_CURVE_POINT]
        ours = (f"{len(static)} static points, |γ̇| ≤ {static.gamma_dot.abs().max():.2f}; {len(flowing)} flowing, "
                f"γ̇ ≥ {flowing.gamma_dot.min():.2f}" if len(static) and len(flowing) else
                f"{len(static)} static and {len(flowing)} flowing points")
        rows.append(statement(f"Fig. 5: at P_yy = {target:g}, γ̇ jumps from γ̇_c to 0", "a discontinuous jump", ours,
                              bool(len(static) and len(flowing)
                                   and flowing.gamma_dot.min() > 3 * static.gamma_dot.abs().max()),
                              "static and flowing points, and the slowest flowing γ̇ > 3 × the fastest static |γ̇|"))
    fit = rheology.get("mu_I_fit")
    if fit and "mu_s" in fit:
        rows.append(compare("μ(I) fit: μ_s against tan θ_r (beyond the paper)", fit["mu_s"], fit["mu_s_err"],
                            fit["tan_theta_r_paper"], math.tan(math.radians(paper.THETA_R_STRESS + paper.THETA_R_STRESS_ERR))
                            - fit["tan_theta_r_paper"], digits=3))
    return rows


def _pxx_enhancement(fig4: dict, profile: pd.DataFrame) -> Row:
    """Fig. 4c in the paper's protocol (bins by centre, Gaussian of 0.5 d): P_xx's peak within
    1.5 d below the boundary against the crystal's middle (3 d above the wall to 3 d below the
    boundary). The exact profile is no test here: it spikes at every crystal row."""
    y_b, _ = _measured(fig4, "y_b")
    what, paper_text = "P_xx enhanced near the phase boundary (Fig. 4c, the paper's smoothed bins)", "enhanced"
    test = "the peak exceeds the crystal's median by > 3 of the peak's errors"
    if not math.isfinite(y_b):
        return statement(what, paper_text, "no phase boundary", None, test)
    filled = profile[inside_packing(profile.nu)]
    near = filled[(filled.y >= y_b - 1.5) & (filled.y <= y_b + 0.5)]
    crystal = filled[(filled.y >= filled.y.min() + 3) & (filled.y <= y_b - 3)]
    if near.empty or crystal.empty:
        return statement(what, paper_text, "too few bins", None, test)
    peak = near.loc[near.P_xx.idxmax()]
    middle = float(crystal.P_xx.median())
    return statement(what, paper_text, f"peak {peak.P_xx:.0f} ± {peak.P_xx_err:.0f} mg/d at y = {peak.y:.1f} d "
                     f"(y_b = {y_b:.1f}); crystal's middle {middle:.0f} (median over {crystal.y.min():.0f}–"
                     f"{crystal.y.max():.0f} d)", bool(peak.P_xx - middle > 3 * peak.P_xx_err), test)


def _stickslip(s: dict) -> list[Row]:
    rise, collapse = s["rise"], s["collapse"]
    holds = (s["n_slips"] >= 3 and s["n_slips_after_stick"] == s["n_slips"] and rise["mean"] is not None
             and collapse["mean"] is not None and rise["mean"] > 2 * rise["sem"] and collapse["mean"] < -2 * collapse["sem"])
    ours = (f"{s['n_slips']} slips ({s['n_slips_after_stick']} after a stick), period "
            f"{_pm(s['period']['mean'], s['period']['std'], 1)}; rise {_pm(rise['mean'], rise['sem'], 3)} d, "
            f"collapse {_pm(collapse['mean'], collapse['sem'], 3)} d" if s["n_slips"] else "no slips")
    return [statement(f"Fig. 3: stick-slip at U_sp = {s['U_sp']:g}; the wall rises while sliding, collapses when sticking",
                      "periodic slips; rise, then collapse", ours, holds,
                      "≥ 3 slips, each after a stick; rise > 2 s.e. and collapse < −2 s.e. (s.e. over the slips)")]


def _angles(angles: pd.DataFrame, fig4: RunDir, fig1c: RunDir | None) -> list[Row]:
    """theta_m by the surface criterion; the chute's theta_r from fixed angles on the wall of
    Fig. 1(c); the stress route at the Fig. 4 run's boundary (the paper gives it for one e)."""
    rows = []
    wall = (fig1c.params.d_w, fig1c.derived["wall_gap"]) if fig1c is not None else None
    for r in angles.itertuples():
        if r.quantity == "theta_m" and r.criterion == chute.SURFACE_MOVES:
            rows.append(compare(f"θ_m, e = {r.e:g} ({r.route})", r.value, r.error, r.paper, r.paper_error, 1))
        elif (r.quantity == "theta_r" and r.protocol == "fixed" and r.criterion == chute.MOTION_CEASES
              and wall is not None and r.d_w == wall[0] and math.isclose(r.wall_gap, wall[1])):
            bounded = not math.isfinite(r.value) and math.isfinite(r.lowest_tried)
            note = f"below {r.lowest_tried:g} degrees (the lowest tried)" if bounded else ""
            rows.append(compare(f"θ_r, chute route, e = {r.e:g} ({r.route})", r.value, r.error, r.paper, r.paper_error,
                                1, note))
            if bounded and r.lowest_tried < r.paper - r.paper_error:
                # an upper bound below the paper's range is a disagreement, not a missing result
                rows[-1].verdict, rows[-1].test = DISAGREES, f"ours < {r.lowest_tried:g} < {r.paper - r.paper_error:g}"
        elif r.quantity == "theta_r" and r.protocol == "couette" and r.run == fig4.dir.name and pd.notna(r.paper):
            rows.append(compare(f"θ_r, stress route, e = {r.e:g} ({r.route})", r.value, r.error, r.paper,
                                r.paper_error, 1))
    return rows


def build(tables: Path, collisions: Path, fig4: Path, fig1: list[Path], fig1c: list[Path],
          fig3: list[Path]) -> list[Row]:
    """The rows, from the tables' directory, the collisions table and the runs of the figures."""
    tables, fig4 = Path(tables), RunDir(fig4)
    rows = _restitution(pd.read_csv(collisions))
    fig1_U = [RunDir(d).params.U for d in fig1]
    rows += _couette(fig4, fig1_U, pd.read_csv(tables / "stress_vs_U.csv"),
                     json.loads((tables / "rheology.json").read_text()), pd.read_csv(tables / "flow_curves.csv"))
    rows.append(_pxx_enhancement(fig4.json(fig4.geometry.OUTPUTS[-1]), pd.read_csv(fig4 / fig4.geometry.OUTPUTS[1])))
    if fig3:
        run = RunDir(fig3[0])
        rows += _stickslip(run.json(run.geometry.OUTPUTS[0]))
    if (tables / "angles.csv").exists():
        rows += _angles(pd.read_csv(tables / "angles.csv"), fig4, RunDir(fig1c[0]) if fig1c else None)
    return rows


def markdown(rows: list[Row], title: str) -> str:
    counts = {v: sum(r.verdict == v for r in rows) for v in (AGREES, DISAGREES, MISSING)}
    lines = [f"# {title}", "",
             f"{counts[AGREES]} of {len(rows)} agree, {counts[DISAGREES]} disagree, {counts[MISSING]} have no result.",
             "", "A number agrees when ours lies within the paper's uncertainty or ours, whichever is larger. "
             "Where the paper gives none, its uncertainty is half a unit of the last digit it quotes. "
             "Our errors are standard errors (block averages over the steady state) unless a row says otherwise.",
             "", "| what | paper | ours | verdict | test |", "|---|---|---|---|---|"]
    cells = [[c.replace("|", "\\|") for c in (r.what, r.paper, r.ours, f"**{r.verdict}**", r.test)] for r in rows]
    lines += ["| " + " | ".join(c) + " |" for c in cells]
    return "\n".join(lines) + "\n"


def write(out_md: Path, tables: list[Path], collisions: Path, fig4: list[Path], fig1: list[Path],
          fig1c: list[Path], fig3: list[Path], title: str = "granflow against Thompson & Grest (1991)") -> list[Row]:
    """summary.md and summary.csv beside it, from the workflow's inputs: files of the tables and
    files inside the figures' runs (fig1c and fig3 may be empty, in a profile without a chute or
    stick-slip)."""
    def runs(files):
        return [Path(f).parent for f in files]

    rows = build(Path(tables[0]).parent, collisions, runs(fig4)[0], runs(fig1), runs(fig1c), runs(fig3))
    atomic.write_text(Path(out_md), markdown(rows, title))
    atomic.to_csv(pd.DataFrame([asdict(r) for r in rows]), Path(out_md).with_suffix(".csv"))
    return rows
