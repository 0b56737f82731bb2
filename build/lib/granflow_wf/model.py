"""The contact model of Thompson & Grest, PRL 67, 1751 (1991), Eq. (1), and nothing else.

Units: grain diameter d, grain mass m and gravity g are 1 (LAMMPS ``units lj``); time is
(d/g)^1/2, force mg, a 2D stress mg/d.

Eq. (1) for two disks i, j that overlap by delta = (d_i + d_j)/2 - r_ij:

    F_ij = {k_n delta - gamma_n (m/2) (rdot_ij . n)} n + {min(-gamma_s (m/2) v_rel, mu |F . n|)} s

The normal part is a damped spring of reduced mass m/2, so a collision lasts half a period of

    omega = (2 k_n / m - gamma_n^2 / 4)^1/2,   t_col = pi / omega,

and the normal velocity comes out scaled by e_n = exp(-gamma_n t_col / 2). (The scanned text of
the paper prints the exponent of t_col as +1/2; dimensions and the paper's own pairs of numbers
require -1/2.) The tangential part uses gamma_s = gamma_n / 2, which makes e_s = e_n.

This module is the one place where a physical constant of the model is written down.
"""
from __future__ import annotations

import math

import numpy as np

#: grain diameter, mass and gravity: the units of the study
D = 1.0
M = 1.0
G = 1.0
#: the grains' material density: a disk's mass over its area (the inertial number's rho)
RHO_GRAIN = M / (math.pi * D**2 / 4)

#: normal stiffness k_n, mg/d (paper)
K_N = 2.0e5
#: Coulomb friction coefficient mu (paper)
MU = 0.5
#: time step of the paper's Gear integrator, (d/g)^1/2
DT_PAPER = 1.12e-4
#: the paper's damping constants gamma_n, (g/d)^1/2, and the restitution it quotes for each
PAPER_GAMMA_N = {0.92: 33.5, 0.82: 80.5}
#: a time step that leaves fewer steps than this per collision is refused
MIN_STEPS_PER_COLLISION = 10


def reduced_mass(m: float = M) -> float:
    """Eq. (1) writes m/2 in the damping of every contact, grain-wall contacts included."""
    return m / 2.0


def grain_mass(d, m: float = M, d_ref: float = D):
    """A disk's mass scales with its area: m (d/d_ref)^2."""
    return m * (d / d_ref) ** 2


def pair_reduced_mass(m_i, m_j=None):
    """The reduced mass of a contact: m_i m_j/(m_i + m_j) between two grains, m_i against a
    wall (``m_j`` None: a rigid wall does not recoil)."""
    return m_i if m_j is None else m_i * m_j / (m_i + m_j)


def contact_mass(m_i, m_j=None, m: float = M):
    """The mass in Eq. (1)'s damping, generalised to grains of unequal mass so that every
    contact of a kind keeps the restitution the paper's contact of that kind has.

    The damping is gamma_n (m/2) s_ij with s_ij = (mu_ij / mu_ij^0)^1/2: mu_ij is the contact's
    reduced mass (``pair_reduced_mass``), mu_ij^0 the same contact's when every grain has mass
    m (m/2 between grains, m against a wall). A contact's restitution depends on its damping
    over its reduced mass and on (k_n / mu_ij)^1/2 only through their ratio, so it comes out
    the same for every pair: e between grains, e_wall against a wall. At equal masses m,
    s_ij = 1 and this is the paper's m/2 for every contact.
    """
    mu = pair_reduced_mass(m_i, m_j)
    mu_0 = m if m_j is None else reduced_mass(m)
    return reduced_mass(m) * np.sqrt(mu / mu_0)


def normal_collision(gamma_n: float, mu_r: float, k_n: float = K_N, m: float = M,
                     damping_mass: float | None = None) -> tuple[float, float]:
    """Duration and normal restitution of a head-on contact of reduced mass mu_r under Eq. (1).

    The overlap obeys mu_r delta'' = -k_n delta - gamma_n m_c delta', with m_c the contact's
    ``damping_mass`` (``contact_mass``; the paper's m/2 when every grain has mass m, by
    default). Two grains of mass m have mu_r = m/2, which gives the paper's t_col and e_n. A
    grain against an immovable wall has mu_r = m: it rebounds with a larger e (0.943 for
    gamma_n = 33.56), because the same damping acts on twice the reduced mass.
    """
    c = gamma_n * (reduced_mass(m) if damping_mass is None else damping_mass) / mu_r
    arg = k_n / mu_r - c * c / 4.0
    if arg <= 0.0:
        raise ValueError(f"gamma_n = {gamma_n} overdamps a contact of reduced mass {mu_r}")
    duration = math.pi / math.sqrt(arg)
    return duration, math.exp(-c * duration / 2.0)


