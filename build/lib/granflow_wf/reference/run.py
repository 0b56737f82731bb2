"""Run a rendered directory on the reference DEM and write the same outputs as the LAMMPS deck:
the samples of two bodies that meet (the collision geometry's ``collision.dat``), or the wall
series, dump and contacts of a sheared slab (the Couette cell's ``wall.dat``, ``dump.lammpstrj``
and ``contacts.dump``); progress lines in ``reference.log``, and ``run.json`` when finished.

A geometry runs here if it declares which of these set-ups it is (``Params.REFERENCE``)."""
from __future__ import annotations

import time
from pathlib import Path

import numpy as np

from .. import model, params
from ..render import next_dump
from ..rundir import CONTACTS, DATA_FILE, DONE, DUMP, RunDir
from ..rundir import REFERENCE_LOG as LOG
from .dem import ContactModel, Gear


def read_data(path: Path) -> dict[str, np.ndarray]:
    """The atoms of a data file written by granflow_wf.build (atom_style sphere)."""
    lines = Path(path).read_text().splitlines()
    atoms_at = lines.index("Atoms # sphere") + 2
    vel_at = lines.index("Velocities") + 2
    n = int(next(line for line in lines if line.endswith(" atoms")).split()[0])
    a = np.array([line.split() for line in lines[atoms_at:atoms_at + n]], float)
    v = np.array([line.split() for line in lines[vel_at:vel_at + n]], float)
    box = [list(map(float, next(line for line in lines if line.endswith(f"{k}lo {k}hi")).split()[:2])) for k in "xy"]
    order, vorder = np.argsort(a[:, 0]), np.argsort(v[:, 0])
    a, v = a[order], v[vorder]
    return dict(id=a[:, 0].astype(int), type=a[:, 1].astype(int), d=a[:, 2], x=a[:, 4:6].copy(),
                v=v[:, 1:3].copy(), omega=v[:, 6].copy(), box=np.array(box))


class Progress:
    """Simulated time, steps/s and time left, every ``every`` steps, to a log file."""

    def __init__(self, path: Path, total: int, every: int, dt: float):
        self.f, self.total, self.every, self.dt = open(path, "w"), total, every, dt
        self.start = time.perf_counter()
        self.f.write("# step time steps_per_s seconds_left\n")

    def __call__(self, step: int) -> None:
        if step % self.every and step != self.total:
            return
        elapsed = time.perf_counter() - self.start
        rate = step / elapsed if elapsed > 0 else 0.0
        left = (self.total - step) / rate if rate > 0 else 0.0
        self.f.write(f"{step} {step * self.dt:.6g} {rate:.0f} {left:.1f}\n")
        self.f.flush()

    def close(self) -> float:
        self.f.close()
        return time.perf_counter() - self.start


