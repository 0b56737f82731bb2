"""Time series written by the decks and the reference engine, read by their header.

``wall.dat`` (the cells): P_xy on the top wall, P_xy on the bottom wall, P_yy on the top wall
(contact force per length), h (spacing of the wall centre lines), X_w (top-wall displacement),
V_w (its y velocity), and for stick-slip f and x_stage. ``chute.dat`` and ``collision.dat`` are
read the same way. Each line is a window mean (a sample, for collisions).
"""
from __future__ import annotations

from pathlib import Path

import pandas as pd

from . import stats

#: the names of the deck's variables (the series header) in the analysis's words
NAMES = {"TimeStep": "step", "v_t": "t", "v_Xw": "X_w", "v_Vw": "V_w"}
FILE = "wall.dat"


class SeriesError(ValueError):
    """A time series that is missing, has no header or is cut short."""


def read(run_dir: Path, name: str = FILE) -> pd.DataFrame:
    """The series with its columns named from its header line (``# TimeStep v_t ...``), so that
    geometries that record more (the stick-slip spring) need no other reader. A resumed run
    appended a second header; every header must name the same columns."""
    path = Path(run_dir) / name
    if not path.exists():
        raise SeriesError(f"{path}: no time series here; has the run finished?")
    headers = {line for line in path.read_text().splitlines() if line.startswith("# TimeStep")}
    if len(headers) != 1:
        raise SeriesError(f"{path}: expected one column header '# TimeStep ...', found {len(headers)}")
    names = [NAMES.get(c, c.removeprefix("v_")) for c in headers.pop()[2:].split()]
    frame = pd.read_csv(path, sep=r"\s+", comment="#", names=names)
    if frame.isna().any().any() or not frame.step.is_monotonic_increasing:
        raise SeriesError(f"{path}: a line is incomplete or out of order")
    return frame


def summary(series: pd.DataFrame, t_start: float, n_blocks: int = stats.N_BLOCKS) -> dict[str, tuple[float, float]]:
    """Mean and block-average standard error of each column after ``t_start``."""
    s = series[series.t > t_start]
    return {c: tuple(float(v) for v in stats.mean_sem(s[c].to_numpy(), n_blocks))
            for c in ("Pxy_top", "Pxy_bottom", "Pyy_top", "h")}
