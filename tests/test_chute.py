"""The chute: gravity tilts as the deck says, also where the deck holds it constant, and after a
resume; the wall carries the pile's weight at rest (P_xy/P_yy = tan theta), and the angle
criteria find known crossings."""
import filecmp
import math
import re

import numpy as np
import pandas as pd
import pytest
from conftest import MD_ENGINES, kill_after_restart, render_and_run, run_on_engine, window_means

from granflow_wf import engine, geometries, params, render, rundir
from granflow_wf.analysis import stats
from granflow_wf.geometries.chute import analysis as chute
from granflow_wf.rundir import RunDir
from granflow_wf.studies import angles as angles_table

# a small pile on the touching d_w = 1 wall: settle 2, then 6 at theta = 10 degrees. e = 0.82,
# because at 0.92 the crystal rings for longer than the run and its stresses are noisy
CELL = dict(N=60, L=10, d_w=1, e=0.82, theta=10, theta_end=10, t_settle=2, t_run=6, t_dump=0.1)
#: a pile tilted to 35 degrees, held, lowered to 19 and held: every piece of the angle's law. Its
#: final angle is 18.999999999999996, whose sine Python's math.sin gives one ulp away from the
#: engines' (measured), so a number computed in Python instead of by the engine would show here
RAMP = dict(N=60, L=10, d_w=1, e=0.82, theta=35, theta_end=19, t_hold=3, t_ramp=2, t_settle=2, t_run=7, t_dump=0.5)


@pytest.fixture(scope="module", params=MD_ENGINES)
def pile(request, tmp_path_factory):
    return run_on_engine(request, tmp_path_factory, geometries.Chute, CELL, "chute")


def test_angle_follows_the_protocol(pile):
    p, out = pile
    s = RunDir(out).series()
    np.testing.assert_allclose(s.theta, window_means(p, p.angle, s), rtol=1e-9, atol=1e-9)


@pytest.mark.parametrize("engine_name", MD_ENGINES)
def test_a_constant_angle_given_as_a_number_keeps_the_trajectory_of_the_law(tmp_path, engine_name):
    # the deck gives gravity numbers where the angle is constant and the linear term on the
    # ramp; the same deck with the whole law in each of those places must give the same
    # trajectory and series, to the last digit
    p = geometries.Chute.parse({**RAMP, "engine": engine_name})
    assert [(piece["theta"], piece["ramp"]) for piece in p.angle_pieces()] == [
        (0.0, False), (None, False), (35.0, False), (None, True), (pytest.approx(19.0), False)]
    pieces = render.render(p, tmp_path / "pieces")
    deck = (pieces / "in.lammps").read_text()
    law = re.search(r"variable +theta equal \(v_t.*\nvariable +gx equal sin.*\nvariable +gy equal -cos.*\n", deck)[0]
    constant = r"variable +theta equal [-0-9.e]+\nvariable +gx equal \$\(.*\)\nvariable +gy equal \$\(.*\)\n"
    ramp = r"variable +theta equal [-0-9.e]+\+[-0-9.e]+\*\(v_t-[0-9.e]+\)\n"
    assert len(re.findall(constant, deck)) == 3 and len(re.findall(ramp, deck)) == 1
    everywhere = render.render(p, tmp_path / "law")
    (everywhere / "in.lammps").write_text(re.sub(ramp, lambda _: law.splitlines(True)[0],
                                                 re.sub(constant, lambda _: law, deck)))
    rundir.seal(everywhere)  # as if render had written it so
    for out in (pieces, everywhere):
        engine.run(out, screen=False)
    for f in ("chute.dat", "dump.lammpstrj", "contacts.dump"):
        assert filecmp.cmp(pieces / f, everywhere / f, shallow=False), f


def test_a_chute_killed_in_its_protocol_resumes_at_the_right_angle(tmp_path):
    # the paper's cell, slow enough to be killed; restarts every 1.5, so the second (restart.b)
    # falls in the hold, after the settling
    p = geometries.Chute.parse({**RAMP, "N": 750, "L": 30, "t_hold": 2, "t_ramp": 2, "t_run": 6, "t_restart": 1.5})
    whole = render_and_run(p, tmp_path / "whole")
    out = render.render(p, tmp_path / "killed")
    step = kill_after_restart(out, "restart.b").step
    d = p.derived()
    assert d["settle_steps"] < step < d["settle_steps"] + d["run_steps"], "the resume point is not after the settling"
    engine.run(out, screen=False)
    series, reference = RunDir(out).series(), RunDir(whole).series()
    np.testing.assert_array_equal(series.step, reference.step)
    np.testing.assert_allclose(series.theta, window_means(p, p.angle, series), rtol=1e-9, atol=1e-9)


def test_resting_pile_puts_its_weight_on_the_wall(pile):
    # momentum balance: at rest the wall carries N m g, split along and normal to the slope
    p, out = pile
    s = RunDir(out).series()
    rest = s[s.t > p.t_settle + 2]
    assert rest.Vx.abs().max() < 0.01
    weight = p.N / p.L
    theta = math.radians(p.theta)
    assert rest.Pyy_bottom.mean() == pytest.approx(weight * math.cos(theta), rel=0.01)
    assert rest.Pxy_bottom.mean() / rest.Pyy_bottom.mean() == pytest.approx(math.tan(theta), rel=0.03)


