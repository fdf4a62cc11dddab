"""Fragility curves: the probability that a run reaches a damage state at a shaking intensity Sa(T1),

    P(DS | Sa = x) = Phi( ln(x / theta) / beta ),

a lognormal with median theta (g) and dispersion beta, fitted by maximum likelihood (Baker 2015, "Efficient
analytical fragility function fitting using dynamic structural analysis", Earthquake Spectra 31(1)):

- IDA data (`fit_capacities`): each record's capacity c_i, the Sa at which its IDA curve first reaches the state;
  the lognormal MLE of the c_i (that of scipy.stats.lognorm.fit with location 0: ln theta = mean ln c_i,
  beta = std ln c_i, n in the denominator). A record that never reached the state up to its highest run is right-censored there
  (the censored likelihood, maximised by scipy.optimize): its capacity is known only to be above it.
- stripes (`fit_stripes`): at each Sa x_j, z_j of n_j runs reached the state; theta, beta maximise the binomial
  likelihood  sum_j ln C(n_j, z_j) + z_j ln p_j + (n_j - z_j) ln(1 - p_j),  p_j = Phi(ln(x_j / theta) / beta)
  (scipy.optimize.minimize on ln theta, ln beta).

The intervals are 95 % bootstrap intervals over records (scipy.stats.bootstrap, percentile, seeded): the records
are resampled, the fit repeated. A controller's theta against the passive TMD's, theta_A / theta_P, is a paired
bootstrap over the same records.

The collapse margin ratio (FEMA P695 section 7.2) is the median collapse capacity over a reference intensity;
here the MCE-level Sa(T1) of FEMA P695's seismic design category D_max (Table 5-1: S_MS = 1.5 g, S_M1 = 0.9 g):
Sa_MT = S_M1 / T1 for T1 above T_s = S_M1 / S_MS = 0.6 s, else S_MS.
"""
from __future__ import annotations

import math
from dataclasses import asdict, dataclass

import numpy as np
from scipy import optimize, special, stats

from .stats import BOOTSTRAP_SEED, CONFIDENCE

FIT_RESAMPLES = 999  # bootstrap resamples of a fit (each a maximum-likelihood fit: more cost without more digits)
SMS_G, SM1_G = 1.5, 0.9  # FEMA P695 Table 5-1, SDC D_max: the MCE spectrum's short-period and 1-s accelerations


def mce_sa_g(t1_s: float) -> float:
    """The MCE-level Sa(T1) (g) of FEMA P695's SDC D_max: S_M1 / T1, at most S_MS."""
    return float(min(SMS_G, SM1_G / t1_s))


@dataclass(frozen=True)
class Fragility:
    """A fitted lognormal fragility: median theta (g), dispersion beta, n records, their 95 % bootstrap intervals;
    censored: records that never reached the state."""
    n: int
    theta: float
    beta: float
    theta_ci: tuple[float, float] = (math.nan, math.nan)
    beta_ci: tuple[float, float] = (math.nan, math.nan)
    censored: int = 0

    def probability(self, sa_g) -> np.ndarray:
        """P(DS | Sa) of the fit."""
        return stats.norm.cdf(np.log(np.asarray(sa_g, dtype=float) / self.theta) / self.beta)

    def to_dict(self) -> dict:
        return asdict(self)


def _mle_capacities(c: np.ndarray, reached: np.ndarray) -> tuple[float, float]:
    """(theta, beta): the lognormal MLE of capacities c, right-censored where not reached. Uncensored it is in
    closed form (what scipy.stats.lognorm.fit(c, floc=0) returns: the mean and the n-denominator standard
    deviation of ln c); censored, the likelihood  prod_reached phi(z_i) / (beta c_i)  prod_censored (1 - Phi(z_i)),
    z_i = ln(c_i / theta) / beta, is maximised by scipy.optimize.minimize from the uncensored estimate."""
    lc = np.log(c)
    if np.all(reached):
        return float(np.exp(lc.mean())), float(lc.std())
    u, r = lc[reached], lc[~reached]

    def nll(p):  # ln phi(z) = -z^2 / 2 - ln sqrt(2 pi); ln(1 - Phi(z)) = log_ndtr(-z)
        mu, b = p[0], math.exp(p[1])
        zu = (u - mu) / b
        return 0.5 * zu @ zu + len(u) * p[1] - np.sum(special.log_ndtr((mu - r) / b))
    start = np.array([lc.mean(), math.log(max(lc.std(), 0.05))])
    res = optimize.minimize(nll, start, method="Nelder-Mead", options={"xatol": 1e-7, "fatol": 1e-10})
    return float(math.exp(res.x[0])), float(math.exp(res.x[1]))


def _interval(n: int, fit, seed: int) -> tuple[tuple[float, float], ...]:
    """95 % percentile bootstrap intervals of each number fit(indices) returns, records resampled."""
    res = stats.bootstrap((np.arange(n),), lambda i: np.asarray(fit(i.astype(int)), dtype=float), vectorized=False,
                          confidence_level=CONFIDENCE, n_resamples=FIT_RESAMPLES, method="percentile",
                          random_state=np.random.default_rng(seed))
    lo, hi = np.atleast_1d(res.confidence_interval.low), np.atleast_1d(res.confidence_interval.high)
    return tuple((float(a), float(b)) for a, b in zip(lo, hi))


