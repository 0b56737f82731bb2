"""Stick-slip of the spring-driven top wall (Fig. 3): slip events and their statistics.

The spring's force per unit length is f = k_sp (x_stage - X_w) / L, so df/dt = k_sp (U_sp - V_x)/L:
f falls exactly while the wall runs ahead of the stage. A *slip* is a fall of f from a peak to
the next trough that is larger than ``min_drop`` of the mean force; the *stick* that follows
lasts until the next peak. For each event the analysis measures the force drop, the slip
distance and duration, the wall's rise while it slips and its collapse while it sticks.

A force drop alone does not make stick-slip: a flowing cell's force fluctuates too. A slip
counts as one of stick-slip when the wall *stuck* before it, i.e. its velocity fell below
``STUCK`` U_sp during the loading; and the fraction of the time the wall is stuck measures the
stick-slip without any threshold on the force.

How the sliding wall comes to rest (``rests``): a stick starts when the velocity of the sliding
wall falls through STUCK U_sp. The wall's velocity fluctuates about U_sp as its grains ride over
the pockets below; if those fluctuations alone bring it to rest, the rate at which it falls
through a level a is that of a Gaussian, ν0 exp(-(U_sp - a)^2 / 2σ^2) (Rice's formula), and the
levels well above the threshold, which the sliding wall crosses often, give σ and the rate of
rests that the sliding alone makes.
"""
from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pandas as pd
from scipy.optimize import minimize
from scipy.signal import find_peaks
from scipy.special import xlogy
from scipy.stats import chi2

from ... import atomic
from ...analysis.profiles import PlanarProfiles, inside_packing, layers
from ...rundir import RunDir, SeriesError

#: a slip must drop the spring force by this fraction of its mean at least; smaller wiggles
#: (the wall's grains passing over the crystal's pockets) are not slips
MIN_DROP = 0.1
#: the wall is stuck while it moves slower than this fraction of the stage
STUCK = 0.1
#: at least this many slips after a stick make a run stick-slip
MIN_CYCLES = 5
#: the start of the drive at U_sp that is not analysed: the spring's first loading and, after
#: a pre-shear, the wall's overshoot (at most this, and at most a quarter of the drive)
T_SKIP = 20.0
#: a layer takes part in a slip when it moves at more than this fraction of the wall's mean
#: velocity over the dumps taken inside slips
SLIP_MOVES = 0.1
#: the most one layer can lift the wall: a row of a triangular crystal rides from its pocket
#: (rows 3^1/2/2 d apart) onto the tops of the row below (1 d apart)
LAYER_LIFT = 1.0 - math.sqrt(3.0) / 2
#: the levels, as fractions of U_sp, whose down-crossings by the wall's velocity measure the sliding
#: wall's fluctuations: well above the stuck threshold, so the crossings come from the sliding,
#: not from the sticks
SLIDING_LEVELS = (0.9, 0.8, 0.7, 0.6, 0.5)
#: the Gaussian tail is rejected when its fit to the counts at SLIDING_LEVELS is this unlikely
#: (a bounded oscillation, as of a wall riding over a perfect crystal, crosses every level above
#: its trough equally often and none below)
TAIL_P = 0.01
#: fewer crossings of the sliding levels than this, in all, say nothing about the tail
MIN_CROSSINGS = 10
EVENT_COLUMNS = ["t_peak", "t_trough", "f_peak", "f_trough", "force_drop", "slip_distance", "slip_time",
                 "h_before", "rise", "collapse", "period", "V_min_before", "after_stick"]


def driven(series: pd.DataFrame, t_start: float) -> pd.DataFrame:
    """The part of the series once the stage moves at U_sp (after any pre-shear)."""
    return series[series.t > t_start].reset_index(drop=True)


def wall_velocity(s: pd.DataFrame) -> np.ndarray:
    return np.gradient(s.X_w.to_numpy(), s.t.to_numpy())


