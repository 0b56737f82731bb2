"""One typed, validated parameter set per geometry.

Every value that reaches a deck passes through here: it is parsed from text (config or
``--set KEY=VALUE``), checked against the range or the fixed set of choices that its field
declares, and only then turned into numbers for the templates. A bad value raises
:class:`ParamError`, which names the key, the value given and what is allowed.

A geometry is a dataclass that lists its fields; ``GEOMETRIES`` maps its name to the class.
Adding a geometry means adding a class here, a template, and a builder in ``build``.
"""
from __future__ import annotations

import dataclasses
import difflib
import hashlib
import json
import math
import re
from dataclasses import dataclass, field
from typing import Any, ClassVar

import numpy as np

from . import model


class ParamError(ValueError):
    """A parameter that is unknown, malformed or out of range."""


def _f(default, doc, *, lo=None, hi=None, lo_open=False, hi_open=False, choices=None, unit=""):
    """A parameter field: its default, its meaning and what values it allows."""
    return field(
        default=default,
        metadata=dict(doc=doc, lo=lo, hi=hi, lo_open=lo_open, hi_open=hi_open, choices=choices, unit=unit),
    )


def _allowed(meta) -> str:
    if meta["choices"] is not None:
        return "one of " + ", ".join(repr(c) for c in meta["choices"])
    parts = []
    if meta["lo"] is not None:
        parts.append(f"{'>' if meta['lo_open'] else '≥'} {meta['lo']:g}")
    if meta["hi"] is not None:
        parts.append(f"{'<' if meta['hi_open'] else '≤'} {meta['hi']:g}")
    return " and ".join(parts) if parts else "any finite number"


_TOKEN = re.compile(r"^[A-Za-z0-9_]+$")


#: the engines a deck can be written for (templates/dialects/ENGINE.j2)
DECK_ENGINES = ("lammps", "liggghts")


def deck_engine(runner: str) -> str:
    """The dialect of the deck that a runner (lammps, liggghts or reference) runs: the reference
    DEM runs a LAMMPS deck's directory."""
    return "liggghts" if runner == "liggghts" else "lammps"


