"""The study against the paper: each of its numbers next to ours, with a verdict a referee accepts.

Gathers every geometry's rows (``compare.py`` in each geometry's folder) and the rows that cut
across geometries (where stick-slip ends against the Couette cell's flat region), from what the
other reductions wrote: the tables, the validation of the collisions, and the runs of Figs. 1, 3
and 4. Writes ``summary.csv``, one row a comparison, and
``summary.md`` rendered from it; the side studies' rows (the polydispersity study's) go to
``beyond.md`` (``write_beyond``). Which rows of the tables are compared follows from the runs that
the config's ``figures`` names: the Fig. 4 system's wall, shear and load, the U of Figs. 1(a, b),
and the wall of Fig. 1(c). The verdicts are ``analysis.verdicts``'. Nothing is left out because
it disagrees.
"""
from __future__ import annotations

import dataclasses
import json
import math
from collections import Counter
from dataclasses import asdict
from pathlib import Path

import numpy as np
import pandas as pd

from .. import atomic, model, paper
from ..analysis import plotting
from ..analysis.verdicts import (
    AGREES,
    BEYOND,
    DISAGREES,
    MODEL,
    Row,
    finite,
    interval,
    markdown,
    over_thresholds,
    pm,
    statement,
)
from ..geometries.chute import compare as chute
from ..geometries.collision import compare as collision
from ..geometries.couette import compare as couette
from ..geometries.couette.analysis import top_grips
from ..geometries.couette.rheology import TABLES
from ..geometries.stickslip import compare as stickslip
from ..geometries.stickslip.analysis import TRANSITION
from ..rundir import RunDir
from . import angles
from .polydisperse import PEAK_Z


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
    if curve is None or not sticks.any() or sticks.all() or not finite(curve["edge"]):
        return [statement(what, words, "no constant-U curve of the cell, or no end of stick-slip in the speeds tried",
                          None, "")]
    last = int(np.nonzero(sticks)[0].max())
    lo, hi = float(t.U_sp.iloc[last]), float(t.U_sp.iloc[last + 1]) if last + 1 < len(t) else math.inf
    e_lo, e_hi = curve["edge_below"], curve["edge"]
    at = stress[(stress.e == curve["e"]) & (stress.P_ext == curve["P_ext"]) & (stress.d_w == curve["d_w"])
                & (stress.U == e_hi)]
    ours = (f"stick-slip up to U_sp = {lo:g}, none at {hi:g}; P_xy ∝ U^α with |α| < {paper.FLAT_EXPONENT:g} "
            f"from U = {e_hi:g} up, not from {e_lo:g}")
    if "reach" in t and last + 1 < len(t) and finite(t.reach.iloc[last]) and finite(t.reach.iloc[last + 1]):
        # what ends it: the sliding wall comes to rest only by a fluctuation of its velocity
        ours += (f"; to rest the sliding wall must slow by {t.reach.iloc[last]:.1f} σ of its velocity at {lo:g}, "
                 f"by {t.reach.iloc[last + 1]:.1f} σ at {hi:g}")
    def overlaps(below, edge):
        return bool(finite(edge) and max(lo, below if finite(below) else -math.inf) < min(hi, edge))

    # the flat region's start moves with the bound on the local exponent (rheology.flatness)
    by_bound = {float(t): AGREES if overlaps(*edges) else DISAGREES for t, edges in (curve.get("edges") or {}).items()}
    row = statement(what, words, ours, overlaps(e_lo, e_hi), "the end of stick-slip, (U_sp where it sticks, where it "
                    "does not], overlaps the start of the flat region, (U below it, U in it]",
                    preconditions=couette.walls(at.iloc[0]) if len(at) else [])
    return [dataclasses.replace(row, thresholds=over_thresholds("|α| bound", by_bound)) if by_bound else row]


def build(tables: Path, collisions: Path, fig4: Path, fig1: list[Path], fig1c: list[Path],
          fig3: list[Path], model_rows: list[Row] = (), chute_runs: list[Path] = ()) -> list[Row]:
    """The rows, from the tables' directory, the collisions table and the runs of the figures;
    ``model_rows`` (checks of the model, such as the time step) follow the collisions'; the
    study's chute runs give Fig. 1(c)'s steady flow."""
    tables, fig4 = Path(tables), RunDir(fig4)
    stress = pd.read_csv(tables / TABLES["stress"])
    rheology = json.loads((tables / TABLES["summary"]).read_text())
    rows = collision.rows(pd.read_csv(collisions)) + list(model_rows)
    fig1_U = [RunDir(d).params.U for d in fig1]
    rows += couette.rows(fig4, fig1_U, stress, rheology, pd.read_csv(tables / TABLES["flow"]))
    rows.append(couette.pxx_enhancement(fig4.summary(), pd.read_csv(fig4.output("profiles_paper"))))
    if fig3:
        run = RunDir(fig3[0])
        s, cell = run.summary(), run.params
        t = pd.read_csv(tables / TRANSITION)
        rows += stickslip.rows(t[(t.U_sp == s["U_sp"]) & (t.U_pre == s["U_pre"]) & (t.k_sp == s["k_sp"])].iloc[0])
        curves = [c for c in rheology["curves"] if (c["e"], c["P_ext"], c["d_w"]) == (cell.e, cell.P_ext, cell.d_w)]
        rows += _stickslip_edge(t, s["U_pre"], s["k_sp"], curves[0] if curves else None, stress)
    if (tables / angles.TABLE).exists():
        rows += chute.rows(pd.read_csv(tables / angles.TABLE), RunDir(fig1c[0]) if fig1c else None)
        rows += chute.steady_flow_rows([RunDir(d) for d in chute_runs])
        rows += chute.flow_start_rows([RunDir(d) for d in chute_runs])
        rows += couette.stress_route(fig4, stress)
    return rows


