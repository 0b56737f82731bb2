"""The Couette cell of Fig. 1(a,b): a fixed bottom wall, a top wall at U under the load P_ext."""
from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any, ClassVar

from ..params import Cell, _f


@dataclass(frozen=True)
class Couette(Cell):
    """The Couette cell of Fig. 1(a,b): the top wall moves at U x-hat exactly."""

    geometry: ClassVar[str] = "couette"
    name_keys: ClassVar[tuple[str, ...]] = ("e", "P_ext", "U")
    PROTOCOL: ClassVar[dict[str, Any]] = {"U": 0.0, "U_pre": 0.0, "t_pre": 0.0, "t_shear": 0.0}
    packing_keys: ClassVar[tuple[str, ...]] = ("d_w", "N")
    OUTPUTS: ClassVar[tuple[str, ...]] = ("profiles.csv", "profiles_paper.csv", "summary.json")

    U: float = _f(10.0, "velocity of the top wall along x", lo=0.0, unit="(gd)^1/2")

    def context(self) -> dict[str, Any]:
        from ..render import Token

        return dict(drive=dict(group=Token("top"), U=self.U))  # the body the shear moves, and at what speed

    @classmethod
    def analyze(cls, run) -> dict:
        """Profiles (exact and the paper's smoothed bins) after the automatically detected
        steady state, and the boundary numbers with errors (``analysis.couette``)."""
        from ..analysis import couette

        return couette.write(run)

    @classmethod
    def headline(cls, s: dict) -> str:
        def show(key):
            v = s.get(key)
            if not v or v["value"] is None or not math.isfinite(v["value"]):
                return f"{key} = none"
            err = "" if v["error"] is None or not math.isfinite(v["error"]) else f" ± {v['error']:.2g}"
            return f"{key} = {v['value']:.4g}{err}"

        line = f"steady from t = {s['t_steady']:.1f} (d/g)^1/2; " + "; ".join(
            show(k) for k in ("gamma_c", "y_b", "flowing_layers", "h", "dilatancy", "Pxy_top", "P_xy_b", "P_yy_b"))
        line += " (gamma_c in (g/d)^1/2, y_b and h in d, stresses in mg/d)"
        # why a number may be missing, or not mean what it says: the walls, and the steady state
        from ..analysis.couette import bottom_holds, top_grips

        notes = [f"the bottom wall lets the static assembly slide (V_static = {s['V_static']['value']:.2f} (gd)^1/2)"
                 if not bottom_holds(s["V_static"]["value"], s["U"]) else "",
                 f"the top wall slips over the grains (top_slip = {s['top_slip']['value']:.2f} (gd)^1/2)"
                 if not top_grips(s["top_slip"]["value"], s["U"]) else "",
                 "" if (s.get("stationarity") or {}).get("steady", True) else
                 "not steady: " + ", ".join(f"{k} drifts by {v['drift']:+.0%}" for k, v in s["stationarity"].items()
                                            if isinstance(v, dict) and not v["steady"])]
        notes = [n for n in notes if n]
        return line + ("\nnote: " + "; ".join(notes) if notes else "")
