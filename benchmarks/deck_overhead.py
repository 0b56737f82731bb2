"""Steps/s of a production 750-grain deck against a bare deck of the same physics.

The bare deck is the production deck with its outputs removed (dumps, the time series,
restarts) and progress lines every 10^6 steps. Both run the same stage after the settling from
the same settled state, alternately and repeated, in one process, so machine noise hits both
alike.

    .venv/bin/python benchmarks/deck_overhead.py [--repeats 3] [--t_shear 20]
"""
from __future__ import annotations

import argparse
import re
import shutil
import statistics
import tempfile
import time
from pathlib import Path

from granflow_wf import engine, geometries, render

OUTPUT_LINES = re.compile(r"^(dump|dump_modify|restart|write_restart|fix\s+(wall|chute)_series"
                          r"|compute\s+contact_\w+)\b")


def bare(deck: str) -> str:
    lines = [line for line in deck.splitlines() if not OUTPUT_LINES.match(line)]
    return "\n".join(re.sub(r"^thermo\s+\d+", "thermo          1000000", line) for line in lines) + "\n"


def settle_end(deck: str, settle_steps: int) -> int:
    """Where the deck's settling ends: the end of the line of its first run command."""
    return deck.index("\n", deck.index(f'then "run {settle_steps} upto"'))


def shear_rate(run_dir: Path, deck: str, settle_steps: int) -> float:
    """Steps/s of what follows the settling: the deck's run commands after the first."""
    (run_dir / "in.lammps").write_text(deck)
    lmp = engine.lammps_module().lammps(cmdargs=["-log", "none", "-screen", "none", "-nocite"])
    try:
        with engine._inside(run_dir):
            settle = settle_end(deck, settle_steps)
            lmp.commands_string(deck[:settle])
            start = time.perf_counter()
            lmp.commands_string(deck[settle:])
            return (lmp.extract_global("ntimestep") - settle_steps) / (time.perf_counter() - start)
    finally:
        lmp.close()


if __name__ == "__main__":
    ap = argparse.ArgumentParser()
    ap.add_argument("--repeats", type=int, default=3)
    ap.add_argument("--t_shear", type=float, default=20.0)
    ap.add_argument("--t_settle", type=float, default=5.0)
    args = ap.parse_args()
    p = geometries.Couette.parse({"U": 10, "t_settle": args.t_settle, "t_shear": args.t_shear})
    work = Path(tempfile.mkdtemp())
    render.render(p, work)
    production = (work / "in.lammps").read_text()
    rates = {"production": [], "bare": []}
    for _ in range(args.repeats):
        for label, deck in (("bare", bare(production)), ("production", production)):
            rates[label].append(shear_rate(work, deck, p.derived()["settle_steps"]))
    shutil.rmtree(work)
    n_atoms = p.N + 2 * p.n_wall
    for label, r in rates.items():
        med = statistics.median(r)
        print(f"{label:10s}: {med:8.0f} steps/s  {med * n_atoms / 1e6:6.2f} Matom-step/s   (runs: "
              + ", ".join(f"{x:.0f}" for x in r) + ")")
    print(f"ratio production/bare: {statistics.median(rates['production']) / statistics.median(rates['bare']):.3f}")
