"""The verdict machinery: one comparison of ours with the paper's is a ``Row``, and its verdict
follows from one of three tests.

- a number: z = |ours − paper| / σ_c with σ_c = sqrt(σ_paper² + σ_ours²); **agrees** for
  z ≤ 2, **tension** for 2 < z ≤ 3, **disagrees** for z > 3, bounds that Student's t widens
  when our error rests on few realisations (``compare``, ``bounds``);
- a claim ("flat at large U", "h grows with U"): an interval test. Our number's 90% interval
  (Student's t) lies inside the region the claim allows: **agrees**; entirely outside it:
  **disagrees**; across its edge: **tension** (``interval``);
- a claim tested by counting, without an error bar: it holds, or it does not (``statement``).

A row whose preconditions fail (a wall slides, a run is not steady) is **not comparable**, and
keeps the verdict it would have without them (``unconditioned``), so that a precondition can
neither hide an agreement nor a disagreement; one without our number is **no result**. Where the
paper's error is a reading error (paper.py's rule), the row also gives its verdict at the
sensitivity error (``sensitivity``). Each row is of one ``kind``: a check of the model, one of
the paper's numbers, one of its claims, or beyond the paper; ``markdown`` counts the verdicts of
each kind apart and renders a table of rows.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import pandas as pd
from scipy import stats as _scipy_stats

from .. import paper

AGREES, TENSION, DISAGREES, NOT_COMPARABLE, MISSING = "agrees", "tension", "disagrees", "not comparable", "no result"
VERDICTS = (AGREES, TENSION, DISAGREES, NOT_COMPARABLE, MISSING)
#: z = |Δ| / σ_c up to which a number agrees, and beyond which it disagrees
AGREE_Z, DISAGREE_Z = 2.0, 3.0
#: the coverage of the interval that a claim's test asks for
INTERVAL = 0.90
#: what a row compares: counted apart, since a check of the model or a row beyond the paper says
#: nothing of whether the paper's results are reproduced
MODEL, NUMBER, CLAIM, BEYOND = "model check", "the paper's number", "the paper's claim", "beyond the paper"
KINDS = (MODEL, NUMBER, CLAIM, BEYOND)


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
    kind: str = NUMBER
    #: the verdict without the preconditions (the same as ``verdict`` when they hold)
    unconditioned: str = ""
    #: the verdict at the paper's sensitivity error, for a reading error; empty otherwise
    sensitivity: str = ""
    #: how the verdict moves over a declared range of the row's own thresholds (``over_thresholds``)
    thresholds: str = ""


def bounds(dof: float = math.inf) -> tuple[float, float]:
    """The z up to which a number agrees and beyond which it disagrees, for a combined error with
    ``dof`` degrees of freedom: Student's t at the coverage that AGREE_Z and DISAGREE_Z have for
    a Gaussian (95.4% and 99.7%), so that an error from few realisations, itself uncertain,
    widens them (four realisations alone: 3.3 and 9.2)."""
    if not math.isfinite(dof):
        return AGREE_Z, DISAGREE_Z
    return tuple(float(_scipy_stats.t.isf(_scipy_stats.norm.sf(z), dof)) for z in (AGREE_Z, DISAGREE_Z))


def verdict_of(z: float, dof: float = math.inf) -> str:
    agree, disagree = bounds(dof)
    return AGREES if z <= agree else TENSION if z <= disagree else DISAGREES


def combined_dof(errors: list[tuple[float, float]]) -> float:
    """Welch-Satterthwaite degrees of freedom of the quadrature sum of errors, each given with its
    own (math.inf for an exact one: the paper's, a systematic one)."""
    total = sum(e * e for e, _ in errors)
    finite_part = sum(e**4 / d for e, d in errors if math.isfinite(d) and e > 0)
    return total**2 / finite_part if finite_part > 0 else math.inf


def finite(x) -> bool:
    return x is not None and isinstance(x, (int, float)) and math.isfinite(x)


def checked(preconditions: list[tuple[str, bool]]) -> tuple[str, bool]:
    """The preconditions as text (each with ✓ or ✗), and whether all hold."""
    text = "; ".join(f"{name} {'✓' if ok else '✗'}" for name, ok in preconditions)
    return text, all(ok for _, ok in preconditions)


def _z(value: float, error: float, ref: float, ref_err: float) -> float:
    sigma = math.hypot(error, ref_err)
    return abs(value - ref) / sigma if sigma > 0 else (0.0 if value == ref else math.inf)


def compare(what: str, value, error, ref: float, ref_err: float, *, error_kind: str = "",
            realisations: int | None = None, preconditions: list[tuple[str, bool]] = (), note: str = "",
            kind: str = NUMBER, sensitivity_err: float | None = None, dof: float = math.inf) -> Row:
    """A number against the paper's, by z = |Δ| / σ_c, its bounds from Student's t with the
    degrees of freedom of σ_c (``dof``: those of our error; the paper's counts as exact).
    ``sensitivity_err``: a second paper's error (for a reading error, paper.READING_SENSITIVITY
    of the value), whose verdict the row gives beside its own."""
    pre, ok = checked(list(preconditions))
    if not finite(value):
        return Row(what, ref, ref_err, None, None, error_kind, realisations, None, MISSING, "", pre, note, kind,
                   MISSING)
    error = float(error) if finite(error) else 0.0
    z = _z(value, error, ref, ref_err)
    nu = combined_dof([(error, dof), (ref_err, math.inf)])
    agree, disagree = bounds(nu)
    test = (f"|Δ| = {abs(value - ref):.3g} = {z:.1f} σ_c (z ≤ {agree:.2g} agrees, > {disagree:.2g} disagrees"
            + (f"; Student's t, {nu:.1f} dof)" if nu < 100 else ")"))
    sensitivity = ""
    if sensitivity_err is not None:
        z_s = _z(value, error, ref, sensitivity_err)
        nu_s = combined_dof([(error, dof), (sensitivity_err, math.inf)])
        sensitivity = f"{verdict_of(z_s, nu_s)} (z = {z_s:.1f} with σ_paper = {sensitivity_err:.3g})"
    return Row(what, ref, ref_err, float(value), error, error_kind, realisations, z,
               verdict_of(z, nu) if ok else NOT_COMPARABLE, test, pre, note, kind, verdict_of(z, nu), sensitivity)


def interval(what: str, paper_words: str, value, error, lo: float, hi: float, *, dof: float = math.inf,
             error_kind: str = "", realisations: int | None = None, preconditions: list[tuple[str, bool]] = (),
             region: str = "", note: str = "", kind: str = CLAIM) -> Row:
    """A claim as an interval test: ours ± t σ (INTERVAL coverage, ``dof`` degrees of freedom)
    inside [lo, hi] agrees, entirely outside disagrees, across an edge is in tension."""
    pre, ok = checked(list(preconditions))
    if not finite(value):
        return Row(what, paper_words, None, None, None, error_kind, realisations, None, MISSING, region, pre, note,
                   kind, MISSING)
    error = float(error) if finite(error) else 0.0
    half = float(_scipy_stats.t.ppf(0.5 + INTERVAL / 2, dof)) * error
    a, b = value - half, value + half
    verdict = AGREES if lo <= a and b <= hi else DISAGREES if b < lo or a > hi else TENSION
    test = f"{INTERVAL:.0%} interval [{a:.3g}, {b:.3g}] against {region or f'[{lo:g}, {hi:g}]'}"
    return Row(what, paper_words, None, float(value), error, error_kind, realisations, None,
               verdict if ok else NOT_COMPARABLE, test, pre, note, kind, verdict)


def statement(what: str, paper_words: str, ours: str, holds: bool | None, test: str,
              preconditions: list[tuple[str, bool]] = (), error_kind: str = "", realisations: int | None = None,
              kind: str = CLAIM) -> Row:
    """A claim tested by counting (no error bar): it holds, or it does not."""
    pre, ok = checked(list(preconditions))
    verdict = MISSING if holds is None else AGREES if holds else DISAGREES
    return Row(what, paper_words, None, ours, None, error_kind, realisations, None,
               verdict if ok or verdict == MISSING else NOT_COMPARABLE, test, pre, "", kind, verdict)


def named(what: str, point) -> str:
    """A row's words with the cell it was measured in (a state point's ``cell``, ``Cell.set_up``:
    its walls and protocol, the paper's or not; of a table of points, each cell they come from)."""
    cell = point.get("cell") if hasattr(point, "get") else None
    if isinstance(cell, pd.Series):
        cell = " | ".join(dict.fromkeys(cell.dropna()))
    return f"{what}; {cell}" if isinstance(cell, str) and cell else what


STABLE, DEPENDENT = "stable", "threshold-dependent"


def over_thresholds(name: str, verdicts_at: dict) -> str:
    """How a row's verdict, without its preconditions, moves over a declared range of one of the
    project's choices (``name``; ``verdicts_at``: the verdict at each value of it, a number or
    words, in order): stable when it is the same over the whole range, else threshold-dependent,
    with each value's."""
    values = list(verdicts_at)
    shown = [f"{v:g}" if isinstance(v, (int, float)) else str(v) for v in values]
    span = f"{name} {shown[0]}–{shown[-1]}" if len(values) > 2 else f"{name} {' or '.join(shown)}"
    if len(set(verdicts_at.values())) == 1:
        return f"{STABLE} over {span}"
    return f"{DEPENDENT} over {span}: " + ", ".join(f"{k}: {verdicts_at[v]}" for k, v in zip(shown, values))


def pm(value, error, digits=2) -> str:
    if not finite(value):
        return "—"
    if not finite(error) or error == 0:
        return f"{value:.{digits}f}"
    return f"{value:.{digits}f} ± {error:.{digits}f}"


def shown(value, error) -> str:
    """A number with its error to the error's second significant digit."""
    if isinstance(value, str) or value is None:
        return value or "—"
    if not finite(error) or error == 0:
        return f"{value:.4g}"
    digits = max(0, 1 - math.floor(math.log10(error)))
    return f"{value:.{digits}f} ± {error:.{digits}f}"


def markdown(table: pd.DataFrame, title: str, source: str = "summary.csv") -> str:
    """summary.md from summary.csv's table."""
    words = ("error_kind", "test", "preconditions", "note", "kind", "unconditioned", "sensitivity", "thresholds")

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

    def counted(of: list[Row], key: str = "verdict") -> str:
        return ", ".join(f"{n} {v}" for v in VERDICTS if (n := sum(getattr(r, key) == v for r in of)))

    hidden = [r for r in rows if r.verdict == NOT_COMPARABLE]
    lines = [f"# {title}", "", f"{len(rows)} comparisons, counted by what they compare:", ""]
    for kind in KINDS:
        if of := [r for r in rows if r.kind == kind]:
            lines.append(f"- {kind}: {len(of)} row{'s' * (len(of) > 1)}, {counted(of)}")
    if hidden:
        rows_are = "rows, without their" if len(hidden) > 1 else "row, without its"
        lines.append(f"- the {len(hidden)} not comparable {rows_are} preconditions: {counted(hidden, 'unconditioned')}")
    judged = [r for r in rows if r.thresholds]
    if judged:
        stable = sum(r.thresholds.startswith(STABLE) for r in judged)
        rest = "rows that rest" if len(judged) > 1 else "row that rests"
        lines.append(f"- the {len(judged)} {rest} on a threshold of ours, over its declared range: {stable} "
                     f"stable, {len(judged) - stable} threshold-dependent")
    lines += ["",
              "A number: z = |ours − paper| / σ_c, σ_c = sqrt(σ_paper² + σ_ours²); it agrees for "
              f"z ≤ {AGREE_Z:g}, is in tension up to {DISAGREE_Z:g} and disagrees beyond, bounds widened by "
              "Student's t when our error comes from few realisations (the same coverage: each row's test says "
              "its bounds). σ_paper is the paper's "
              "stated uncertainty; where it writes \"about\" (≈), a reading error of half a unit of the last digit it "
              "quotes (`granflow_wf/paper.py`), and the verdict with a reading error of "
              f"{paper.READING_SENSITIVITY:.0%} of the value beside it (sensitivity). A claim: our "
              f"{INTERVAL:.0%} interval inside the region it allows agrees, outside it disagrees, across its edge "
              "is in tension. A row whose preconditions fail (✗: a wall slides, a run is not steady) is not "
              "comparable; the column after its verdict gives the verdict it would have without them. A claim "
              "that rests on a threshold of ours is judged over a declared range of it too: stable, or "
              "threshold-dependent. "
              "The error column says where our error comes from: the spread of independent realisations (n of them), "
              "their block errors where those are larger, blocks of one run, a bracket of angles, or an exact number. "
              f"Generated from {source}.",
              "", "| what | kind | paper | ours | error from | z | verdict | without preconditions | "
                  f"σ_paper {paper.READING_SENSITIVITY:.0%} | over its thresholds | test | preconditions |",
              "|---|---|---|---|---|---|---|---|---|---|---|---|"]
    for r in rows:
        ours = shown(r.ours, r.ours_error) + (f" ({r.note})" if r.note else "")
        counted_n = r.realisations and r.error_kind.startswith("realisations")
        kind = r.error_kind + (f", n = {r.realisations}" if counted_n else "")
        cells = (r.what, r.kind, shown(r.paper, r.paper_error), ours, kind, "" if r.z is None else f"{r.z:.1f}",
                 f"**{r.verdict}**", r.unconditioned if r.verdict == NOT_COMPARABLE else "", r.sensitivity,
                 r.thresholds, r.test or "", r.preconditions or "")
        lines.append("| " + " | ".join(str(c).replace("|", "\\|") for c in cells) + " |")
    return "\n".join(lines) + "\n"
