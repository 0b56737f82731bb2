"""The agreement bound of the bin-by-bin tests: with nothing wrong, any of n comparisons of
block means exceeds it with 1% probability, where a flat 3 sigma does far more often."""
import numpy as np

from granflow_wf.analysis import stats


def _false_alarms(bound, n_compared=17, trials=4000, seed=0):
    """Fraction of trials in which any of n_compared null comparisons, each a mean with its
    standard error from N_BLOCKS independent blocks, exceeds ``bound``."""
    rng = np.random.default_rng(seed)
    blocks = rng.normal(size=(trials, n_compared, stats.N_BLOCKS))
    z = blocks.mean(axis=2) / (blocks.std(axis=2, ddof=1) / np.sqrt(stats.N_BLOCKS))
    return (np.abs(z) > bound).any(axis=1).mean()


def test_the_bound_raises_a_false_alarm_once_in_a_hundred():
    rate = _false_alarms(stats.critical_z(17))
    assert 0.005 < rate < 0.016  # 1% within binomial scatter (sd 0.16% over 4000 trials)


def test_three_sigma_over_seventeen_bins_alarms_about_a_quarter_of_the_time():
    assert 0.19 < _false_alarms(3.0) < 0.27


def test_welch_degrees_of_freedom():
    # equal errors from equal samples add their degrees of freedom; one dominant error keeps its own
    assert abs(stats.welch_dof(1.0, 10, 1.0, 10) - 18.0) < 1e-9
    assert abs(stats.welch_dof(1.0, 10, 1e-3, 10) - 9.0) < 1e-4
