"""The chute of Fig. 1(c): grains on a fixed bottom wall, a free surface, gravity tilted by theta."""
from __future__ import annotations

from dataclasses import dataclass
from typing import Any, ClassVar

import numpy as np

from ... import build, model
from ...params import ParamError, Walls, _f

#: the surface layer (and the base layer) of the chute's series: the grains within this of the
#: highest grain (of the wall), two layers
SURFACE_LAYER = 2.0 * model.D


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
    #: per window: theta, the mean V_x of all grains, of the surface and of the base, the kinetic
    #: energy per grain, the height of the centre of mass, the grains' stress on the wall
    SERIES: ClassVar[tuple[str, ...]] = ("chute.dat",)
    OUTPUTS: ClassVar[dict[str, str]] = {"summary": "chute.json"}
    #: a fixed angle's profiles (a ramp has none)
    SOMETIMES: ClassVar[tuple[str, ...]] = ("chute_profiles.csv",)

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

    @property
    def protocol(self) -> str:
        """What the run measures, from the shape of its angle against time:

        - "raise": theta rises to theta_end (the static yield angle theta_m);
        - "fixed": the angle is fixed, or reached from a flowing start and then held for longer
          than it took to get there (steady flow, or a stop: theta_r from a bracket of angles);
        - "lower": theta falls to theta_end and the run ends soon after (theta_r as it goes).
        """
        if self.theta == self.theta_end or self.t_run - self.t_hold - self.t_ramp > self.t_hold + self.t_ramp:
            return "fixed"
        return "raise" if self.theta_end > self.theta else "lower"

    def configuration(self):
        return build.cell(self, top=False)

    def species(self) -> dict[int, dict]:
        return build.species(("bottom wall", self.d_w, model.M), ("unused", self.d_w, model.M, "fixed"),
                             grain=self.grain_sizes)

    def context(self) -> dict[str, Any]:
        return dict(surface=SURFACE_LAYER, pieces=self.angle_pieces())

    def derived(self) -> dict[str, Any]:
        out = super().derived()
        settle = out["settle_steps"]
        hold = self.steps(self.t_hold) if self.t_hold > 0 else 0
        ramp = self.steps(self.t_ramp) if self.t_ramp > 0 else 0
        # the clock of the angle, in whole steps as the deck reads them (v_t = step dt)
        out.update(run_steps=self.steps(self.t_run) if self.t_run > 0 else 0, t_tilt0=settle * self.dt,
                   t_ramp0=(settle + hold) * self.dt,
                   t_ramp1=(settle + hold + ramp) * self.dt,
                   ramp_rate=(self.theta_end - self.theta) / (ramp * self.dt) if ramp else 0.0)
        return out

    def angle_pieces(self) -> list[dict[str, Any]]:
        """The deck's runs, each with the step it runs up to and how it gives gravity its angle:
        the settling, then the pieces of the protocol. A constant piece carries its angle
        (``theta``); on the ramp ``theta`` is None and ``ramp`` true; elsewhere both are off and
        the deck evaluates its whole law.

        Gravity is evaluated at every step, and the law (two ternaries of the step) made the
        deck spend about 40% of its time in LAMMPS's variable parser (docs/benchmarks.md). So each
        piece gives gravity only what the law reduces to there: on the ramp its linear term;
        where the angle is constant, that angle (computed here as the law computes it: IEEE
        arithmetic is the same everywhere) and its sine and cosine, which the deck has the engine
        evaluate once (Python's sin differs from the engines' by one ulp at some angles,
        measured). The trajectory stays the law's to the last digit (tested). Every piece after
        the settling begins where the law is continuous: a run's forces at its first step are
        those its predecessor ended on. The tilt is not continuous, so the first step after the
        settling keeps the law (its forces at the settling's last step are the vertical ones)."""
        d = self.derived()
        settle, end = d["settle_steps"], d["settle_steps"] + d["run_steps"]
        hold_end, ramp_end = round(d["t_ramp0"] / self.dt), round(d["t_ramp1"] / self.dt)
        out = [dict(until=settle, theta=0.0, ramp=False)]
        for until, kind in ((settle + 1, "law"), (hold_end, "constant"), (ramp_end, "ramp"), (end, "constant")):
            until = min(until, end)
            if until <= out[-1]["until"]:
                continue
            # a constant piece's angle: the law's at its last step
            theta = float(self.angle(until * self.dt)) if kind == "constant" else None
            piece = dict(until=until, theta=theta, ramp=kind == "ramp")
            if (out[-1]["theta"], out[-1]["ramp"]) == (theta, piece["ramp"]):
                out[-1]["until"] = until
            else:
                out.append(piece)
        return out

    def angle(self, t):
        """The incline angle (degrees) at time t, as the deck computes it."""
        d = self.derived()
        t = np.asarray(t, float)
        ramp = self.theta + d["ramp_rate"] * (np.clip(t, d["t_ramp0"], d["t_ramp1"]) - d["t_ramp0"])
        return np.where(t > d["t_tilt0"], ramp, 0.0)
