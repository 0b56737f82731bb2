"""The top-wall time series (wall.dat): shear stress, normal stress, wall spacing, displacement.

Each line is a window mean written by either engine; columns as in the Couette deck:
P_xy on the top wall, P_xy on the bottom wall, P_yy on the top wall (contact force per length),
h (spacing of the wall centre lines), X_w (top-wall displacement), V_w (its y velocity).
"""
from __future__ import annotations

from pathlib import Path

import pandas as pd

from . import stats

COLUMNS = ["step", "t", "Pxy_top", "Pxy_bottom", "Pyy_top", "h", "X_w", "V_w"]
FILE = "wall.dat"


def read(run_dir: Path) -> pd.DataFrame:
    return pd.read_csv(Path(run_dir) / FILE, sep=r"\s+", comment="#", names=COLUMNS)


def summary(series: pd.DataFrame, t_start: float, n_blocks: int = stats.N_BLOCKS) -> dict[str, tuple[float, float]]:
    """Mean and block-average standard error of each column after ``t_start``."""
    s = series[series.t > t_start]
    return {c: tuple(float(v) for v in stats.mean_sem(s[c].to_numpy(), n_blocks))
            for c in ("Pxy_top", "Pxy_bottom", "Pyy_top", "h")}
