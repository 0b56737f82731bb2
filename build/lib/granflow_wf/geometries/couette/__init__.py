"""The Couette cell of Fig. 1(a,b): a fixed bottom wall, a top wall at U under the load P_ext;
its analysis (Fig. 4: profiles, the phase boundary), the rheology tables (Figs. 2, 5, mu(I)), its
figures and its rows against the paper."""
from .params import Couette

__all__ = ["Couette"]
