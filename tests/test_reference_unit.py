"""The reference engine's parts: the Gear integrator's order, and the neighbour search."""
import numpy as np
import pytest

from granflow_wf.reference.dem import ContactModel, Gear


def _oscillator_error(dt: float, damping: float) -> float:
    """Integrate q'' = -q - damping q' from q = 1 at rest over one period; return the error."""
    g = Gear(np.array([1.0]), np.array([0.0]), dt)

    def acc():
        return -g.q - damping * g.v

    g.set_acceleration(acc())
    n = round(2 * np.pi / dt)
    for _ in range(n):
        g.predict()
        g.correct(acc())
    t, b = n * dt, damping / 2
    w = np.sqrt(1 - b * b)
    return abs(g.q[0] - np.exp(-b * t) * (np.cos(w * t) + b / w * np.sin(w * t)))


def _order(damping: float) -> float:
    return np.log2(_oscillator_error(0.02, damping) / _oscillator_error(0.01, damping))


def test_gear_is_at_least_third_order_for_position_forces():
    # a force of the position alone: the error of the four-value Gear scheme falls at least as
    # dt^3 (for the harmonic oscillator it falls faster still)
    assert _order(0.0) >= 3.0


def test_gear_is_second_order_with_velocity_dependent_forces():
    # Eq. (1)'s damping depends on the velocity, which the corrector carries one order lower
    assert _order(0.5) >= 2.0


def test_neighbour_search_survives_coordinates_on_the_periodic_edge():
    x = np.array([[-1e-17, 1.0], [29.6, 1.0], [15.0, 1.0]])
    cm = ContactModel(np.ones(3), np.ones(3, bool), 30.0, 2e5, 30.0, 15.0, 0.5, np.ones(3))
    c = cm.forces(x, np.zeros((3, 2)), np.zeros(3))
    # the first two grains overlap by 0.6 across the periodic boundary: equal and opposite forces
    assert c.force[0, 0] == pytest.approx(-c.force[1, 0]) and c.force[0, 0] > 0
    assert c.force[2] == pytest.approx([0.0, 0.0])
