"""The engines against each other on the Couette cell: LAMMPS's deck on LAMMPS and on the reference
DEM (the same run directory), the LIGGGHTS deck of the same state point on LIGGGHTS; and the MPI
check, one run on 1 and on 2 ranks.

:func:`run_ensemble` runs one Couette state point on the engines for several seeds, and
:func:`compare_couette` tabulates the steady-state wall stresses, wall spacing and V_x profile
with their errors, so that a person can read where the engines agree and by how much.
"""
from __future__ import annotations

import textwrap
from concurrent.futures import ProcessPoolExecutor
from multiprocessing import get_context
from pathlib import Path

import matplotlib.pyplot as plt
import numpy as np
import pandas as pd

from .. import atomic, engine, render
from ..analysis import plotting, stats, wall
from ..analysis.profiles import PlanarProfiles, inside_packing
from ..geometries.couette import Couette
from ..params import deck_engine
from ..rundir import PARAMS_FILE, RunDir

WALL_QUANTITIES = ("Pxy_top", "Pxy_bottom", "Pyy_top", "h")
#: the numbers the study reports of a Couette run (its summary.json, each with its block error):
#: Fig. 4's y_b, shear rate and flowing layers, the dilatancy, and theta_r by momentum balance
HEADLINE = ("y_b", "gamma_c", "flowing_layers", "dilatancy", "theta_r_balance_deg")


def _run_one(job: tuple[str, str]) -> str:
    run_dir, engine_name = job
    if not RunDir(Path(run_dir)).is_done():
        engine.run(Path(run_dir), screen=False, engine=engine_name)
    return run_dir


def run_ensemble(p: Couette, seeds: list[int], out: Path, workers: int = 2,
                 engines: tuple[str, ...] = ("lammps", "reference")) -> dict[str, list[Path]]:
    """Render ``p`` for each seed and run every directory on each engine, ``workers`` at a time
    (LIGGGHTS gets a deck in its dialect; the reference DEM runs a LAMMPS deck's directory).

    Independent seeds, not blocks of one run, give the error bars: a small sheared cell has slow
    modes (the height of the flowing layer, its layering) that outlive any block of one run."""
    out = Path(out)
    dirs: dict[str, list[Path]] = {name: [] for name in engines}
    for seed in seeds:
        ps = p.replace(seed=seed)
        for name in engines:
            d = out / f"seed{seed}" / name
            if not (d / PARAMS_FILE).exists():
                render.render(ps.replace(engine=deck_engine(name)), d)
            dirs[name].append(d)
    jobs = [(str(d), name) for name, ds in dirs.items() for d in ds]
    with ProcessPoolExecutor(max_workers=workers, mp_context=get_context("spawn")) as pool:
        list(pool.map(_run_one, jobs))
    return dirs


def run_means(d: Path, t_steady: float, bin_width: float, headline: bool = False) -> dict[str, tuple]:
    """Steady-state (mean, block standard error) of one run: the wall quantities, and the V_x
    and nu profiles; with ``headline``, also the HEADLINE numbers its analysis reported (NaN
    where it found none, e.g. no static crystal for y_b, or wrote none). The run's own parameters give its
    times (its dt may differ from the other set's)."""
    run = RunDir(d)
    p = run.params
    t0 = p.t_settle + t_steady
    out = dict(wall.summary(run.series(), t0))
    if headline:
        reported = run.summary()
        out.update({q: tuple(np.nan if (reported.get(q) or {}).get(k) is None else reported[q][k]
                             for k in ("value", "error")) for q in HEADLINE})
    start = int(np.searchsorted(run.frame_steps() * p.dt, t0))
    prof = PlanarProfiles(run.universe(), bin_width=bin_width, stress=False).run(start=start).results
    out.update(y=(prof.y, 0 * prof.y), V_x=(prof.V_x, prof.V_x_err), nu=(prof.nu, prof.nu_err))
    return out


