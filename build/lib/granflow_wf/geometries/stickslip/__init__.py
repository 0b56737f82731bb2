"""The stick-slip cell of Fig. 3: the Couette cell, its top wall pulled along x by a spring."""
from .params import StickSlip

__all__ = ["StickSlip"]
