"""Current, Gauss-Markov process and measurement noise (random numbers drawn outside)."""

from __future__ import annotations

import math

import numpy as np
import pytest

from auv_vehicles.remus100 import current_ned, gauss_markov_step, measure


def test_current_flows_toward_its_direction():
    vn, ve, vd = current_ned(0.5, math.pi / 2, -0.1)
    assert vn == pytest.approx(0.0, abs=1e-16) and ve == 0.5 and vd == -0.1
    assert current_ned(0.5, math.pi, 0.0)[0] == -0.5


def test_gauss_markov_stationary_mean_variance_and_correlation():
    """A long seeded run from a stationary start: mean 0, variance sigma^2 / (2 mu), lag-one
    correlation exp(-mu h), each within five standard errors of an AR(1) sample."""
    mu, sigma, h, n = 0.05, 0.1, 0.5, 200_000
    rng = np.random.default_rng(2024)
    w = rng.standard_normal(n)
    var = sigma * sigma / (2 * mu)
    x = math.sqrt(var) * rng.standard_normal()
    xs = np.empty(n)
    for k in range(n):
        x = gauss_markov_step(x, mu, sigma, w[k], h)
        xs[k] = x
    rho = math.exp(-mu * h)
    n_eff = n * (1 - rho) / (1 + rho)
    assert abs(xs.mean()) < 5 * math.sqrt(var / n_eff)
    se_var = var * math.sqrt(2 * (1 + rho * rho) / ((1 - rho * rho) * n))
    assert abs(xs.var() - var) < 5 * se_var
    r1 = np.corrcoef(xs[:-1], xs[1:])[0, 1]
    assert abs(r1 - rho) < 5 * math.sqrt((1 - rho * rho) / n) + 1e-3


def test_gauss_markov_exact_for_any_step_and_random_walk_limit():
    """Two steps of h equal one of 2h in distribution: the means (w = 0) compose exactly and
    the variances add up; mu -> 0 is the random walk."""
    mu, sigma, h = 0.3, 0.2, 0.7
    x1 = gauss_markov_step(gauss_markov_step(1.0, mu, sigma, 0.0, h), mu, sigma, 0.0, h)
    assert x1 == pytest.approx(gauss_markov_step(1.0, mu, sigma, 0.0, 2 * h), rel=1e-15)
    g1 = gauss_markov_step(0.0, mu, sigma, 1.0, h)
    var2 = g1 * g1 * math.exp(-2 * mu * h) + g1 * g1
    assert var2 == pytest.approx(gauss_markov_step(0.0, mu, sigma, 1.0, 2 * h) ** 2)
    assert gauss_markov_step(0.5, 0.0, sigma, 1.5, h) == 0.5 + sigma * math.sqrt(h) * 1.5
    assert gauss_markov_step(0.5, 1e-14, sigma, 1.5, h) == pytest.approx(
        gauss_markov_step(0.5, 0.0, sigma, 1.5, h), rel=1e-12)


def test_measure_adds_bias_and_scaled_white_noise():
    rng = np.random.default_rng(5)
    s, white, bias, std = (tuple(rng.normal(size=12)) for _ in range(4))
    assert np.array_equal(measure(s, white, bias, std),
                          np.array(s) + np.array(bias) + np.array(std) * np.array(white))


def test_water_velocity_is_the_body_velocity_less_the_current_in_body_axes():
    """nu - R^T v_c, R from scipy's ZYX Euler rotation (an independent reference)."""
    from scipy.spatial.transform import Rotation

    from auv_vehicles.remus100 import water_velocity

    rng = np.random.default_rng(5)
    for _ in range(20):
        phi, theta, psi = rng.uniform(-1.2, 1.2, 3)
        s = (1.0, 2.0, 3.0, phi, theta, psi, *rng.uniform(-2.0, 2.0, 6))
        v_c = tuple(rng.uniform(-0.5, 0.5, 3))
        R = Rotation.from_euler("ZYX", [psi, theta, phi]).as_matrix()  # body to NED
        want = np.array(s[6:9]) - R.T @ np.array(v_c)
        assert np.allclose(water_velocity(s, v_c), want, rtol=0.0, atol=1e-14)
    level = (0.0,) * 6 + (1.5, 0.0, 0.0, 0.0, 0.0, 0.0)
    assert water_velocity(level, current_ned(0.4, 0.0, 0.0)) == pytest.approx((1.1, 0.0, 0.0))
