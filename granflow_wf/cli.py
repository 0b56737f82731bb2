"""granflow: render LAMMPS decks for the Thompson & Grest geometries, and run them.

    granflow render couette --set U=33.5 --set P_ext=24 --set e=0.92 --out results/runs/x
    granflow run results/runs/x
    granflow keys couette
"""
from __future__ import annotations

import argparse
import os
import signal
import sys
from pathlib import Path

from . import engine, params, render
from .analysis.stats import TooShort
from .geometries import GEOMETRIES, geometry_class
from .rundir import DONE, LOG, REFERENCE_LOG, RESTARTS, RunDir, RunDirError
from .tokens import RenderError


def _render(args) -> int:
    cls = geometry_class(args.geometry)
    sets = params.parse_sets(args.set)
    if args.dialect is not None:
        if sets.get("engine", args.dialect) != args.dialect:
            raise params.ParamError(f"--dialect {args.dialect} and --set engine={sets['engine']} disagree: give one")
        sets["engine"] = args.dialect
    p = cls.parse(sets)
    out = render.render(p, Path(args.out) if args.out else Path("results/runs") / p.geometry / p.unique_name(),
                        overwrite=args.overwrite)
    print(f"rendered {p.geometry} {p.name()} -> {out}")
    return 0


def _run(args) -> int:
    cores = engine.mpi.usable_cores()
    if args.ranks > (args.max_ranks or cores):
        limit = f"--max-ranks {args.max_ranks}" if args.max_ranks else f"the {cores} cores this machine gives it"
        raise params.ParamError(f"--ranks {args.ranks} is more than {limit}: ranks that share a core wait on each "
                                "other at every step and run many times slower; ask for fewer ranks, or give "
                                f"--max-ranks {args.ranks} to run them all the same (a launcher such as srun that "
                                "places them on other nodes)")
    # a directory that holds no rendered run is refused before any line about its log
    if not Path(args.run_dir).is_dir():
        raise RunDirError(f"{args.run_dir}: no such run directory: render the run first (granflow render ...)")
    RunDir(args.run_dir).record  # noqa: B018 -- its params.json, read: refused here when it has none
    if not args.overwrite and RunDir(args.run_dir).is_done():
        # the runner would return the same without running (under the lock): here, to say so in one line
        result = engine.finished(RunDir(args.run_dir), args.engine)
        print(f"{args.run_dir} has finished already ({DONE}: {result['steps']} steps on {result['engine']}); "
              "nothing to run (--overwrite runs it again from the start)")
        return 0
    # first, and flushed: a run killed from outside (a scheduler's time limit) still says where to look
    log = REFERENCE_LOG if args.engine == "reference" else LOG
    print(f"granflow run {args.run_dir}: the engine's log is {Path(args.run_dir) / log}", flush=True)
    result = engine.run(Path(args.run_dir), screen=args.verbose, progress=not (args.quiet or args.verbose),
                        engine=args.engine, packing=Path(args.packing) if args.packing else None, ranks=args.ranks,
                        mpi=args.mpi, overwrite=args.overwrite)
    print(f"finished {args.run_dir}: {result['steps']} steps, {result['steps_per_second']:.0f} steps/s")
    return 0


def _analyze(args) -> int:
    run = RunDir(args.run_dir)
    cls = run.geometry
    if not cls.OUTPUTS:
        raise params.ParamError(f"the {cls.geometry} geometry declares no analysis: granflow analyze knows "
                                f"{', '.join(g for g, c in GEOMETRIES.items() if c.OUTPUTS)}")
    run.verify()  # refuses an unfinished run, and one whose files changed since it finished
    analysis = cls.analysis()
    try:
        result = analysis.write(run)
    except TooShort as err:
        raise RunDirError(f"{run.dir} is too short to analyse ({err}): run it for longer, or sample it more often "
                          f"(the time series' t_sample, the dumps' t_dump; granflow keys {cls.geometry})") from None
    print(analysis.headline(result))
    print(f"wrote {', '.join(str(run / name) for name in cls.OUTPUTS.values())}")
    return 0


def _keys(args) -> int:
    import dataclasses

    if args.geometry is None:
        for name, cls in GEOMETRIES.items():
            print(f"{name:10s} {(cls.__doc__ or '').strip().splitlines()[0]}")
        return 0
    cls = geometry_class(args.geometry)
    for f in dataclasses.fields(cls):
        unit = f" [{f.metadata['unit']}]" if f.metadata["unit"] else ""
        print(f"{f.name:14s} = {f.default!r:10}  {f.metadata['doc']}{unit}; allowed: {params._allowed(f.metadata)}")
    return 0


