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


def run_means(p: Couette, d: Path, t_steady: float, bin_width: float) -> dict[str, tuple]:
    """Steady-state (mean, block standard error) of one run: the wall quantities, and the V_x
    and nu profiles."""
    t0 = p.t_settle + t_steady
    out = dict(wall.summary(wall.read(d), t0))
    u = universe(d)
    steps = np.array([ts.data["step"] for ts in u.trajectory])
    start = int(np.searchsorted(steps * p.dt, t0))
    prof = CouetteProfiles(u, bin_width=bin_width, stress=False).run(start=start).results
    out.update(y=(prof.y, 0 * prof.y), V_x=(prof.V_x, prof.V_x_err), nu=(prof.nu, prof.nu_err))
    return out


def _combine(per_run: list[tuple], errors: str):
    """Mean over runs; its error from the spread of the runs ("seeds") or from their block
    errors ("blocks", for a few long runs)."""
    x = np.array([m for m, _ in per_run], float)
    if errors == "seeds":
        return x.mean(axis=0), x.std(axis=0, ddof=1) / np.sqrt(len(x))
    e = np.array([s for _, s in per_run], float)
    return x.mean(axis=0), np.sqrt((e**2).sum(axis=0)) / len(x)


def compare_couette(p: Couette, dirs: dict[str, list[Path]], t_steady: float, bin_width: float = 1.0,
                    errors: str = "seeds") -> tuple[pd.DataFrame, dict]:
    """One row per quantity: each engine's mean over its runs with its standard error, and the
    difference in combined errors. Also returns each engine's combined profiles."""
    means = {k: [run_means(p, d, t_steady, bin_width) for d in ds] for k, ds in dirs.items()}
    comb = {k: {q: _combine([m[q] for m in ms], errors) for q in ms[0]} for k, ms in means.items()}
    a, b = comb["lammps"], comb["reference"]
    rows = [_row(q, a[q], b[q]) for q in WALL_QUANTITIES]
    y = a["y"][0]
    # bins that hold grains in both engines
    ok = np.isfinite(a["V_x"][0]) & np.isfinite(b["V_x"][0]) & (a["nu"][0] > 0.3) & (b["nu"][0] > 0.3)
    for i in np.nonzero(ok)[0]:
        rows.append(_row(f"V_x(y={y[i]:.2f})", (a["V_x"][0][i], a["V_x"][1][i]), (b["V_x"][0][i], b["V_x"][1][i])))
    return pd.DataFrame(rows), comb


def report(spec: dict, run_dirs: list[str], table_path: str) -> None:
    """The validation table (markdown and csv) and the overlaid profiles, from the runs."""
    dirs = {name: sorted(Path(d) for d in run_dirs if Path(d).parent.name == name) for name in engine.ENGINES}
    table, comb = compare_couette(spec["base"], dirs, spec["t_steady"], errors=spec["errors"])
    table_path = Path(table_path)
    p = spec["base"]
    title = (f"Couette cell, LAMMPS against the reference DEM: N = {p.N}, L = {p.L:g}, U = {p.U:g}, "
             f"P_ext = {p.P_ext:g}, e = {p.e:g}; {len(dirs['lammps'])} seeds an engine, "
             f"{p.t_shear - spec['t_steady']:g} (d/g)^1/2 of steady shear each, errors from {spec['errors']}")
    table_path.write_text(markdown(table, title))
    table.to_csv(table_path.with_suffix(".csv"), index=False)
    from . import figures

    figures.validation_profiles(comb, table_path.with_name(table_path.stem + "_profiles.png"), title)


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