class Slab:
    """Free grains (Gear-integrated, translation and rotation), fixed wall grains, and an
    optional top wall that moves at U along x and as one body along y under its load."""

    def __init__(self, p: params.Params, atoms: dict, gravity: np.ndarray, L: float | None,
                 M_w: float = 0.0, load: float = 0.0):
        species = p.species()
        motion = np.array([species[t]["motion"] for t in atoms["type"]])
        self.atoms, self.p, self.L = atoms, p, L
        # which atoms are free grains (only pairs with one interact) and top-wall grains
        self.free, self.top = motion == "free", motion == "wall"
        # the same as slices where they are contiguous (they are in granflow's data files): a
        # slice copies a block each step where a mask gathers
        self.grains, self.top_at = _index(self.free), _index(self.top)
        self.x, self.v, self.omega = atoms["x"].copy(), atoms["v"].copy(), atoms["omega"].copy()
        # each grain's mass and inertia from its species, as the deck's "set type ... mass"
        self.mass = np.array([species[t]["m"] for t in atoms["type"]], float)
        self.m = self.mass[self.grains][:, None]
        self.inertia = model.disk_inertia(self.mass[self.grains], atoms["d"][self.grains])
        self.gravity = gravity
        self.contacts = ContactModel(atoms["d"], self.free, L, p.k_n, p.gamma_n, p.gamma_s, p.mu, self.mass)
        self.pos = Gear(self.x[self.grains], self.v[self.grains], p.dt)
        self.phi = Gear(np.zeros(self.free.sum()), self.omega[self.grains], p.dt)
        self.has_top = bool(self.top.any())
        self.U, self.M_w, self.load = 0.0, M_w, load
        if self.has_top:
            self.top_x0 = self.x[self.top_at, 0].copy()
            self.top_dy = self.x[self.top_at, 1] - self.x[self.top_at, 1].mean()
            self.wall = Gear(np.array([self.x[self.top_at, 1].mean()]), np.zeros(1), p.dt)
            self.wall_x = 0.0  # displacement along x since the start
        self.last = None
        self._sync()
        c = self._evaluate()
        self.pos.set_acceleration(self._a_free(c))
        self.phi.set_acceleration(c.torque[self.grains] / self.inertia)
        if self.has_top:
            self.wall.set_acceleration(self._a_wall(c))

    def _sync(self) -> None:
        """Positions and velocities of every atom from the integrators' (predicted) state."""
        self.x[self.grains], self.v[self.grains] = self.pos.q, self.pos.v
        self.omega[self.grains] = self.phi.v
        if self.has_top:
            self.x[self.top_at, 0] = self.top_x0 + self.wall_x
            self.x[self.top_at, 1] = self.wall.q[0] + self.top_dy
            self.v[self.top_at] = [self.U, self.wall.v[0]]

    def _evaluate(self):
        c = self.contacts.forces(self.x, self.v, self.omega)
        self.last = c
        return c

    def _a_free(self, c) -> np.ndarray:
        return c.force[self.grains] / self.m + self.gravity

    def _a_wall(self, c) -> np.ndarray:
        # contacts, the load P_ext L and the wall's own weight, on the wall's mass
        f_y = c.force[self.top_at, 1].sum() - self.load + self.M_w * self.gravity[1]
        return np.array([f_y / self.M_w])

    def step(self) -> None:
        self.pos.predict()
        self.phi.predict()
        if self.has_top:
            self.wall.predict()
            self.wall_x += self.U * self.p.dt  # exactly U: the wall's x motion is prescribed
        self._sync()
        c = self._evaluate()
        self.pos.correct(self._a_free(c))
        self.phi.correct(c.torque[self.grains] / self.inertia)
        if self.has_top:
            self.wall.correct(self._a_wall(c))
        self._sync()


def _index(mask: np.ndarray):
    """The atoms a boolean mask selects: a slice when they are one contiguous run, else indices."""
    idx = np.flatnonzero(mask)
    if len(idx) and idx[-1] - idx[0] + 1 == len(idx):
        return slice(int(idx[0]), int(idx[-1]) + 1)
    return idx


def _two_bodies(p, atoms: dict, run_dir: Path, progress: Progress, layout: dict) -> int:
    sim = Slab(p, atoms, np.array([0.0, -p.g]), None)
    steps, every = p.steps(p.t_run), p.steps(p.t_sample)
    rows = []

    def sample(step):
        x, v, w, f = sim.x, sim.v, sim.omega, sim.last.force[0] + sim.mass[0] * sim.gravity
        rows.append([step, step * p.dt, x[0, 0], x[0, 1], v[0, 0], v[0, 1], w[0],
                     x[1, 0], x[1, 1], v[1, 0], v[1, 1], w[1], f[0], f[1]])

    sample(0)
    for step in range(1, steps + 1):
        sim.step()
        if step % every == 0:
            sample(step)
        progress(step)
    with open(run_dir / p.SERIES[0], "w") as f:
        f.write("# reference engine: samples of the two bodies\n")
        f.write("# TimeStep v_t v_x1 v_y1 v_vx1 v_vy1 v_w1 v_x2 v_y2 v_vx2 v_vy2 v_w2 v_fx1 v_fy1\n")
        for r in rows:
            f.write(f"{int(r[0])} " + " ".join(f"{x:.17g}" for x in r[1:]) + "\n")
    return steps


def _header(step: int, count: str, n: int, box: np.ndarray, columns: str) -> str:
    """The header of a LAMMPS text dump (``count`` is ATOMS or ENTRIES) for our 2D box."""
    return (f"ITEM: TIMESTEP\n{step}\nITEM: NUMBER OF {count}\n{n}\nITEM: BOX BOUNDS pp ff pp\n"
            f"{box[0, 0]:.16g} {box[0, 1]:.16g}\n{box[1, 0]:.16g} {box[1, 1]:.16g}\n-0.5 0.5\n"
            f"ITEM: {count} {columns}\n")


