"""The steady means of the cells' wall series (``wall.dat``: P_xy on the top wall, P_xy on the
bottom wall, P_yy on the top wall, as contact force per length; h, the spacing of the wall
centre lines; X_w and V_w, the top wall's displacement and y velocity; for stick-slip f and
x_stage). ``RunDir.series`` reads it; each line is a window mean."""
from __future__ import annotations

import pandas as pd

from . import stats


def summary(series: pd.DataFrame, t_start: float, n_blocks: int = stats.N_BLOCKS) -> dict[str, tuple[float, float]]:
    """Mean and block-average standard error of each column after ``t_start``."""
    s = series[series.t > t_start]
    return {c: tuple(float(v) for v in stats.mean_sem(s[c].to_numpy(), n_blocks))
            for c in ("Pxy_top", "Pxy_bottom", "Pyy_top", "h")}