def parser() -> argparse.ArgumentParser:
    ap = argparse.ArgumentParser(prog="granflow", description=__doc__,
                                 formatter_class=argparse.RawDescriptionHelpFormatter)
    sub = ap.add_subparsers(dest="command", required=True)

    r = sub.add_parser("render", help="write a run directory: in.lammps, the data file, params.json",
                       description="Render a geometry's template with validated parameters into a run directory.")
    r.add_argument("geometry", help=f"one of: {', '.join(GEOMETRIES)}")
    r.add_argument("--set", action="append", default=[], metavar="KEY=VALUE",
                   help="override a parameter (repeatable); `granflow keys GEOMETRY` lists them")
    r.add_argument("--out", help="run directory (default results/runs/GEOMETRY/NAME, NAME unique to the parameters)")
    r.add_argument("--overwrite", action="store_true",
                   help="render over a run that has finished or started, clearing its outputs")
    r.add_argument("--dialect", choices=params.DECK_ENGINES,
                   help="the engine to write the deck for: lammps (default) or liggghts (the same as --set engine=...)")
    r.set_defaults(func=_render)

    x = sub.add_parser("run", help="run a rendered directory with LAMMPS (in-process) or LIGGGHTS",
                       description="Run DIR/in.lammps through the lammps Python module, or a LIGGGHTS deck with "
                                   "the liggghts executable. One progress line shows the simulated time out of the "
                                   "total, steps/s and the time left; LAMMPS's own output goes to log.lammps "
                                   "(--verbose shows it). run.json marks a finished run.")
    x.add_argument("run_dir")
    x.add_argument("--quiet", action="store_true", help="print nothing but the last line (LAMMPS's output is in "
                                                        "log.lammps)")
    x.add_argument("--verbose", action="store_true", help="show LAMMPS's own output as it runs, instead of the "
                                                          "progress line")
    x.add_argument("--engine", choices=engine.ENGINES, default=None,
                   help="the engine the deck is written for (default: lammps, in-process, or liggghts, the "
                        "executable), or reference: the pure-Python DEM with the paper's Gear integrator, on "
                        "the same run directory (progress in reference.log)")
    x.add_argument("--packing", metavar="PACKING_DIR",
                   help="start from this finished settle-only run (the same fields, drive off) instead of settling")
    x.add_argument("--overwrite", action="store_true",
                   help="run a finished run again from the start (on this engine), clearing its outputs and analysis")
    x.add_argument("--ranks", type=int, default=1, help="MPI ranks for LAMMPS (default 1: in this process)")
    x.add_argument("--mpi", default="mpiexec", help="the MPI launcher used when ranks > 1 (e.g. srun on SLURM)")
    x.add_argument("--max-ranks", type=int, default=None,
                   help="the most ranks --ranks may ask for (default: the cores this machine gives the process; "
                        "the study passes its config's max_ranks)")
    x.set_defaults(func=_run)

    a = sub.add_parser("analyze", help="reduce a finished run to its geometry's profiles and numbers",
                       description="Reduce a finished run with its geometry's analysis, into the run directory: "
                                   + "; ".join(f"{g}: {', '.join(c.OUTPUTS.values())}" for g, c in GEOMETRIES.items()
                                               if c.OUTPUTS))
    a.add_argument("run_dir")
    a.set_defaults(func=_analyze)

    k = sub.add_parser("keys", help="list a geometry's parameters, defaults and allowed values (no geometry: "
                                    "list the geometries)")
    k.add_argument("geometry", nargs="?")
    k.set_defaults(func=_keys)
    return ap


def _stopped(args, err: KeyboardInterrupt) -> str:
    """The one line for a command stopped by Ctrl-C or SIGTERM: for a run, how it resumes."""
    signum = getattr(err, "signum", signal.SIGINT)
    said = f"granflow {args.command}: stopped by {signal.Signals(signum).name}"
    if args.command != "run":
        return said
    # the checksums alone, not engine.resume_point: its probe of the restart's step starts a
    # process of its own, a second or two before the prompt comes back
    whole = [name for name in RESTARTS if engine.checksum_holds(Path(args.run_dir) / name)]
    where = "resumes it from its last whole restart file" if whole else \
        "starts it again (no restart file was whole yet)"
    step = f" at step {err.step}" if getattr(err, "step", None) is not None else ""
    return f"{said}{step}; nothing is lost: `granflow run {args.run_dir}` {where}"


def main(argv: list[str] | None = None) -> int:
    # the messages and the keys' listing hold "≥", "±", "°": a terminal that cannot show them
    # gets escapes rather than a UnicodeEncodeError
    for stream in (sys.stdout, sys.stderr):
        if hasattr(stream, "reconfigure"):
            stream.reconfigure(errors="backslashreplace")
    ap = parser()
    args, extra = ap.parse_known_args(argv)
    if extra:
        # `--set N 150` took N as its value and left 150 over
        bare = [s for s in getattr(args, "set", []) if "=" not in s]
        hint = f"; --set takes KEY=VALUE, e.g. --set {bare[0]}={extra[0]}" if bare else ""
        ap.error(f"unrecognized arguments: {' '.join(extra)}{hint}")
    try:
        status = args.func(args)
        sys.stdout.flush()  # a reader that went away shows here, not in the interpreter's exit
        return status
    except BrokenPipeError:
        # `granflow keys couette | head`: the reader has all it wanted; stop quietly, as Unix tools do
        os.dup2(os.open(os.devnull, os.O_WRONLY), sys.stdout.fileno())
        return 128 + signal.SIGPIPE
    except KeyboardInterrupt as err:  # Ctrl-C, or a run's SIGTERM (engine.lammps.Interrupted)
        print(_stopped(args, err), file=sys.stderr)
        return 128 + getattr(err, "signum", signal.SIGINT)
    except (params.ParamError, RenderError, engine.RunError, RunDirError) as err:
        print(f"granflow {args.command}: {err}", file=sys.stderr)
        return 2
    except OSError as err:  # an unwritable or full output directory, a missing file
        # a full disk names no file: the directory the command writes into instead
        where = err.filename or getattr(args, "run_dir", None) or getattr(args, "out", None) or ""
        print(f"granflow {args.command}: cannot read or write {where}: {err.strerror or err}", file=sys.stderr)
        return 2


if __name__ == "__main__":
    sys.exit(main())
