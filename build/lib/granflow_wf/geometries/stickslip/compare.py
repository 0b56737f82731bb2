"""The stick-slip cell against the paper: Fig. 3's periodic slips, the wall rising while it
slides and collapsing when it sticks, from the transition table's row of the Fig. 3 point."""
from __future__ import annotations

import pandas as pd

from ...analysis.verdicts import Row, finite, pm, statement


def rows(s: pd.Series) -> list[Row]:
    """Fig. 3 from the transition table's row of its state point: the slips of all its
    realisations pooled, the stuck fraction over the realisations."""
    n = int(s.realisations)
    holds = bool(s.n_slips >= 3 * n and s.n_slips_after_stick == s.n_slips and finite(s.rise_sem)
                 and s.rise_mean > 2 * s.rise_sem and s.collapse_mean < -2 * s.collapse_sem)
    ours = (f"{s.n_slips} slips ({s.n_slips_after_stick} after a stick), period {pm(s.period_mean, s.period_std, 1)}; "
            f"rise {pm(s.rise_mean, s.rise_sem, 3)} d, collapse {pm(s.collapse_mean, s.collapse_sem, 3)} d; "
            f"stuck {pm(s.stuck_fraction, s.stuck_fraction_err)} of the time" if s.n_slips else "no slips")
    return [statement(f"Fig. 3: stick-slip at U_sp = {s.U_sp:g}; the wall rises while sliding, collapses when sticking",
                      "periodic slips; rise, then collapse", ours, holds,
                      "≥ 3 slips a realisation, each after a stick; rise > 2 s.e. and collapse < −2 s.e. "
                      "(s.e. over the slips of all realisations)",
                      error_kind="realisations" if n > 1 else "slips of one run", realisations=n)]
