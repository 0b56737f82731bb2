"""The collision geometry's verification of Eq. (1): every cross-check collision (grain on grain,
grain on a fixed wall grain; head-on, oblique, spinning; both e, at the paper's dt and at dt/8) on
every engine, and the table of e and the contact time against the analytic Eq. (1), and of each
engine against LAMMPS.
"""
from __future__ import annotations

import json
import re
import sys
from pathlib import Path

import numpy as np
import pandas as pd

from ... import atomic, engine, model, paper, render
from ...params import deck_engine
from ...rundir import RunDir
from .analysis import contact
from .params import Collision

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


def collision_outcome(settings: dict, engine_name: str, out: Path) -> dict:
    """Run one collision on an engine (lammps, liggghts or reference); return its contact (see
    ``analysis.contact``)."""
    p = Collision.parse(settings).replace(engine=deck_engine(engine_name))
    d = render.render(p, out, overwrite=True)
    engine.run(d, screen=False, engine=engine_name)
    return contact(RunDir(d).series(), p.contact_distance, g=p.g)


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


# the workflow's collision jobs: python -m granflow_wf.geometries.collision.verification collision KEY DIR
if __name__ == "__main__":
    _, what, key, out = sys.argv
    if what != "collision" or key not in COLLISIONS:
        sys.exit("usage: python -m granflow_wf.geometries.collision.verification collision KEY DIR, KEY one of "
                 + ", ".join(COLLISIONS))
    print(f"wrote {collision_case(key, Path(out))}")
