"""Two bodies that meet once: the verification geometry of Eq. (1) (its analysis: the contact)."""
from .params import Collision

__all__ = ["Collision"]