def events(s: pd.DataFrame, U_sp: float, min_drop: float = MIN_DROP) -> pd.DataFrame:
    """One row per slip: peak of f, the following trough, and what the wall did in between;
    and the wall's slowest speed in the loading before the peak."""
    f, h = s.f.to_numpy(), s.h.to_numpy()
    v = wall_velocity(s)
    scale = min_drop * max(abs(f.mean()), 1e-12)
    peaks, _ = find_peaks(f, prominence=scale)
    rows = []
    loading_start = 0
    for i, p in enumerate(peaks):
        end = peaks[i + 1] if i + 1 < len(peaks) else len(f)
        trough = p + int(np.argmin(f[p:end]))
        # too small, or still falling when the series ends: not a whole slip
        if f[p] - f[trough] < scale or trough == len(f) - 1:
            continue
        v_min = float(np.abs(v[loading_start:p + 1]).min())
        loading_start = trough
        h_top = h[p:trough + 1].max()
        rows.append(dict(
            t_peak=s.t[p], t_trough=s.t[trough], f_peak=f[p], f_trough=f[trough], force_drop=f[p] - f[trough],
            slip_distance=s.X_w[trough] - s.X_w[p], slip_time=s.t[trough] - s.t[p], h_before=h[p],
            rise=h_top - h[p],
            # the collapse is measured up to the next peak, so the last slip has none
            collapse=h[end] - h_top if end < len(f) else np.nan,
            period=s.t[end] - s.t[p] if end < len(f) else np.nan,
            V_min_before=v_min, after_stick=v_min < STUCK * U_sp,
        ))
    return pd.DataFrame(rows, columns=EVENT_COLUMNS)


def down_crossings(v: np.ndarray, level: float) -> int:
    """How often the velocity ``v`` falls through ``level``."""
    below = v < level
    return int(np.sum(below[1:] & ~below[:-1]))


def rests(v: np.ndarray, U_sp: float, span: float) -> dict:
    """How often the wall comes to rest (its velocity falls through STUCK U_sp), against how often
    the Gaussian tail of its sliding fluctuations says it would. The counts n_i of crossings of
    the SLIDING_LEVELS a_i are Poisson with means exp(A - (U_sp - a_i)^2 / 2σ^2): a maximum-
    likelihood fit of A and σ, its deviance against χ² with two degrees of freedom fewer than
    levels (rejected below TAIL_P; not tried on fewer than MIN_CROSSINGS crossings), and the
    tail extrapolated to STUCK U_sp. ``reach`` is how many σ the wall must slow down to come
    to rest."""
    a = np.array(SLIDING_LEVELS) * U_sp
    n = np.array([down_crossings(v, x) for x in a], dtype=float)
    rest = down_crossings(v, STUCK * U_sp)
    out = dict(rests=rest, rest_rate=rest / span, sliding_crossings=[int(x) for x in n],
               sigma_sliding=None, rest_rate_gaussian=None, reach=None, tail_p=None)
    if n.sum() < MIN_CROSSINGS:
        return out
    x = (U_sp - a) ** 2

    def mean(q):  # q = (A, log of 1/2σ^2): σ stays real
        return np.exp(q[0] - np.exp(q[1]) * x)

    def nll(q):
        m = mean(q)
        return float(np.sum(m - n * np.log(m)))

    fit = minimize(nll, [math.log(n.max()), math.log(0.5 / (0.2 * U_sp) ** 2)], method="Nelder-Mead",
                   options=dict(xatol=1e-9, fatol=1e-12, maxiter=10_000))
    m = mean(fit.x)
    deviance = 2.0 * float(np.sum(xlogy(n, n / m) - (n - m)))  # Poisson; a level never crossed adds m
    p = float(chi2.sf(deviance, len(n) - 2))
    if p < TAIL_P:
        return dict(out, tail_p=p)
    sigma = math.sqrt(0.5 / math.exp(fit.x[1]))
    fall = (1.0 - STUCK) * U_sp
    return dict(out, sigma_sliding=sigma, reach=fall / sigma, tail_p=p,
                rest_rate_gaussian=math.exp(fit.x[0] - math.exp(fit.x[1]) * fall ** 2) / span)


def _stat(x: pd.Series) -> dict:
    x = x.dropna().to_numpy()
    if len(x) == 0:
        return dict(mean=None, std=None, sem=None, n=0)
    std = float(x.std(ddof=1)) if len(x) > 1 else None
    return dict(mean=float(x.mean()), std=std, sem=std / np.sqrt(len(x)) if std is not None else None, n=len(x))


