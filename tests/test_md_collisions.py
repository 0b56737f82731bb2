"""Eq. (1) through the real MD engines, LAMMPS and LIGGGHTS: binary collisions against the
model's analytic numbers. Every test runs on both; none skips when LIGGGHTS is missing."""
import numpy as np
import pytest
from conftest import MD_ENGINES

from granflow_wf import geometries, model, params
from granflow_wf.geometries.collision import verification


@pytest.fixture(params=MD_ENGINES)
def collide(request, run_collision):
    """run_collision on each MD engine: (engine, params, contact)."""
    def _run(**settings):
        return (request.param, *run_collision(request.param, **settings))

    return _run


def torque_arm(engine, c, contact_distance):
    """The lever arm of grain 1's tangential force at each step of the contact. Eq. (1) and LAMMPS
    take the radius, LIGGGHTS the contact point's distance r - delta/2 (docs/liggghts-notes.md)."""
    s = c["during"]
    if engine == "lammps":
        return np.full(len(s), model.D / 2)
    overlap = contact_distance - np.hypot(s.x1 - s.x2, s.y1 - s.y2).to_numpy()
    return model.D / 2 - overlap / 2


# velocity Verlet at dt = t_col/44 resolves a collision to a few parts in 1e3: the issue asks
# for e within 1% and the contact time within 2% of the analytic values
E_TOL, T_TOL = 0.01, 0.02


@pytest.mark.parametrize("e", [0.92, 0.82])
def test_head_on_grains_restitution_and_duration(collide, e):
    _, p, c = collide(e=e)
    assert c["e"] == pytest.approx(e, rel=E_TOL)
    assert c["duration"] == pytest.approx(model.t_col(p.gamma_n), rel=T_TOL)
    # momentum is exchanged between equal masses: the total is kept
    np.testing.assert_allclose(c["v1_out"] + c["v2_out"], c["v1_in"] + c["v2_in"], atol=1e-12)


@pytest.mark.parametrize("e", [0.92, 0.82])
@pytest.mark.parametrize("m_w", [1.0, 2.5, 1000.0])
def test_grain_falling_on_wall_rebounds_with_eq1_restitution(collide, e, m_w):
    # the grain drops from rest 0.5 d above a fixed wall grain; whatever mass LAMMPS sees for the
    # wall grain (its m_eff), the deck compensates (LIGGGHTS's absolute damping needs none), so
    # Eq. (1)'s m/2 damping acts on a reduced mass m: e_wall = 0.943 / 0.869, not the
    # 0.889 / 0.753 of an uncompensated frozen wall
    _, p, c = collide(e=e, target="wall", d_w=2.0, m_w=m_w, g=1.0, x1=0.0, y1=2.0, x2=0.0, y2=0.0,
                         vx1=0.0, t_run=1.1)
    duration, e_wall = model.normal_collision(p.gamma_n, mu_r=model.M)
    assert c["e"] == pytest.approx(e_wall, rel=E_TOL)
    assert c["duration"] == pytest.approx(duration, rel=T_TOL)
    assert c["v2_out"] == pytest.approx([0.0, 0.0])  # the wall did not move


def _force_decomposition(c):
    """Normal and tangential parts of the force on grain 1, step by step, in the frame of the
    line of centres that LAMMPS used for that step."""
    s = c["during"]
    n = np.column_stack([s.x1 - s.x2, s.y1 - s.y2])
    n /= np.linalg.norm(n, axis=1)[:, None]
    f = np.column_stack([s.fx1, s.fy1])
    f_n = np.einsum("ij,ij->i", f, n)
    f_t = n[:, 0] * f[:, 1] - n[:, 1] * f[:, 0]  # n x F, the torque arm's cross product
    return f_n, f_t


