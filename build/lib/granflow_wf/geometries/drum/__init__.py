"""A rotating drum, not in the paper: the second worked example of adding a geometry
(docs/extending.md), on the ``Grains`` base, with a wall that a clocked fix moves."""
from .params import Drum

__all__ = ["Drum"]
