"""The stick-slip cell of Fig. 3: the Couette cell, its top wall pulled along x by a spring."""
from __future__ import annotations

from dataclasses import dataclass
from typing import Any, ClassVar

import numpy as np

from ... import build, model
from ...params import Cell, _f
from ...tokens import Token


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
    OUTPUTS: ClassVar[dict[str, str]] = {"summary": "stickslip.json", "slips": "slips.csv"}

    e: float = _f(0.82, "coefficient of restitution e = e_n = e_s", lo=0.0, hi=1.0, lo_open=True, hi_open=True)
    P_ext: float = _f(21.0, "load per unit length on the top wall", lo=0.0, lo_open=True, unit="mg/d")
    k_sp: float = _f(20.0, "stiffness of the spring between stage and top wall (force per displacement "
                           "of the whole wall)", lo=0.0, lo_open=True, unit="mg/d")
    U_sp: float = _f(0.45, "velocity of the stage along x", lo=0.0, unit="(gd)^1/2")
    t_shear: float = _f(200.0, "driving time", lo=0.0, unit="(d/g)^1/2")
    t_sample: float = _f(0.05, "averaging window of each line of the wall time series", lo=0.0, lo_open=True,
                         unit="(d/g)^1/2")
    t_dump: float = _f(5.0, "interval between dumps of the grains", lo=0.0, lo_open=True, unit="(d/g)^1/2")

    def derived(self) -> dict[str, Any]:
        out = super().derived()
        # the stage starts when the settling ends and slows to U_sp after the pre-shear, at
        # whole steps, as the deck's clock (step dt) reads them
        out["t_stage0"] = out["settle_steps"] * self.dt
        out["t_stage1"] = out["pre_steps"] * self.dt
        return out

    def configuration(self):
        return super().configuration().with_stage()

    def species(self) -> dict[int, dict]:
        # the stage is a point the spring is tied to: it touches nothing, and its mass is unused
        return {**super().species(), build.STAGE: dict(name="stage", d=model.D, m=model.M, motion="stage")}

    def context(self) -> dict[str, Any]:
        return dict(drive=dict(group=Token("stage"), U=self.U_sp))  # the shear moves the stage

    def x_stage(self, t):
        """The stage's displacement at time t: at rest, then U_pre, then U_sp, as the deck sets it."""
        d = self.derived()
        t0, t1 = d["t_stage0"], d["t_stage1"]
        return self.U_pre * (np.clip(t, t0, t1) - t0) + self.U_sp * np.maximum(np.asarray(t) - t1, 0.0)
