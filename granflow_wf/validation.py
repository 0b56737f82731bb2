"""Cross-checks of the LAMMPS decks against the reference DEM on the same run directory.

:func:`run_ensemble` runs one Couette state point on both engines for several seeds, and
:func:`compare_couette` tabulates the steady-state wall stresses, wall spacing and V_x profile
with their errors, so that a person can read where the engines agree and by how much.
"""
from __future__ import annotations

import json
import re
import sys
from concurrent.futures import ProcessPoolExecutor
from multiprocessing import get_context
from pathlib import Path

import numpy as np
import pandas as pd

from . import atomic, engine, figures, model, paper, render
from .analysis import collision, stats, wall
from .analysis.profiles import PlanarProfiles, inside_packing
from .geometries.collision import Collision
from .geometries.couette import Couette
from .params import deck_engine
from .rundir import PARAMS_FILE, RunDir

#: binary collisions of the cross-check: settings of the collision geometry, grain on grain
GRAIN_CASES = {
    "head-on": dict(),
    "oblique, sticking regime": dict(vx1=2.0, vy1=0.1, w1=0.0),
    "oblique with spin, sliding": dict(vx1=0.2, vy1=0.3, w1=40.0, t_run=0.3),
    "oblique, both spinning": dict(vx1=1.0, vy1=-0.4, w1=3.0, w2=-2.0, y1=0.2, y2=-0.1, t_run=0.2),
}
#: ... and grain on a fixed wall grain of d_w = 2
WALL = dict(target="wall", d_w=2.0, x2=0.0)
WALL_CASES = {
    "head-on": dict(x1=-1.52),
    "oblique with spin, sliding": dict(x1=-1.52, y1=0.1, vx1=0.3, vy1=0.5, w1=30.0, t_run=0.2),
    "oblique, sticking regime": dict(x1=-1.52, y1=0.1, vx1=2.0, vy1=0.2, w1=1.0),
}

WALL_QUANTITIES = ("Pxy_top", "Pxy_bottom", "Pyy_top", "h")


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


def run_means(p: Couette, d: Path, t_steady: float, bin_width: float) -> dict[str, tuple]:
    """Steady-state (mean, block standard error) of one run: the wall quantities, and the V_x
    and nu profiles."""
    t0 = p.t_settle + t_steady
    run = RunDir(d)
    out = dict(wall.summary(run.series(), t0))
    start = int(np.searchsorted(run.frame_steps() * p.dt, t0))
    prof = PlanarProfiles(run.universe(), bin_width=bin_width, stress=False).run(start=start).results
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
    """One row per quantity: the mean of each of the two sets of runs (the engines, or the
    numbers of MPI ranks; ``dirs`` in that order) with its standard error, and the difference in
    combined errors. Also returns each set's combined profiles."""
    means = {k: [run_means(p, d, t_steady, bin_width) for d in ds] for k, ds in dirs.items()}
    comb = {k: {q: _combine([m[q] for m in ms], errors) for q in ms[0]} for k, ms in means.items()}
    (la, a), (lb, b) = comb.items()

    def _row(name, x, y):
        x, y = (float(x[0]), float(x[1])), (float(y[0]), float(y[1]))
        diff = x[0] - y[0]
        sigma = float(np.hypot(x[1], y[1]))
        return {"quantity": name, la: x[0], f"{la}_err": x[1], lb: y[0], f"{lb}_err": y[1], "difference": diff,
                "sigmas": abs(diff) / sigma if sigma > 0 else np.inf}

    rows = [_row(q, a[q], b[q]) for q in WALL_QUANTITIES]
    y = a["y"][0]
    # bins that hold grains in both engines
    ok = np.isfinite(a["V_x"][0]) & np.isfinite(b["V_x"][0]) & inside_packing(a["nu"][0]) & inside_packing(b["nu"][0])
    for i in np.nonzero(ok)[0]:
        rows.append(_row(f"V_x(y={y[i]:.2f})", (a["V_x"][0][i], a["V_x"][1][i]), (b["V_x"][0][i], b["V_x"][1][i])))
    table = pd.DataFrame(rows)
    # agreement: no more than a 1% chance that any row of the table differs this much by chance
    n = [len(ds) if errors == "seeds" else stats.N_BLOCKS for ds in dirs.values()]
    table["dof"] = stats.welch_dof(table[f"{la}_err"], n[0], table[f"{lb}_err"], n[1])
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
            f"seeds an engine, {p.t_shear - spec['t_steady']:g} (d/g)^1/2 of steady shear each, errors from "
            f"{spec['errors']}")
    sections, tables, comb = [], [], {}
    for a, b in PAIRS:
        if a in dirs and b in dirs:
            table, c = compare_couette(p, {a: dirs[a], b: dirs[b]}, spec["t_steady"], errors=spec["errors"])
            comb.update(c)
            sections.append(markdown(table, f"Couette cell, {a} against {b}: {head}", (a, b)))
            tables.append(table.rename(columns={a: "first", f"{a}_err": "first_err", b: "second",
                                                f"{b}_err": "second_err"}).assign(first_engine=a, second_engine=b))
    table_path = Path(table_path)
    atomic.write_text(table_path, "\n".join(sections))
    atomic.to_csv(pd.concat(tables, ignore_index=True), table_path.with_suffix(".csv"))
    figures.validation_profiles(comb, table_path.with_name(table_path.stem + "_profiles.png"),
                                f"Couette cell on {', '.join(comb)}: {head}")


