"""The spring-driven top wall (Fig. 3): the spring force is exactly k_sp (x_stage(t) - X_w),
continuous across run commands and across a SIGKILL and resume, on LAMMPS and on LIGGGHTS; slips
are found where they are."""

import numpy as np
import pandas as pd
import pytest
from conftest import MD_ENGINES, kill_after_restart, render_and_run, run_on_engine, window_means

from granflow_wf import build, engine, geometries, params, render, rundir
from granflow_wf.geometries.stickslip import analysis as stickslip
from granflow_wf.rundir import RunDir

# a small cell: settle 1, pre-shear at U = 5 for 1, then the stage at 0.45; restarts every 0.5
CELL = dict(N=150, L=15, t_settle=1, t_shear=5, U_pre=5, t_pre=1, t_sample=0.05, t_dump=1, t_restart=0.5)


def _spring_checks(p, series):
    """The deck's spring against the model: the stage where x_stage(t) says (across the settle
    and shear run commands and the change of speed) and f L = k_sp (x_stage - X_w) in every line."""
    np.testing.assert_allclose(series.x_stage, window_means(p, p.x_stage, series), rtol=1e-9, atol=1e-9)
    np.testing.assert_allclose(series.f * p.L, p.k_sp * (series.x_stage - series.X_w), rtol=1e-8, atol=1e-8)
    # one line per window, none lost or repeated
    steps = np.diff(series.step.to_numpy())
    assert (steps == p.derived()["sample_steps"]).all()


@pytest.fixture(scope="module", params=MD_ENGINES)
def uninterrupted(request, tmp_path_factory):
    return run_on_engine(request, tmp_path_factory, geometries.StickSlip, CELL, "whole")


def test_spring_force_is_k_times_stretch_across_run_commands(uninterrupted):
    p, out = uninterrupted
    series = RunDir(out).series()
    _spring_checks(p, series)
    d = p.derived()
    # the stage rested through the settling run, and the wall was held by the spring only
    settle = series[series.t <= d["t_stage0"]]
    assert (settle.x_stage == 0).all()
    assert series.t.iloc[-1] == pytest.approx((d["settle_steps"] + d["shear_steps"]) * p.dt, abs=p.t_sample)
    # the stage is one atom that touches nothing: in no contact, and not in the dumps of the disks
    run = RunDir(out)
    stage_id = len(p.configuration().type)
    assert p.configuration().type[-1] == build.STAGE
    u = run.universe()
    assert len(u.atoms) == stage_id - 1 and build.STAGE not in set(u.atoms.types.astype(int))
    contacts = np.concatenate(list(run.contacts().values()))
    assert len(contacts) and stage_id not in set(contacts[:, :2].astype(int).ravel())


def test_spring_is_continuous_across_sigkill_and_resume(tmp_path, uninterrupted):
    p, whole = uninterrupted
    out = render.render(p, tmp_path / "killed")
    resume = kill_after_restart(out)
    step = resume.step
    assert step < p.derived()["settle_steps"] + p.derived()["shear_steps"]

    result = engine.run(out, screen=False)
    assert result["resumed_from"] == dict(file=resume.file, step=step)
    series = RunDir(out).series()
    _spring_checks(p, series)
    reference = RunDir(whole).series()
    assert len(series) == len(reference)
    np.testing.assert_array_equal(series.step, reference.step)
    # identical up to the restart, to the digit: the resumed run rewound the file, not the physics
    before = series.step <= step
    pd.testing.assert_frame_equal(series[before], reference[before])
    # no jump at the resume: the wall moves no more across it than in a typical window
    dx = np.abs(np.diff(series.X_w.to_numpy()))
    at = int(np.argmax(series.step.to_numpy() > step))
    assert dx[at - 1] <= 5 * np.percentile(dx, 90) + 1e-12
    # dumps: every frame step once, in order, the same steps as the uninterrupted run
    def frame_steps(path):
        lines = path.read_text().splitlines()
        return [int(lines[i + 1]) for i, line in enumerate(lines) if line == "ITEM: TIMESTEP"]
    assert frame_steps(out / "dump.lammpstrj") == frame_steps(whole / "dump.lammpstrj")
    assert frame_steps(out / "contacts.dump") == frame_steps(whole / "contacts.dump")


