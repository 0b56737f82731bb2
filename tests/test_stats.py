"""The agreement bound of the bin-by-bin tests: with nothing wrong, any of n comparisons of
block means exceeds it with 1% probability, where a flat 3 sigma does far more often."""
import numpy as np

from granflow_wf.analysis import stats
from granflow_wf.studies import validation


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


def test_the_larger_error_keeps_false_alarms_rare_when_realisations_differ_more_than_their_blocks():
    # two sets of four runs of one state point: each realisation sits off the true mean by more
    # (0.3) than its own block error says (0.05), as two smoke seeds' h did. The block errors
    # alone raise an alarm most of the time; the larger of seeds and blocks at the 1% it promises
    rng = np.random.default_rng(7)
    trials, runs, spread, block = 4000, 4, 0.3, 0.05

    def one_set():
        return [(rng.normal(0, spread, trials) + rng.normal(0, block, trials), np.full(trials, block))
                for _ in range(runs)]

    a, b = one_set(), one_set()
    alarms = {}
    for errors in ("blocks", "larger"):
        (ma, ea, na), (mb, eb, nb) = validation._combine(a, errors), validation._combine(b, errors)
        dof = stats.welch_dof(ea, na, eb, nb)
        z = np.abs(ma - mb) / np.hypot(ea, eb)
        alarms[errors] = np.mean(z > np.array([stats.critical_z(1, f) for f in dof]))
    assert alarms["blocks"] > 0.5, alarms
    assert alarms["larger"] < 0.02, alarms  # 1% within binomial scatter (sd 0.16% over 4000 trials)
    # and where the runs agree with their blocks, the larger error is the blocks' (more dof)
    same = [(np.full(3, 1.0) + 1e-3 * i, np.full(3, block)) for i in range(runs)]
    _, err, n = validation._combine(same, "larger")
    assert np.allclose(err, block / np.sqrt(runs)) and np.all(n == stats.N_BLOCKS)