@dataclass(frozen=True)
class Params:
    """Fields every geometry shares: the contact model of Eq. (1) and the run control."""

    geometry: ClassVar[str] = ""
    #: the fields whose values name a run directory, in order
    name_keys: ClassVar[tuple[str, ...]] = ()
    #: the fields that act only after the settling, with their values in a settle-only run:
    #: runs that differ in these alone start from one shared settled packing
    PROTOCOL: ClassVar[dict[str, Any]] = {}
    #: the fields that name a shared packing
    packing_keys: ClassVar[tuple[str, ...]] = ()

    e: float = _f(0.92, "coefficient of restitution e = e_n = e_s", lo=0.0, hi=1.0, lo_open=True, hi_open=True)
    k_n: float = _f(model.K_N, "normal stiffness k_n", lo=0.0, lo_open=True, unit="mg/d")
    mu: float = _f(model.MU, "Coulomb friction coefficient mu", lo=0.0)
    tangential: str = _f(
        "eq1",
        "tangential force: 'eq1' is Eq. (1) (viscous, capped at mu|F_n|, no history); "
        "'history' adds a tangential spring k_t (LAMMPS gran/hooke/history), not the paper's model",
        choices=("eq1", "history"),
    )
    k_t_over_k_n: float = _f(2.0 / 7.0, "tangential spring k_t / k_n, used only with tangential=history",
                             lo=0.0, lo_open=True)
    dt: float = _f(model.DT_PAPER, "time step", lo=0.0, lo_open=True, unit="(d/g)^1/2")
    seed: int = _f(12345, "random seed of the initial configuration", lo=1, hi=2**31 - 1)
    t_thermo: float = _f(1.0, "interval of the progress lines (simulated time, steps/s, ETA)",
                         lo=0.0, lo_open=True, unit="(d/g)^1/2")
    engine: str = _f("lammps", "the engine the deck is written for: 'lammps' (its Python module, in-process) or "
                               "'liggghts' (LIGGGHTS 3.8, the liggghts executable, templates/dialects/liggghts.j2)",
                     choices=DECK_ENGINES)

    # ---- construction -------------------------------------------------------------------
    def __post_init__(self):
        for f in dataclasses.fields(self):
            self._check(f, getattr(self, f.name))
        if self.engine == "liggghts" and self.tangential != "eq1":
            raise ParamError(f"tangential = {self.tangential!r} is not allowed with engine = 'liggghts': the LIGGGHTS "
                             "dialect writes Eq. (1) only (tangential = 'eq1'); LIGGGHTS' own tangential history "
                             "model is not LAMMPS's gran/hooke/history")
        if self.dt > (limit := model.max_time_step(self.gamma_n, self.k_n)):
            raise ParamError(
                f"dt = {self.dt:g} does not resolve a collision: t_col = {self.t_col:.4g}, and dt must be "
                f"≤ t_col/{model.MIN_STEPS_PER_COLLISION} = {limit:.4g}"
            )

    @classmethod
    def _check(cls, f, value):
        meta = f.metadata
        if meta["choices"] is not None:
            if value not in meta["choices"]:
                raise ParamError(f"{f.name} = {value!r} is not allowed: {f.name} must be {_allowed(meta)}")
            return
        if isinstance(value, bool) or not isinstance(value, (int, float)) or not math.isfinite(value):
            raise ParamError(f"{f.name} = {value!r} is not a finite number: {f.name} must be {_allowed(meta)}")
        lo, hi = meta["lo"], meta["hi"]
        bad = (lo is not None and (value < lo or (meta["lo_open"] and value == lo))) or (
            hi is not None and (value > hi or (meta["hi_open"] and value == hi))
        )
        if bad:
            unit = f" ({meta['unit']})" if meta["unit"] else ""
            raise ParamError(f"{f.name} = {value!r} is not allowed: {f.name}{unit} must be {_allowed(meta)}")

    @classmethod
    def keys(cls) -> list[str]:
        return [f.name for f in dataclasses.fields(cls)]

    @classmethod
    def parse(cls, settings: dict[str, Any]) -> "Params":
        """Build from text or YAML values, refusing unknown keys and malformed values."""
        fields = {f.name: f for f in dataclasses.fields(cls)}
        kwargs = {}
        for key, raw in settings.items():
            if key not in fields:
                near = difflib.get_close_matches(str(key), fields, n=1)
                hint = f" Did you mean {near[0]!r}?" if near else ""
                raise ParamError(
                    f"unknown key {key!r} for geometry {cls.geometry!r}.{hint} "
                    f"Allowed keys: {', '.join(fields)}"
                )
            kwargs[key] = _convert(fields[key], raw)
        try:
            return cls(**kwargs)
        except TypeError as err:  # a field without default left out
            raise ParamError(f"{cls.geometry}: {err}") from None

    def replace(self, **changes) -> "Params":
        return dataclasses.replace(self, **changes)

    # ---- derived quantities -------------------------------------------------------------
    @property
    def gamma_n(self) -> float:
        return model.gamma_n(self.e, self.k_n)

    @property
    def gamma_s(self) -> float:
        return model.gamma_s(self.gamma_n)

    @property
    def t_col(self) -> float:
        return model.t_col(self.gamma_n, self.k_n)

    def steps(self, duration: float) -> int:
        """A duration in (d/g)^1/2 as a whole number of time steps (at least one)."""
        return max(1, round(duration / self.dt))

    def derived(self) -> dict[str, Any]:
        """Values computed from the fields, written to params.json beside them."""
        c = model.contact(self.e, self.k_n, self.mu, model.M, self.dt)
        c.pop("e"), c.pop("k_n"), c.pop("mu"), c.pop("dt")
        c["k_t"] = self.k_t_over_k_n * self.k_n if self.tangential == "history" else 0.0
        c["thermo_steps"] = self.steps(self.t_thermo)
        return c

    def name(self, extra: tuple[str, ...] = ()) -> str:
        """A run directory name built from the parameters, e.g. e0.92_P24_U33.5; ``extra``
        adds keys that a sweep varies beyond the geometry's usual ones."""
        return _label(self, list(self.name_keys) + [k for k in extra if k not in self.name_keys])

    def as_dict(self) -> dict[str, Any]:
        return dataclasses.asdict(self)

    def packing(self) -> "Params":
        """The settle-only run whose final state this run starts from: the same fields, with
        the drive switched off."""
        return self.replace(**self.PROTOCOL)

    def packing_name(self) -> str:
        """A readable name, plus a hash of every field, so that two packings never share one."""
        p = self.packing()
        digest = hashlib.sha256(json.dumps(p.as_dict(), sort_keys=True).encode()).hexdigest()[:8]
        return f"{_label(p, [k for k in self.name_keys if k not in self.PROTOCOL] + list(self.packing_keys))}_{digest}"


