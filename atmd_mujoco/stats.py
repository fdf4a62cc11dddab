"""Statistics over record sets: medians and dispersions of the responses, paired comparisons record by record.

All from SciPy:
- the median and the logarithmic standard deviation beta of a response over the records: beta is the lognormal
  maximum-likelihood shape (scipy.stats.lognorm.fit with the location at 0: the standard deviation of ln x, n in
  the denominator), the median the sample median;
- a paired comparison of controller A against B on the same records: the ratios r_i = x_A,i / x_B,i, their median,
  a 95 % paired bootstrap confidence interval of that median (scipy.stats.bootstrap, records resampled in pairs,
  percentile method, seeded: the same study gives the same interval), the share of records where A is better
  (r_i < 1: every response here is a peak, smaller is better) and the two-sided Wilcoxon signed-rank p-value of
  ln r_i (scipy.stats.wilcoxon: is the median ratio 1?), exact up to 50 records without ties, else the normal
  approximation with SciPy's tie correction.
"""
from __future__ import annotations

import math
from dataclasses import asdict, dataclass

import numpy as np
from scipy import stats

BOOTSTRAP_RESAMPLES = 9999
BOOTSTRAP_SEED = 0
CONFIDENCE = 0.95


# (key, label, unit, value of a run (a RunSummary) in SI, the factor to the unit printed)
RESPONSES = [
    ("roof", "peak roof displacement", "cm", lambda r: r.roof_m, 100.0),
    ("drift_ratio", "peak inter-story drift ratio", "%", lambda r: max(r.response.peak_drift_ratio), 100.0),
    ("floor_acc", "peak absolute floor acceleration", "m/s2", lambda r: max(r.response.peak_abs_acceleration_mps2),
     1.0),
    ("base_shear", "peak base shear", "MN", lambda r: r.response.peak_base_shear_N, 1e-6),
    ("force", "peak control force", "kN", lambda r: r.response.peak_control_force_N, 1e-3),
    ("stroke", "peak stroke", "m", lambda r: r.response.peak_tmd_stroke_m, 1.0),
    ("guard", "stroke guard time", "s", lambda r: r.stroke_guard_active_s or 0.0, 1.0),
]
RESPONSE = {key: (label, unit, fn, scale) for key, label, unit, fn, scale in RESPONSES}


def response(run, key: str) -> float | None:
    v = RESPONSE[key][2](run)
    return None if v is None else float(v)


@dataclass(frozen=True)
class Dispersion:
    n: int
    median: float
    beta: float  # nan when a value is zero (no logarithm) or with fewer than two records

    def to_dict(self) -> dict:
        return asdict(self)


def median_beta(values) -> Dispersion:
    """The sample median and the lognormal MLE beta (std of ln x) of positive values."""
    x = np.asarray(values, dtype=float)
    if len(x) == 0:
        return Dispersion(0, math.nan, math.nan)
    beta = math.nan
    if len(x) > 1 and np.all(x > 0):
        if np.ptp(x) == 0:
            beta = 0.0
        else:
            beta = float(stats.lognorm.fit(x, floc=0)[0])
    return Dispersion(len(x), float(np.median(x)), beta)


@dataclass(frozen=True)
class Paired:
    """A against B on the same n records: ratios r_i = a_i / b_i."""
    n: int
    median_ratio: float
    ci_low: float
    ci_high: float
    better: int          # records with r_i < 1
    p_value: float       # two-sided Wilcoxon signed-rank of ln r_i

    @property
    def share_better(self) -> float:
        return self.better / self.n if self.n else math.nan

    def to_dict(self) -> dict:
        return asdict(self) | {"share_better": self.share_better}

    def sentence(self, a: str, b: str, what: str) -> str:
        """'a is better than b on k of n records (...): median ratio r [lo, hi], Wilcoxon p = ...'"""
        return (f"{a} is better than {b} on {self.better} of {self.n} records ({what}): median ratio "
                f"{self.median_ratio:.3f} [{self.ci_low:.3f}, {self.ci_high:.3f}], Wilcoxon p = {self.p_value:.2g}")


def paired(a, b, seed: int = BOOTSTRAP_SEED) -> Paired:
    """The paired comparison of a against b (each one value per record, in the same order)."""
    a, b = np.asarray(a, dtype=float), np.asarray(b, dtype=float)
    if len(a) != len(b):
        raise ValueError(f"paired: {len(a)} values against {len(b)}")
    ok = (a > 0) & (b > 0)  # a ratio needs both (a zero guard time, say, has none)
    a, b = a[ok], b[ok]
    n = len(a)
    if n == 0:
        return Paired(0, math.nan, math.nan, math.nan, 0, math.nan)
    r = a / b
    med = float(np.median(r))
    if n > 1 and np.ptp(r) > 0:
        res = stats.bootstrap((a, b), lambda x, y, axis=-1: np.median(x / y, axis=axis), paired=True,
                              vectorized=True, confidence_level=CONFIDENCE, n_resamples=BOOTSTRAP_RESAMPLES,
                              method="percentile", random_state=np.random.default_rng(seed))
        lo, hi = float(res.confidence_interval.low), float(res.confidence_interval.high)
    else:
        lo = hi = med
    logs = np.log(r)
    # exact without ties or zeros (n <= 50); with them SciPy's default enumerates every sign flip (seconds), so
    # its normal approximation with the tie correction
    ties = len(np.unique(np.abs(logs))) < n or np.any(logs == 0)
    p = float(stats.wilcoxon(logs, method="approx" if ties or n > 50 else "exact").pvalue) \
        if n > 1 and np.any(logs != 0) else math.nan
    return Paired(n, med, lo, hi, int(np.count_nonzero(r < 1)), p)


def verdict(p: Paired, a: str, b: str, what: str, alpha: float = 0.05) -> str:
    """A sentence from the numbers: the claim 'a is better than b' supported, contradicted or not shown."""
    if p.n == 0:
        return f"{a} against {b} ({what}): no records"
    if p.ci_high < 1 and p.p_value < alpha:
        call = "supported"
    elif p.ci_low > 1 and p.p_value < alpha:
        call = "contradicted"
    else:
        call = "not shown (the interval holds 1 or p >= 0.05)"
    return f"{p.sentence(a, b, what)}: the claim is {call}."
