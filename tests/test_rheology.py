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


def test_mu_of_I_fit_recovers_its_parameters():
    rng = np.random.default_rng(1)
    i = np.logspace(-3, 0, 200)
    err = np.full(len(i), 0.01)
    mu = rheology.mu_of_I(i, 0.26, 0.65, 0.28) + rng.normal(0, 0.01, len(i))
    fit = rheology.fit_mu_of_I(pd.DataFrame(dict(I=i, mu=mu, mu_err=err)))
    for key, true in (("mu_s", 0.26), ("mu_2", 0.65), ("I_0", 0.28)):
        assert abs(fit[key] - true) < 3 * fit[f"{key}_err"], key