#: how a run's name abbreviates a key
SHORT_KEYS = {"P_ext": "P", "theta": "th", "U_sp": "Usp"}


def _label(p: Params, keys: list[str]) -> str:
    """``e0.92_P24_U33.5``: each key, abbreviated, with its value."""
    return "_".join(f"{SHORT_KEYS.get(k, k)}{_fmt(getattr(p, k))}" for k in keys)


def _fmt(value) -> str:
    return f"{value:g}" if isinstance(value, (int, float)) else str(value)


def _convert(f, raw):
    """Text from the command line or a YAML scalar to the field's type."""
    typ = f.type if isinstance(f.type, type) else {"float": float, "int": int, "str": str, "bool": bool}[f.type]
    if typ is str:
        if not isinstance(raw, str) or not _TOKEN.match(raw):
            raise ParamError(f"{f.name} = {raw!r} is not allowed: {f.name} must be {_allowed(f.metadata)}")
        return raw
    if isinstance(raw, bool):
        raise ParamError(f"{f.name} = {raw!r} is not a number: {f.name} must be {_allowed(f.metadata)}")
    try:
        if typ is int:
            value = float(raw)
            if not value.is_integer():
                raise ValueError
            return int(value)
        return float(raw)
    except (TypeError, ValueError):
        kind = "an integer" if typ is int else "a number"
        raise ParamError(f"{f.name} = {raw!r} is not {kind}: {f.name} must be {_allowed(f.metadata)}") from None


@dataclass(frozen=True)
class Collision(Params):
    """Two bodies that meet once: a grain and a grain, or a grain and a fixed wall grain.

    Grain 1 starts at (x1, y1) with velocity (vx1, vy1) and spin w1; the target, grain 2,
    at (x2, y2) with (vx2, vy2) and w2. A wall target is a wall grain of diameter d_w and mass
    m_w that is not integrated: it cannot move, as in the Couette walls. The verification
    geometry of Eq. (1).
    """

    geometry: ClassVar[str] = "collision"
    name_keys: ClassVar[tuple[str, ...]] = ("e",)

    target: str = _f("grain", "what grain 1 hits: another grain, or a fixed wall grain", choices=("grain", "wall"))
    d_w: float = _f(2.0, "diameter of a wall target", lo=0.0, lo_open=True, unit="d")
    m_w: float = _f(1.0, "mass of a wall target; a wall does not move, whatever its mass",
                    lo=0.0, lo_open=True, unit="m")
    x1: float = _f(-0.52, "grain 1, x", unit="d")
    y1: float = _f(0.0, "grain 1, y", unit="d")
    vx1: float = _f(1.0, "grain 1, x velocity", unit="(gd)^1/2")
    vy1: float = _f(0.0, "grain 1, y velocity", unit="(gd)^1/2")
    w1: float = _f(0.0, "grain 1, spin", unit="(g/d)^1/2")
    x2: float = _f(0.52, "target, x", unit="d")
    y2: float = _f(0.0, "target, y", unit="d")
    vx2: float = _f(0.0, "target grain, x velocity", unit="(gd)^1/2")
    vy2: float = _f(0.0, "target grain, y velocity", unit="(gd)^1/2")
    w2: float = _f(0.0, "target grain, spin", unit="(g/d)^1/2")
    g: float = _f(0.0, "gravity along -y during the collision", lo=0.0, unit="g")
    t_run: float = _f(0.06, "duration of the run", lo=0.0, lo_open=True, unit="(d/g)^1/2")
    t_sample: float = _f(model.DT_PAPER, "interval between samples of the two bodies", lo=0.0, lo_open=True,
                         unit="(d/g)^1/2")

    def __post_init__(self):
        super().__post_init__()
        d2 = self.d_w if self.target == "wall" else model.D
        gap = math.hypot(self.x2 - self.x1, self.y2 - self.y1) - (model.D + d2) / 2
        if gap < 0:
            raise ParamError(f"x1, y1, x2, y2: the two bodies start overlapping by {-gap:g} d; they must start apart")

    def derived(self) -> dict[str, Any]:
        out = super().derived()
        out["run_steps"] = self.steps(self.t_run)
        out["sample_steps"] = self.steps(self.t_sample)
        return out


