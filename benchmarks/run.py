"""Every benchmark in one command, written as a markdown table: granflow's speed, side by side.

    .venv/bin/python benchmarks/run.py            # the full set, about 10 min on one core
    .venv/bin/python benchmarks/run.py --fast     # tiny sizes: keeps the code paths alive (CI)

Writes ``benchmarks/results.md`` (``--out`` to change). Nothing here asserts a time: these
machines are noisy, so what is compared is measured in the same process, alternately, and
reported as ratios. Run it on an idle machine; the table records the machine.

1. Deck overhead: for the Couette, stick-slip and chute decks (750 grains), the stage after the
   settling of the production deck (dumps, the time series, restarts) against the bare deck of
   the same physics, and against the production deck with its series sampled at every step
   (``series_stride = 1``; the default averages over every 10th step).
2. Analysis: MDAnalysis's read throughput on our dump, and the cost of reducing a run's dumps to
   profiles (granflow analyze) against the cost of simulating it.
3. The steps/s of the 750-grain cell on the reference DEM and on LIGGGHTS, next to LAMMPS's.
4. Scaling: cost per atom-step of the bare deck for N from 10^3 to 10^5 grains (wider cells, the
   same height), and 1 against 2 MPI ranks at the largest N.
5. A render job: the ``granflow render`` command that the render rule runs, against Snakemake
   parsing the paper study, which is what each job of a ``run:`` rule pays (Snakemake runs it in
   a process that parses the workflow again).
6. The stick-slip drive: the bare stick-slip deck against the bare Couette deck of the same cell,
   with LAMMPS's own timing breakdown, so that the cost of the drive (Modify) stands apart from
   the contacts (Pair).
7. Polydisperse cells: the bare Couette deck with grains of 5 sizes (uniform, delta = 0.2) and of 2
   (bidisperse), each size an atom type so that Eq. (1)'s damping is exact per pair of types
   (pair_style hybrid of one gran/hooke a pair of types), against the monodisperse deck, with
   LAMMPS's Pair and Neigh times.
8. The chute's gravity: the chute deck, which gives gravity what its angle's law reduces to in
   each piece (a number where the angle is constant, the linear term on the ramp), against the
   same deck with the whole law in every piece (the previous revision's deck: the same
   trajectory to the last digit), for the three protocols of the study.
"""
from __future__ import annotations

import argparse
import os
import platform
import re
import statistics
import sys
import tempfile
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).parent))

from deck_overhead import bare, settle_end, shear_rate  # noqa: E402

from granflow_wf import engine, geometries, params, render, rundir  # noqa: E402
from granflow_wf.rundir import RunDir  # noqa: E402

#: grains per d of cell length in the paper's cell (750 in L = 30)
GRAINS_PER_LENGTH = 25


#: each geometry's stage after the settling, at the paper's state points
DECKS = {"Couette": (geometries.Couette, {"U": 10}),
         "stick-slip": (geometries.StickSlip, {"U_pre": 10, "t_pre": 0.2}),
         "chute": (geometries.Chute, {"d_w": 2, "theta": 35, "theta_end": 20, "t_hold": 1, "t_ramp": 1})}


def deck_overhead(repeats: int, t_run: float) -> list[tuple]:
    """For each geometry: the production deck (default series_stride), the same with the series
    sampled at every step (series_stride = 1), and the bare deck, alternately in one process."""
    rows = []
    for geometry, (cls, state) in DECKS.items():
        length = {"t_run": t_run + 2} if cls is geometries.Chute else {"t_shear": t_run}
        p = cls.parse({**state, **length, "t_settle": 2})
        every = p.replace(series_stride=1)
        work = Path(tempfile.mkdtemp())
        production = (render.render(p, work / "production") / "in.lammps").read_text()
        decks = {"bare": (work / "production", bare(production), p),
                 f"production (series_stride = {p.series_stride})": (work / "production", production, p),
                 "production, series at every step (series_stride = 1)": (
                     render.render(every, work / "every"), (work / "every" / "in.lammps").read_text(), every)}
        rates = {k: [] for k in decks}
        for _ in range(repeats):
            for label, (d, deck, q) in decks.items():
                rates[label].append(shear_rate(d, deck, q.derived()["settle_steps"]))
        atoms = p.N + 2 * p.n_wall
        base = statistics.median(rates["bare"])
        rows += [(f"{geometry} deck: {label}", f"{statistics.median(r):,.0f} steps/s",
                  f"{statistics.median(r) * atoms / 1e6:.2f}", f"{statistics.median(r) / base:.3f} of bare")
                 for label, r in rates.items()]
    return rows


#: the sections of LAMMPS's own timing breakdown, printed after every run command
SECTION = re.compile(r"^(Pair|Neigh|Comm|Output|Modify|Other)\s*\|\s*([\d.]+)?\s*\|\s*([\d.]+)")


