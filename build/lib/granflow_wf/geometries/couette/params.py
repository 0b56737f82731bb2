"""The Couette cell of Fig. 1(a,b): a fixed bottom wall, a top wall at U under the load P_ext."""
from __future__ import annotations

from dataclasses import dataclass
from typing import Any, ClassVar

from ...params import Cell, ParamError, _f
from ...tokens import Token


@dataclass(frozen=True)
class Couette(Cell):
    """The Couette cell of Fig. 1(a,b): the top wall moves at U x-hat exactly."""

    geometry: ClassVar[str] = "couette"
    name_keys: ClassVar[tuple[str, ...]] = ("e", "P_ext", "U")
    REFERENCE: ClassVar[str | None] = "sheared slab"
    #: the stopping rule's fields, which act only on the shear: a run with the rule and one without
    #: share a packing, under the name it had before the rule existed (``identity``)
    RULE: ClassVar[dict[str, Any]] = {"sem_h": 0.0, "sem_Pxy": 0.0, "drift_Vx": 0.01, "t_check": 5.0}
    PROTOCOL: ClassVar[dict[str, Any]] = {"U": 0.0, "U_pre": 0.0, "t_pre": 0.0, "t_shear": 0.0, **RULE}
    packing_keys: ClassVar[tuple[str, ...]] = ("d_w", "N")
    OUTPUTS: ClassVar[dict[str, str]] = {"profiles": "profiles.csv", "profiles_paper": "profiles_paper.csv",
                                         "summary": "summary.json"}

    U: float = _f(10.0, "velocity of the top wall along x", lo=0.0, unit="(gd)^1/2")
    # the stopping rule (granflow_wf.stopping): t_shear becomes the cap
    sem_h: float = _f(0.0, "stopping rule: shear until the standard error of h over the steady state is at most "
                           "this, within t_shear (0: no target on h)", lo=0.0, unit="d")
    sem_Pxy: float = _f(0.0, "stopping rule: shear until the standard error of the top wall's P_xy over the steady "
                             "state is at most this, within t_shear (0: no target on P_xy)", lo=0.0, unit="mg/d")
    # the grains' mean V_x is the slowest observable (the flowing layers speed up long after h and
    # the wall stress have settled), and what the profiles of Fig. 4 average
    drift_Vx: float = _f(0.01, "stopping rule: the most that the grains' mean V_x may have drifted over the steady "
                               "state (at 99% confidence), as a fraction of U", lo=0.0, lo_open=True)
    t_check: float = _f(5.0, "stopping rule: the time between two of its checks, the first one t_check after the "
                             "pre-shear", lo=0.0, lo_open=True, unit="(d/g)^1/2")

    def __post_init__(self):
        super().__post_init__()
        if self.precision_targets() and self.engine != "lammps":
            raise ParamError(f"sem_h = {self.sem_h:g}, sem_Pxy = {self.sem_Pxy:g} is not allowed with engine = "
                             f"{self.engine}: the stopping rule runs in granflow's LAMMPS runner, between the runs "
                             "of the lammps module; set both to 0 for a fixed t_shear")

    def identity(self) -> dict[str, Any]:
        out = super().identity()
        for k in self.RULE:
            out.pop(k)
        return out

    def precision_targets(self) -> dict[str, float]:
        return {c: t for c, t in (("h", self.sem_h), ("Pxy_top", self.sem_Pxy)) if t > 0}

    def steady_series(self) -> dict[str, float | None]:
        # h and P_xy: no drift is seen. A bound on their drift as tight as their target errors
        # would need a steady state tens of times longer than the errors do: at 99% the most a
        # series can have drifted is about 15 standard errors of its mean. Vx, the grains' mean x
        # velocity, which a deck with the rule writes: within drift_Vx of U
        return {"h": None, "Pxy_top": None, "Vx": self.drift_Vx * self.U}

    def derived(self) -> dict[str, Any]:
        out = super().derived()
        if self.precision_targets():
            # checks at whole windows of the series, so that each judges whole lines
            out["check_steps"] = out["sample_steps"] * max(1, round(self.t_check / self.t_sample))
            out["first_check"] = min(out["pre_steps"] + out["check_steps"], out["settle_steps"] + out["shear_steps"])
        return out

    def context(self) -> dict[str, Any]:
        return dict(drive=dict(group=Token("top"), U=self.U))  # the body the shear moves, and at what speed