def _polydisperse(table: pd.DataFrame) -> list[Row]:
    """Beyond the paper: its two claims about crystals, at the widest size spread δ_max against
    δ = 0 (the polydispersity study). Without a crystal there is no static assembly for the
    bottom wall to hold, so the Couette row's preconditions are the top wall's grip and
    steadiness; the chute's, that its base locks under the slowest flow."""
    mono, wide = table[table.delta == 0], table[table.delta == table.delta.max()]
    if mono.empty or wide.empty or wide.delta.iloc[0] == 0:
        return []
    m, w = mono.iloc[0], wide.iloc[0]
    rows = []
    if finite(m.get("pxx_enhancement")) and finite(w.get("pxx_enhancement")):
        pre = [(f"δ = {r.delta:g}: top wall grips (top slip {r.top_slip / r.U:.2f} U)", top_grips(r.top_slip, r.U))
               for r in (m, w)]
        pre += [(f"δ = {r.delta:g}: steady {r.steady}", r.steady.split("/")[0] == r.steady.split("/")[1])
                for r in (m, w)]
        ours = (f"P_xx/P_yy peak over its median − 1: {pm(w.pxx_enhancement, w.pxx_enhancement_err)} at "
                f"δ = {w.delta:g}, against {pm(m.pxx_enhancement, m.pxx_enhancement_err)} at δ = 0; the peak stands "
                f"{w.pxx_peak_z_min:.1f}–{w.pxx_peak_z_max:.1f} block errors above the median at δ = {w.delta:g}, "
                f"{m.pxx_peak_z_min:.0f}–{m.pxx_peak_z_max:.0f} at δ = 0")
        rows.append(statement("the P_xx enhancement disappears with polydispersity (Fig. 4 point)",
                              "not observed in polydisperse assemblies", ours,
                              bool(w.pxx_peak_z_max < PEAK_Z <= m.pxx_peak_z_min),
                              f"no realisation at δ = {w.delta:g} has a peak {PEAK_Z:g} block errors above the bulk's "
                              "median, and every one at δ = 0 has", pre, "realisations", int(w.realisations),
                              kind=BEYOND))
    if finite(m.get("theta_gap")) and finite(w.get("theta_gap")):
        shrink, err = m.theta_gap - w.theta_gap, math.hypot(m.theta_gap_err, w.theta_gap_err)
        pre = [(f"δ = {r.delta:g}: the chute base locks under the slowest flow", r.theta_r_base_locks in (True, "True"))
               for r in (m, w)]
        rows.append(interval("θ_m − θ_r shrinks with polydispersity (degrees)",
                             "crystals' static yield well above their dynamic yield", shrink, err, 0.0, math.inf,
                             error_kind="ramps extrapolated to rate 0, brackets of fixed angles", preconditions=pre,
                             region="(0, ∞): smaller at the widest spread", kind=BEYOND,
                             note=f"θ_m − θ_r = {pm(w.theta_gap, w.theta_gap_err, 1)} at δ = {w.delta:g} "
                                  f"(θ_m {pm(w.theta_m, w.theta_m_err, 1)}, θ_r {pm(w.theta_r, w.theta_r_err, 1)}), "
                                  f"{pm(m.theta_gap, m.theta_gap_err, 1)} at δ = 0 "
                                  f"(θ_m {pm(m.theta_m, m.theta_m_err, 1)}, "
                                  f"θ_r {pm(m.theta_r, m.theta_r_err, 1)})"))
    return rows


def time_step(table: pd.DataFrame, factor: float) -> Row:
    """The study's time step against the paper's: the dt check's table (validation/dt.csv),
    whose rows each compare one number of one state point at both steps."""
    bad = table[~table.agree.astype(bool)]
    # the row nearest its own bound (each row's bound has its own degrees of freedom)
    nearest = table.loc[(table.sigmas / table.critical).idxmax()]
    ours = (f"{len(table) - len(bad)} of {len(table)} numbers agree at {factor:g} dt and at the paper's dt (wall "
            f"stresses, h, the V_x profile and the analysis's reported numbers; nearest its bound: "
            f"{nearest.quantity}, {nearest.sigmas:.1f} σ against {nearest.critical:.1f})")
    if len(bad):
        ours += "; differ: " + ", ".join(bad.quantity)
    return statement(f"the study's time step, {factor:g} times the paper's dt",
                     f"Δt = {model.DT_PAPER:g} (d/g)^1/2, Gear; \"an accurate simulation typically requires "
                     "Δt ~ t_col/50\"", ours, bool(len(bad) == 0),
                     "every number of the dt check within the bound that any row exceeds by chance with 1% "
                     "probability (validation/dt.md)", kind=MODEL)