def timing_breakdown(run_dir: Path, deck: str, settle_steps: int) -> tuple[float, dict[str, float]]:
    """Steps/s of what follows the settling, as `shear_rate`, and LAMMPS's timing breakdown of
    it: the seconds of each section (average over ranks), summed over its run commands."""
    log = run_dir / "breakdown.log"
    settle = settle_end(deck, settle_steps)
    rate = shear_rate(run_dir, deck[:settle] + f"\nlog {log}\n" + deck[settle:], settle_steps)
    seconds: dict[str, float] = {}
    for line in log.read_text().splitlines():
        if m := SECTION.match(line):
            seconds[m.group(1)] = seconds.get(m.group(1), 0.0) + float(m.group(3))
    return rate, seconds


def side_by_side(cells: dict[str, params.Params], repeats: int, sections: tuple[str, str]) -> dict[str, tuple]:
    """Bare decks of ``cells`` run alternately, ``repeats`` times: for each, the median steps/s
    of what follows the settling and the median µs a step LAMMPS books under each of
    ``sections`` (its timing breakdown)."""
    work = Path(tempfile.mkdtemp())
    decks = {label: (render.render(p, work / str(i)), p) for i, (label, p) in enumerate(cells.items())}
    runs = {label: [] for label in decks}
    for _ in range(repeats):
        for label, (d, p) in decks.items():
            rate, seconds = timing_breakdown(d, bare((d / "in.lammps").read_text()), p.derived()["settle_steps"])
            steps = p.derived()["shear_steps"]
            runs[label].append((rate, *(seconds[k] / steps * 1e6 for k in sections)))
    return {label: tuple(statistics.median(x) for x in zip(*r)) for label, r in runs.items()}


def stickslip_drive(repeats: int, t_run: float) -> list[tuple]:
    """The stick-slip deck against the Couette deck of the same cell (bare decks, the wall at
    U = U_sp), alternately: steps/s, and the seconds per step LAMMPS books under Modify (the
    fixes; the stick-slip drive is fix spring couple to a one-atom stage) and under Pair."""
    cell = {"e": 0.82, "P_ext": 21, "t_settle": 2, "t_shear": t_run}
    cells = {"Couette deck at U = U_sp": geometries.Couette.parse({**cell, "U": 0.45}),
             "stick-slip deck": geometries.StickSlip.parse({**cell, "U_sp": 0.45})}
    medians = side_by_side(cells, repeats, ("Modify", "Pair"))
    base = medians["Couette deck at U = U_sp"][0]
    return [(f"{label} (bare), e = 0.82, P_ext = 21", f"{rate:,.0f} steps/s", "",
             f"{rate / base:.3f} of the Couette deck; Modify {modify:.1f} µs a step, Pair {pair:.1f}")
            for label, (rate, modify, pair) in medians.items()]


def polydisperse_decks(repeats: int, t_run: float) -> list[tuple]:
    """The monodisperse Couette deck against polydisperse ones of the same cell (bare decks),
    alternately: steps/s, and the seconds per step under Pair and Neigh."""
    cell = {"U": 10, "t_settle": 2, "t_shear": t_run}
    sizes = {"monodisperse": {}, "5 sizes, uniform, delta = 0.2": {"polydispersity": 0.2},
             "2 sizes, bidisperse, delta = 0.2": {"polydispersity": 0.2, "size_distribution": "bidisperse"}}
    medians = side_by_side({label: geometries.Couette.parse({**cell, **extra}) for label, extra in sizes.items()},
                           repeats, ("Pair", "Neigh"))
    base = medians["monodisperse"][0]
    return [(f"Couette deck (bare), {label}", f"{rate:,.0f} steps/s", "",
             f"{rate / base:.3f} of the monodisperse deck; Pair {pair:.1f} µs a step, Neigh {neigh:.1f}")
            for label, (rate, pair, neigh) in medians.items()]


#: the chute's protocols, and how long each runs before the benchmarked time: hold, ramp and
#: hold (the deck overhead's cell); theta_r's fixed angle reached from a flowing start; theta_m's
#: raise, whose ramp is the whole benchmarked time
CHUTE_PROTOCOLS = {"35 to 20 degrees, hold 1, ramp 1":
                   ({"d_w": 2, "theta": 35, "theta_end": 20, "t_hold": 1, "t_ramp": 1}, 2),
                   "theta_r: 35 for 3, ramp 2 to 15, hold":
                   ({"d_w": 1, "theta": 35, "theta_end": 15, "t_hold": 3, "t_ramp": 2}, 5),
                   "theta_m: 26 raised to 34": ({"d_w": 1, "theta": 26, "theta_end": 34}, 0)}