def analyze(run: RunDir | Path, t_skip: float | None = None,
            min_drop: float = MIN_DROP) -> tuple[dict, pd.DataFrame, pd.DataFrame]:
    """Summary, events and the driven series of a stick-slip run. ``t_skip`` drops the start of
    the drive at U_sp (default: see ``T_SKIP``)."""
    run = RunDir.of(run)
    p, d = run.params, run.derived
    if t_skip is None:
        t_skip = min(T_SKIP, 0.25 * (d["t_stage0"] + p.t_shear - d["t_stage1"]))
    s = driven(run.series(), d["t_stage1"] + t_skip)
    if s.empty:
        raise SeriesError(f"{run.dir}: the series ends before the stage has moved")
    ev = events(s, p.U_sp, min_drop)
    v = wall_velocity(s)
    stuck = ev[ev.after_stick.astype(bool)] if len(ev) else ev
    f = s.f.to_numpy()
    span = float(s.t.iloc[-1] - s.t.iloc[0])
    summary = dict(
        run=run.dir.name, e=p.e, P_ext=p.P_ext, U_sp=p.U_sp, k_sp=p.k_sp, U_pre=p.U_pre, t_pre=p.t_pre, cell=p.set_up(),
        t_analysed=span, n_slips=len(ev), n_slips_after_stick=len(stuck),
        slips_per_time=len(ev) / span if span > 0 else None,
        stick_slip=bool(len(stuck) >= MIN_CYCLES),
        stuck_fraction=float(np.mean(np.abs(v) < STUCK * p.U_sp)),
        f_mean=float(f.mean()), f_std=float(f.std()), f_relative_std=float(f.std() / abs(f.mean())),
        # the wall's mean speed against the stage's: 1 once the spring's stretch is steady
        V_w_mean=float((s.X_w.iloc[-1] - s.X_w.iloc[0]) / span) if span > 0 else None,
        V_w_std=float(v.std()),
        **(rests(v, p.U_sp, span) if span > 0 else {}),
        h_mean=float(s.h.mean()), h_std=float(s.h.std()),
        **{name: _stat(ev[name]) for name in
           ("period", "force_drop", "slip_distance", "slip_time", "rise", "collapse")},
        min_drop=min_drop, t_skip=t_skip,
    )
    return summary, ev, s


def slip_zone(run: RunDir, ev: pd.DataFrame, s: pd.DataFrame) -> dict:
    """How deep a slip reaches: the grains' layers (``profiles.layers``) averaged over the dumps
    taken inside slips (from a peak of f to its trough), their V_x as fractions of the wall's
    mean velocity over the same dumps (from the series ``s``), top layer first. The slipping
    zone is the run of layers from the top that move at more than SLIP_MOVES of the wall; with
    no dump inside a slip there is nothing to measure (dumps far apart against a slip)."""
    out = dict(slip_frames=0, slip_layers=None, slip_layer_speeds=None, V_w_in_slips=None)
    if ev.empty:
        return out
    u = run.universe()
    t = np.array([ts.time for ts in u.trajectory])
    inside = ((t[:, None] >= ev.t_peak.to_numpy()) & (t[:, None] <= ev.t_trough.to_numpy())).any(axis=1)
    frames = np.nonzero(inside)[0]
    if len(frames) < 2:
        return dict(out, slip_frames=int(len(frames)))
    prof = PlanarProfiles(u, stress=False, n_blocks=2).run(frames=frames).results
    filled = inside_packing(prof.nu)
    _, speeds = layers(prof.y_c[filled], prof.rho[filled], prof.V_x[filled], prof.y[1] - prof.y[0])
    v_w = float(np.interp(t[frames], s.t, wall_velocity(s)).mean())
    relative = speeds[::-1] / v_w
    moving = int(np.cumprod(relative > SLIP_MOVES).sum())  # the run of moving layers from the top
    return dict(slip_frames=int(len(frames)), slip_layers=moving, slip_layer_speeds=[float(x) for x in relative[:6]],
                V_w_in_slips=v_w)