#: what each ``errors`` setting means, as the tables say it
ERRORS = {"seeds": "from the seeds' spread", "blocks": "from the runs' block errors",
          "larger": "the larger of the seeds' spread and the runs' block errors"}


def _combine(per_run: list[tuple], errors: str):
    """Mean over runs, its error and the number of samples that error comes from: the spread of
    the runs ("seeds"), their block errors combined ("blocks", for a few long runs), or the
    larger of the two ("larger": realisations can differ by more than one run's block errors
    say, and a few seeds can spread by less than the time series fluctuates)."""
    x = np.array([m for m, _ in per_run], float)
    e = np.array([s for _, s in per_run], float)
    n = len(x)
    if errors == "seeds":
        seeds = x.std(axis=0, ddof=1) / np.sqrt(n) if n > 1 else np.full_like(x[0], np.nan)
        return x.mean(axis=0), seeds, np.full_like(seeds, n)
    if errors == "blocks":
        return x.mean(axis=0), np.sqrt((e**2).sum(axis=0)) / n, np.full_like(x[0], stats.N_BLOCKS)
    return stats.over_runs(x, e)[:3]


def compare_couette(dirs: dict[str, list[Path]], t_steady: float, bin_width: float = 1.0,
                    errors: str = "seeds", headline: bool = False) -> tuple[pd.DataFrame, dict]:
    """One row per quantity: the mean of each of the two sets of runs (the engines, the numbers
    of MPI ranks, or the time steps; ``dirs`` in that order) with its standard error, and the
    difference in combined errors. Also returns each set's combined profiles."""
    means = {k: [run_means(d, t_steady, bin_width, headline) for d in ds] for k, ds in dirs.items()}
    comb = {k: {q: _combine([m[q] for m in ms], errors) for q in ms[0]} for k, ms in means.items()}
    (la, a), (lb, b) = comb.items()

    def _row(name, x, y):
        x, y = [float(v) for v in x], [float(v) for v in y]
        diff = x[0] - y[0]
        sigma = float(np.hypot(x[1], y[1]))
        return {"quantity": name, la: x[0], f"{la}_err": x[1], lb: y[0], f"{lb}_err": y[1], "difference": diff,
                "sigmas": abs(diff) / sigma if sigma > 0 else np.inf, "n_a": x[2], "n_b": y[2]}

    rows = [_row(q, a[q], b[q]) for q in WALL_QUANTITIES]
    # the reported numbers that both sets found (a y_b needs a static crystal in every run)
    rows += [_row(q, a[q], b[q]) for q in HEADLINE if q in a and np.isfinite([a[q][0], b[q][0]]).all()]
    y = a["y"][0]
    # bins that hold grains in both engines
    ok = np.isfinite(a["V_x"][0]) & np.isfinite(b["V_x"][0]) & inside_packing(a["nu"][0]) & inside_packing(b["nu"][0])
    for i in np.nonzero(ok)[0]:
        rows.append(_row(f"V_x(y={y[i]:.2f})", [v[i] for v in a["V_x"]], [v[i] for v in b["V_x"]]))
    table = pd.DataFrame(rows)
    # agreement: no more than a 1% chance that any row of the table differs this much by chance;
    # each error's degrees of freedom from the samples it came from (seeds or blocks)
    table["dof"] = stats.welch_dof(table[f"{la}_err"], table.n_a, table[f"{lb}_err"], table.n_b)
    table = table.drop(columns=["n_a", "n_b"])
    table["critical"] = [stats.critical_z(len(table), dof) for dof in table.dof]
    table["agree"] = table.sigmas <= table.critical
    return table, comb


#: the engine pairs that the Couette validation compares, each where both engines ran
PAIRS = (("lammps", "reference"), ("liggghts", "reference"), ("lammps", "liggghts"))