def provenance(run_dirs: list[Path]) -> str:
    """Which revisions of granflow rendered the runs (their decks, so their physics), as a
    markdown section: one line a revision, with its runs by geometry. More than one revision
    is said in so many words: the results then mix decks of different code."""
    by_revision: dict[str, Counter] = {}
    for d in run_dirs:
        record = RunDir(Path(d)).record
        revision = (record.get("versions") or {}).get("git", "unknown")
        by_revision.setdefault(revision, Counter())[record["geometry"]] += 1
    n = sum(sum(c.values()) for c in by_revision.values())
    verdict = ("all rendered at one revision" if len(by_revision) == 1 else
               f"rendered at {len(by_revision)} revisions: **these results mix decks of different code**")
    lines = ["", "## Provenance", "",
             f"The {n} runs behind these rows (the study's and its time-step check's) were {verdict}. "
             "The analyses, tables and this page were made at the revision that ran their rules.", "",
             "| revision that rendered the runs | runs |", "|---|---|"]
    for revision, count in sorted(by_revision.items(), key=lambda item: -sum(item[1].values())):
        lines.append(f"| `{revision}` | " + ", ".join(f"{g} {k}" for g, k in sorted(count.items())) + " |")
    return "\n".join(lines) + "\n"


def figures(pngs: list[Path]) -> str:
    """The figures beside the rows, as a markdown section: each with whether the CSV beside it is
    the data it drew. A figure and a CSV of two different runs are refused: neither would then
    be what one run of its rule gives."""
    if not pngs:
        return ""
    found = {Path(f).name: plotting.drawn_from(Path(f)) for f in pngs}
    mixed = [name for name, how in found.items() if how == "another run"]
    if mixed:
        raise ValueError(f"{', '.join(mixed)}: the CSV beside the figure is not the data it drew (a figure and a CSV "
                         "of different runs); run their rules again (snakemake --forcerun RULE) so that both are "
                         "written by one run")
    lines = ["", "## Figures", "", "Each figure carries the sha256 of the CSV it drew: the CSV beside it is its data, "
             "written by the same run of its rule, unless the table says otherwise.", "",
             "| figure | its CSV |", "|---|---|"]
    lines += [f"| `{name}` | {'the data it drew' if how == 'same run' else 'unknown (saved without its fingerprint)'} |"
              for name, how in sorted(found.items())]
    return "\n".join(lines) + "\n"


def write(out_md: Path, inputs, dt_factor: float = 1.0,
          title: str = "granflow against Thompson & Grest (1991)") -> list[Row]:
    """summary.csv and summary.md rendered from it, from the summary rule's ``inputs`` (named
    lists of files): ``tables``, files of the tables; ``fig4``, ``fig1``, ``fig1c``, ``fig3``,
    files inside the figures' runs (fig1c and fig3 may be empty, in a profile without a chute or
    stick-slip); ``collisions``; ``dt``, the dt check's table when the study runs at a step other
    than the paper's (``dt_factor`` times it); ``rendered``, a file inside each run the rows
    rest on, whose revisions the page lists; ``pngs``, the study's figures, each checked against
    its CSV; ``chute``, a file inside each of the study's chute runs."""
    def runs(files):
        return [Path(f).parent for f in files]

    step = [time_step(pd.read_csv(inputs.dt[0]), dt_factor)] if inputs.dt else []
    rows = build(Path(inputs.tables[0]).parent, inputs.collisions, runs(inputs.fig4)[0], runs(inputs.fig1),
                 runs(inputs.fig1c), runs(inputs.fig3), step, runs(inputs.chute))
    appendix = (provenance(runs(inputs.rendered)) if inputs.rendered else "") + figures(inputs.pngs)
    _write(rows, Path(out_md), title, appendix)
    return rows


def write_beyond(out_md: Path, polydisperse_table: Path, pngs: list[Path] = (),
                 title: str = "granflow beyond Thompson & Grest (1991): the paper's claims in other cells",
                 ) -> list[Row]:
    """beyond.csv and beyond.md: the rows of the side studies (`snakemake beyond`) against the
    paper's claims, apart from the summary of the paper's own study; its figures checked."""
    rows = _polydisperse(pd.read_csv(polydisperse_table))
    _write(rows, Path(out_md), title, figures(pngs))
    return rows


def _write(rows: list[Row], out_md: Path, title: str, appendix: str = "") -> None:
    """The rows as a CSV beside ``out_md``, and the markdown rendered from that CSV (then
    ``appendix``)."""
    csv = out_md.with_suffix(".csv")
    atomic.to_csv(pd.DataFrame([asdict(r) for r in rows]), csv)
    atomic.write_text(out_md, markdown(pd.read_csv(csv, keep_default_na=False, na_values=[""]), title, csv.name)
                      + appendix)