def _sawtooth(period=10.0, drop=2.7, rise=0.05, n_cycles=8, dt=0.05, U_sp=0.45, k_sp=20.0, L=30.0):
    """A synthetic stick-slip record: f climbs for period - 1, falls by ``drop`` in 1; h rises by
    ``rise`` while slipping and falls back while sticking; X_w follows from f. With the default
    drop, f climbs at k_sp U_sp / L: the wall stands still while it sticks."""
    t = np.arange(0, n_cycles * period, dt)
    phase = t % period
    slip = phase >= period - 1.0
    f = np.where(slip, 3 + drop - drop * (phase - (period - 1)), 3 + drop * phase / (period - 1))
    h = 20 + np.where(slip, rise * (phase - (period - 1)), rise * (1 - phase / (period - 1)))
    x_stage = U_sp * t
    return pd.DataFrame(dict(t=t, f=f, h=h, x_stage=x_stage, X_w=x_stage - f * L / k_sp))


def test_slip_events_recover_a_known_sawtooth():
    s = _sawtooth()
    ev = stickslip.events(s, U_sp=0.45)
    assert len(ev) == 7  # the eighth is still falling when the record ends: not a whole slip
    np.testing.assert_allclose(ev.period.dropna(), 10.0, atol=0.051)
    np.testing.assert_allclose(ev.force_drop, 2.7, atol=0.03)
    # the first loading starts at the record's start; every slip follows a stick
    assert ev.after_stick.all()
    np.testing.assert_allclose(ev.V_min_before, 0.0, atol=1e-9)
    np.testing.assert_allclose(ev.rise, 0.05, atol=0.002)
    np.testing.assert_allclose(ev.collapse.dropna(), -0.05, atol=0.002)
    # the slip distance is the stage's advance plus the spring's release: U_sp t + drop L / k_sp
    np.testing.assert_allclose(ev.slip_distance, 0.45 * ev.slip_time + 2.7 * 30 / 20, atol=0.05)


def test_uniform_sliding_has_no_slips():
    s = _sawtooth(drop=0.02)  # wiggles of 0.5 % of the force
    assert stickslip.events(s, U_sp=0.45).empty


def test_force_drops_without_a_stick_are_not_stick_slip():
    # a wall that never stops: f wiggles by 40 %, but the wall moves at 0.45 +- 0.3
    s = _sawtooth(drop=0.6)
    ev = stickslip.events(s, U_sp=0.45)
    assert len(ev) == 7 and not ev.after_stick.any()


def test_rests_of_a_gaussian_wall_follow_its_sliding_tail():
    # a smooth Gaussian velocity about U_sp (white noise through a Gaussian filter of 0.3): the
    # sliding levels' crossings give back its spread, and their tail extrapolated to the stuck
    # threshold gives the rests it really makes, 2.7 spreads below U_sp
    rng = np.random.default_rng(7)
    dt, U_sp, sigma = 0.05, 0.45, 0.15
    kernel = np.exp(-0.5 * (np.arange(-60, 61) * dt / 0.3) ** 2)
    g = np.convolve(rng.standard_normal(400_000), kernel, mode="valid")
    v = U_sp + sigma * g / g.std()
    span = len(v) * dt
    r = stickslip.rests(v, U_sp, span)
    assert r["sigma_sliding"] == pytest.approx(sigma, rel=0.05)
    assert r["reach"] == pytest.approx(0.9 * U_sp / sigma, rel=0.05)
    # over 100 rests: their Poisson error is under 10%, so 25% is 2.5 of it
    assert r["rests"] > 100 and r["rest_rate_gaussian"] == pytest.approx(r["rest_rate"], rel=0.25)
    assert r["tail_p"] > stickslip.TAIL_P
    # a bounded oscillation (a wall riding over a perfect crystal) crosses 0.6-0.9 U_sp every
    # period and 0.5 U_sp never: no Gaussian tail, so no prediction
    t = np.arange(0, 200, dt)
    ride = stickslip.rests(U_sp * (1 - 0.45 * np.sin(2 * np.pi * t / 1.1)), U_sp, 200.0)
    assert ride["sliding_crossings"][:4] == [182] * 4 and ride["sliding_crossings"][4] == 0
    assert ride["tail_p"] < stickslip.TAIL_P and ride["sigma_sliding"] is None and ride["rest_rate_gaussian"] is None
    # a run too short to cross the sliding levels often (one crossing each) has no tail to fit
    short = stickslip.rests(U_sp * (1 - 0.6 * np.sin(2 * np.pi * np.arange(0, 3, dt) / 3)), U_sp, 3.0)
    assert short["sliding_crossings"] == [1] * 5 and short["sigma_sliding"] is None and short["tail_p"] is None
    # a wall that never slows down has nothing to fit, and no rests
    steady = stickslip.rests(np.full(1000, U_sp), U_sp, 50.0)
    assert steady["rests"] == 0 and steady["sigma_sliding"] is None and steady["reach"] is None