#: the whole law, and the pieces of a deck that give gravity less: a number, or the ramp's term
LAW = re.compile(r"variable +theta equal \(v_t.*\nvariable +gx equal sin.*\nvariable +gy equal -cos.*\n")
LESS = re.compile(r"variable +theta equal [-0-9.e]+\nvariable +gx equal \$\(.*\)\nvariable +gy equal \$\(.*\)\n"
                  r"|variable +theta equal [-0-9.e]+\+[-0-9.e]+\*\(v_t-[0-9.e]+\)\n(?=variable +gx)")


def chute_gravity(repeats: int, t_run: float) -> list[tuple]:
    """The chute deck (production) against the same deck with the whole law in every piece,
    alternately, for each protocol: steps/s of what follows the settling."""
    rows = []
    for label, (state, t_before) in CHUTE_PROTOCOLS.items():
        p = geometries.Chute.parse({"t_ramp": t_run, **state, "t_run": t_before + t_run, "t_settle": 2})
        d = render.render(p, Path(tempfile.mkdtemp()))
        deck = (d / "in.lammps").read_text()
        law = LAW.search(deck)[0]
        everywhere = LESS.sub(lambda m, law=law: law if "gx" in m[0] else law.splitlines(True)[0], deck)
        decks = {"pieces": deck, "law": everywhere}
        rates = {k: [] for k in decks}
        for _ in range(repeats):
            for k, text in decks.items():
                rates[k].append(shear_rate(d, text, p.derived()["settle_steps"]))
        law_rate, pieces_rate = statistics.median(rates["law"]), statistics.median(rates["pieces"])
        rows += [(f"chute deck, {label}: the law at every step", f"{law_rate:,.0f} steps/s", "", "1"),
                 (f"chute deck, {label}: its pieces (production)", f"{pieces_rate:,.0f} steps/s", "",
                  f"{pieces_rate / law_rate:.3f} of the law at every step")]
    return rows


def analysis_cost(t_shear: float, t_dump: float) -> list[tuple]:
    """Simulate one 750-grain run with its dumps, then reduce it; MDAnalysis reads its dump."""
    p = geometries.Couette.parse({"U": 10, "t_settle": 5, "t_shear": t_shear, "t_dump": t_dump})
    work = render.render(p, Path(tempfile.mkdtemp()))
    sim = engine.run(work, screen=False)["wall_seconds"]
    start = time.perf_counter()
    run = RunDir(work)
    u = run.universe()
    for _ in u.trajectory:
        pass
    read = time.perf_counter() - start
    size = (work / "dump.lammpstrj").stat().st_size / 1e6
    start = time.perf_counter()
    p.analysis().write(run)
    reduce = time.perf_counter() - start
    return [("MDAnalysis: read the grain dump", f"{len(u.trajectory) / read:,.0f} frames/s", "",
             f"{size / read:.1f} MB/s ({len(u.trajectory)} frames, {size:.1f} MB)"),
            ("analysis: profiles, stresses, boundary (granflow analyze)", f"{reduce:.1f} s", "",
             f"{reduce / sim:.1%} of the simulation ({sim:.0f} s)")]


def engine_speeds(steps: int) -> list[tuple]:
    """The same 750-grain Couette run on every engine: LAMMPS, LIGGGHTS and the reference DEM."""
    speed, atoms = {}, 0
    # the MD engines run ten times longer, so that LIGGGHTS's start as a process (about 0.3 s)
    # does not count against it
    for name, n in (("lammps", 10 * steps), ("liggghts", 10 * steps), ("reference", steps)):
        p = geometries.Couette.parse({"U": 10, "t_settle": n * geometries.Couette.dt / 2, "t_sample": 0.00448,
                                  "t_shear": n * geometries.Couette.dt / 2, "t_dump": 1.0,
                                  "engine": params.deck_engine(name)})
        work = render.render(p, Path(tempfile.mkdtemp()))
        speed[name] = engine.run(work, screen=False, engine=name)["steps_per_second"]
        atoms = p.N + 2 * p.n_wall
    return [(f"750-grain cell on {name}", f"{v:,.1f} steps/s", f"{v * atoms / 1e6:.4f}",
             f"{v / speed['lammps']:.3f} of LAMMPS")
            for name, v in speed.items()]


def _bare_cell(n: int) -> tuple[Path, str, int, int]:
    # the measured stage starts after LAMMPS's first spatial sort of the atoms (every 1000
    # steps): the data file lists a wide cell row by row, so neighbours start far apart in memory
    p = geometries.Couette.parse({"N": n, "L": n / GRAINS_PER_LENGTH, "U": 10, "t_settle": 0.15, "t_shear": 0.1,
                              "t_sample": 0.01})
    work = render.render(p, Path(tempfile.mkdtemp()))
    return work, bare((work / "in.lammps").read_text()), p.derived()["settle_steps"], p.N + 2 * p.n_wall