@dataclass(frozen=True)
class Walls(Params):
    """What every geometry with a bottom wall shares: N grains resting on a rigid row of wall
    grains of diameter d_w, periodic along x with length L; settling, series and restarts."""

    N: int = _f(750, "number of grains", lo=1)
    L: float = _f(30.0, "cell length along x (periodic)", lo=1.0, unit="d")
    d_w: float = _f(2.0, "diameter of the wall grains", choices=(1.0, 2.0))
    wall_gap: float = _f(-1.0, "gap between neighbouring wall grains; -1 chooses the measured default "
                               "(0.5 d for d_w = 2, touching for d_w = 1)", lo=-1.0, unit="d")
    t_settle: float = _f(20.0, "settling time under vertical gravity (and the load, if any) before the drive",
                         lo=0.0, unit="(d/g)^1/2")
    t_sample: float = _f(0.1, "averaging window of each line of the wall time series", lo=0.0, lo_open=True,
                         unit="(d/g)^1/2")
    t_dump: float = _f(1.0, "interval between dumps of the grains", lo=0.0, lo_open=True, unit="(d/g)^1/2")
    t_restart: float = _f(20.0, "interval between restart files", lo=0.0, lo_open=True, unit="(d/g)^1/2")
    series_stride: int = _f(10, "the time series averages every this many steps of its window (1: every step; "
                                "the window is rounded to a whole number of strides)", lo=1, hi=1000)

    #: measured (SPEC.md): d_w = 2 walls need gaps to hold the crystal; touching d_w = 1 walls hold
    DEFAULT_WALL_GAP: ClassVar[dict[float, float]] = {2.0: 0.5, 1.0: 0.0}

    def __post_init__(self):
        super().__post_init__()
        if self.wall_gap != -1.0 and self.wall_gap < 0:
            raise ParamError(f"wall_gap = {self.wall_gap!r} is not allowed: wall_gap must be ≥ 0, or -1 for the default")
        per_row = math.floor(self.L / model.D)
        if self.N < per_row:
            raise ParamError(f"N = {self.N} is too small for a cell of L = {self.L:g}: N must be ≥ {per_row} "
                             f"(one full layer)")
        if self.n_wall < 2:
            raise ParamError(f"L = {self.L:g} holds fewer than two wall grains of d_w = {self.d_w:g}")
        actual = self.L / self.n_wall - self.d_w
        if not 0.0 <= actual < model.D:
            raise ParamError(f"L = {self.L:g}, d_w = {self.d_w:g}, wall_gap = {self.wall_gap:g}: evenly spaced wall "
                             f"grains would leave gaps of {actual:.3g} d; the gap must be ≥ 0 and < {model.D:g} d "
                             "or grains fall through the wall")

    @property
    def gap(self) -> float:
        return self.DEFAULT_WALL_GAP[self.d_w] if self.wall_gap == -1.0 else self.wall_gap

    @property
    def n_wall(self) -> int:
        """Wall grains per wall: as many as fit at the requested gap, spaced evenly over L."""
        return max(1, round(self.L / (self.d_w + self.gap)))

    @property
    def wall_spacing(self) -> float:
        return self.L / self.n_wall

    @property
    def sample_steps(self) -> int:
        """Steps in a window of the series: a whole number of strides (LAMMPS's ave/time
        needs it). Evaluating the series' variables at every step left the Couette deck at 0.82
        of the bare one and the chute's at 0.37 (its per-atom variables); the default stride of
        10 brings them to 0.93 and 0.79 (measured: benchmarks/run.py). Ten steps still sample a
        collision (44 steps) four times."""
        stride = self.series_stride
        return stride * max(1, round(self.steps(self.t_sample) / stride))

    def derived(self) -> dict[str, Any]:
        out = super().derived()
        out.update(
            wall_gap=self.wall_spacing - self.d_w,
            n_wall=self.n_wall,
            wall_spacing=self.wall_spacing,
            # whole windows of the series, so that a run started from a shared settled
            # packing continues the packing's series without a broken window
            settle_steps=self.sample_steps * round(self.t_settle / self.t_sample),
            sample_steps=self.sample_steps,
            dump_steps=self.steps(self.t_dump),
            # whole windows of the time series between restarts, so that a resumed run
            # continues the series without a broken window
            restart_steps=self.sample_steps * max(1, round(self.t_restart / self.t_sample)),
        )
        return out