def report(spec: dict, run_dirs: list[str], table_path: str) -> None:
    """The validation tables (markdown and csv), one for each pair of the engines that ran, and
    the overlaid profiles, from the runs."""
    dirs = {name: sorted(Path(d) for d in run_dirs if Path(d).parent.name == name) for name in engine.ENGINES}
    dirs = {k: v for k, v in dirs.items() if v}
    p = spec["base"]
    head = (f"N = {p.N}, L = {p.L:g}, U = {p.U:g}, P_ext = {p.P_ext:g}, e = {p.e:g}; {len(next(iter(dirs.values())))} "
            f"seeds an engine, {p.t_shear - spec['t_steady']:g} (d/g)^1/2 of steady shear each, errors "
            f"{ERRORS[spec['errors']]}")
    sections, tables, comb = [], [], {}
    for a, b in PAIRS:
        if a in dirs and b in dirs:
            table, c = compare_couette({a: dirs[a], b: dirs[b]}, spec["t_steady"], errors=spec["errors"])
            comb.update(c)
            sections.append(markdown(table, f"Couette cell, {a} against {b}: {head}", (a, b)))
            tables.append(table.rename(columns={a: "first", f"{a}_err": "first_err", b: "second",
                                                f"{b}_err": "second_err"}).assign(first_engine=a, second_engine=b))
    table_path = Path(table_path)
    atomic.write_text(table_path, "\n".join(sections))
    atomic.to_csv(pd.concat(tables, ignore_index=True), table_path.with_suffix(".csv"))
    validation_profiles(comb, table_path.with_name(table_path.stem + "_profiles.png"),
                                f"Couette cell on {', '.join(comb)}: {head}")


def ranks_report(check: dict, run_dirs: list[str], table_path: str) -> None:
    """The MPI check: the same run (one shared packing) on 1 rank and on more, compared as
    statistics, since the ranks change the order of the force sums and so the trajectory."""
    by_ranks = {n: [Path(d) for d in run_dirs if Path(d).name.endswith(f"_ranks{n}")]
                for n in sorted(check["ranks"].values())}
    (n1, d1), (n2, d2) = by_ranks.items()
    labels = (f"ranks{n1}", f"ranks{n2}")
    table, _ = compare_couette(dict(zip(labels, (d1, d2))), check["t_steady"], errors="blocks")
    p = check["base"]
    speeds = {n: RunDir(d[0]).result()["steps_per_second"] for n, d in by_ranks.items()}
    title = (f"Couette cell on {n1} and {n2} MPI ranks, the same packing: N = {p.N}, L = {p.L:g}, U = {p.U:g}, "
             f"P_ext = {p.P_ext:g}, e = {p.e:g}; {p.t_shear - check['t_steady']:g} (d/g)^1/2 of steady shear, "
             f"errors from blocks. Speed: " + ", ".join(f"{n} rank(s) {v:,.0f} steps/s" for n, v in speeds.items()))
    table_path = Path(table_path)
    atomic.write_text(table_path, markdown(table, title, labels))
    atomic.to_csv(table, table_path.with_suffix(".csv"))