def scaling(sizes: list[int], mpi_n: int) -> list[tuple]:
    rows, per_atom = [], {}
    for n in sizes:
        work, deck, settle, atoms = _bare_cell(n)
        rate = shear_rate(work, deck, settle)
        per_atom[n] = 1e6 / (rate * atoms)
        rows.append((f"bare deck, N = {n:,} (L = {n / GRAINS_PER_LENGTH:g} d)", f"{rate:,.0f} steps/s",
                     f"{rate * atoms / 1e6:.2f}", f"{per_atom[n]:.3f} µs per atom-step"))
    spread = max(per_atom.values()) / min(per_atom.values()) - 1
    rows.append(("cost per atom-step, largest over smallest", "", "", f"+{spread:.0%}"))
    # MPI: the same bare deck as a run directory, through the engine on 1 and on 2 ranks
    work, deck, settle, atoms = _bare_cell(mpi_n)
    (work / "in.lammps").write_text(deck)
    rundir.seal(work)  # a deck render did not write: a run refuses it unless params.json records it
    speeds = {}
    for ranks in (1, 2):
        # overwrite: the second is a run of its own, not the first one's run.json
        r = engine.run(work, screen=False, ranks=ranks, overwrite=True)
        speeds[ranks] = r["steps_per_second"]
        rows.append((f"N = {mpi_n:,}, {ranks} MPI rank(s), whole run through the engine",
                     f"{r['steps_per_second']:,.0f} steps/s", f"{r['steps_per_second'] * atoms / 1e6:.2f}",
                     "" if ranks == 1 else f"speed-up {speeds[2] / speeds[1]:.2f}"))
    return rows


def render_job(repeats: int) -> list[tuple]:
    """One render job's command against a dry run of the paper study, alternately."""
    import subprocess

    root = Path(__file__).resolve().parents[1]
    with tempfile.TemporaryDirectory() as tmp:
        commands = {
            "granflow render": [sys.executable, "-m", "granflow_wf.cli", "render", "couette", "--set=U=33.5",
                                "--out", f"{tmp}/run", "--overwrite"],
            "Snakemake parsing the study": [sys.executable, "-m", "snakemake", "--directory", str(root), "-n",
                                            "--quiet", "all", "--snakefile", str(root / "Snakefile")],
        }
        times = {name: [] for name in commands}
        for _ in range(repeats):
            for name, command in commands.items():
                t0 = time.perf_counter()
                subprocess.run(command, check=True, capture_output=True, cwd=root)
                times[name].append(time.perf_counter() - t0)
    render, parse = (statistics.median(t) for t in times.values())
    return [("render job: `granflow render` (a shell rule)", f"{render:.2f} s", "", "1"),
            ("render job: Snakemake parsing the paper study (a run: rule's process)", f"{parse:.2f} s", "",
             f"{parse / render:.1f} × the shell rule")]


def machine() -> str:
    cpu = next((line.split(":", 1)[1].strip() for line in Path("/proc/cpuinfo").read_text().splitlines()
                if line.startswith("model name")), platform.processor())
    load = os.getloadavg()[0]
    return (f"{platform.node()}: {cpu}, {os.cpu_count()} cores, Python {platform.python_version()}, "
            f"LAMMPS {engine.lammps_version()}; load average at the start {load:.2f}")


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--fast", action="store_true", help="tiny sizes: the code paths, not the numbers")
    ap.add_argument("--out", default=str(Path(__file__).with_name("results.md")))
    args = ap.parse_args()
    fast = args.fast
    header = machine()
    start = time.perf_counter()
    rows = deck_overhead(repeats=1 if fast else 3, t_run=0.5 if fast else 10)
    rows += stickslip_drive(repeats=1 if fast else 3, t_run=0.5 if fast else 10)
    rows += polydisperse_decks(repeats=1 if fast else 3, t_run=0.5 if fast else 10)
    rows += chute_gravity(repeats=1 if fast else 3, t_run=0.5 if fast else 10)
    rows += analysis_cost(t_shear=4 if fast else 60, t_dump=0.1 if fast else 0.5)
    rows += engine_speeds(steps=20 if fast else 2000)
    rows += scaling([1000, 2000] if fast else [1000, 10_000, 100_000], mpi_n=2000 if fast else 50_000)
    rows += render_job(repeats=1 if fast else 5)
    lines = [f"# granflow benchmarks{' (--fast: sizes too small to mean anything)' if fast else ''}", "",
             f"Machine: {header}. Took {(time.perf_counter() - start) / 60:.1f} min.", "",
             "| what | speed | Matom-step/s | compared |", "|---|---|---|---|"]
    lines += ["| " + " | ".join(r) + " |" for r in rows]
    text = "\n".join(lines) + "\n"
    Path(args.out).write_text(text)
    print(text)
    return 0


if __name__ == "__main__":
    sys.exit(main())