def write(run: RunDir | Path, t_skip: float | None = None) -> dict:
    """``granflow analyze``: stickslip.json (the summary, with the slipping zone's depth) and
    slips.csv (one row a slip)."""
    run = RunDir.of(run)
    summary, ev, s = analyze(run, t_skip)
    summary.update(slip_zone(run, ev, s))
    atomic.to_csv(ev, run.output("slips"))
    atomic.write_json(run.output("summary"), summary)
    return summary


def headline(s: dict) -> str:
    """The line ``granflow analyze`` prints: the slips and their statistics."""
    parts = [f"{s['n_slips']} slips in {s['t_analysed']:.1f} (d/g)^1/2", f"f = {s['f_mean']:.3g} ± {s['f_std']:.2g}"]
    for key in ("period", "force_drop", "slip_distance", "rise", "collapse"):
        if s[key]["mean"] is not None:
            parts.append(f"{key} = {s[key]['mean']:.3g} (spread {s[key]['std'] or 0:.2g})")
    return "; ".join(parts)


#: per state point (k_sp, U_pre, U_sp), over its realisations: the mean of each of these, with its
#: standard error where there are two or more
PER_RUN = ("stuck_fraction", "slips_per_time", "f_mean", "f_relative_std", "V_w_mean", "V_w_std", "h_std",
           "slip_layers", "rest_rate", "rest_rate_gaussian", "sigma_sliding", "reach")
#: and the slips of all its realisations together: mean, spread and standard error of each of these
PER_SLIP = ("force_drop", "period", "slip_distance", "rise", "collapse")


def transition(runs: list[tuple[dict, pd.DataFrame]]) -> pd.DataFrame:
    """Stick-slip against U_sp, one row a state point (k_sp, U_pre, U_sp): ``runs`` are the
    (stickslip.json, slips.csv) of its realisations. The numbers that need no threshold (the
    stuck fraction, the spread of f and of the wall's velocity) are averaged over the
    realisations, with the standard error of their spread; the slips are pooled."""
    rows = []
    by_state: dict[tuple, list] = {}
    for summary, slips in runs:
        # the cell's walls are part of its state (a summary from before they were named has none)
        key = (summary["k_sp"], summary["U_pre"], summary["U_sp"], summary.get("cell", ""))
        by_state.setdefault(key, []).append((summary, slips))
    for (k_sp, U_pre, U_sp, cell), group in sorted(by_state.items()):
        summaries = pd.DataFrame([s for s, _ in group])
        slips = pd.concat([ev for _, ev in group], ignore_index=True)
        n = len(group)
        row = dict(U_sp=U_sp, U_pre=U_pre, k_sp=k_sp, cell=cell, realisations=n, runs=" ".join(summaries.run),
                   stick_slip_runs=int(summaries.stick_slip.sum()), n_slips=int(summaries.n_slips.sum()),
                   n_slips_after_stick=int(summaries.n_slips_after_stick.sum()))
        for name in PER_RUN:
            x = summaries[name].astype(float).dropna()  # a run without the measure does not count
            row[name], row[f"{name}_err"] = x.mean(), x.std(ddof=1) / np.sqrt(len(x)) if len(x) > 1 else math.nan
        for name in PER_SLIP:
            stat = _stat(slips[name]) if len(slips) else _stat(pd.Series(dtype=float))
            row[f"{name}_mean"], row[f"{name}_std"], row[f"{name}_sem"] = stat["mean"], stat["std"], stat["sem"]
        # the wall's rise per slip in units of the most one slipping layer can lift it
        row["rise_in_layer_lifts"] = row["rise_mean"] / LAYER_LIFT if row["rise_mean"] is not None else math.nan
        rows.append(row)
    return pd.DataFrame(rows)


#: the transition table: stick-slip against U_sp, a row a state point
TRANSITION = "stickslip_transition.csv"


def write_transition(run_dirs: list[Path], table: Path) -> pd.DataFrame:
    """The transition table (``transition``) of the analysed runs ``run_dirs``, written to ``table``."""
    runs = [RunDir(d) for d in run_dirs]
    t = transition([(run.summary(), pd.read_csv(run.output("slips"))) for run in runs])
    atomic.to_csv(t, table)
    return t