def test_raising_and_lowering_criteria_find_the_crossing():
    t = np.arange(0, 50, 0.1)
    theta = 20 + 0.2 * t  # raised at 0.2 degrees per time
    v = np.where(theta > 28, 0.5 * (theta - 28), 0.0)  # flow from 28 degrees, 0.1 reached at 28.2
    assert chute._crossing(t, theta, v, 0.1, rising=True) == pytest.approx(28.2, abs=1e-9)
    t = np.arange(0, 150, 0.1)
    lowered = 40 - 0.2 * t
    v = np.where(lowered > 15, 0.5 * (lowered - 15), 0.0)  # motion ceases below 15.2 for v_c = 0.1
    assert chute._crossing(t, lowered, v, 0.1, rising=False) == pytest.approx(15.2, abs=1e-9)
    # a blip above v_c shorter than the hold is not an onset
    theta = 20 + 0.2 * t
    v = np.zeros_like(t)
    v[10] = 1.0
    assert math.isnan(chute._crossing(t, theta, v, 0.1, rising=True))


def test_ramps_extrapolate_to_a_zero_rate_with_the_realisations_scatter():
    # theta_m = 30 + 4 x rate (the faster the ramp, the later the surface moves), three
    # realisations at each of two rates with a scatter of 0.1 degree
    rng = np.random.default_rng(1)
    rates = np.repeat([0.2, 0.1], 3)
    angles = 30 + 4 * rates + rng.normal(0, 0.1, len(rates))
    group = pd.DataFrame(dict(rate=rates, angles=[{f"{v:g}": a + 0.05 * (v - chute.V_C) / 0.05
                                                   for v in chute.THRESHOLDS} for a in angles]))
    out = angles_table.at_zero_rate(group, "angles")
    assert out["value"] == pytest.approx(30, abs=3 * out["stat_error"])
    assert 0.02 < out["stat_error"] < 0.3
    assert out["realisations"] == 3
    # the extrapolation from the slowest rate (about 0.4 degree) is a systematic error, and so is
    # the thresholds' half spread (0.075)
    slowest = angles[rates == 0.1].mean()
    assert out["sys_error"] == pytest.approx(math.hypot(slowest - out["value"], 0.075), rel=1e-6)
    assert out["error"] == pytest.approx(math.hypot(out["stat_error"], out["sys_error"]), rel=1e-6)


def test_ramps_are_also_extrapolated_in_the_square_root_of_the_rate():
    # theta_m = 30 + 6 x rate^1/2 at three rates: the square-root line finds 30, the straight one
    # overshoots it, and the summary shows both
    rates = np.repeat([0.5, 0.2, 0.1], 2)
    angles = 30 + 6 * np.sqrt(rates)
    group = pd.DataFrame(dict(rate=rates, angles=[{f"{v:g}": a for v in chute.THRESHOLDS} for a in angles]))
    out = angles_table.at_zero_rate(group, "angles")
    assert out["value_sqrt"] == pytest.approx(30, abs=1e-6)
    assert out["value"] > 31


def test_angle_keys_are_checked():
    with pytest.raises(params.ParamError, match="theta"):
        geometries.Chute.parse(dict(theta=90))
    with pytest.raises(params.ParamError, match="t_ramp"):
        geometries.Chute.parse(dict(theta=20, theta_end=30, t_ramp=0))
    with pytest.raises(params.ParamError, match="t_hold"):
        geometries.Chute.parse(dict(t_hold=50, t_ramp=60, t_run=100, theta_end=20))


def test_bulk_stress_profiles_close_the_force_balance(pile):
    # the exact stress profiles of step 3, on a geometry they were not built for: at rest the
    # plane at every height carries the weight above it, so P_xy/P_yy = tan(theta) throughout
    p, out = pile
    summary, t = chute.steady(RunDir(out), t_steady=p.t_settle + 2, margin=1.0)
    bulk = (t.y > 1) & (t.y < summary["surface"] - 1)
    assert bulk.sum() >= 10
    tan = math.tan(math.radians(p.theta))
    z = (t.P_xy - tan * t.P_yy)[bulk] / np.hypot(t.P_xy_err, tan * t.P_yy_err)[bulk]
    assert np.all(np.abs(z) < stats.critical_z(bulk.sum())), np.round(z, 2)
    assert summary["bulk_Pxy_over_Pyy"] == pytest.approx(tan, rel=0.02)


def test_the_angles_table_keeps_theta_m_at_each_rate_tried():
    rates = np.repeat([0.5, 0.2], 2)
    angles = np.array([31.6, 32.0, 30.9, 31.1])
    group = pd.DataFrame(dict(rate=rates, angles=[{f"{v:g}": a for v in chute.THRESHOLDS} for a in angles]))
    by_rate = {r["rate"]: r for r in angles_table.at_each_rate(group, "angles")}
    assert by_rate[0.5]["value"] == pytest.approx(31.8) and by_rate[0.5]["error"] == pytest.approx(0.2)
    assert by_rate[0.2]["value"] == pytest.approx(31.0) and by_rate[0.2]["n"] == 2


def test_fig5s_static_yield_takes_our_theta_m_from_the_angles_table():
    table = pd.DataFrame([dict(quantity="theta_m", protocol="raise", criterion=chute.SURFACE_MOVES, e=0.92,
                               value=31.4, error=0.6),
                          dict(quantity="theta_m", protocol="raise at a rate", criterion=chute.SURFACE_MOVES,
                               e=0.92, value=31.8, error=0.1),
                          dict(quantity="theta_m", protocol="raise", criterion=chute.PILE_SHEARS, e=0.92,
                               value=33.0, error=0.5)])
    assert angles_table.theta_m(table, 0.92) == (31.4, 0.6)
    assert angles_table.theta_m(table, 0.82) is None


def test_a_profiles_selection_that_matches_no_run_is_refused(tmp_path):
    from granflow_wf.geometries.chute import figures

    with pytest.raises(ValueError, match="theta = 15 selects no fixed-angle run at e = 0.92, d_w = 1"):
        figures.chute_profiles([], tmp_path / "p.png", e=0.92, d_w=1.0, wall_gap=0.0, theta=[15.0])
