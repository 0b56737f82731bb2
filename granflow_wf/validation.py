"""Cross-checks of the LAMMPS decks against the reference DEM on the same run directory.

:func:`run_ensemble` runs one Couette state point on both engines for several seeds, and
:func:`compare_couette` tabulates the steady-state wall stresses, wall spacing and V_x profile
with their errors, so that a person can read where the engines agree and by how much.
"""
from __future__ import annotations

from concurrent.futures import ProcessPoolExecutor
from multiprocessing import get_context
from pathlib import Path

import numpy as np
import pandas as pd

from . import engine, render
from .analysis import stats, wall
from .analysis.profiles import CouetteProfiles, universe
from .params import Couette

#: a difference within this many combined standard errors counts as agreement
K_SIGMA = 3.0
WALL_QUANTITIES = ("Pxy_top", "Pxy_bottom", "Pyy_top", "h")


def _run_one(job: tuple[str, str]) -> str:
    run_dir, engine_name = job
    if not engine.is_done(Path(run_dir)):
        engine.run(Path(run_dir), screen=False, engine=engine_name)
    return run_dir


def run_ensemble(p: Couette, seeds: list[int], out: Path, workers: int = 2) -> dict[str, list[Path]]:
    """Render ``p`` for each seed and run every directory on both engines, ``workers`` at a time.

    Independent seeds, not blocks of one run, give the error bars: a small sheared cell has slow
    modes (the height of the flowing layer, its layering) that outlive any block of one run."""
    out = Path(out)
    dirs: dict[str, list[Path]] = {name: [] for name in engine.ENGINES}
    for seed in seeds:
        ps = p.replace(seed=seed)
        for name in engine.ENGINES:
            d = out / f"seed{seed}" / name
            if not (d / "params.json").exists():
                render.render(ps, d)
            dirs[name].append(d)
    jobs = [(str(d), name) for name, ds in dirs.items() for d in ds]
    with ProcessPoolExecutor(max_workers=workers, mp_context=get_context("spawn")) as pool:
        list(pool.map(_run_one, jobs))
    return dirs


def run_means(p: Couette, d: Path, t_steady: float, bin_width: float) -> dict[str, np.ndarray]:
    """Steady-state means of one run: the wall quantities and the V_x and nu profiles."""
    t0 = p.t_settle + t_steady
    series = wall.read(d)
    steady = series[series.t > t0]
    out = {q: np.array(steady[q].mean()) for q in WALL_QUANTITIES}
    u = universe(d)
    steps = np.array([ts.data["step"] for ts in u.trajectory])
    start = int(np.searchsorted(steps * p.dt, t0))
    prof = CouetteProfiles(u, bin_width=bin_width, n_blocks=2).run(start=start).results
    out.update(y=prof.y, V_x=prof.V_x, nu=prof.nu)
    return out


def compare_couette(p: Couette, dirs: dict[str, list[Path]], t_steady: float, bin_width: float = 1.0) -> pd.DataFrame:
    """One row per quantity: each engine's mean over its runs with the standard error from their
    spread, and the difference in combined errors."""
    means = {k: [run_means(p, d, t_steady, bin_width) for d in ds] for k, ds in dirs.items()}

    def ens(k, q):
        x = np.array([m[q] for m in means[k]], float)
        return x.mean(axis=0), x.std(axis=0, ddof=1) / np.sqrt(len(x))

    rows = [_row(q, ens("lammps", q), ens("reference", q)) for q in WALL_QUANTITIES]
    (va, ea), (vb, eb) = ens("lammps", "V_x"), ens("reference", "V_x")
    nu_a, nu_b = ens("lammps", "nu")[0], ens("reference", "nu")[0]
    y = means["lammps"][0]["y"]
    # bins that hold grains in both engines
    for i in np.nonzero(np.isfinite(va) & np.isfinite(vb) & (nu_a > 0.3) & (nu_b > 0.3))[0]:
        rows.append(_row(f"V_x(y={y[i]:.2f})", (va[i], ea[i]), (vb[i], eb[i])))
    return pd.DataFrame(rows)


def _row(name, a, b):
    a, b = (float(a[0]), float(a[1])), (float(b[0]), float(b[1]))
    diff = a[0] - b[0]
    sigma = float(np.hypot(a[1], b[1]))
    return dict(quantity=name, lammps=a[0], lammps_err=a[1], reference=b[0], reference_err=b[1],
                difference=diff, sigmas=abs(diff) / sigma if sigma > 0 else np.inf,
                agree=stats.agree(a[0], a[1], b[0], b[1], K_SIGMA))


def markdown(table: pd.DataFrame, title: str) -> str:
    lines = [f"# {title}", "", "| quantity | LAMMPS | reference | difference / combined error | agree (3σ) |",
             "|---|---|---|---|---|"]
    for r in table.itertuples():
        lines.append(f"| {r.quantity} | {r.lammps:.4g} ± {r.lammps_err:.2g} | {r.reference:.4g} ± {r.reference_err:.2g} "
                     f"| {r.sigmas:.2f} | {'yes' if r.agree else 'NO'} |")
    return "\n".join(lines) + "\n"
