"""The stopping rule: a shear that goes on until the observables it exists for are known to the
precision asked for, or until its cap (t_shear), instead of for a fixed time.

A geometry names its observables, columns of its time series, and the standard error wanted of
each (``Params.precision_targets``; the Couette cell: h and the top wall's P_xy). The runner
shears to the first check, then from check to check. At each check every observable's steady
state (after the transients of the geometry's ``steady_series``, found by MSER-5 as the
analysis finds them, and never in the pre-shear) gives the standard error of each mean from its
integrated autocorrelation time (``stats.correlated_sem``). The shear stops at the first check
where no steady series drifts and every error is at most its target, on a steady state long
enough for its correlation time to be believed; or at the cap.

A verdict depends only on the series up to its check, and the checks are at fixed steps; the
runner goes from check to check with ``run ... pre no``, which continues the trajectory as one
run would, to the last digit. So a run is deterministic for its seed, and a stopped run is the
run to the cap cut at its stop (``replay`` prices a target on a run that exists). A run killed
and resumed goes on from its restart (LAMMPS's read_restart continues it only to round-off, as
for every resumed run) and stops at the first check after it whose verdict says so.
"""
from __future__ import annotations

import math

import numpy as np
import pandas as pd

from .analysis import stats


def checks(p) -> dict[str, int] | None:
    """The steps of the checks: the first, the steps between two, and the cap; None when the
    run has no targets (it shears for the whole t_shear)."""
    if not p.precision_targets():
        return None
    d = p.derived()
    return dict(first=d["first_check"], every=d["check_steps"], cap=p.total_steps())


def is_check(p, step: int) -> bool:
    c = checks(p)
    return c is not None and step >= c["first"] and (step - c["first"]) % c["every"] == 0


def next_step(p, step: int) -> int:
    """Where the shear runs to next from ``step``: the next check, or the cap."""
    c = checks(p)
    if step < c["first"]:
        return min(c["first"], c["cap"])
    return min(c["first"] + ((step - c["first"]) // c["every"] + 1) * c["every"], c["cap"])


def verdict(series: pd.DataFrame, p, step: int) -> dict:
    """The rule's judgement at ``step`` from the series lines up to it. The steady state starts
    where the last transient of the geometry's ``steady_series`` ends (MSER-5 on each, after the
    pre-shear); on it, each target's standard error, correlation time (in (d/g)^1/2) and n_eff,
    and each steady series' slope. Reached when every error is at most its target, on a steady
    state long enough to believe its correlation time, and no series drifts: its slope is within
    the bound that chance exceeds with probability stats.STEADY_ALPHA (a drift is not seen, the
    analysis' own test of a steady state), and the
    most it can have drifted over the steady state with that bound is within its tolerance (a
    short steady state, whose slope is too uncertain to show a drift, is not taken as steady)."""
    d = p.derived()
    sample = d["sample_steps"] * p.dt
    driven = series[(series.step > d["pre_steps"]) & (series.step <= step)]
    out = dict(step=int(step), t=float(step * p.dt), reached=False, t_steady=math.nan, observables={}, drift={})
    try:
        tolerances = p.steady_series()
        start = max(stats.mser_start(driven[c].to_numpy()) for c in tolerances)
        steady = driven.iloc[start:]
        results = {c: stats.correlated_sem(steady[c].to_numpy()) for c in p.precision_targets()}
        trends = {c: stats.trend(steady.t.to_numpy(), steady[c].to_numpy()) for c in tolerances}
    except stats.TooShort:
        return out
    bound = stats.drift_bound(len(trends))
    out["t_steady"] = float(steady.t.iloc[0])
    window = float(steady.t.iloc[-1] - steady.t.iloc[0])
    targets = p.precision_targets()
    out["observables"] = {c: dict(target=targets[c], sem=r["sem"], tau=r["tau"] * sample, n_eff=r["n_eff"],
                                  trusted=r["trusted"]) for c, r in results.items()}
    for c, (s, e) in trends.items():
        most, tolerance = (abs(s) + bound * e) * window, tolerances[c]
        out["drift"][c] = dict(slope=s, error=e, most=most, tolerance=tolerance,
                               steady=bool(abs(s) <= bound * e and (tolerance is None or most <= tolerance)))
    out["reached"] = bool(all(v["trusted"] and v["sem"] <= v["target"] for v in out["observables"].values())
                          and all(v["steady"] for v in out["drift"].values()))
    return out


def shear_until_precise(lmp, p, read_series) -> int:
    """In a LAMMPS instance that has run its deck (which stops at the first check): shear from
    check to check until the verdict says stop or the cap is reached, then write the final
    restart. ``read_series()`` gives the series as written so far. The last step.

    Under MPI every rank runs this loop and reads the same file: rank 0 flushes each line as it
    writes it, and no rank returns from a ``run`` before rank 0 has finished its last step."""
    step = int(lmp.extract_global("ntimestep"))
    cap = checks(p)["cap"]
    while step < cap and not (is_check(p, step) and verdict(read_series(), p, step)["reached"]):
        step = next_step(p, step)
        lmp.command(f"run {step} upto pre no post no")
    lmp.command("write_restart final.restart")
    return int(lmp.extract_global("ntimestep"))


def replay(series: pd.DataFrame, p) -> dict:
    """What the rule with ``p``'s targets decides on the series of a run that went to its cap (one
    whose series has the ``steady_series`` columns): the verdict at the check where it stops, or
    the cap's."""
    c = checks(p)
    steps = np.arange(c["first"], c["cap"], c["every"])
    for step in steps:
        v = verdict(series, p, int(step))
        if v["reached"]:
            return v
    return verdict(series, p, c["cap"])
