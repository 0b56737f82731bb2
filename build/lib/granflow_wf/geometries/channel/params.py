"""A vertical channel (Poiseuille) flow: grains fall along the periodic x under gravity between two
rigid walls of frozen grains, at y = 0 and y = H.

Not in the paper: the example of a geometry added the way docs/extending.md tells, with this
folder and config entries, and no other file changed.

In a steady flow nothing accelerates, so the two walls together carry the grains' whole weight
along x: P_xy on the bottom wall plus P_xy on the top wall equals N m g / L. ``analyze`` tests
that, and gives the velocity profile across the channel and the stress profiles, which carry
the same momentum balance plane by plane.
"""
from __future__ import annotations

from dataclasses import dataclass
from typing import Any, ClassVar

from ... import build, model
from ...params import ParamError, Walls, _f


@dataclass(frozen=True)
class Channel(Walls):
    """A vertical channel: gravity along the periodic x between two fixed rough walls H apart."""

    geometry: ClassVar[str] = "channel"
    name_keys: ClassVar[tuple[str, ...]] = ("e", "H")
    # the grains rest between the walls, without gravity, before the flow: runs that differ in
    # the flow's length alone share that packing
    PROTOCOL: ClassVar[dict[str, Any]] = {"t_run": 0.0}
    packing_keys: ClassVar[tuple[str, ...]] = ("N",)
    #: per window: the grains' mean V_x and kinetic energy, and their stresses on both walls
    SERIES: ClassVar[tuple[str, ...]] = ("channel.dat",)
    OUTPUTS: ClassVar[dict[str, str]] = {"summary": "channel.json", "profiles": "channel_profiles.csv",
                                         "figure": "channel.png"}

    H: float = _f(40.0, "spacing of the two walls' centre lines", lo=0.0, lo_open=True, unit="d")
    t_settle: float = _f(1.0, "rest between the walls, without gravity, before the flow", lo=0.0,
                         unit="(d/g)^1/2")
    t_run: float = _f(50.0, "time with gravity along x (0: rest only)", lo=0.0, unit="(d/g)^1/2")

    def __post_init__(self):
        super().__post_init__()
        packed = build.cell(self, top=True).info["y_top0"]
        if self.H < packed:
            raise ParamError(f"H = {self.H:g} is not allowed: the {self.N} grains' triangular array needs the "
                             f"walls at least {packed:.3g} d apart (N = {self.N}, L = {self.L:g}, d_w = {self.d_w:g})")

    def configuration(self) -> build.Configuration:
        """The packed cell (build.cell), its top wall moved up to y = H: the grains start as a
        crystal on the bottom wall and spread across the channel as they fall."""
        c = build.cell(self, top=True)
        c.x[c.type == build.TOP_WALL, 1] = self.H
        c.info.update(y_top0=self.H, y_max=self.H + self.d_w)
        c.box = (c.box[0], c.box[1], c.box[2], self.H + self.d_w)
        return c

    def species(self) -> dict[int, dict]:
        return build.species(("bottom wall", self.d_w, model.M), ("top wall", self.d_w, model.M, "fixed"),
                             grain=self.grain_sizes)

    def derived(self) -> dict[str, Any]:
        out = super().derived()
        out.update(run_steps=self.steps(self.t_run) if self.t_run > 0 else 0, t_flow0=out["settle_steps"] * self.dt)
        return out
