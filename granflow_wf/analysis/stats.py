"""Means with error bars from block averages (Flyvbjerg & Petersen, J. Chem. Phys. 91, 461 (1989)).

A time series of correlated samples is cut into contiguous blocks; when the blocks are longer
than the correlation time their means are independent, and the standard error of the mean is
the spread of the block means over the square root of their number.
"""
from __future__ import annotations

import numpy as np

# emcee and scipy.stats are imported where they are used: the runner imports this module for the
# stopping rule, and the two took 0.75 s of every render and simulate job's start (importtime)

#: blocks per series unless told otherwise: enough for a spread, few enough to be long
N_BLOCKS = 10


class TooShort(ValueError):
    """A series or a set of frames too short for the statistics asked of it."""


def block_means(x: np.ndarray, n_blocks: int = N_BLOCKS) -> np.ndarray:
    """Means of ``n_blocks`` equal contiguous blocks along axis 0 (a remainder is dropped)."""
    x = np.asarray(x, float)
    size = len(x) // n_blocks
    if size < 1:
        raise TooShort(f"{len(x)} samples cannot fill {n_blocks} blocks")
    return x[: size * n_blocks].reshape((n_blocks, size) + x.shape[1:]).mean(axis=1)


def mean_sem(x: np.ndarray, n_blocks: int = N_BLOCKS) -> tuple[np.ndarray, np.ndarray]:
    """Mean along axis 0 and its standard error from block means."""
    b = block_means(x, n_blocks)
    return b.mean(axis=0), b.std(axis=0, ddof=1) / np.sqrt(n_blocks)


#: a correlation time is trusted only on a series at least this many times longer: a shorter
#: one cuts the windowed sum of the autocorrelation short and underestimates it (emcee's own
#: criterion, after Sokal)
MIN_TAUS = 50


def correlated_sem(x: np.ndarray) -> dict[str, float]:
    """The mean of a correlated series and its standard error from its integrated
    autocorrelation time tau (in samples; Sokal's automatic window, c = 5, by emcee):
    n_eff = n / tau independent samples, error = std / sqrt(n_eff). ``trusted`` says whether
    the series is at least MIN_TAUS times tau long, so that tau itself can be believed."""
    x = np.asarray(x, float)
    if len(x) < 2:
        raise TooShort(f"{len(x)} samples have no spread")
    from emcee import autocorr

    tau = max(1.0, float(autocorr.integrated_time(x, c=5, tol=0, has_walkers=False)[0]))
    n_eff = len(x) / tau
    return dict(mean=float(x.mean()), sem=float(x.std(ddof=1) / np.sqrt(n_eff)), tau=tau, n_eff=n_eff,
                trusted=bool(len(x) >= MIN_TAUS * tau))


def over_realisations(x) -> tuple[float, float]:
    """The mean of independent realisations' numbers and its standard error (NaN with fewer
    than two); the ones that have no number (NaN) are left out."""
    x = np.asarray(x, float)
    x = x[np.isfinite(x)]
    if len(x) == 0:
        return np.nan, np.nan
    return float(x.mean()), float(x.std(ddof=1) / np.sqrt(len(x))) if len(x) > 1 else np.nan


#: where an error over realisations comes from (``over_runs``): their spread, or their block errors
FROM_REALISATIONS, FROM_BLOCKS = "realisations", "blocks"


def over_runs(values, block_errors) -> tuple:
    """The mean of independent runs' numbers (axis 0), its error, the samples that error rests
    on, and where it comes from: the larger of the runs' standard error and their block errors
    combined, sqrt(Σ e²) / n. Realisations can spread by less than each run fluctuates (four
    seeds of one lattice gave theta_r by momentum balance to 0.011 degree, each run's block
    error 0.10), and a few can spread by more than their block errors say (two smoke seeds' h
    differed by 5 block errors). The samples: n runs, or the N_BLOCKS blocks of a run."""
    x, e = np.asarray(values, float), np.asarray(block_errors, float)
    n = len(x)
    spread = x.std(axis=0, ddof=1) / np.sqrt(n) if n > 1 else np.full_like(x[0], np.nan)
    blocks = np.sqrt((e**2).sum(axis=0)) / n
    larger = spread > blocks
    return (x.mean(axis=0), np.where(larger, spread, blocks), np.where(larger, n, N_BLOCKS),
            np.where(larger, FROM_REALISATIONS, FROM_BLOCKS))


def critical_z(n_compared: int, dof: float = N_BLOCKS - 1, alpha: float = 0.01) -> float:
    """The |difference| / combined error that any of ``n_compared`` comparisons exceeds by chance
    with probability ``alpha`` when nothing is wrong. An error from n blocks (or seeds) is itself
    uncertain, so the ratio follows Student's t with ``dof`` degrees of freedom (n - 1 for one
    error; :func:`welch_dof` for two), not a Gaussian; Bonferroni over the comparisons. A flat
    3 over 17 bins with 10 blocks would raise a false alarm 23% of the time."""
    from scipy import stats

    return float(stats.t.isf(alpha / (2 * n_compared), dof))


def welch_dof(sa, na: int, sb, nb: int):
    """Welch-Satterthwaite degrees of freedom of hypot(sa, sb), errors from na and nb samples."""
    sa, sb = np.asarray(sa, float) ** 2, np.asarray(sb, float) ** 2
    return (sa + sb) ** 2 / (sa**2 / (na - 1) + sb**2 / (nb - 1))


def trend(t: np.ndarray, x: np.ndarray, n_blocks: int = N_BLOCKS) -> tuple[float, float]:
    """The slope of x against t and its standard error: a straight line through the means of
    ``n_blocks`` contiguous blocks (the samples themselves are correlated), its error from the
    scatter about it (n_blocks - 2 degrees of freedom)."""
    tb, xb = block_means(t, n_blocks), block_means(x, n_blocks)
    (slope, _), cov = np.polyfit(tb, xb, 1, cov=True)
    return float(slope), float(np.sqrt(cov[0, 0]))


#: a run is steady when no observable drifts: the slopes of its observables over the averaged
#: window are each within the bound that any of them exceeds by chance with this probability
STEADY_ALPHA = 0.01


def drift_bound(n_series: int) -> float:
    """The bound on |slope| / error (``trend``, from N_BLOCKS blocks) that any of ``n_series``
    steady series exceeds by chance with probability STEADY_ALPHA."""
    return critical_z(n_series, dof=N_BLOCKS - 2, alpha=STEADY_ALPHA)


def agree(a: float, sa: float, b: float, sb: float, k: float = 3.0) -> bool:
    """|a - b| within k combined standard errors."""
    return bool(abs(a - b) <= k * np.hypot(sa, sb))


def mser_start(x: np.ndarray, batch: int = 5) -> int:
    """Index at which the initial transient of ``x`` ends, by MSER-5 (White, Simulation 69, 323
    (1997)): in batches of ``batch`` samples, the truncation d that minimises the squared
    standard error of the remaining mean, sum (x_i - mean)^2 / (n - d)^2, searched over the
    first half of the series so that enough is left to average."""
    x = np.asarray(x, float)
    n_b = len(x) // batch
    if n_b < 4:
        raise TooShort(f"{len(x)} samples are too few to find the end of a transient")
    b = x[: n_b * batch].reshape(n_b, batch).mean(axis=1)
    scores = [np.sum((b[d:] - b[d:].mean()) ** 2) / (n_b - d) ** 2 for d in range(n_b // 2)]
    return int(np.argmin(scores)) * batch