def test_oblique_sliding_collision_is_capped_at_mu_fn(collide):
    # a grazing grain with a fast spin: the relative surface velocity is far above what the
    # viscous force can carry, so the tangential force sits on the Coulomb cap mu|F.n|
    _, p, c = collide(vx1=0.2, vy1=0.3, w1=40.0, t_run=0.3)
    f_n, f_t = _force_decomposition(c)
    assert np.abs(f_t) == pytest.approx(p.mu * np.abs(f_n), rel=1e-9)


def test_oblique_slow_collision_stays_below_the_cap(collide):
    # a fast, nearly head-on grain: at peak compression the viscous force is well below mu|F.n|
    _, p, c = collide(vx1=2.0, vy1=0.1, w1=0.0)
    f_n, f_t = _force_decomposition(c)
    peak = np.argmax(np.abs(f_n))
    assert np.abs(f_t[peak]) < 0.5 * p.mu * np.abs(f_n[peak])
    assert np.all(np.abs(f_t) <= p.mu * np.abs(f_n) * (1 + 1e-9))


def test_grain_mass_is_m_and_inertia_is_m_d2_over_8(collide):
    # velocity Verlet: v and omega change by the trapezoid sum of force and torque over the
    # steps, so Delta v = sum F dt / m and Delta omega = sum tau dt / I hold to rounding
    engine, p, c = collide(target="wall", d_w=2.0, x1=-1.52, y1=0.1, x2=0.0, vx1=1.0, vy1=0.5, w1=5.0)
    s = c["during"]
    dt = p.dt
    # include the free-flight samples on both sides, where the force is zero
    fx = np.concatenate([[0.0], s.fx1.to_numpy(), [0.0]])
    fy = np.concatenate([[0.0], s.fy1.to_numpy(), [0.0]])
    impulse = np.array([np.sum(fx[1:] + fx[:-1]), np.sum(fy[1:] + fy[:-1])]) * dt / 2
    mass = impulse / (c["v1_out"] - c["v1_in"])
    np.testing.assert_allclose(mass, model.M, rtol=1e-9)

    f_n, f_t = _force_decomposition(c)
    torque = np.concatenate([[0.0], -torque_arm(engine, c, (model.D + p.d_w) / 2) * f_t, [0.0]])
    angular_impulse = np.sum(torque[1:] + torque[:-1]) * dt / 2
    inertia = angular_impulse / (c["w1_out"] - c["w1_in"])
    assert inertia == pytest.approx(model.disk_inertia(), rel=1e-9)