def test_stage_keys_are_checked():
    with pytest.raises(params.ParamError, match="t_pre"):
        geometries.StickSlip.parse(dict(t_shear=10, t_pre=10))
    with pytest.raises(params.ParamError, match="U_sp"):
        geometries.StickSlip.parse(dict(U_sp=-1))
    assert geometries.StickSlip.parse({}).name() == "e0.82_P21_Usp0.45"


def test_restart_files_of_another_deck_are_never_resumed(tmp_path):
    # a finished run, then the deck changes (as when a template changes and Snakemake renders
    # the run again, deleting the old deck first): the old restart files must not be used
    p = geometries.StickSlip.parse(dict(CELL, t_shear=2))
    out = render_and_run(p, tmp_path / "run")
    assert engine.resume_point(out) is not None  # its own restart files: resumable
    # as Snakemake does it: the deck deleted, the run rendered again over its old outputs; the
    # restart files the old deck wrote are not its own, even if they were left behind
    restarts = {name: (out / name).read_bytes() for name in rundir.RESTARTS}
    (out / rundir.DECK).unlink()
    render.render(p.replace(U_sp=0.5), out, overwrite=True)
    for name, data in restarts.items():
        (out / name).write_bytes(data)
    assert engine.resume_point(out) is None
    result = engine.run(out, screen=False)
    assert result["resumed_from"] is None
    series = RunDir(out).series()
    assert series.t.iloc[0] < p.t_settle  # the whole run again, from the start


def test_transition_pools_the_slips_of_a_state_points_realisations():
    def run(name, U_sp, stuck, rises, depth=None, k_sp=20.0):
        summary = dict(run=name, U_pre=10.0, U_sp=U_sp, k_sp=k_sp, stick_slip=len(rises) >= stickslip.MIN_CYCLES,
                       n_slips=len(rises), n_slips_after_stick=len(rises), stuck_fraction=stuck,
                       slips_per_time=0.04, f_mean=4.0, f_relative_std=0.2, V_w_mean=U_sp, V_w_std=0.4, h_std=0.02,
                       slip_layers=depth, rest_rate=0.1, rest_rate_gaussian=0.03, sigma_sliding=0.2,
                       reach=None if depth is None else 2.0 * depth)
        slips = pd.DataFrame({c: np.full(len(rises), 1.0) for c in stickslip.EVENT_COLUMNS})
        slips["rise"] = rises
        return summary, slips
    t = stickslip.transition([run("a", 0.45, 0.30, [0.03, 0.05], 1), run("b", 0.45, 0.34, [0.04], 2),
                              run("c", 0.8, 0.0, []), run("d", 0.45, 0.1, [0.02], k_sp=80.0)])
    # a stiffer spring is another state point, even at the same U_sp
    assert list(t.k_sp) == [20, 20, 80] and list(t.U_sp) == [0.45, 0.8, 0.45] and list(t.realisations) == [2, 1, 1]
    first = t.iloc[0]
    assert first.runs == "a b" and first.n_slips == 3
    assert first.stuck_fraction == pytest.approx(0.32) and first.stuck_fraction_err == pytest.approx(0.02)
    assert first.rise_mean == pytest.approx(0.04) and first.rise_sem == pytest.approx(0.01 / np.sqrt(3))
    assert first.slip_layers == pytest.approx(1.5) and np.isnan(t.iloc[1].slip_layers)
    assert first.reach == pytest.approx(3.0) and first.reach_err == pytest.approx(1.0)
    # a run without a measure (no tail to fit) counts in neither its mean nor its error
    mixed = stickslip.transition([run("c", 0.8, 0.0, []), run("e", 0.8, 0.0, [], depth=1)]).iloc[0]
    assert mixed.realisations == 2 and mixed.reach == pytest.approx(2.0) and np.isnan(mixed.reach_err)
    assert first.rise_in_layer_lifts == pytest.approx(0.04 / (1 - np.sqrt(3) / 2))
    assert np.isnan(t.iloc[1].stuck_fraction_err) and t.iloc[1].n_slips == 0