def ranks_report(check: dict, run_dirs: list[str], table_path: str) -> None:
    """The MPI check: the same run (one shared packing) on 1 rank and on more, compared as
    statistics, since the ranks change the order of the force sums and so the trajectory."""
    by_ranks = {n: [Path(d) for d in run_dirs if Path(d).name.endswith(f"_ranks{n}")] for n in sorted(check["ranks"].values())}
    (n1, d1), (n2, d2) = by_ranks.items()
    labels = (f"ranks{n1}", f"ranks{n2}")
    table, _ = compare_couette(check["base"], dict(zip(labels, (d1, d2))), check["t_steady"], errors="blocks")
    p = check["base"]
    speeds = {n: RunDir(d[0]).result()["steps_per_second"] for n, d in by_ranks.items()}
    title = (f"Couette cell on {n1} and {n2} MPI ranks, the same packing: N = {p.N}, L = {p.L:g}, U = {p.U:g}, "
             f"P_ext = {p.P_ext:g}, e = {p.e:g}; {p.t_shear - check['t_steady']:g} (d/g)^1/2 of steady shear, "
             f"errors from blocks. Speed: " + ", ".join(f"{n} rank(s) {v:,.0f} steps/s" for n, v in speeds.items()))
    table_path = Path(table_path)
    atomic.write_text(table_path, markdown(table, title, labels))
    atomic.to_csv(table, table_path.with_suffix(".csv"))


def collision_outcome(settings: dict, engine_name: str, out: Path) -> dict:
    """Run one collision on an engine (lammps, liggghts or reference); return its contact (see
    analysis.collision)."""
    p = Collision.parse(settings).replace(engine=deck_engine(engine_name))
    d = render.render(p, out, overwrite=True)
    engine.run(d, screen=False, engine=engine_name)
    return collision.contact(RunDir(d).series(), p.contact_distance, g=p.g)


def speed_scale(c: dict) -> float:
    """A collision's speed scale: the incoming relative speed, or the surface speed of a spin."""
    v = np.linalg.norm(c["v1_in"] - c["v2_in"])
    return max(v, abs(c["w1_in"]) * model.D / 2, abs(c["w2_in"]) * model.D / 2)


def engine_difference(lmp: dict, other: dict, d2: float) -> float:
    """Largest difference of the post-collision velocities and surface speeds of the spins,
    over the collision's speed scale."""
    diffs = [np.abs(other[k] - lmp[k]).max() for k in ("v1_out", "v2_out")]
    diffs += [abs(other["w1_out"] - lmp["w1_out"]) * model.D / 2, abs(other["w2_out"] - lmp["w2_out"]) * d2 / 2]
    return float(max(diffs) / speed_scale(lmp))


#: the time steps of the cross-check collisions: the paper's, and an eighth of it
COLLISION_STEPS = {"paper dt": 1, "dt/8": 8}


def _collision_cases() -> dict[str, dict]:
    """Every cross-check collision, by a key that is a file name: its target, case, e, dt and
    the collision geometry's settings."""
    out = {}
    for target, cases in (("grain", GRAIN_CASES), ("wall", WALL_CASES)):
        for case, settings in cases.items():
            for e in paper.RESTITUTION.values():
                for label, f in COLLISION_STEPS.items():
                    key = "_".join([target, re.sub(r"[^a-z]+", "-", case).strip("-"), f"e{e:g}", f"dt{f}"])
                    out[key] = dict(target=target, case=case, e=e, dt=label,
                                    settings=dict(settings, e=e, dt=model.DT_PAPER / f, t_sample=model.DT_PAPER / f,
                                                  **(WALL if target == "wall" else {})))
    return out


COLLISIONS = _collision_cases()
#: what a collision case writes: its contact on every engine
CONTACTS = "contacts.json"