@pytest.mark.parametrize("e", [0.92, 0.82])
def test_normal_force_turns_attractive_at_the_end_as_eq1_says(collide, e):
    # Eq. (1) has no clip: once the overlap shrinks fast enough the damping term makes F.n
    # negative. Some LAMMPS sources clip it at zero ("if (ccel < 0.0) ccel = 0.0"), which would
    # raise e; the pinned wheel does not. Grain 1 comes from the left, so attraction is +x.
    _, p, c = collide(e=e)
    f_n = -c["during"].fx1.to_numpy()
    assert f_n[len(f_n) // 2] > 0 and f_n[-1] < 0


def test_tangential_history_option_runs_and_keeps_the_normal_restitution(run_collision):
    # not the paper's model (a tangential spring), offered as an option: the deck must run and
    # the normal part of Eq. (1) must be untouched by it
    p, c = run_collision(e=0.92, tangential="history")
    assert c["e"] == pytest.approx(0.92, rel=E_TOL)


def test_liggghts_refuses_the_tangential_history_option():
    # LIGGGHTS's "tangential history" is its own spring law, not gran/hooke/history's
    with pytest.raises(params.ParamError, match="tangential = 'history' is not allowed with engine = 'liggghts'"):
        geometries.Collision.parse(dict(tangential="history", engine="liggghts"))


CASES = [("grain", case, s) for case, s in verification.GRAIN_CASES.items()] + \
        [("wall", case, {**verification.WALL, **s}) for case, s in verification.WALL_CASES.items()]


@pytest.mark.parametrize("e", [0.92, 0.82])
@pytest.mark.parametrize("target, case, settings", CASES, ids=[f"{t}: {c}" for t, c, _ in CASES])
def test_liggghts_and_lammps_agree_collision_by_collision(run_collision, target, case, settings, e):
    # the same force law and the same integrator: head-on, where no torque acts, the two agree
    # to rounding; with a tangential force they differ only by LIGGGHTS's lever arm r - delta/2
    # (at most delta/2 = 0.16% of d at these speeds), which must stay below the 1e-3 of the speed
    # scale that the reference DEM is held to
    _, lmp = run_collision("lammps", e=e, **settings)
    _, lig = run_collision("liggghts", e=e, **settings)
    d2 = settings.get("d_w", 1.0) if target == "wall" else 1.0
    bound = 1e-12 if case == "head-on" else 1e-3
    assert verification.engine_difference(lmp, lig, d2) <= bound


#: grains of unequal size: the engines' own damping would change e with the pair's reduced mass
UNEQUAL = (0.5, 1.5)


@pytest.mark.parametrize("engine_name", MD_ENGINES + ["reference"])
@pytest.mark.parametrize("e", [0.92, 0.82])
def test_unequal_grains_collide_with_the_restitution_of_equal_ones(run_collision, engine_name, e):
    # Eq. (1) generalised with each pair's damping mass (model.contact_mass): a 0.5 d grain hits
    # a 1.5 d one (masses 0.25 and 2.25 m) head-on and rebounds with e, in the contact time of
    # its reduced mass. LAMMPS's m_eff damping left as it is would give e = 0.946 / 0.857
    d1, d2 = UNEQUAL
    gap = (d1 + d2) / 2 + 0.02
    p, c = run_collision(engine_name, e=e, d1=d1, d2=d2, x1=-gap / 2, x2=gap / 2)
    m1, m2 = model.grain_mass(d1), model.grain_mass(d2)
    mu = model.pair_reduced_mass(m1, m2)
    duration, e_exact = model.normal_collision(p.gamma_n, mu, damping_mass=model.contact_mass(m1, m2))
    assert e_exact == pytest.approx(e, rel=1e-12)
    _, e_meff = model.normal_collision(p.gamma_n, mu, damping_mass=mu)
    assert abs(e_meff / e - 1) > 2 * E_TOL  # the test tells the two apart
    assert c["e"] == pytest.approx(e, rel=E_TOL)
    assert c["duration"] == pytest.approx(duration, rel=T_TOL)
    np.testing.assert_allclose(m1 * c["v1_out"] + m2 * c["v2_out"], m1 * c["v1_in"] + m2 * c["v2_in"], atol=1e-12)


@pytest.mark.parametrize("engine_name", MD_ENGINES + ["reference"])
@pytest.mark.parametrize("d1", UNEQUAL)
def test_unequal_grains_rebound_from_a_wall_with_the_wall_restitution(run_collision, engine_name, d1):
    # a small and a large grain dropped on a fixed d_w = 2 wall grain of mass 2.5 m both rebound
    # with the e_wall of a unit grain (0.943 at e = 0.92)
    p, c = run_collision(engine_name, e=0.92, d1=d1, target="wall", d_w=2.0, m_w=2.5, g=1.0, x1=0.0,
                         y1=(d1 + 2.0) / 2 + 0.5, x2=0.0, y2=0.0, vx1=0.0, t_run=1.1)
    m1 = model.grain_mass(d1)
    duration, e_wall = model.normal_collision(p.gamma_n, m1, damping_mass=model.contact_mass(m1))
    assert e_wall == pytest.approx(model.normal_collision(p.gamma_n, model.M)[1], rel=1e-12)
    assert c["e"] == pytest.approx(e_wall, rel=E_TOL)
    assert c["duration"] == pytest.approx(duration, rel=T_TOL)