@dataclass(frozen=True)
class Cell(Walls):
    """The sheared cells: the grains between the bottom wall and a top wall (mass M_w) that is
    free in y under the load P_ext per unit length plus its own weight. The packing settles
    under the load for t_settle with the top wall at rest, then is sheared for t_shear; how the
    top wall is driven along x is what tells the geometries apart."""

    M_w: float = _f(30.0, "mass of the top wall", lo=0.0, lo_open=True, unit="m")
    P_ext: float = _f(24.0, "load per unit length on the top wall", lo=0.0, lo_open=True, unit="mg/d")
    t_shear: float = _f(100.0, "shearing time", lo=0.0, unit="(d/g)^1/2")

    @property
    def m_wall_grain(self) -> float:
        """Each top-wall grain carries an equal share of M_w, so the wall accelerates as one body."""
        return self.M_w / self.n_wall

    def derived(self) -> dict[str, Any]:
        out = super().derived()
        out.update(
            m_wall_grain=self.m_wall_grain,
            load_per_wall_grain=self.P_ext * self.L / self.n_wall,
            shear_steps=self.steps(self.t_shear) if self.t_shear > 0 else 0,
        )
        return out


@dataclass(frozen=True)
class Couette(Cell):
    """The Couette cell of Fig. 1(a,b): the top wall moves at U x-hat exactly."""

    geometry: ClassVar[str] = "couette"
    name_keys: ClassVar[tuple[str, ...]] = ("e", "P_ext", "U")
    PROTOCOL: ClassVar[dict[str, Any]] = {"U": 0.0, "t_shear": 0.0}
    packing_keys: ClassVar[tuple[str, ...]] = ("d_w", "N")

    U: float = _f(10.0, "velocity of the top wall along x", lo=0.0, unit="(gd)^1/2")


@dataclass(frozen=True)
class StickSlip(Cell):
    """The stick-slip cell of Fig. 3: the top wall is pulled along x by a spring of stiffness
    k_sp whose other end, the stage, starts at the wall's initial position and moves at U_sp
    once the settling is over. The spring force on the wall is k_sp (x_stage(t) - X_w); the
    defaults are the paper's Fig. 3."""

    geometry: ClassVar[str] = "stickslip"
    name_keys: ClassVar[tuple[str, ...]] = ("e", "P_ext", "U_sp")
    # the spring holds the wall while the packing settles, so k_sp is not protocol
    PROTOCOL: ClassVar[dict[str, Any]] = {"U_sp": 0.0, "U_pre": 0.0, "t_pre": 0.0, "t_shear": 0.0}
    packing_keys: ClassVar[tuple[str, ...]] = ("d_w", "N")

    e: float = _f(0.82, "coefficient of restitution e = e_n = e_s", lo=0.0, hi=1.0, lo_open=True, hi_open=True)
    P_ext: float = _f(21.0, "load per unit length on the top wall", lo=0.0, lo_open=True, unit="mg/d")
    k_sp: float = _f(20.0, "stiffness of the spring between stage and top wall (force per displacement "
                           "of the whole wall)", lo=0.0, lo_open=True, unit="mg/d")
    U_sp: float = _f(0.45, "velocity of the stage along x", lo=0.0, unit="(gd)^1/2")
    U_pre: float = _f(0.0, "velocity of the stage during the pre-shear, before it slows to U_sp", lo=0.0,
                      unit="(gd)^1/2")
    t_pre: float = _f(0.0, "duration of the pre-shear at U_pre, at the start of t_shear (0: none)", lo=0.0,
                      unit="(d/g)^1/2")
    t_shear: float = _f(200.0, "driving time", lo=0.0, unit="(d/g)^1/2")
    t_sample: float = _f(0.05, "averaging window of each line of the wall time series", lo=0.0, lo_open=True,
                         unit="(d/g)^1/2")
    t_dump: float = _f(5.0, "interval between dumps of the grains", lo=0.0, lo_open=True, unit="(d/g)^1/2")

    def __post_init__(self):
        super().__post_init__()
        if self.t_pre >= self.t_shear and self.t_shear > 0:
            raise ParamError(f"t_pre = {self.t_pre:g} is not allowed: the pre-shear must end before the drive "
                             f"does, t_pre < t_shear = {self.t_shear:g}")

    def derived(self) -> dict[str, Any]:
        out = super().derived()
        # the stage starts when the settling ends and slows to U_sp after the pre-shear, at
        # whole steps, as the deck's clock (step dt) reads them
        out["t_stage0"] = out["settle_steps"] * self.dt
        out["t_stage1"] = (out["settle_steps"] + (self.steps(self.t_pre) if self.t_pre > 0 else 0)) * self.dt
        return out

    def x_stage(self, t):
        """The stage's displacement at time t, as the deck computes it."""
        d = self.derived()
        t0, t1 = d["t_stage0"], d["t_stage1"]
        return self.U_pre * (np.clip(t, t0, t1) - t0) + self.U_sp * np.maximum(np.asarray(t) - t1, 0.0)


