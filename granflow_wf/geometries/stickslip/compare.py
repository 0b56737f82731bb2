"""The stick-slip cell against the paper: Fig. 3's claims, from the transition table's row of the
Fig. 3 point: the wall rises while it slides and collapses when it sticks, and the motion is
periodic, slip after stick."""
from __future__ import annotations

import dataclasses

import pandas as pd

from ...analysis.verdicts import AGREES, DISAGREES, Row, finite, named, over_thresholds, pm, statement

#: periodic stick-slip: at least this many slips a realisation, and at least AFTER_STICK of them
#: after a stick (all of them: the paper's figure shows no slip that is not); judged over
#: AFTER_STICK_RANGE too, since a drop barely above the slip detector's threshold can come
#: without a stick
MIN_SLIPS = 3
AFTER_STICK = 1.0
AFTER_STICK_RANGE = (0.8, 0.9, 1.0)


def rows(s: pd.Series) -> list[Row]:
    """Fig. 3 from the transition table's row of its state point: the slips of all its
    realisations pooled, the stuck fraction over the realisations."""
    n = int(s.realisations)
    where = named(f"U_sp = {s.U_sp:g}", s)
    kind = dict(error_kind="realisations" if n > 1 else "slips of one run", realisations=n)
    if not s.n_slips:
        return [statement(f"Fig. 3: {claim} at {where}", words, "no slips", False, test, **kind)
                for claim, words, test in (("the wall rises while sliding, collapses when sticking", "rise, then "
                                            "collapse", ""), ("periodic stick-slip", "periodic slips", ""))]
    enough = bool(s.n_slips >= MIN_SLIPS * n)
    rise_z = s.rise_mean / s.rise_sem if finite(s.rise_sem) and s.rise_sem > 0 else float("nan")
    collapse_z = -s.collapse_mean / s.collapse_sem if finite(s.collapse_sem) and s.collapse_sem > 0 else float("nan")
    lifts = bool(enough and finite(rise_z) and finite(collapse_z) and rise_z > 2 and collapse_z > 2)
    after = s.n_slips_after_stick / s.n_slips
    period = (f"period {pm(s.period_mean, s.period_std, 1)} (d/g)^1/2, varying by "
              f"{s.period_std / s.period_mean:.0%}" if finite(s.period_mean) and s.period_mean > 0 else "no period")
    lift = statement(f"Fig. 3: the wall rises while sliding, collapses when sticking, at {where}",
                     "rise, then collapse",
                     f"rise {pm(s.rise_mean, s.rise_sem, 3)} d ({rise_z:.1f} s.e.), collapse "
                     f"{pm(s.collapse_mean, s.collapse_sem, 3)} d ({collapse_z:.1f} s.e.) over {s.n_slips} slips",
                     lifts, f"≥ {MIN_SLIPS} slips a realisation; rise > 2 s.e. and collapse < −2 s.e. (s.e. over "
                     "the slips of all realisations)", **kind)
    periodic = statement(f"Fig. 3: periodic stick-slip at {where}", "periodic slips",
                         f"{s.n_slips} slips, {s.n_slips_after_stick} after a stick ({after:.0%}); {period}; "
                         f"stuck {pm(s.stuck_fraction, s.stuck_fraction_err)} of the time",
                         bool(enough and after >= AFTER_STICK),
                         f"≥ {MIN_SLIPS} slips a realisation, at least {AFTER_STICK:.0%} of them after a stick", **kind)
    by_fraction = {f: AGREES if enough and after >= f else DISAGREES for f in AFTER_STICK_RANGE}
    return [lift, dataclasses.replace(periodic, thresholds=over_thresholds("fraction after a stick", by_fraction))]
