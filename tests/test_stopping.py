"""The stopping rule: a Couette shear that stops once h is known well enough. Its error estimate
on series of known correlation time, its verdicts on a transient, a drift and a target out of
reach, and on LAMMPS: the shear stops at a check, is the same run as one that goes to its cap,
records why it stopped, and resumes after a kill."""
import json

import numpy as np
import pandas as pd
import pytest
from conftest import kill_after_restart, render_and_run

from granflow_wf import engine, geometries, params, render, stopping, study
from granflow_wf.analysis import stats
from granflow_wf.rundir import RunDir


def _ar1(n, phi, rng):
    """An AR(1) series of unit innovations: tau = (1 + phi)/(1 - phi) samples, variance 1/(1 - phi^2)."""
    x = np.empty(n)
    x[0] = rng.normal() / np.sqrt(1 - phi**2)
    for i, z in enumerate(rng.normal(size=n - 1), start=1):
        x[i] = phi * x[i - 1] + z
    return x


def test_the_error_of_a_correlated_mean_comes_from_its_correlation_time():
    rng = np.random.default_rng(3)
    phi, n = 0.8, 20_000
    tau = (1 + phi) / (1 - phi)
    r = stats.correlated_sem(_ar1(n, phi, rng))
    # Sokal: tau's own error is sqrt(2 (2M + 1) / n) with the window M = c tau = 45 samples, 9.5%,
    # so the tolerances are 1.6 of its errors for tau and 2 for the error (which goes as sqrt(tau))
    assert r["tau"] == pytest.approx(tau, rel=0.15) and r["trusted"]
    assert r["sem"] == pytest.approx(np.sqrt(tau / n / (1 - phi**2)), rel=0.1)
    # the spread of the means of independent series is the error it gives: the sd of 200 means is
    # known to 5%, the mean of 20 errors (each to 15% at n = 2000) to 3.4%, so 0.2 is 3.3 of them
    means = [_ar1(2_000, phi, rng).mean() for _ in range(200)]
    sems = [stats.correlated_sem(_ar1(2_000, phi, rng))["sem"] for _ in range(20)]
    assert np.mean(sems) == pytest.approx(np.std(means, ddof=1), rel=0.2)


def test_a_series_shorter_than_fifty_correlation_times_is_not_trusted():
    r = stats.correlated_sem(_ar1(300, 0.95, np.random.default_rng(1)))  # tau = 39 samples
    assert not r["trusted"]


#: a cell this small has a noisy mean V_x: its drift is bounded to 10% of U, not the default 1%
COUETTE = {"N": 150, "L": 15, "d_w": 2, "U": 10, "t_settle": 2, "t_shear": 80, "t_dump": 0.5, "drift_Vx": 0.1}


def _series(h, p, start_t):
    """A Couette series with ``h`` at every window after ``start_t``, quiet walls elsewhere."""
    window = p.derived()["sample_steps"]
    steps = window * np.arange(1, len(h) + 1) + p.derived()["pre_steps"]
    rng = np.random.default_rng(0)
    return pd.DataFrame(dict(step=steps, t=steps * p.dt, h=h, Pxy_top=5 + 0.1 * rng.normal(size=len(h)),
                             Vx=10 + 0.01 * rng.normal(size=len(h))))


def test_the_verdict_waits_for_the_transient_refuses_a_drift_and_a_target_out_of_reach():
    # at U = 10 with drift_Vx = 0.1, the grains' mean V_x may drift by 1 (gd)^1/2
    p = geometries.Couette.parse({**COUETTE, "sem_h": 0.01})
    rng = np.random.default_rng(5)
    noise = 0.05 * _ar1(2000, 0.5, rng)  # tau = 3 samples: sem about 0.002 over 2000
    transient = 1.0 * np.exp(-np.arange(2000) / 40)
    last = lambda s: int(s.step.iloc[-1])  # noqa: E731
    ok = _series(12 + noise + transient, p, 0)
    v = stopping.verdict(ok, p, last(ok))
    assert v["reached"] and v["observables"]["h"]["sem"] < 0.01
    assert v["t_steady"] > ok.t.iloc[100]  # the transient, 1 d decaying over 40 windows, is cut away
    drifting = _series(12 + noise + np.linspace(0, 0.3, 2000), p, 0)
    v = stopping.verdict(drifting, p, last(drifting))
    assert not v["reached"] and not v["drift"]["h"]["steady"]
    # a mean V_x too noisy to show that it drifts by less than drift_Vx U is not taken as steady
    noisy = ok.assign(Vx=10 + 10 * rng.normal(size=len(ok)))
    v = stopping.verdict(noisy, p, last(noisy))
    assert not v["reached"] and abs(v["drift"]["Vx"]["slope"]) <= v["drift"]["Vx"]["error"] * 5
    assert v["drift"]["Vx"]["most"] > v["drift"]["Vx"]["tolerance"] == pytest.approx(1.0)
    strict = geometries.Couette.parse({**COUETTE, "sem_h": 1e-4})
    assert not stopping.verdict(ok, strict, last(ok))["reached"]
    # a verdict reads only the lines up to its step
    assert stopping.verdict(pd.concat([ok, drifting.assign(step=drifting.step + last(ok))]), p, last(ok)) == \
        stopping.verdict(ok, p, last(ok))


