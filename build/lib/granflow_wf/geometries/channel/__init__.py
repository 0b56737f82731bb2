"""A vertical channel (Poiseuille) flow, not in the paper: the worked example of adding a geometry
(docs/extending.md)."""
from .params import Channel

__all__ = ["Channel"]
