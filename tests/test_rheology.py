"""The stress-curve reductions on data with known answers."""
import json

import numpy as np
import pandas as pd
import pytest

from granflow_wf.geometries.couette import rheology


def test_flatness_measures_a_known_slope_and_the_drop():
    u = np.array([0.5, 1, 2, 3.5, 5, 7.5, 10, 15, 22, 33.5])
    p = np.where(u < 2, 2.0, 8.0 + 0.01 * u)  # a plateau with a small slope, a drop below U = 2
    curve = pd.DataFrame(dict(U=u, Pxy_top=p, Pxy_top_err=np.full(len(u), 0.1)))
    f = rheology.flatness(curve)
    assert f["U_lo"] == 7.5 and f["U_hi"] == 33.5
    assert f["relative_change"] == pytest.approx(0.01 * (33.5 - 7.5) / (8.0 + 0.075), rel=1e-9)
    assert f["bagnold_change"] == pytest.approx((33.5 / 7.5) ** 2 - 1)
    assert f["drop_ratio"] == pytest.approx(2.0 / np.mean(p[5:]), rel=1e-6)
    # the flat region starts at U = 2, above the steep rise from U = 1
    assert (f["edge_below"], f["edge"]) == (1.0, 2.0)


def test_the_flat_region_starts_above_the_last_steep_step_of_the_curve():
    u = np.array([0.5, 1, 2, 3.5, 5, 7.5, 10])
    p = np.array([1.0, 2.0, 7.5, 5.0, 9.6, 10.0, 10.4])  # steep up, a dip, steep up, then flat
    f = rheology.flatness(pd.DataFrame(dict(U=u, Pxy_top=p, Pxy_top_err=np.full(len(u), 0.1))))
    assert (f["edge_below"], f["edge"]) == (3.5, 5.0)
    # a steep fall at the top: no flat region
    f = rheology.flatness(pd.DataFrame(dict(U=u, Pxy_top=np.r_[p[:-1], 5.0], Pxy_top_err=np.full(len(u), 0.1))))
    assert np.isnan(f["edge"])


def test_mu_of_I_fit_recovers_its_parameters_with_errors_from_the_runs():
    # 20 runs of 10 bins each; each run carries an offset of its own (its bins share a
    # trajectory), so the bins are not independent: the fit's covariance over the bins is too
    # small, and the bootstrap over the runs is not
    rng = np.random.default_rng(1)
    runs = np.repeat(np.arange(20), 10)
    i = np.logspace(-3, 0, 200)
    rng.shuffle(i)
    offset = rng.normal(0, 0.02, 20)[runs]
    mu = rheology.mu_of_I(i, 0.26, 0.65, 0.28) + offset + rng.normal(0, 0.005, len(i))
    fit = rheology.fit_mu_of_I(pd.DataFrame(dict(I=i, mu=mu, mu_err=np.full(len(i), 0.005), run=runs)))
    assert fit["n_runs"] == 20 and fit["n_resamples"] > 150
    assert fit["mu_s_err"] > 2 * fit["mu_s_err_fit"]
    for key, true in (("mu_s", 0.26), ("mu_2", 0.65), ("I_0", 0.28)):
        assert abs(fit[key] - true) < 3 * fit[f"{key}_err"], key


