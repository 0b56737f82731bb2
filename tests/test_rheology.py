"""The stress-curve reductions on data with known answers."""
import numpy as np
import pandas as pd
import pytest

from granflow_wf.analysis import rheology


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
