"""The rotating drum, the second geometry that docs/extending.md adds: the torque balance about its
axis, its ring turned rigidly at the prescribed angle, the angle that a resumed run and a run
from the shared packing give it (its fix move is clocked), and bad input (that it lives in its
own folder: tests/test_layout.py)."""
import math

import numpy as np
import pytest
from conftest import MD_ENGINES, kill_after_restart, run_on_engine

from granflow_wf import cli, engine, geometries, render
from granflow_wf.analysis import stats
from granflow_wf.params import ParamError
from granflow_wf.rundir import RunDir

# a small drum that turns fast (Fr = 0.08): steady within 15 (d/g)^1/2 of the start of the turn
# (measured: MSER on the grains' centre-of-mass angle), 15 more to average. The first restart
# files come at 5 and 10, after the settling, so a kill after restart.a resumes a turning drum
DRUM = dict(N=80, R=8, omega=0.1, t_settle=6, t_run=30, t_dump=0.2, t_restart=5)


@pytest.fixture(scope="module", params=MD_ENGINES)
def drum(request, tmp_path_factory):
    p, out = run_on_engine(request, tmp_path_factory, geometries.Drum, DRUM, "drum")
    assert cli.main(["analyze", str(out)]) == 0
    return p, RunDir(out)


def test_the_torques_about_the_axis_balance(drum):
    # Newton's law about the axis, dL_z/dt = (the drum's torque on the grains) + (gravity's),
    # block by block: the residual's mean over the 10 blocks is zero within its error from their
    # spread, Student's t with 9 degrees of freedom (10 blocks, one mean). And in steady rotation
    # L_z does not grow: the two torques cancel on average. Two comparisons, 1% in all.
    p, run = drum
    s = run.summary()
    bound = stats.critical_z(2, dof=s["blocks"] - 1)
    assert s["balance_dof"] == s["blocks"] - 1 == stats.N_BLOCKS - 1
    assert abs(s["balance"]) <= bound * s["balance_err"], s
    assert abs(s["sum"]) <= bound * s["sum_err"], s
    # the drum carries the pile up the way its bottom moves: both torques are far from zero
    assert s["T_drum_on_grains"] * p.omega > 0 and s["T_gravity"] * p.omega < 0
    assert abs(s["T_drum_on_grains"]) > bound * s["T_drum_on_grains_err"]


def test_the_surface_rises_the_way_the_drum_turns(drum):
    # the pile is dragged up on the side to which the bottom moves: a positive angle, beyond its
    # error, by both estimators
    p, run = drum
    s = run.summary()
    z = stats.critical_z(2, dof=stats.N_BLOCKS - 1)
    assert s["angle"] > z * s["angle_block_err"], s
    assert s["angle_principal"] > z * s["angle_principal_err"], s


def _ring_frames(run):
    """The wall grains' ids and positions in every frame of the dump, read at the dump's full
    precision (MDAnalysis keeps float32), with the steps."""
    steps, frames = [], []
    with open(run / "dump.lammpstrj") as f:
        lines = f.read().splitlines()
    k = 0
    while k < len(lines):
        step, n = int(lines[k + 1]), int(lines[k + 3])
        columns = lines[k + 8].split()[2:]
        a = np.array([line.split() for line in lines[k + 9:k + 9 + n]], float)
        ring = a[a[:, columns.index("type")] == 2]
        frames.append(ring[:, [columns.index("id"), columns.index("x"), columns.index("y")]])
        steps.append(step)
        k += 9 + n
    return np.array(steps), frames


def test_the_ring_turns_rigidly_on_its_circle_at_the_prescribed_angle(drum):
    # every wall grain k of n sits at R (cos, sin)(2 pi (k - 1)/n + omega (t - t_turn0)) in every
    # frame: fix move turns the ring as one rigid body, at omega, from the end of the settling.
    # The dump writes 12 significant digits: within two units of the last of them at R
    p, run = drum
    d = run.derived
    steps, frames = _ring_frames(run)
    assert steps[0] >= d["settle_steps"] and len(steps) > 100  # the dumps begin with the turn
    tolerance = 2 * p.R * 10.0**-11
    for step, ring in zip(steps, frames, strict=True):
        assert len(ring) == d["n_wall"]
        turn = p.omega * (step - d["settle_steps"]) * p.dt
        start = 2 * math.pi * (ring[:, 0] - 1) / d["n_wall"]
        assert np.abs(ring[:, 1] - p.R * np.cos(start + turn)).max() <= tolerance, step
        assert np.abs(ring[:, 2] - p.R * np.sin(start + turn)).max() <= tolerance, step
    # and the series' angle, measured from wall grain 1, is the prescribed one, to the 10
    # significant digits that LAMMPS's series writes of it and of t
    assert run.summary()["drum_angle_deviation"] <= 10.0**-9 * p.omega * (p.t_settle + p.t_run)