def collision_case(key: str, out: Path) -> Path:
    """One cross-check collision on every engine, each in its own run directory under ``out``;
    the contacts (velocities in and out, e, duration) go to out/contacts.json."""
    out = Path(out)
    settings = COLLISIONS[key]["settings"]
    keep = ("e", "duration", "v1_in", "v1_out", "v2_in", "v2_out", "w1_in", "w1_out", "w2_in", "w2_out")
    res = {k: collision_outcome(settings, k, out / k) for k in engine.ENGINES}
    atomic.write_json(out / CONTACTS, {k: {q: np.asarray(c[q]).tolist() for q in keep} for k, c in res.items()})
    return out / CONTACTS


def collisions_report(contact_files: list[Path], table_path: Path) -> None:
    """Every cross-check collision (``collision_case``'s outputs) on every engine at the paper's
    dt and at dt/8: e, contact time against the analytic Eq. (1), and the largest difference of
    each engine from LAMMPS."""
    rows = []
    others = [k for k in engine.ENGINES if k != "lammps"]
    for path in map(Path, contact_files):
        case = COLLISIONS[path.parent.name]
        res = {k: {q: np.asarray(v) if isinstance(v, list) else v for q, v in c.items()}
               for k, c in json.loads(path.read_text()).items()}
        target, e = case["target"], case["e"]
        mu_r = model.M if target == "wall" else model.reduced_mass()
        duration, e_exact = model.normal_collision(model.gamma_n(e), mu_r)
        head_on = case["case"] == "head-on"
        row = dict(target=target, case=case["case"], e=e, dt=case["dt"], e_exact=e_exact if head_on else np.nan)
        for k in engine.ENGINES:
            row[f"e_{k}"] = res[k]["e"] if head_on else np.nan
            row[f"t_{k}"] = res[k]["duration"] / duration if head_on else np.nan
        for k in others:
            row[f"{k}_vs_lammps"] = engine_difference(res["lammps"], res[k], 2.0 if target == "wall" else 1.0)
        rows.append(row)
    t = pd.DataFrame(rows)
    atomic.to_csv(t, Path(table_path).with_suffix(".csv"))
    names = {"lammps": "LAMMPS", "liggghts": "LIGGGHTS", "reference": "reference"}
    lines = ["# Binary collisions: LAMMPS and LIGGGHTS (velocity Verlet) and the reference DEM (Gear) against Eq. (1)",
             "", "e and the contact time (over the analytic one) for head-on collisions; for every case, the largest "
             "difference of each engine's post-collision velocities and spin surface speeds from LAMMPS's, over the "
             "collision's speed scale.", "",
             "| target | case | e | dt | " + " | ".join(f"e {names[k]}" for k in engine.ENGINES) + " | e exact | "
             + " | ".join(f"t/t_exact {names[k]}" for k in engine.ENGINES) + " | "
             + " | ".join(f"{names[k]} − LAMMPS" for k in others) + " |",
             "|---|---|---|---|" + "---|" * (2 * len(engine.ENGINES) + 1 + len(others))]

    def f(x, fmt):
        return "" if not np.isfinite(x) else format(x, fmt)
    for r in t.to_dict("records"):
        lines.append(f"| {r['target']} | {r['case']} | {r['e']:g} | {r['dt']} | "
                     + " | ".join(f(r[f"e_{k}"], ".5f") for k in engine.ENGINES) + f" | {f(r['e_exact'], '.5f')} | "
                     + " | ".join(f(r[f"t_{k}"], ".5f") for k in engine.ENGINES) + " | "
                     + " | ".join(f"{r[f'{k}_vs_lammps']:.1e}" for k in others) + " |")
    atomic.write_text(Path(table_path), "\n".join(lines) + "\n")


def markdown(table: pd.DataFrame, title: str, labels: tuple[str, str] = ("lammps", "reference")) -> str:
    a, b = labels
    lines = [f"# {title}", "",
             "A row agrees when the difference is within the bound that any of the "
             f"{len(table)} rows exceeds by chance with 1% probability: Student's t, with the Welch degrees of "
             "freedom of the two errors, Bonferroni over the rows (`stats.critical_z`).", "",
             "| quantity | {a} | {b} | difference / combined error | bound | agree |".format(a=a, b=b),
             "|---|---|---|---|---|---|"]
    for r in table.to_dict("records"):
        lines.append(f"| {r['quantity']} | {r[a]:.4g} ± {r[f'{a}_err']:.2g} | {r[b]:.4g} ± {r[f'{b}_err']:.2g} "
                     f"| {r['sigmas']:.2f} | {r['critical']:.2f} | {'yes' if r['agree'] else 'NO'} |")
    return "\n".join(lines) + "\n"


if __name__ == "__main__":  # the workflow's collision jobs: python -m granflow_wf.validation collision KEY DIR
    _, what, key, out = sys.argv
    if what != "collision" or key not in COLLISIONS:
        sys.exit(f"usage: python -m granflow_wf.validation collision KEY DIR, KEY one of {', '.join(COLLISIONS)}")
    print(f"wrote {collision_case(key, Path(out))}")