def _write_dump(f, step: int, sim: Slab, atoms: dict, box: np.ndarray) -> None:
    n = len(atoms["id"])
    x = sim.x.copy()
    x[:, 0] = box[0, 0] + (x[:, 0] - box[0, 0]) % (box[0, 1] - box[0, 0])
    mass = np.where(sim.top, sim.M_w / max(sim.top.sum(), 1), sim.mass)
    force = sim.last.force + np.where(sim.free[:, None], sim.mass[:, None] * sim.gravity, 0.0)
    f.write(_header(step, "ATOMS", n, box, "id type x y z vx vy vz omegaz radius mass fx fy"))
    cols = np.column_stack([atoms["id"], atoms["type"], x, np.zeros(n), sim.v, np.zeros(n), sim.omega,
                            atoms["d"] / 2, mass, force])
    np.savetxt(f, cols, fmt=["%d", "%d"] + ["%.12g"] * 11)


def _write_contacts(f, step: int, sim: Slab, atoms: dict, box: np.ndarray) -> None:
    """The same local dump as the deck's: IDs, then the normal and tangential force on the first."""
    c = sim.last
    f.write(_header(step, "ENTRIES", len(c.i), box,
                    "c_contact_ids[1] c_contact_ids[2] c_contact_f[1] c_contact_f[2] c_contact_f[3] c_contact_f[4]"))
    np.savetxt(f, np.column_stack([atoms["id"][c.i], atoms["id"][c.j], c.f_n, c.f_t]), fmt=["%d", "%d"] + ["%.12g"] * 4)


def _sheared_slab(p, atoms: dict, run_dir: Path, progress: Progress, layout: dict) -> int:
    sim = Slab(p, atoms, np.array([0.0, -model.G]), p.L, M_w=p.M_w, load=p.P_ext * p.L)
    d = p.derived()
    settle, total = d["settle_steps"], d["settle_steps"] + d["shear_steps"]
    window, dump_every = d["sample_steps"], d["dump_steps"]
    bottom = ~(sim.free | sim.top)
    y_bottom = sim.x[bottom, 1].mean()
    acc, n_acc = np.zeros(7), 0
    dump_at = next_dump(settle, dump_every)
    with open(run_dir / p.SERIES[0], "w") as series, open(run_dir / DUMP, "w") as dump, \
            open(run_dir / CONTACTS, "w") as contacts:
        series.write("# reference engine: wall time series, window means\n"
                     "# TimeStep v_t v_Pxy_top v_Pxy_bottom v_Pyy_top v_h v_Xw v_Vw\n")
        for step in range(1, total + 1):
            if step == settle + 1:
                sim.U = p.U
            sim.step()
            c = sim.last
            acc += [step * p.dt, -c.force[sim.top, 0].sum() / p.L, c.force[bottom, 0].sum() / p.L,
                    c.force[sim.top, 1].sum() / p.L, sim.wall.q[0] - y_bottom,
                    sim.wall_x + sim.top_x0.mean() - layout["x_top0"], sim.wall.v[0]]
            n_acc += 1
            if step % window == 0:
                series.write(f"{step} " + " ".join(f"{x:.10g}" for x in acc / n_acc) + "\n")
                acc[:], n_acc = 0.0, 0
            # as the deck: dumps at irregular steps once the shear has started
            if step == dump_at:
                _write_dump(dump, step, sim, atoms, atoms["box"])
                _write_contacts(contacts, step, sim, atoms, atoms["box"])
                dump_at = next_dump(step, dump_every)
            progress(step)
    return total


#: the set-ups the reference DEM implements (a geometry's ``REFERENCE``), and how it runs each
SETUPS = {"two bodies": _two_bodies, "sheared slab": _sheared_slab}


def run(run: RunDir) -> dict:
    """Run a rendered directory on the reference engine; the timings (the engine's runner checks
    the outputs and writes run.json)."""
    p = run.params
    if p.REFERENCE not in SETUPS:
        known = [name for name, cls in params.geometries().items() if cls.REFERENCE in SETUPS]
        raise NotImplementedError(f"the reference engine has no {p.geometry} geometry (it has "
                                  f"{', '.join(known)})")
    if p.precision_targets():
        raise NotImplementedError("the reference engine runs every shear for its whole t_shear: it has no stopping "
                                  "rule (set sem_h and sem_Pxy to 0)")
    atoms = read_data(run / DATA_FILE)
    d = p.derived()
    total = d.get("run_steps") or d["settle_steps"] + d["shear_steps"]
    progress = Progress(run / LOG, total, d["thermo_steps"], p.dt)
    (run / DONE).unlink(missing_ok=True)
    steps = SETUPS[p.REFERENCE](p, atoms, run.dir, progress, run.layout)
    wall = progress.close()
    return dict(engine="reference", steps=steps, wall_seconds=wall, steps_per_second=steps / wall)
