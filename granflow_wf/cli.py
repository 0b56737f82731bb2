"""granflow: render LAMMPS decks for the Thompson & Grest geometries, and run them.

    granflow render couette --set U=33.5 --set P_ext=24 --set e=0.92 --out results/runs/x
    granflow run results/runs/x
    granflow keys couette
"""
from __future__ import annotations

import argparse
import sys
from pathlib import Path

from . import engine, params, render


def _render(args) -> int:
    cls = params.geometry_class(args.geometry)
    sets = params.parse_sets(args.set)
    if args.dialect is not None:
        if sets.get("engine", args.dialect) != args.dialect:
            raise params.ParamError(f"--dialect {args.dialect} and --set engine={sets['engine']} disagree: give one")
        sets["engine"] = args.dialect
    p = cls.parse(sets)
    out = render.render(p, Path(args.out) if args.out else Path("results/runs") / p.geometry / p.name())
    print(f"rendered {p.geometry} {p.name()} -> {out}")
    return 0


def _run(args) -> int:
    result = engine.run(Path(args.run_dir), screen=not args.quiet, engine=args.engine,
                        packing=Path(args.packing) if args.packing else None, ranks=args.ranks, mpi=args.mpi)
    print(f"finished {args.run_dir}: {result['steps']} steps, {result['steps_per_second']:.0f} steps/s")
    return 0


def _analyze(args) -> int:
    run_dir = Path(args.run_dir)
    record = render.load_params(run_dir)
    if record["geometry"] not in ("couette", "stickslip", "chute"):
        raise params.ParamError(f"granflow analyze knows the couette, stickslip and chute geometries, not "
                                f"{record['geometry']!r}")
    if not engine.is_done(run_dir):
        raise engine.RunError(run_dir, "the run has not finished (no run.json): its outputs are partial")
    if record["geometry"] == "stickslip":
        return _analyze_stickslip(run_dir)
    if record["geometry"] == "chute":
        from .analysis import chute

        out = chute.write(run_dir)
        print(", ".join(f"{k} = {v}" for k, v in out.items() if not isinstance(v, (list, dict))))
        print(f"wrote {run_dir}/chute.json")
        return 0
    from .analysis import couette

    s = couette.write(run_dir)

    def show(key):
        v = s.get(key)
        if not v or v["value"] is None or v["value"] != v["value"]:
            return f"{key} = none"
        err = "" if v["error"] is None or v["error"] != v["error"] else f" ± {v['error']:.2g}"
        return f"{key} = {v['value']:.4g}{err}"

    print(f"steady from t = {s['t_steady']:.1f}; " + "; ".join(
        show(k) for k in ("gamma_c", "y_b", "flowing_layers", "h", "dilatancy", "Pxy_top", "P_xy_b", "P_yy_b")))
    print(f"wrote {run_dir}/profiles.csv, profiles_paper.csv, summary.json")
    return 0


def _analyze_stickslip(run_dir: Path) -> int:
    from .analysis import stickslip

    s = stickslip.write(run_dir)
    parts = [f"{s['n_slips']} slips in {s['t_analysed']:.1f} (d/g)^1/2", f"f = {s['f_mean']:.3g} ± {s['f_std']:.2g}"]
    for key in ("period", "force_drop", "slip_distance", "rise", "collapse"):
        if s[key]["mean"] is not None:
            parts.append(f"{key} = {s[key]['mean']:.3g} (spread {s[key]['std'] or 0:.2g})")
    print("; ".join(parts))
    print(f"wrote {run_dir}/stickslip.json, slips.csv")
    return 0


def _keys(args) -> int:
    import dataclasses

    cls = params.geometry_class(args.geometry)
    for f in dataclasses.fields(cls):
        unit = f" [{f.metadata['unit']}]" if f.metadata["unit"] else ""
        print(f"{f.name:14s} = {f.default!r:10}  {f.metadata['doc']}{unit}; allowed: {params._allowed(f.metadata)}")
    return 0


def parser() -> argparse.ArgumentParser:
    ap = argparse.ArgumentParser(prog="granflow", description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    sub = ap.add_subparsers(dest="command", required=True)

    r = sub.add_parser("render", help="write a run directory: in.lammps, the data file, params.json",
                       description="Render a geometry's template with validated parameters into a run directory.")
    r.add_argument("geometry", help=f"one of: {', '.join(params.GEOMETRIES)}")
    r.add_argument("--set", action="append", default=[], metavar="KEY=VALUE",
                   help="override a parameter (repeatable); `granflow keys GEOMETRY` lists them")
    r.add_argument("--out", help="run directory (default results/runs/GEOMETRY/NAME)")
    r.add_argument("--dialect", choices=params.DECK_ENGINES,
                   help="the engine to write the deck for: lammps (default) or liggghts (the same as --set engine=...)")
    r.set_defaults(func=_render)

    x = sub.add_parser("run", help="run a rendered directory with LAMMPS (in-process) or LIGGGHTS",
                       description="Run DIR/in.lammps through the lammps Python module, or a LIGGGHTS deck with "
                                   "the liggghts executable. Progress lines show "
                                   "simulated time, steps/s and the time left (CPULeft); run.json marks a finished run.")
    x.add_argument("run_dir")
    x.add_argument("--quiet", action="store_true", help="keep LAMMPS's screen output in log.lammps only")
    x.add_argument("--engine", choices=engine.ENGINES, default=None,
                   help="the engine the deck is written for (default: lammps, in-process, or liggghts, the "
                        "executable), or reference: the pure-Python DEM with the paper's Gear integrator, on "
                        "the same run directory (progress in reference.log)")
    x.add_argument("--packing", metavar="PACKING_DIR",
                   help="start from this finished settle-only run (the same fields, drive off) instead of settling")
    x.add_argument("--ranks", type=int, default=1, help="MPI ranks for LAMMPS (default 1: in this process)")
    x.add_argument("--mpi", default="mpiexec", help="the MPI launcher used when ranks > 1 (e.g. srun on SLURM)")
    x.set_defaults(func=_run)

    a = sub.add_parser("analyze", help="reduce a finished Couette run to profiles.csv and summary.json",
                       description="Profiles of nu, V_x and the stresses (exact and the paper's smoothed bins) "
                                   "after the automatically detected steady state, and the boundary numbers "
                                   "(gamma_c, flowing layers, stresses at the boundary, dilatancy) with errors.")
    a.add_argument("run_dir")
    a.set_defaults(func=_analyze)

    k = sub.add_parser("keys", help="list a geometry's parameters, defaults and allowed values")
    k.add_argument("geometry")
    k.set_defaults(func=_keys)
    return ap


def main(argv: list[str] | None = None) -> int:
    args = parser().parse_args(argv)
    try:
        return args.func(args)
    except (params.ParamError, render.RenderError, engine.RunError) as err:
        print(f"granflow {args.command}: {err}", file=sys.stderr)
        return 2
    except OSError as err:  # an unwritable or full output directory, a missing file
        print(f"granflow {args.command}: cannot read or write {err.filename or ''}: {err.strerror or err}",
              file=sys.stderr)
        return 2


if __name__ == "__main__":
    sys.exit(main())