def _same_angle(theirs, mine):
    # the series writes 10 significant digits on LAMMPS (15 on LIGGGHTS): equal to one unit of
    # the tenth
    a, b = theirs.theta.to_numpy(), mine.theta.to_numpy()
    assert np.array_equal(theirs.step.to_numpy(), mine.step.to_numpy())
    assert np.abs(a - b).max() <= 10.0**-9 * np.abs(a).max(), np.abs(a - b).max()


@pytest.mark.parametrize("restart, turning", [("restart.a", False), ("restart.b", True)])
def test_a_killed_run_resumes_with_the_drum_at_the_uninterrupted_angle(drum, tmp_path, restart, turning):
    # Killed once restart.a is whole (restart.b then holds no checksum yet), the run resumes from
    # restart.a, taken during the settling (t = 5): the resumed deck settles to the end, then
    # defines fix move, whose clock starts there as in the uninterrupted run. Killed once
    # restart.b is whole, it resumes from restart.b (t = 10), taken while the drum turns: the file
    # holds fix move's clock and the ring's original positions, which the resumed deck's fix of
    # the same ID takes back
    p, whole = drum
    out = render.render(p, tmp_path / "killed")
    point = kill_after_restart(out, restart)
    assert (point.step > whole.derived["settle_steps"]) == turning, point
    result = engine.run(out, screen=False)
    assert result["resumed_from"] == dict(file=point.file, step=point.step)
    _same_angle(whole.series(), RunDir(out).series())


def test_a_run_from_the_shared_packing_turns_the_drum_as_a_fresh_one(drum, tmp_path):
    # the packing settles with the drum at rest and ends at the step where the turn begins; its
    # final restart holds no fix move, so the run's fix starts its clock there, as a fresh run's
    p, whole = drum
    packing = render.render(p.packing(), tmp_path / "packing")
    engine.run(packing, screen=False)
    out = render.render(p, tmp_path / "run")
    result = engine.run(out, screen=False, packing=packing)
    assert result["packing"]["step"] == whole.derived["settle_steps"]
    _same_angle(whole.series(), RunDir(out).series())


@pytest.mark.parametrize("settings, says", [
    # a grain falls through gaps of 1.2 d between the wall grains
    (dict(N=80, R=8, wall_gap=1.2), ["R = 8", "d_w = 1", "wall_gap = 1.2", "gap must be < 0.8 d", "falls through"]),
    # monodisperse grains of d pass a gap of d, and not one just below it
    (dict(N=80, R=8, wall_gap=1.0, polydispersity=0), ["wall_gap = 1", "gap must be < 1 d"]),
    (dict(N=200, R=8), ["N = 200 is too many", "at most 88 fit"]),
    (dict(N=80, R=8, omega=0.5), ["omega = 0.5", "Froude number", "must be < (g/R)^1/2 = 0.3536"]),
    (dict(N=1, R=1, d_w=2.5), ["R must be > (d_w + wall_gap)/2 = 1.25"]),
    (dict(N=1, R=0.5), ["R = 0.5 is not allowed", "≥ 1"]),
])
def test_bad_drums_are_refused_naming_the_keys(settings, says):
    with pytest.raises(ParamError) as err:
        geometries.Drum.parse(settings)
    for words in says:
        assert words in str(err.value), str(err.value)


def test_a_ring_just_tight_enough_is_accepted():
    # the largest gap that holds the smallest grain (0.8 d at delta = 0.2) is allowed
    p = geometries.Drum.parse(dict(N=80, R=8, wall_gap=0.75))
    assert p.ring_gap < min(p.grain_sizes)


@pytest.mark.parametrize("key, value", [("R", 1e308), ("omega", 1e308), ("d_w", 1e-300), ("d_w", 1e-9)])
def test_extreme_drums_are_refused_naming_the_key(key, value):
    # a ZeroDivisionError, an OverflowError, and rings of hundreds of GiB, before
    with pytest.raises(ParamError, match=key):
        geometries.Drum.parse({**dict(N=30, R=6, t_settle=1, t_run=2), key: value}).check_derived()


def test_a_frame_without_pile_grains_has_no_surface():
    from granflow_wf.geometries.drum import analysis

    slope, intercept, tops = analysis.surface_line(np.empty((0, 2)), np.empty(0))
    assert math.isnan(slope) and math.isnan(intercept) and len(tops) == 0