def dt_report(check: dict, run_dirs: list[str], table_path: str) -> None:
    """The time-step check: one state point at the paper's dt and at the profile's, compared as
    statistics (a larger step changes the trajectory; it must not change the numbers). The
    table says, for each quantity, whether the two agree; the study keeps its step only if every
    row does."""
    factor = {key.split("/", 1)[1]: f for key, f in check["dt"].items()}
    by_dt = {f: sorted(Path(d) for d in run_dirs if factor[Path(d).name] == f) for f in sorted(set(factor.values()))}
    labels = tuple(f"dt{f:g}" for f in by_dt)
    table, _ = compare_couette(dict(zip(labels, by_dt.values())), check["t_steady"], errors=check["errors"],
                               headline=True)
    p = check["base"]
    speeds = {f: np.mean([RunDir(d).result()["wall_seconds"] for d in ds]) for f, ds in by_dt.items()}
    title = (f"Couette cell at the paper's dt ({p.dt:g}) and at {check['factor']:g} times it: N = {p.N}, "
             f"L = {p.L:g}, U = {p.U:g}, P_ext = {p.P_ext:g}, e = {p.e:g}; {len(by_dt[1.0])} seeds a step, "
             f"{p.t_shear - check['t_steady']:g} (d/g)^1/2 of steady shear each (the reported numbers over "
             f"the steady part their analysis found), errors {ERRORS[check['errors']]}. "
             f"{'Every row agrees' if table.agree.all() else 'NOT every row agrees'}. Mean wall time a run: "
             + ", ".join(f"{f:g} dt {s:.3g} s" for f, s in speeds.items()))
    table_path = Path(table_path)
    atomic.write_text(table_path, markdown(table, title, labels))
    atomic.to_csv(table, table_path.with_suffix(".csv"))


def markdown(table: pd.DataFrame, title: str, labels: tuple[str, str] = ("lammps", "reference")) -> str:
    a, b = labels
    lines = [f"# {title}", "",
             "A row agrees when the difference is within the bound that any of the "
             f"{len(table)} rows exceeds by chance with 1% probability: Student's t, with the Welch degrees of "
             "freedom of the two errors, Bonferroni over the rows (`stats.critical_z`).", "",
             f"| quantity | {a} | {b} | difference / combined error | bound | agree |",
             "|---|---|---|---|---|---|"]
    for r in table.to_dict("records"):
        lines.append(f"| {r['quantity']} | {r[a]:.4g} ± {r[f'{a}_err']:.2g} | {r[b]:.4g} ± {r[f'{b}_err']:.2g} "
                     f"| {r['sigmas']:.2f} | {r['critical']:.2f} | {'yes' if r['agree'] else 'NO'} |")
    return "\n".join(lines) + "\n"


ENGINE_STYLE = {"lammps": dict(color="C0", marker="o", label="LAMMPS (velocity Verlet)"),
                "liggghts": dict(color="C2", marker="^", label="LIGGGHTS 3.8 (velocity Verlet)"),
                "reference": dict(color="C3", marker="s", label="reference DEM (Gear)")}


@plotting.one_at_a_time
def validation_profiles(profiles: dict[str, dict], path: Path, title: str) -> None:
    """V_x(y) and nu(y) of every engine overlaid, with their error bars."""
    fig, (ax_v, ax_n) = plt.subplots(1, 2, figsize=(9, 5), sharey=True)
    for name, prof in profiles.items():
        y = prof["y"][0]
        style = ENGINE_STYLE[name]
        ok = np.isfinite(prof["V_x"][0])
        ax_v.errorbar(prof["V_x"][0][ok], y[ok], xerr=prof["V_x"][1][ok], ms=4, lw=1, capsize=2, **style)
        ax_n.errorbar(prof["nu"][0], y, xerr=prof["nu"][1], ms=4, lw=1, capsize=2, **style)
    ax_v.set_xlabel(r"$V_x$ [$(gd)^{1/2}$]")
    ax_n.set_xlabel(r"area fraction $\nu$")
    ax_v.set_ylabel(r"$y$ [$d$] (bottom wall at 0)")
    ax_v.legend(loc="upper left", fontsize=8)
    top = max(p["y"][0][p["nu"][0] > 0.01].max() for p in profiles.values())
    ax_v.set_ylim(-1, top + 1)
    fig.suptitle(textwrap.fill(title, 110), fontsize=8)
    fig.tight_layout()
    data = pd.concat([pd.DataFrame(dict(engine=name, y=prof["y"][0], V_x=prof["V_x"][0], V_x_err=prof["V_x"][1],
                                        nu=prof["nu"][0], nu_err=prof["nu"][1])) for name, prof in profiles.items()])
    plotting.save(fig, path, data, dpi=120)
