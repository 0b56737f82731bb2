"""The stress profiles against momentum balance, an independent physical truth.

In a steady Couette flow, x momentum crosses every horizontal plane at the same rate, so the
exact (line-integral) P_xy(y) must equal the shear traction measured on the top wall at every
height. And P_yy(y) must carry the load on the top wall plus the weight of the grains above y.
On LAMMPS and on LIGGGHTS, whose contact dumps differ in how they are made.
Both are compared bin by bin, in combined standard errors from block averages, against the bound
that any bin exceeds by chance with 1% probability (stats.critical_z)."""
import numpy as np
import pytest
from conftest import MD_ENGINES

from granflow_wf import build, engine, geometries, model, render
from granflow_wf.analysis import stats, wall
from granflow_wf.analysis.profiles import PlanarProfiles, inside_packing
from granflow_wf.rundir import RunDir

CELL = dict(N=150, L=15, U=5, t_settle=5, t_shear=20, t_dump=0.1)
T_STEADY = 5.0


@pytest.fixture(scope="module", params=MD_ENGINES)
def steady(request, tmp_path_factory):
    p = geometries.Couette.parse({**CELL, "engine": request.param})
    out = render.render(p, tmp_path_factory.mktemp("stress"))
    engine.run(out, screen=False)
    run = RunDir(out)
    u = run.universe()
    t0 = p.t_settle + T_STEADY
    start = int(np.searchsorted(run.frame_steps() * p.dt, t0))
    prof = PlanarProfiles(u, bin_width=0.5).run(start=start).results
    grains = u.select_atoms(f"type {build.GRAIN}")
    above = np.zeros(len(prof.y))
    for _ in u.trajectory[start:]:
        y = grains.positions[:, 1] + u.granflow_run.origin[1]
        above += (y[None, :] > prof.y[:, None]).sum(axis=1)
    weight_above = model.M * model.G * above / prof.n_frames / p.L
    return p, prof, wall.summary(run.series(), t0), weight_above


def _bound(profile_err, wall_err):
    """Each bin's bound: both errors from block averages, compared over every bin at once."""
    dof = stats.welch_dof(profile_err, stats.N_BLOCKS, wall_err, stats.N_BLOCKS)
    return np.array([stats.critical_z(len(profile_err), k) for k in dof])


def _inside(prof):
    return inside_packing(prof.nu)


def test_shear_stress_profile_equals_wall_traction(steady):
    p, prof, w, _ = steady
    ok = _inside(prof)
    assert ok.sum() >= 15
    mean, err = w["Pxy_top"]
    z = (prof.P_xy[ok] - mean) / np.hypot(prof.P_xy_err[ok], err)
    assert np.all(np.abs(z) < _bound(prof.P_xy_err[ok], err)), np.round(z, 2)


def test_normal_stress_profile_is_hydrostatic(steady):
    p, prof, w, weight_above = steady
    ok = _inside(prof)
    mean, err = w["Pyy_top"]
    z = (prof.P_yy[ok] - (mean + weight_above[ok])) / np.hypot(prof.P_yy_err[ok], err)
    assert np.all(np.abs(z) < _bound(prof.P_yy_err[ok], err)), np.round(z, 2)
    # and the load itself: the wall carries P_ext plus its own weight
    assert mean == pytest.approx(p.P_ext + p.M_w * model.G / p.L, abs=stats.critical_z(1) * err)


def test_both_binnings_carry_the_same_total_stress(steady):
    # per-grain halves in fine bins, smoothed, and the line integral spread each contact
    # differently along y, but summed over the cell both are the whole virial sum r f (and the
    # same kinetic sums): an identity, to rounding
    p, prof, w, _ = steady
    width = prof.y[1] - prof.y[0]
    fine = prof.paper.y[1] - prof.paper.y[0]
    for comp in ("xx", "yy", "xy"):
        exact = np.nansum(prof[f"P_{comp}_contact"]) * width
        paper = np.nansum(prof.paper[f"P_{comp}_contact"]) * fine
        assert paper == pytest.approx(exact, rel=1e-9), comp