def test_a_flow_curve_point_takes_its_shear_rate_from_the_layers_of_one_state(tmp_path):
    # a rendered cell with a synthetic layered profile: rows 0.9 d apart sliding as wholes at
    # gamma_dot = 1.2 above y = 8 (static below), P_yy falling by 1 mg/d a d from the bottom,
    # and the top row, which touches the wall (h = 20.9, its grains' lower edge at 19.9), dragged
    # at 20 instead of the flow's 13.7
    from granflow_wf import geometries, render

    out = render.render(geometries.Couette.parse(dict(N=150, L=15, t_settle=1, t_shear=1)), tmp_path / "run")
    (out / "summary.json").write_text(json.dumps({"h": {"value": 20.9, "error": 0.01}}))
    y = np.arange(0.125, 20, 0.25)
    rows = 0.5 + 0.9 * np.arange(22)
    nearest = rows[np.argmin(np.abs(y[:, None] - rows[None, :]), axis=1)]
    v = np.where(nearest > 8, 1.2 * (nearest - 8), 0.0)
    v[nearest == rows[-1]] = 20.0
    prof = pd.DataFrame(dict(y=y, nu=0.85, rho=sum(np.exp(-0.5 * ((y - r) / 0.08) ** 2) for r in rows), y_c=nearest,
                             V_x=v, P_yy=30.0 - y, P_xy=5.0, P_xy_err=0.1))
    prof.to_csv(out / "profiles.csv", index=False)
    t = rheology.flow_curves([out], targets=(11.0, 17.0, 22.0, 25.0), band=2.0).set_index(["P_yy_target", "phase"])
    # P_yy = 17 at y = 13, in the flow: the layers within 11-15 d give the shear rate exactly,
    # where the bins' own gradient would swing between 0 and 1.2 / 0.25 across each layer
    assert t.loc[(17.0, "flowing"), "gamma_dot"] == pytest.approx(1.2, rel=1e-6)
    assert t.loc[(17.0, "flowing"), "n_layers"] == 5
    assert t.loc[(25.0, "static"), "gamma_dot"] == pytest.approx(0.0, abs=1e-9)  # y = 3-7: the static crystal
    # y = 6-10 holds two static layers and two flowing ones: a point on each side, none across
    assert t.loc[(22.0, "static"), ["gamma_dot", "n_layers"]].tolist() == pytest.approx([0.0, 2])
    assert t.loc[(22.0, "flowing"), ["gamma_dot", "n_layers"]].tolist() == pytest.approx([1.2, 2])
    # y = 17-21: the dragged top row is left out
    assert t.loc[(11.0, "flowing"), ["gamma_dot", "n_layers"]].tolist() == pytest.approx([1.2, 2])
    assert len(t) == 5


def test_a_state_points_error_is_the_larger_of_the_realisations_spread_and_their_block_errors():
    from granflow_wf.analysis import stats

    base = dict(e=0.92, P_ext=24.0, U=33.5, N=750, L=30.0, d_w=2.0, t_shear=520.0, cell="c", run="r", gamma_c_sys=0.0,
                V_static=0.0, top_slip=0.0, steady=True, t_steady=60.0)
    quantities = {k: 1.0 for k in rheology.QUANTITIES} | {f"{k}_err": 0.01 for k in rheology.QUANTITIES}
    # theta_r by momentum balance as measured: four seeds within 0.011 degree, each run's block error 0.10
    runs = pd.DataFrame([{**base, **quantities, "seed": s, "theta_r_balance_deg": 14.26 + 0.011 * k / 3,
                          "theta_r_balance_deg_err": 0.10, "h": 20.0 + k, "h_err": 0.01}
                         for k, s in enumerate((1, 2, 3, 4))])
    row = rheology.stress_vs_U(runs).iloc[0]
    assert row.theta_r_balance_deg_err == pytest.approx(0.05)  # sqrt(4 x 0.10^2) / 4: the blocks'
    assert row.theta_r_balance_deg_err_from == stats.FROM_BLOCKS
    # h spread by 1 between seeds, block errors of 0.01: the spread's
    assert row.h_err == pytest.approx(np.std([20, 21, 22, 23], ddof=1) / 2)
    assert row.h_err_from == stats.FROM_REALISATIONS


def test_each_trajectory_counts_once_the_longest_run_of_it(tmp_path):
    from granflow_wf import geometries, render

    cell = dict(N=150, L=15, t_settle=2, t_dump=0.5)
    dirs = {}
    for name, extra in {"80": dict(t_shear=80), "120": dict(t_shear=120, t_restart=10),
                        "seed2": dict(t_shear=80, seed=2), "U5": dict(t_shear=80, U=5)}.items():
        dirs[name] = render.render(geometries.Couette.parse({**cell, **extra}), tmp_path / name)
    kept = rheology.one_trajectory_each(list(dirs.values()))
    # the run of 80 is the first 80 of the run of 120 (its restart files change nothing); another
    # seed and another U are trajectories of their own
    assert kept == [dirs["120"], dirs["seed2"], dirs["U5"]]
