"""What the stopping rule saves on the paper's Couette sweep, at the precision the sweep has now.

    .venv/bin/python benchmarks/stopping_rule.py           # the Fig. 2 sweep at P_ext = 24, both e
    .venv/bin/python benchmarks/stopping_rule.py --fast    # two tiny cells: keeps the code alive (CI)

Each run of the study's Fig. 2 sweep at P_ext = 24 (both e, every U, the study's t_shear as the
cap, one realisation) is rendered with the stopping rule and a target it cannot reach, so that it
shears to its cap and records the rule's verdict there. A stopped run is the capped run cut at
its stop, to the last digit (the checks go on with ``run ... pre no``), so ``stopping.replay`` on
the capped series gives where any target would have stopped it without running it again. The
target here is each curve's largest error at the cap, for h and for the top wall's P_xy: the
error bar that the curve has now, which the rule then gives every point.

Writes ``benchmarks/stopping_rule.md`` (``--out`` to change) and, beside it, the per-run numbers
as JSON. Nothing is asserted.
"""
from __future__ import annotations

import argparse
import json
import sys
import tempfile
import time
from concurrent.futures import ProcessPoolExecutor
from pathlib import Path

import numpy as np
import yaml

from granflow_wf import engine, geometries, render, stopping, study
from granflow_wf.analysis import wall
from granflow_wf.rundir import RunDir

ROOT = Path(__file__).resolve().parent.parent
#: a target no run reaches: the rule checks, writes what it needs, and shears to the cap
OUT_OF_REACH = 1e-12


def sweep(fast: bool) -> dict[str, object]:
    """The runs priced: the study's Fig. 2 sweep at P_ext = 24 (both e), one realisation each."""
    if fast:
        cell = dict(N=150, L=15, d_w=2, t_settle=2, t_shear=20, t_dump=0.5)
        return {f"couette/e0.92_P24_U{u:g}": geometries.Couette.parse({**cell, "U": u}) for u in (2, 10)}
    config = yaml.safe_load((ROOT / "config" / "config.yaml").read_text())
    return {k: p for k, p in study.runs(config).items()
            if "_t_shear" in k and p.P_ext == 24 and "seed" not in k}


def _run(out: str) -> float:
    """Run one directory in a worker process; its wall time."""
    start = time.perf_counter()
    engine.run(Path(out), screen=False)
    return time.perf_counter() - start


def price(runs: dict, work: Path, workers: int) -> list[dict]:
    dirs = {key: work / key.replace("/", "_") for key in runs}
    todo = [key for key, d in dirs.items() if not RunDir(d).is_done()]
    for key in todo:
        render.render(runs[key].replace(sem_h=OUT_OF_REACH, sem_Pxy=OUT_OF_REACH), dirs[key])
    with ProcessPoolExecutor(workers) as pool:
        walls = dict(zip(todo, pool.map(_run, [str(dirs[k]) for k in todo])))
    rows = []
    for key, d in dirs.items():
        run = RunDir(d)
        capped = run.params
        series = run.series()
        rows.append(dict(key=key, e=capped.e, U=capped.U, wall_s=walls.get(key), params=capped,
                         series=series, cap=stopping.verdict(series, capped, capped.total_steps())))
    return rows


def replay_at_curve_targets(rows: list[dict]) -> list[dict]:
    """Each curve's (one e) largest error at the cap, for h and P_xy, as the target of all its runs."""
    for e in sorted({r["e"] for r in rows}):
        curve = [r for r in rows if r["e"] == e]
        targets = {c: max(r["cap"]["observables"][c]["sem"] for r in curve) for c in ("h", "Pxy_top")}
        for r in curve:
            p = r["params"].replace(sem_h=targets["h"], sem_Pxy=targets["Pxy_top"])
            r["target"], r["stop"] = targets, stopping.replay(r["series"], p)
            # the analysis' own error of the wall's h and P_xy (blocks) on the rule's steady state, at the stop
            for where, v in (("cap", r["cap"]), ("stop", r["stop"])):
                cut = r["series"][r["series"].step <= v["step"]]
                r[f"blocks_{where}"] = wall.summary(cut, v["t_steady"]) if np.isfinite(v["t_steady"]) else None
    return rows