@dataclass(frozen=True)
class Chute(Walls):
    """The chute of Fig. 1(c): no top wall, a free surface; the incline set by tilting gravity
    to the angle theta from -y, so that the grains flow along +x.

    After settling under vertical gravity, the angle is theta for t_hold, then changes linearly
    to theta_end over t_ramp and stays there until t_run is over. theta = theta_end is a run
    at a fixed angle; theta < theta_end a slow raise (theta_m); theta > theta_end a lowering
    from a flowing state (theta_r).
    """

    geometry: ClassVar[str] = "chute"
    name_keys: ClassVar[tuple[str, ...]] = ("e", "d_w", "theta", "theta_end")
    # gravity is vertical until the settling ends, whatever the angles
    PROTOCOL: ClassVar[dict[str, Any]] = {"theta": 0.0, "theta_end": 0.0, "t_hold": 0.0, "t_ramp": 0.0, "t_run": 0.0}
    packing_keys: ClassVar[tuple[str, ...]] = ("N",)

    theta: float = _f(15.0, "incline angle during the hold", lo=0.0, hi=90.0, hi_open=True, unit="degrees")
    theta_end: float = _f(15.0, "incline angle at the end of the ramp", lo=0.0, hi=90.0, hi_open=True,
                          unit="degrees")
    t_hold: float = _f(0.0, "time at theta before the ramp", lo=0.0, unit="(d/g)^1/2")
    t_ramp: float = _f(0.0, "duration of the ramp from theta to theta_end", lo=0.0, unit="(d/g)^1/2")
    t_run: float = _f(100.0, "time after the settling: hold, ramp and what follows (0: settle only)", lo=0.0,
                      unit="(d/g)^1/2")

    def __post_init__(self):
        super().__post_init__()
        if self.t_hold + self.t_ramp > self.t_run:
            raise ParamError(f"t_hold + t_ramp = {self.t_hold + self.t_ramp:g} is not allowed: the hold and the "
                             f"ramp must fit in t_run = {self.t_run:g}")
        if self.t_ramp == 0 and self.theta != self.theta_end:
            raise ParamError(f"theta = {self.theta:g} and theta_end = {self.theta_end:g} differ, so t_ramp must be > 0")

    def derived(self) -> dict[str, Any]:
        out = super().derived()
        settle = out["settle_steps"]
        hold = self.steps(self.t_hold) if self.t_hold > 0 else 0
        ramp = self.steps(self.t_ramp) if self.t_ramp > 0 else 0
        # the clock of the angle, in whole steps as the deck reads them (v_t = step dt)
        out.update(run_steps=self.steps(self.t_run) if self.t_run > 0 else 0, t_tilt0=settle * self.dt, t_ramp0=(settle + hold) * self.dt,
                   t_ramp1=(settle + hold + ramp) * self.dt,
                   ramp_rate=(self.theta_end - self.theta) / (ramp * self.dt) if ramp else 0.0)
        return out

    def angle(self, t):
        """The incline angle (degrees) at time t, as the deck computes it."""
        d = self.derived()
        t = np.asarray(t, float)
        ramp = self.theta + d["ramp_rate"] * (np.clip(t, d["t_ramp0"], d["t_ramp1"]) - d["t_ramp0"])
        return np.where(t > d["t_tilt0"], ramp, 0.0)


GEOMETRIES: dict[str, type[Params]] = {cls.geometry: cls for cls in (Collision, Couette, StickSlip, Chute)}


def geometry_class(name: str) -> type[Params]:
    if name not in GEOMETRIES:
        near = difflib.get_close_matches(str(name), GEOMETRIES, n=1)
        hint = f" Did you mean {near[0]!r}?" if near else ""
        raise ParamError(f"unknown geometry {name!r}.{hint} Allowed: {', '.join(GEOMETRIES)}")
    return GEOMETRIES[name]


def parse_sets(pairs: list[str]) -> dict[str, str]:
    """``["U=10", "e=0.92"]`` to a dict, refusing anything that is not KEY=VALUE."""
    out = {}
    for pair in pairs:
        key, sep, value = pair.partition("=")
        if not sep or not key.strip():
            raise ParamError(f"--set {pair!r} is not KEY=VALUE")
        out[key.strip()] = value.strip()
    return out
