"""Two bodies that meet once: the verification geometry of Eq. (1) (its analysis: the contact; its
verification: every engine against Eq. (1))."""
from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any, ClassVar

import numpy as np

from ... import build, model
from ...params import ParamError, Params, _f


@dataclass(frozen=True)
class Collision(Params):
    """Two bodies that meet once: a grain and a grain, or a grain and a fixed wall grain.

    Grain 1 (diameter d1) starts at (x1, y1) with velocity (vx1, vy1) and spin w1; the target,
    grain 2 (diameter d2), at (x2, y2) with (vx2, vy2) and w2. A grain's mass scales with its
    area, so unequal diameters test Eq. (1) for unequal pairs (``model.contact_mass``). A wall
    target is a wall grain of diameter d_w and mass m_w that is not integrated: it cannot move,
    as in the Couette walls. The verification geometry of Eq. (1).
    """

    geometry: ClassVar[str] = "collision"
    name_keys: ClassVar[tuple[str, ...]] = ("e",)
    REFERENCE: ClassVar[str | None] = "two bodies"
    #: a sample of both bodies every t_sample
    SERIES: ClassVar[tuple[str, ...]] = ("collision.dat",)

    target: str = _f("grain", "what grain 1 hits: another grain, or a fixed wall grain", choices=("grain", "wall"))
    d_w: float = _f(2.0, "diameter of a wall target", lo=0.0, lo_open=True, unit="d")
    m_w: float = _f(1.0, "mass of a wall target; a wall does not move, whatever its mass",
                    lo=0.0, lo_open=True, unit="m")
    d1: float = _f(model.D, "diameter of grain 1", lo=0.0, lo_open=True, unit="d")
    d2: float = _f(model.D, "diameter of a target grain", lo=0.0, lo_open=True, unit="d")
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
        gap = math.hypot(self.x2 - self.x1, self.y2 - self.y1) - self.contact_distance
        if gap < 0:
            raise ParamError(f"x1, y1, x2, y2: the two bodies start overlapping by {-gap:g} d; they must start apart")
        # Eq. (1)'s damping and LAMMPS's m_eff divide by the reduced mass of every pair of types,
        # a type with itself too: a mass, or a reduced mass, of 0 or inf would divide by zero
        bodies = [("d1", model.grain_mass(self.d1))]
        bodies.append(("d2", model.grain_mass(self.d2)) if self.target == "grain" else ("m_w", self.m_w))
        for key, m in bodies:
            if not (0.0 < m < math.inf and 0.0 < model.pair_reduced_mass(m, m) < math.inf):
                raise ParamError(f"{key} = {getattr(self, key)!r} is not allowed: it gives a body the mass {m:g}, and "
                                 f"two such bodies a reduced mass of {m * m / (m + m) if m > 0 else 0.0:g}; {key} must "
                                 "give a mass that a contact can divide by (a positive, finite reduced mass)")

    @property
    def target_diameter(self) -> float:
        return self.d2 if self.target == "grain" else self.d_w

    @property
    def contact_distance(self) -> float:
        return (self.d1 + self.target_diameter) / 2

    def configuration(self) -> build.Configuration:
        # a target grain is the third type, so that its mass can differ from grain 1's
        t2 = build.TOP_WALL if self.target == "grain" else build.FIXED_WALL
        d2 = self.target_diameter
        v2 = (self.vx2, self.vy2) if self.target == "grain" else (0.0, 0.0)
        w2 = self.w2 if self.target == "grain" else 0.0
        span = max(abs(self.x1), abs(self.x2), abs(self.y1), abs(self.y2)) + 2 * max(d2, self.d1) + 2.0
        return build.Configuration(
            box=(-span, span, -span, span),
            type=np.array([build.GRAIN, t2]),
            diameter=np.array([self.d1, d2]),
            x=np.array([[self.x1, self.y1], [self.x2, self.y2]]),
            v=np.array([[self.vx1, self.vy1], v2]),
            omega=np.array([self.w1, w2]),
            info={},
        )

    def species(self) -> dict[int, dict]:
        third = ("target grain", self.d2, model.grain_mass(self.d2), "free") if self.target == "grain" \
            else ("unused", model.D, model.M, "fixed")
        return build.species(("wall target", self.d_w, self.m_w), third, grain=self.d1)

    def derived(self) -> dict[str, Any]:
        out = super().derived()
        out["run_steps"] = self.steps(self.t_run)
        out["sample_steps"] = self.steps(self.t_sample)
        return out