def table(rows: list[dict], seconds: float, workers: int) -> str:
    lines = ["# The stopping rule on the Couette sweep", "",
             f"`benchmarks/stopping_rule.py`: {len(rows)} runs on {workers} workers, {seconds / 60:.1f} min "
             f"({sum(r['wall_s'] or 0 for r in rows) / 60:.1f} min of runs in this call). "
             "t in (d/g)^1/2 of shear after the settling, h in d, P_xy in mg/d; tau the integrated correlation "
             "time; errors from tau (the rule's) and from 10 blocks (the analysis', on the rule's steady state).",
             "", "| e | U | cap | stop | tau_h | sem h at cap / stop | blocks h at cap / stop | tau_Pxy | "
             "sem P_xy at cap / stop | blocks P_xy at cap / stop | target h, P_xy |",
             "|---|---|---|---|---|---|---|---|---|---|---|"]
    for r in sorted(rows, key=lambda r: (-r["e"], r["U"])):
        p, cap, stop = r["params"], r["cap"], r["stop"]
        t0 = p.t_settle
        o, s = cap["observables"], stop["observables"]

        def blocks(c, r=r):
            b = [r[f"blocks_{w}"] for w in ("cap", "stop")]
            return " / ".join(f"{x[c][1]:.3g}" if x else "–" for x in b)
        lines.append(f"| {p.e:g} | {p.U:g} | {cap['t'] - t0:.0f} | "
                     f"{stop['t'] - t0:.0f}{'' if stop['reached'] else ' (not reached)'} "
                     f"| {o['h']['tau']:.2f} | {o['h']['sem']:.3g} / {s['h']['sem']:.3g} | {blocks('h')} "
                     f"| {o['Pxy_top']['tau']:.3f} | {o['Pxy_top']['sem']:.3g} / {s['Pxy_top']['sem']:.3g} "
                     f"| {blocks('Pxy_top')} | {r['target']['h']:.3g}, {r['target']['Pxy_top']:.3g} |")
    shear = sum(r["cap"]["t"] - r["params"].t_settle for r in rows)
    stopped = sum(r["stop"]["t"] - r["params"].t_settle for r in rows)
    whole = sum(r["cap"]["t"] for r in rows)
    lines += ["", f"Shear time: {stopped:.0f} of {shear:.0f} (d/g)^1/2 with the rule ({stopped / shear:.2f}); "
                  f"with each run's settling: {whole - shear + stopped:.0f} of {whole:.0f} "
                  f"({(whole - shear + stopped) / whole:.2f})."]
    return "\n".join(lines) + "\n"


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--fast", action="store_true")
    ap.add_argument("--out", type=Path, default=Path(__file__).with_name("stopping_rule.md"))
    ap.add_argument("--workers", type=int, default=2)
    ap.add_argument("--keep", type=Path, help="run the cells into this directory and keep them; runs already "
                                              "finished there are priced again without running them")
    a = ap.parse_args()
    start = time.perf_counter()
    with tempfile.TemporaryDirectory(prefix="granflow-stopping-") as work:
        rows = replay_at_curve_targets(price(sweep(a.fast), a.keep or Path(work), a.workers))
    text = table(rows, time.perf_counter() - start, a.workers)
    a.out.write_text(text)
    keep = [{k: v for k, v in r.items() if k not in ("params", "series", "blocks_cap", "blocks_stop")} for r in rows]
    a.out.with_suffix(".json").write_text(json.dumps(keep, indent=1) + "\n")
    print(text)
    return 0


if __name__ == "__main__":
    sys.exit(main())
