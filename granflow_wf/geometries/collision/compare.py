"""The collisions against the paper: the restitution of its two gamma_n, head-on, on LAMMPS at the
paper's time step, from the collisions table."""
from __future__ import annotations

import pandas as pd

from ... import paper
from ...analysis.verdicts import MODEL, Row, compare


def rows(collisions: pd.DataFrame) -> list[Row]:
    out = []
    c = collisions
    head_on = c[(c.target == "grain") & (c.case == "head-on") & (c.dt == "paper dt")]
    for gamma_n, e in paper.RESTITUTION.items():
        r = head_on[head_on.e == e]
        value = float(r.e_lammps.iloc[0]) if len(r) else None
        out.append(compare(f"restitution of γ_n = {gamma_n:g}, head-on (LAMMPS, paper's dt)", value, None, e,
                            paper.RESTITUTION_ERR, error_kind="exact", kind=MODEL))
    return out