def t_col(gamma_n: float, k_n: float = K_N, m: float = M) -> float:
    """Duration of a binary collision, t_col = pi (2 k_n/m - gamma_n^2/4)^-1/2."""
    return normal_collision(gamma_n, reduced_mass(m), k_n, m)[0]


def e_n(gamma_n: float, k_n: float = K_N, m: float = M) -> float:
    """Normal coefficient of restitution, e_n = exp(-gamma_n t_col / 2)."""
    return normal_collision(gamma_n, reduced_mass(m), k_n, m)[1]


def gamma_n(e: float, k_n: float = K_N, m: float = M) -> float:
    """Invert e_n(gamma_n) = e exactly.

    With a = -2 ln(e)/pi and omega_0^2 = 2 k_n/m, e = exp(-gamma pi / (2 omega)) gives
    gamma = a omega, omega^2 = omega_0^2 - gamma^2/4, so gamma = a omega_0 / (1 + a^2/4)^1/2.
    """
    if not 0.0 < e < 1.0:
        raise ValueError(f"e = {e} is outside (0, 1)")
    a = -2.0 * math.log(e) / math.pi
    return a * math.sqrt(2.0 * k_n / m) / math.sqrt(1.0 + a * a / 4.0)


def gamma_s(gamma_n_value: float) -> float:
    """Tangential damping: the paper sets gamma_n = 2 gamma_s so that e_s = e_n."""
    return gamma_n_value / 2.0


def e_s(gamma_s_value: float, t_col_value: float) -> float:
    """Tangential coefficient of restitution, e_s = exp(-gamma_s t_col)."""
    return math.exp(-gamma_s_value * t_col_value)


def max_time_step(gamma_n_value: float, k_n: float = K_N, m: float = M) -> float:
    """The largest time step accepted: t_col / MIN_STEPS_PER_COLLISION."""
    return t_col(gamma_n_value, k_n, m) / MIN_STEPS_PER_COLLISION


def disk_inertia(m: float = M, d: float = D) -> float:
    """Moment of inertia of a uniform disk, m d^2 / 8."""
    return m * d * d / 8.0


def contact(e: float, k_n: float = K_N, mu: float = MU, m: float = M, dt: float = DT_PAPER) -> dict:
    """Every coefficient of Eq. (1) for restitution e, and the collision it implies."""
    g_n = gamma_n(e, k_n, m)
    tc = t_col(g_n, k_n, m)
    g_s = gamma_s(g_n)
    return {
        "e": e,
        "k_n": k_n,
        "mu": mu,
        "gamma_n": g_n,
        "gamma_s": g_s,
        "t_col": tc,
        "e_n": e_n(g_n, k_n, m),
        "e_s": e_s(g_s, tc),
        "dt": dt,
        "steps_per_collision": tc / dt,
    }


def sliding_impulse_ratio(gamma_n: float, mu_r: float, k_n: float = K_N, m: float = M) -> float:
    """int |F.n| dt / int F.n dt over a head-on contact of reduced mass mu_r.

    A collision that slides throughout takes the tangential impulse mu int |F.n| dt. Near the end
    of the contact the damping term makes F.n attractive, so int |F.n| exceeds the normal
    impulse int F.n = mu_r (1 + e) v_n. The overlap is delta(t) = (v/w) e^(-b t) sin(w t), with
    b = gamma_n (m/2) / (2 mu_r); the ratio does not depend on v.
    """
    from scipy.integrate import quad
    from scipy.optimize import brentq

    duration, e = normal_collision(gamma_n, mu_r, k_n, m)
    w = math.pi / duration
    b = gamma_n * reduced_mass(m) / (2 * mu_r)

    def force(t):  # per unit incoming normal speed
        delta = math.exp(-b * t) * math.sin(w * t) / w
        rate = math.exp(-b * t) * (math.cos(w * t) - b / w * math.sin(w * t))
        return k_n * delta + gamma_n * reduced_mass(m) * rate

    # F.n is repulsive from the start and turns attractive once, late in the contact
    t_zero = brentq(force, duration / 2, duration)
    total = mu_r * (1 + e)
    pos, _ = quad(force, 0.0, t_zero)
    neg, _ = quad(force, t_zero, duration)
    return (pos - neg) / total