def test_the_rule_is_refused_where_it_cannot_run(tmp_path):
    with pytest.raises(params.ParamError, match="sem_h = 0.01, sem_Pxy = 0 is not allowed with engine = liggghts"):
        geometries.Couette.parse({**COUETTE, "sem_h": 0.01, "engine": "liggghts"})
    with pytest.raises(params.ParamError, match="sem_Pxy"):
        geometries.Couette.parse({**COUETTE, "sem_Pxy": -1})
    out = render.render(geometries.Couette.parse({**COUETTE, "sem_h": 0.01}), tmp_path / "run")
    with pytest.raises(engine.RunError, match="reference engine: .* no stopping rule"):
        engine.run(out, screen=False, engine="reference")
    assert not RunDir(out).is_done()


@pytest.fixture(scope="module")
def stopped(tmp_path_factory):
    """The same cell and seed with a target it reaches and with one it cannot reach."""
    base = tmp_path_factory.mktemp("stopping")
    loose = geometries.Couette.parse({**COUETTE, "sem_h": 0.025, "t_check": 2})
    strict = geometries.Couette.parse({**COUETTE, "sem_h": 1e-6, "t_check": 2})
    return (loose, render_and_run(loose, base / "loose")), (strict, render_and_run(strict, base / "strict"))


def test_the_shear_stops_at_a_check_once_h_is_known_well_enough(stopped):
    (p, out), (strict, capped) = stopped
    result, cap = RunDir(out).result(), RunDir(capped).result()
    assert stopping.is_check(p, result["steps"]) and result["steps"] < p.total_steps()
    rule = result["stopping"]
    assert rule["reached"] and rule["observables"]["h"]["sem"] <= 0.025 and rule["observables"]["h"]["trusted"]
    # a check earlier said go on
    assert not stopping.verdict(RunDir(out).series(), p, result["steps"] - p.derived()["check_steps"])["reached"]
    assert cap["steps"] == strict.total_steps() and not cap["stopping"]["reached"]
    # the summary says where the run stopped and why, and averages up to there
    from granflow_wf.geometries.couette import analysis as couette

    summary = couette.write(RunDir(out))
    assert summary["stopping"] == json.loads(json.dumps(rule))
    assert summary["averaged_time"] == pytest.approx(result["steps"] * p.dt - summary["t_steady"])
    assert f"stopping rule: stopped at t = {result['steps'] * p.dt:.1f}: h ± " in couette.headline(summary)
    capped_summary = couette.write(RunDir(capped))
    assert "not reached, sheared to the cap" in couette.headline(capped_summary)


def test_a_stopped_shear_is_the_capped_one_cut_at_its_stop(stopped):
    # the checks run on with "pre no": the trajectory goes on as one run, to the last digit
    (p, out), (strict, capped) = stopped
    mine, theirs = RunDir(out).series(), RunDir(capped).series()
    np.testing.assert_array_equal(mine.to_numpy(), theirs[theirs.step <= mine.step.iloc[-1]].to_numpy())
    frames = RunDir(out).frame_steps()
    assert (frames == RunDir(capped).frame_steps()[:len(frames)]).all()
    # so the capped run's series prices the target without running it again
    assert stopping.replay(theirs, p) == RunDir(out).result()["stopping"]


def test_a_run_with_the_rule_starts_from_the_packing_of_one_without(tmp_path):
    fixed = geometries.Couette.parse({**COUETTE, "t_shear": 4})
    ruled = fixed.replace(sem_h=0.025, t_check=0.5, drift_Vx=0.2)
    assert study.packing_key(ruled) == study.packing_key(fixed)
    packing = render_and_run(fixed.packing(), tmp_path / "packing")
    out = render.render(ruled, tmp_path / "ruled")
    result = engine.run(out, screen=False, packing=packing)
    assert result["packing"]["step"] == ruled.derived()["settle_steps"] and "stopping" in result


def test_a_killed_run_with_the_rule_resumes_and_stops_at_a_check(tmp_path):
    # a short settling and frequent checks, so that the first (at t = 0.8) comes before the kill's restart
    p = geometries.Couette.parse({**COUETTE, "t_settle": 0.5, "t_restart": 1, "sem_h": 0.025, "t_check": 0.3})
    out = render.render(p, tmp_path / "killed")
    step = kill_after_restart(out, "restart.a").step
    assert step > p.derived()["first_check"], "the kill came before the rule's first check"
    killed = RunDir(out).series()
    engine.run(out, screen=False)
    result = RunDir(out).result()
    assert result["resumed_from"]["step"] == step
    assert result["stopping"]["reached"] and stopping.is_check(p, result["steps"])
    series = RunDir(out).series()
    np.testing.assert_array_equal(series[series.step <= step].to_numpy(), killed[killed.step <= step].to_numpy())
    RunDir(out).check_complete(result["steps"])
