"""Cross-check (a) and (b): binary collisions on the reference DEM (Gear) and on LAMMPS
(velocity Verlet), against each other and against the analytic solution of Eq. (1)."""
import numpy as np
import pytest

from granflow_wf import model
from granflow_wf.geometries.collision import verification

# the bounds: engines agree on post-collision velocities and spins to 1e-3 of the
# collision's speed scale; e within 1% and the contact time within 2% of the analytic values
ENGINE_TOL, E_TOL, T_TOL = 1e-3, 0.01, 0.02
# Eq. (1)'s damping force does not vanish at first touch (it is gamma_n (m/2) v_n there), so
# where in a time step a contact begins moves the outcome by up to ~gamma_n dt / (1 + e): 2e-3
# at e = 0.92 and 5e-3 at e = 0.82 with the paper's dt, for Gear and Verlet alike and with
# different signs. The engines are compared where that is below ENGINE_TOL: at dt/8.
RESOLVED = dict(dt=model.DT_PAPER / 8, t_sample=model.DT_PAPER / 8)
# a sliding collision: the line of centres turns by about v_t t_col / d = 2e-3 rad while in
# contact, which mixes that fraction of the normal impulse into the tangential one
SLIDE_TOL = 0.01

GRAIN_CASES, WALL_CASES, WALL = verification.GRAIN_CASES, verification.WALL_CASES, verification.WALL


def _assert_engines_agree(lmp, ref, d2):
    assert verification.engine_difference(lmp, ref, d2) <= ENGINE_TOL


def _both(run_collision, **settings):
    p, lmp = run_collision("lammps", **settings)
    _, ref = run_collision("reference", **settings)
    return p, lmp, ref


@pytest.mark.parametrize("e", [0.92, 0.82])
@pytest.mark.parametrize("case", GRAIN_CASES)
def test_grain_grain_engines_agree(run_collision, e, case):
    _, lmp, ref = _both(run_collision, e=e, **GRAIN_CASES[case], **RESOLVED)
    _assert_engines_agree(lmp, ref, model.D)


@pytest.mark.parametrize("e", [0.92, 0.82])
@pytest.mark.parametrize("case", WALL_CASES)
def test_grain_wall_engines_agree(run_collision, e, case):
    p, lmp, ref = _both(run_collision, e=e, **WALL, **WALL_CASES[case], **RESOLVED)
    _assert_engines_agree(lmp, ref, p.d_w)


@pytest.mark.parametrize("e", [0.92, 0.82])
@pytest.mark.parametrize("target", ["grain", "wall"])
def test_head_on_at_paper_dt_against_analytic(run_collision, e, target):
    settings = dict(WALL, **WALL_CASES["head-on"]) if target == "wall" else {}
    p, lmp, ref = _both(run_collision, e=e, **settings)
    duration, e_exact = model.normal_collision(p.gamma_n, model.M if target == "wall" else model.reduced_mass())
    for c in (lmp, ref):
        assert c["e"] == pytest.approx(e_exact, rel=E_TOL)
        assert c["duration"] == pytest.approx(duration, rel=T_TOL)


@pytest.mark.parametrize("e", [0.92, 0.82])
@pytest.mark.parametrize("target", ["grain", "wall"])
def test_sliding_impulse_against_analytic(run_collision, e, target):
    # slides throughout, so the tangential impulse is mu int|F.n|dt: its ratio to the normal
    # impulse is mu times the closed-form ratio of Eq. (1)'s damped contact
    wall = dict(target="wall", d_w=2.0, x1=-1.52, x2=0.0) if target == "wall" else {}
    mu_r = model.M if target == "wall" else model.reduced_mass()
    expected = model.MU * model.sliding_impulse_ratio(model.gamma_n(e), mu_r)
    for engine_name in ("lammps", "reference"):
        p, c = run_collision(engine_name, e=e, vx1=0.2, vy1=0.0, w1=40.0, t_run=0.3, **wall)
        n = c["n_in"] + c["n_out"]
        n /= np.linalg.norm(n)
        s = np.array([n[1], -n[0]])
        dv = c["v1_out"] - c["v1_in"]
        assert abs(dv @ s) / abs(dv @ n) == pytest.approx(expected, rel=SLIDE_TOL), engine_name