def fit_capacities(capacities, reached=None, seed: int = BOOTSTRAP_SEED, interval: bool = True) -> Fragility:
    """The lognormal MLE of IDA capacities (g), one per record; `reached[i]` False: record i never reached the
    state, its capacity is censored at capacities[i] (its highest Sa run)."""
    c = np.asarray(capacities, dtype=float)
    ok = np.ones(len(c), bool) if reached is None else np.asarray(reached, dtype=bool)
    if len(c) == 0 or not np.any(ok):
        return Fragility(len(c), math.nan, math.nan, censored=int(np.count_nonzero(~ok)))
    theta, beta = _mle_capacities(c, ok)
    t_ci = b_ci = (math.nan, math.nan)
    if interval and len(c) > 2 and np.ptp(c) > 0:
        t_ci, b_ci = _interval(len(c), lambda i: _mle_capacities(c[i], ok[i]) if np.any(ok[i])
                               else (math.nan, math.nan), seed)
    return Fragility(len(c), theta, beta, t_ci, b_ci, int(np.count_nonzero(~ok)))


def _mle_stripes(x: np.ndarray, reached: np.ndarray) -> tuple[float, float]:
    """(theta, beta) maximising the binomial likelihood of `reached` (records x stripes, bool) at Sa x (stripes)."""
    n = reached.shape[0]
    z = reached.sum(axis=0)
    lx = np.log(x)

    def nll(p):  # the binomial coefficients do not depend on theta, beta: left out
        zs = (lx - p[0]) / math.exp(p[1])
        return -np.sum(z * special.log_ndtr(zs) + (n - z) * special.log_ndtr(-zs))
    frac = z / n  # a start: the stripe nearest to half reached, and a moderate dispersion
    start = np.array([lx[int(np.argmin(np.abs(frac - 0.5)))], math.log(0.4)])
    res = optimize.minimize(nll, start, method="Nelder-Mead", options={"xatol": 1e-8, "fatol": 1e-10,
                                                                        "maxiter": 4000})
    return float(math.exp(res.x[0])), float(math.exp(res.x[1]))


def fit_stripes(sa_g, reached, seed: int = BOOTSTRAP_SEED, interval: bool = True) -> Fragility:
    """The binomial-likelihood fit of stripe data: `reached[i][j]` True if record i reached the state at `sa_g[j]`."""
    x, r = np.asarray(sa_g, dtype=float), np.asarray(reached, dtype=bool)
    if r.ndim != 2 or r.shape[1] != len(x):
        raise ValueError(f"fit_stripes: reached must be records x {len(x)} stripes, got shape {r.shape}")
    if not r.any() or r.all():
        return Fragility(r.shape[0], math.nan, math.nan)  # no transition: the likelihood has no maximum
    theta, beta = _mle_stripes(x, r)
    t_ci = b_ci = (math.nan, math.nan)
    if interval and r.shape[0] > 2:
        def fit(i):
            s = r[i]
            return _mle_stripes(x, s) if s.any() and not s.all() else (math.nan, math.nan)
        t_ci, b_ci = _interval(r.shape[0], fit, seed)
    return Fragility(r.shape[0], theta, beta, t_ci, b_ci)


@dataclass(frozen=True)
class ThetaRatio:
    """theta_A / theta_B on the same records, with its 95 % paired bootstrap interval."""
    ratio: float
    ci_low: float
    ci_high: float

    def to_dict(self) -> dict:
        return asdict(self)


def theta_ratio(cap_a, cap_b, reached_a=None, reached_b=None, seed: int = BOOTSTRAP_SEED) -> ThetaRatio:
    """The ratio of the capacity fits of A and B (one capacity per record, the same records in the same order)."""
    a, b = np.asarray(cap_a, dtype=float), np.asarray(cap_b, dtype=float)
    ra = np.ones(len(a), bool) if reached_a is None else np.asarray(reached_a, dtype=bool)
    rb = np.ones(len(b), bool) if reached_b is None else np.asarray(reached_b, dtype=bool)
    if len(a) != len(b):
        raise ValueError(f"theta_ratio: {len(a)} capacities against {len(b)}")
    if not (ra.any() and rb.any()):
        return ThetaRatio(math.nan, math.nan, math.nan)

    def ratio(i):
        if not (ra[i].any() and rb[i].any()):
            return math.nan
        return _mle_capacities(a[i], ra[i])[0] / _mle_capacities(b[i], rb[i])[0]
    idx = np.arange(len(a))
    r = ratio(idx)
    lo = hi = r
    if len(a) > 2 and (np.ptp(a) > 0 or np.ptp(b) > 0):
        (lo, hi), = _interval(len(a), lambda i: [ratio(i)], seed)
    return ThetaRatio(float(r), lo, hi)
