"""Fragility fits on synthetic data drawn from a known lognormal: theta and beta recovered within their intervals."""
import math

import numpy as np
import pytest
from scipy import stats

from atmd_mujoco.fragility import fit_capacities, fit_stripes, mce_sa_g, theta_ratio

THETA, BETA = 0.8, 0.4


def capacities(n, seed, theta=THETA, beta=BETA):
    return theta * np.exp(beta * np.random.default_rng(seed).standard_normal(n))


def test_ida_capacities_recover_theta_and_beta_within_the_interval():
    c = capacities(60, 1)
    f = fit_capacities(c)
    shape, _, scale = stats.lognorm.fit(c, floc=0)  # SciPy's MLE: the same numbers
    assert math.isclose(f.theta, scale, rel_tol=1e-9) and math.isclose(f.beta, shape, rel_tol=1e-9)
    assert f.theta_ci[0] < THETA < f.theta_ci[1] and f.beta_ci[0] < BETA < f.beta_ci[1]
    assert f.theta_ci[1] - f.theta_ci[0] < 0.4  # an interval that says something


def test_censored_records_are_capacities_above_their_last_run():
    c = capacities(60, 2)
    top = 1.2  # the hunt stopped at 1.2 g: records stronger than that are known only to be above it
    reached = c <= top
    f = fit_capacities(np.minimum(c, top), reached)
    assert f.censored == int(np.count_nonzero(~reached)) > 5
    assert f.theta_ci[0] < THETA < f.theta_ci[1] and f.beta_ci[0] < BETA < f.beta_ci[1]
    cd = stats.lognorm.fit(stats.CensoredData(uncensored=c[reached], right=np.full((~reached).sum(), top)), floc=0)
    assert math.isclose(f.theta, cd[2], rel_tol=1e-4) and math.isclose(f.beta, cd[0], rel_tol=1e-4)  # SciPy's
    naive = fit_capacities(np.minimum(c, top), interval=False)  # treating them as reached biases theta low
    assert naive.theta < f.theta


@pytest.mark.slow  # 999 bootstrap fits (the censored fit's test keeps the bootstrap in the quick subset)
def test_stripes_binomial_likelihood_recovers_theta_and_beta():
    c = capacities(40, 3)
    sa = np.array([0.3, 0.5, 0.7, 0.9, 1.2, 1.6, 2.2])
    reached = c[:, None] <= sa[None, :]
    f = fit_stripes(sa, reached)
    assert f.theta_ci[0] < THETA < f.theta_ci[1] and f.beta_ci[0] < BETA < f.beta_ci[1]
    p = f.probability(sa)  # the fit follows the observed fractions
    assert np.max(np.abs(p - reached.mean(axis=0))) < 0.12


def test_theta_ratio_of_a_stronger_controller():
    base = capacities(60, 4)
    better = capacities(60, 5, theta=1.5 * THETA)  # independent draws, theta 1.5 times as high
    r = theta_ratio(better, base)
    assert r.ci_low < 1.5 < r.ci_high and r.ci_low > 1.1
    same = theta_ratio(base, base)
    assert same.ratio == 1.0


def test_mce_reference():
    assert mce_sa_g(2.0) == 0.45 and mce_sa_g(0.3) == 1.5
