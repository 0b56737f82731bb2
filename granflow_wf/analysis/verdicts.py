"""The verdict machinery: one comparison of ours with the paper's is a ``Row``, and its verdict
follows from one of three tests.

- a number: z = |ours − paper| / σ_c with σ_c = sqrt(σ_paper² + σ_ours²); **agrees** for
  z ≤ 2, **tension** for 2 < z ≤ 3, **disagrees** for z > 3 (``compare``);
- a claim ("flat at large U", "h grows with U"): an interval test. Our number's 90% interval
  (Student's t) lies inside the region the claim allows: **agrees**; entirely outside it:
  **disagrees**; across its edge: **tension** (``interval``);
- a claim tested by counting, without an error bar: it holds, or it does not (``statement``).

A row whose preconditions fail (a wall slides, a run is not steady) is **not comparable**; one
without our number is **no result**. ``markdown`` renders a table of rows.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import pandas as pd
from scipy import stats as _scipy_stats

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


def finite(x) -> bool:
    return x is not None and isinstance(x, (int, float)) and math.isfinite(x)


def checked(preconditions: list[tuple[str, bool]]) -> tuple[str, bool]:
    """The preconditions as text (each with ✓ or ✗), and whether all hold."""
    text = "; ".join(f"{name} {'✓' if ok else '✗'}" for name, ok in preconditions)
    return text, all(ok for _, ok in preconditions)


def compare(what: str, value, error, ref: float, ref_err: float, *, error_kind: str = "",
            realisations: int | None = None, preconditions: list[tuple[str, bool]] = (), note: str = "") -> Row:
    """A number against the paper's, by z = |Δ| / σ_c."""
    pre, ok = checked(list(preconditions))
    if not finite(value):
        return Row(what, ref, ref_err, None, None, error_kind, realisations, None, MISSING, "", pre, note)
    error = float(error) if finite(error) else 0.0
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
    pre, ok = checked(list(preconditions))
    if not finite(value):
        return Row(what, paper_words, None, None, None, error_kind, realisations, None, MISSING, region, pre, note)
    error = float(error) if finite(error) else 0.0
    half = float(_scipy_stats.t.ppf(0.5 + INTERVAL / 2, dof)) * error
    a, b = value - half, value + half
    verdict = AGREES if lo <= a and b <= hi else DISAGREES if b < lo or a > hi else TENSION
    test = f"{INTERVAL:.0%} interval [{a:.3g}, {b:.3g}] against {region or f'[{lo:g}, {hi:g}]'}"
    return Row(what, paper_words, None, float(value), error, error_kind, realisations, None,
               verdict if ok else NOT_COMPARABLE, test, pre, note)


def statement(what: str, paper_words: str, ours: str, holds: bool | None, test: str,
              preconditions: list[tuple[str, bool]] = (), error_kind: str = "", realisations: int | None = None) -> Row:
    """A claim tested by counting (no error bar): it holds, or it does not."""
    pre, ok = checked(list(preconditions))
    verdict = MISSING if holds is None else NOT_COMPARABLE if not ok else AGREES if holds else DISAGREES
    return Row(what, paper_words, None, ours, None, error_kind, realisations, None, verdict, test, pre)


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
             "A number: z = |ours − paper| / σ_c, σ_c = sqrt(σ_paper² + σ_ours²); it agrees for "
             f"z ≤ {AGREE_Z:g}, is in tension up to {DISAGREE_Z:g} and disagrees beyond. σ_paper is the paper's "
             "stated uncertainty, or a reading "
             "error declared in `granflow_wf/paper.py` where it writes \"about\". A claim: our "
             f"{INTERVAL:.0%} interval inside the region it allows agrees, outside it disagrees, across its edge is in "
             "tension. A row whose preconditions fail (✗: a wall slides, a run is not steady) is not comparable. "
             "The error column says where our error comes from: the spread of independent realisations (n of them), "
             "blocks of one run, a bracket of angles, or an exact number. "
             f"Generated from {source}.",
             "", "| what | paper | ours | error from | z | verdict | test | preconditions |",
             "|---|---|---|---|---|---|---|---|"]
    for r in rows:
        ours = shown(r.ours, r.ours_error) + (f" ({r.note})" if r.note else "")
        counted = r.realisations and r.error_kind.startswith("realisations")
        kind = r.error_kind + (f", n = {r.realisations}" if counted else "")
        cells = (r.what, shown(r.paper, r.paper_error), ours, kind, "" if r.z is None else f"{r.z:.1f}",
                 f"**{r.verdict}**", r.test or "", r.preconditions or "")
        lines.append("| " + " | ".join(str(c).replace("|", "\\|") for c in cells) + " |")
    return "\n".join(lines) + "\n"
