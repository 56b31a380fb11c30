"""The statistics of position errors (insdesign.core.statistics): the CEP and the radii of
2-D Gaussians against their closed forms and samples, and the intervals of a sample."""

import math

import numpy as np
import pytest

from insdesign.core.statistics import cep_from_covariance, percentile_interval, rms_interval


# ------------------------------------------------------------------ radii of 2-D Gaussians
def test_cep_closed_forms():
    s = 3.0
    assert cep_from_covariance(np.diag([s * s, s * s])) == pytest.approx(
        s * math.sqrt(2 * math.log(2)), rel=1e-12)               # measured 9.9e-14
    assert cep_from_covariance(np.diag([s * s, 0.0])) == pytest.approx(
        s * 0.6744897501960817, rel=1e-12)                       # measured 2.2e-13
    assert cep_from_covariance(np.zeros((2, 2))) == 0.0
    # rotation invariance and exact vs tabulated
    R = np.array([[math.cos(0.3), -math.sin(0.3)], [math.sin(0.3), math.cos(0.3)]])
    P = R @ np.diag([9.0, 1.0]) @ R.T
    assert cep_from_covariance(P) == pytest.approx(cep_from_covariance(np.diag([9.0, 1.0])),
                                                   rel=1e-12)
    # the tabulated CEP against the exact one: measured 3.5e-8
    assert cep_from_covariance(P) == pytest.approx(cep_from_covariance(P, exact=True), rel=2e-7)


@pytest.mark.parametrize("ratio", [1.0, 0.5, 0.1])
def test_cep_contains_half_of_samples(ratio):
    rng = np.random.default_rng(5)
    P = np.array([[4.0, 0.0], [0.0, 4.0 * ratio ** 2]])
    cep = cep_from_covariance(P)
    x = rng.multivariate_normal([0, 0], P, size=400_000)
    frac = np.mean(np.hypot(x[:, 0], x[:, 1]) <= cep)
    assert abs(frac - 0.5) < 0.003      # 4 sigma of the binomial sampling error



# ------------------------------------------------------------------ intervals of a sample
def _coverage(n, p, r, s):
    """P(r <= K <= s - 1), K ~ Binomial(n, p), summed term by term."""
    return sum(math.comb(n, k) * p ** k * (1 - p) ** (n - k) for k in range(r, s))


@pytest.mark.parametrize("n, p", [(200, 0.5), (200, 0.95), (60, 0.5), (25, 0.9)])
def test_percentile_interval_is_the_order_statistic_interval(n, p):
    x = np.arange(1.0, n + 1.0)            # x_(k) = k: the interval ends are the indices
    ci = percentile_interval(x, p)
    r = int(ci["low"]) if math.isfinite(ci["low"]) else 0
    s = int(ci["high"]) if math.isfinite(ci["high"]) else n + 1
    assert ci["coverage"] == pytest.approx(_coverage(n, p, max(r, 1), min(s, n + 1)),
                                           rel=1e-9)
    assert ci["coverage"] >= 0.95
    # neither end can move inwards with the coverage kept (the tails split evenly)
    if r >= 1:
        assert _coverage(n, p, 0, r) < 0.025 <= _coverage(n, p, 0, r + 1)
    if s <= n:
        assert _coverage(n, p, s, n + 1) <= 0.025


def test_percentile_interval_covers_the_true_percentile():
    """Distribution-free: for samples of a known distribution (exponential) the 95 %
    interval of the 95th percentile covers the true one in at least 95 % of 2000
    samples of 200 (within the binomial sampling error of that rate)."""
    rng = np.random.default_rng(5)
    true = -math.log(0.05)
    hits = 0
    for _ in range(2000):
        ci = percentile_interval(rng.exponential(size=200), 0.95)
        hits += ci["low"] <= true <= ci["high"]
    assert hits / 2000 >= 0.95 - 3 * math.sqrt(0.95 * 0.05 / 2000)


def test_rms_interval_is_the_normal_interval_of_the_mean_square():
    x = np.array([3.0, 4.0, 12.0])
    ci = rms_interval(x, 0.95)
    m, se = 169.0 / 3, float(np.std(x ** 2, ddof=1)) / math.sqrt(3)
    assert ci["value"] == pytest.approx(math.sqrt(m), rel=1e-15)
    assert ci["high"] == pytest.approx(math.sqrt(m + 1.959963984540054 * se), rel=1e-12)
    assert ci["low"] == 0.0 and ci["confidence"] == 0.95    # m - z se < 0
    one = rms_interval([2.0])
    assert one["value"] == 2.0 and one["high"] == math.inf
