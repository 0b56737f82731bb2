"""A short Couette run through each MD engine (LAMMPS, LIGGGHTS): the walls behave as the
paper's rigid walls, the top one at U exactly under the load."""
import numpy as np
import pandas as pd
import pytest
from conftest import MD_ENGINES, kill_after_restart, render_and_run, run_on_engine

from granflow_wf import build, engine, geometries, render, rundir
from granflow_wf.rundir import RunDir


def _frames(path):
    """Frames of a LAMMPS text dump as DataFrames (only what this test needs)."""
    lines = path.read_text().splitlines()
    frames, i = [], 0
    while i < len(lines):
        n = int(lines[i + 3])
        cols = lines[i + 8].split()[2:]
        rows = [line.split() for line in lines[i + 9:i + 9 + n]]
        frames.append(pd.DataFrame(rows, columns=cols).astype(float))
        i += 9 + n
    return frames


@pytest.fixture(scope="module", params=MD_ENGINES)
def couette_run(request, tmp_path_factory):
    p = geometries.Couette.parse({"N": 150, "L": 15, "U": 7.5, "t_settle": 1.0, "t_shear": 1.0, "t_dump": 0.1,
                              "engine": request.param})
    out = render.render(p, tmp_path_factory.mktemp("couette"))
    engine.run(out, screen=False)
    return p, out


def test_top_wall_is_rigid_and_moves_at_exactly_U(couette_run):
    p, out = couette_run
    frames = _frames(out / "dump.lammpstrj")
    assert len(frames) >= 10
    ref = None
    for f in frames:
        top = f[f.type == build.TOP_WALL].sort_values("id")
        assert (top.vx == p.U).all()  # exactly, not approximately
        assert np.ptp(top.vy) == 0.0  # the wall moves as one body in y too
        rel = np.column_stack([(top.x - top.x.iloc[0]) % p.L, top.y - top.y.iloc[0]])
        if ref is None:
            ref = rel
        np.testing.assert_allclose(rel, ref, atol=1e-9)
        bottom = f[f.type == build.FIXED_WALL]
        assert (bottom.vx == 0).all() and (bottom.vy == 0).all()


def test_wall_series_shows_the_prescribed_motion(couette_run):
    p, out = couette_run
    a = np.loadtxt(out / "wall.dat")
    t, x_w = a[:, 1], a[:, 6]
    shear = t > p.t_settle + p.t_sample
    # X_w grows at U during shear (each line a window mean, so compare slopes)
    slope = np.polyfit(t[shear], x_w[shear], 1)[0]
    assert slope == pytest.approx(p.U, rel=1e-6)
    assert (RunDir(out).is_done())


def test_dumps_are_irregular_and_contacts_come_with_them(couette_run):
    # evenly spaced snapshots would lock onto the period at which the top wall's grains pass
    p, out = couette_run


    lines = (out / "dump.lammpstrj").read_text().splitlines()
    steps = [int(lines[i + 1]) for i, line in enumerate(lines) if line == "ITEM: TIMESTEP"]
    assert steps == sorted(rundir.read_contacts(out / rundir.CONTACTS))
    gaps = np.diff(steps)
    every = p.steps(p.t_dump)
    assert len(set(gaps)) > len(gaps) // 2  # no fixed spacing
    # one dump in each interval of t_dump once the shear has started, at the steps that the
    # Python rule (which the reference engine follows, and a resumed run repeats) gives
    k = np.array(steps) // every
    assert (np.diff(k) == 1).all()
    expected = [render.next_dump(p.derived()["settle_steps"], every)]
    while len(expected) < len(steps):
        expected.append(render.next_dump(expected[-1], every))
    assert steps == expected


# settle 0.5, pre-shear at U_pre = 5 until 6.5, then U = 0.5; restarts every 0.5
PRE = dict(N=150, L=15, U=0.5, U_pre=5, t_pre=6, t_settle=0.5, t_shear=7.5, t_sample=0.05, t_dump=0.5, t_restart=0.5)


def _wall_speeds(p, series):
    """The top wall's mean velocity along x in the pre-shear and after it, from X_w."""
    d = p.derived()
    t_pre_end = d["pre_steps"] * p.dt
    def speed(a, b):
        s = series[(series.t > a) & (series.t < b)]
        return np.polyfit(s.t, s.X_w, 1)[0]
    return speed(p.t_settle + 0.1, t_pre_end - 0.1), speed(t_pre_end + 0.1, p.t_settle + p.t_shear)


@pytest.fixture(scope="module", params=MD_ENGINES)
def pre_sheared(request, tmp_path_factory):
    return run_on_engine(request, tmp_path_factory, geometries.Couette, PRE, "pre")


def test_a_pre_shear_drives_the_top_wall_at_U_pre_then_at_U(pre_sheared):
    p, out = pre_sheared
    series = RunDir(out).series()
    pre, after = _wall_speeds(p, series)
    assert pre == pytest.approx(p.U_pre, rel=1e-6) and after == pytest.approx(p.U, rel=1e-6)
    settle = series[series.t < p.t_settle - 0.05]
    assert np.abs(settle.X_w).max() < 1e-9  # at rest while the packing settles
    # the analysis averages frames only: none is taken in the pre-shear
    steps = [int(ts.data["step"]) for ts in RunDir(out).universe().trajectory]
    assert steps and min(steps) > p.derived()["pre_steps"]


def test_a_run_killed_in_its_pre_shear_resumes_it(tmp_path):
    # the paper's cell: slow enough that the engine checksums each restart file as it goes
    p = geometries.Couette.parse({**PRE, "N": 750, "L": 30})
    whole = render_and_run(p, tmp_path / "whole")
    out = render.render(p, tmp_path / "killed")
    # restart.b is whole once restart.a has followed it, at t = 1.5: the kill comes well before
    # the pre-shear ends at 6.5
    step = kill_after_restart(out, "restart.b").step
    d = p.derived()
    assert d["settle_steps"] < step < d["pre_steps"], "the resume point is not inside the pre-shear"
    engine.run(out, screen=False)
    series, reference = RunDir(out).series(), RunDir(whole).series()
    np.testing.assert_array_equal(series.step, reference.step)
    pre, after = _wall_speeds(p, series)
    assert pre == pytest.approx(p.U_pre, rel=1e-6) and after == pytest.approx(p.U, rel=1e-6)
    np.testing.assert_allclose(series.X_w, reference.X_w, atol=1e-9)
