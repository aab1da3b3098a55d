"""Campaign report statistics against scipy: ranks with ties, Spearman's rho, Wilson."""

import numpy as np
import pytest
from scipy import stats

from auv_campaign.report import _ranks, spearman, wilson


def test_ranks_and_spearman_match_scipy():
    rng = np.random.default_rng(3)
    for x, y in ((rng.normal(size=500), rng.normal(size=500)),
                 (rng.integers(0, 6, 400).astype(float), rng.normal(size=400)),  # ties
                 (np.arange(50.0), np.arange(50.0) ** 3)):
        assert np.array_equal(_ranks(x), stats.rankdata(x) - 1.0)
        assert spearman(x, y) == pytest.approx(stats.spearmanr(x, y).statistic, abs=1e-12)
    assert spearman(np.ones(10), np.arange(10.0)) == 0.0  # a constant side


def test_wilson_interval_matches_scipy():
    for k, n in ((0, 10), (3, 10), (995, 1000), (1000, 1000)):
        ci = stats.binomtest(k, n).proportion_ci(method="wilson")
        assert wilson(k, n, z=stats.norm.ppf(0.975)) == pytest.approx((ci.low, ci.high), abs=1e-12)
