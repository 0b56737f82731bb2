"""The chute of Fig. 1(c): grains on a fixed bottom wall, a free surface, gravity tilted by theta."""
from .params import Chute

__all__ = ["Chute"]
