# Copyright 2026 The sensor_placement_ros authors
#
# Licensed under the Apache License, Version 2.0 (the "License");
# you may not use this file except in compliance with the License.
# You may obtain a copy of the License at
#
#     http://www.apache.org/licenses/LICENSE-2.0
#
# Unless required by applicable law or agreed to in writing, software
# distributed under the License is distributed on an "AS IS" BASIS,
# WITHOUT WARRANTIES OR CONDITIONS OF ANY KIND, either express or implied.
# See the License for the specific language governing permissions and
# limitations under the License.

"""
Tests of the bearing triangulation core.

Statistical tests use seeded RNGs and bands computed from the sample size (Wilson-Hilferty
chi-square quantiles, the Wishart variance of a sample covariance), so they are deterministic
and each band would fail with probability well below 1e-3 if the code were right by chance.
"""

import math
from statistics import NormalDist

from hypothesis import assume, given, settings
from hypothesis import strategies as st
import numpy as np
import pytest

from sensor_placement_ros.core import triangulation
from sensor_placement_ros.core.errors import InvalidRequestError, TriangulationError
from sensor_placement_ros.core.triangulation import (
    batch_triangulate_pairs, bearing_rad, bearing_stddev_problem, chi2_p_value,
    covariance_to_pose_covariance, DEFAULT_MIN_ANGLE_RAD, far_off_bearings, Fix,
    MAX_BEARING_ABS_RAD,
    MAX_BEARING_STDDEV_RAD, MIN_BEARING_STDDEV_RAD, PAIR_BEHIND, pair_covariance,
    PAIR_INVALID_INPUT, PAIR_OK, PAIR_PARALLEL, parallel_limit_rad, triangulate,
    triangulate_pair, wrap_angle_rad)

coord = st.floats(min_value=-50.0, max_value=50.0, allow_nan=False, allow_infinity=False)
point = st.tuples(coord, coord).map(np.array)
sigma = st.floats(min_value=1e-4, max_value=1e-1)


def paper_u(a, b, p):
    """Return the paper's U = d1 d2 / |sin angle(a, p, b)|, the angle from arccos of a dot."""
    va, vb = np.asarray(a) - p, np.asarray(b) - p
    d1, d2 = np.linalg.norm(va), np.linalg.norm(vb)
    angle = math.acos(max(-1.0, min(1.0, float(va @ vb) / (d1 * d2))))
    return d1 * d2 / abs(math.sin(angle))


def numeric_information(sensors, p, sigmas, h=1e-6):
    """Return H^T R^-1 H with H from central differences of atan2 (independent of the code)."""
    sensors = np.asarray(sensors, float)
    rows = []
    for s in sensors:
        def theta(q):
            return math.atan2(q[1] - s[1], q[0] - s[0])
        rows.append([(theta(p + [h, 0]) - theta(p - [h, 0])) / (2 * h),
                     (theta(p + [0, h]) - theta(p - [0, h])) / (2 * h)])
    big_h = np.array(rows)
    return big_h.T @ np.diag(1.0 / np.asarray(sigmas) ** 2) @ big_h


def good_geometry(a, b, p, min_sin=0.05, min_d=0.5):
    """Return whether (a, b) see p from >= min_d with an angle of at least asin(min_sin)."""
    va, vb = a - p, b - p
    d1, d2 = np.linalg.norm(va), np.linalg.norm(vb)
    if d1 < min_d or d2 < min_d:
        return False
    return abs(va[0] * vb[1] - va[1] * vb[0]) / (d1 * d2) >= min_sin


def random_geometries(rng, count, n_sensors, min_sin=0.25):
    """Yield (sensors (n, 2), target (2,)) with every pair well conditioned."""
    out = []
    while len(out) < count:
        target = rng.uniform(-10, 10, 2)
        rng_m = rng.uniform(1.0, 25.0, n_sensors)
        ang = rng.uniform(-np.pi, np.pi, n_sensors)
        sensors = target + rng_m[:, None] * np.c_[np.cos(ang), np.sin(ang)]
        if all(good_geometry(sensors[i], sensors[j], target, min_sin)
               for i in range(n_sensors) for j in range(i + 1, n_sensors)):
            out.append((sensors, target))
    return out


def chi2_band(k, alpha):
    """Two-sided (1 - alpha) band of a chi2(k) variable (Wilson-Hilferty)."""
    z = NormalDist().inv_cdf(1.0 - alpha / 2.0)
    c = 2.0 / (9.0 * k)
    return k * (1 - c - z * math.sqrt(c)) ** 3, k * (1 - c + z * math.sqrt(c)) ** 3


# --------------------------------------------------------------------------- exact recovery


def test_pair_hand_derived_fix():
    # Rays at 45 and 135 deg from (0,0) and (10,0) meet at (5,5); d = 5*sqrt(2), sin = 1, the
    # rays are perpendicular so Sigma = sigma^2 * 50 * (u_a u_a^T + u_b u_b^T) = 50 sigma^2 I.
    fix = triangulate_pair((0.0, 0.0), math.pi / 4, (10.0, 0.0), 3 * math.pi / 4, 0.01, 0.01)
    assert isinstance(fix, Fix)
    np.testing.assert_allclose(fix.position, [5.0, 5.0], atol=1e-12)
    np.testing.assert_allclose(fix.covariance, 50 * 1e-4 * np.eye(2), atol=1e-15)
    assert fix.gdop == pytest.approx(50.0)
    assert fix.iterations == 0 and fix.chi2 == 0.0
    np.testing.assert_array_equal(fix.residuals_rad, [0.0, 0.0])


def test_pair_unequal_noise_hand_derived():
    # Same geometry, sigma_a = 0.01, sigma_b = 0.03: noise of a slides along ray b (direction
    # (-1, 1)/sqrt 2), so Sigma = 50 (sa^2 u_b u_b^T + sb^2 u_a u_a^T).
    fix = triangulate_pair([0, 0], math.pi / 4, [10, 0], 3 * math.pi / 4, 0.01, 0.03)
    ua, ub = np.array([1, 1]) / math.sqrt(2), np.array([-1, 1]) / math.sqrt(2)
    expect = 50 * (1e-4 * np.outer(ub, ub) + 9e-4 * np.outer(ua, ua))
    np.testing.assert_allclose(fix.covariance, expect, rtol=1e-12, atol=1e-18)


@settings(max_examples=200, deadline=None)
@given(point, point, point)
def test_pair_recovers_noiseless_position(a, b, p):
    assume(good_geometry(a, b, p, min_sin=0.02))
    fix = triangulate_pair(a, bearing_rad(a, p), b, bearing_rad(b, p), 1e-3, 1e-3)
    np.testing.assert_allclose(fix.position, p, atol=1e-9 * (1 + np.abs(p).max()) * 60)


@pytest.mark.parametrize('n_sensors', [3, 4])
def test_n_rays_recover_noiseless_position(n_sensors):
    rng = np.random.default_rng(10 + n_sensors)
    for sensors, target in random_geometries(rng, 25, n_sensors, min_sin=0.1):
        theta = bearing_rad(sensors, target) + 2 * np.pi * rng.integers(-3, 4, n_sensors)
        sig = rng.uniform(1e-3, 1e-2, n_sensors)
        fix = triangulate(sensors, theta, sig)
        np.testing.assert_allclose(fix.position, target, atol=1e-9)
        np.testing.assert_allclose(fix.residuals_rad, 0.0, atol=1e-12)
        assert fix.chi2 < 1e-12
        assert fix.iterations <= 2


def test_triangulate_two_rays_matches_pair():
    a, b, p = np.array([1.0, -2.0]), np.array([7.0, 3.0]), np.array([-3.0, 6.0])
    ta, tb = bearing_rad(a, p), bearing_rad(b, p)
    pair = triangulate_pair(a, ta, b, tb, 2e-3, 5e-3)
    many = triangulate(np.stack([a, b]), [ta, tb], [2e-3, 5e-3])
    np.testing.assert_allclose(many.position, pair.position, atol=1e-12)
    np.testing.assert_allclose(many.covariance, pair.covariance, rtol=1e-9)
    assert many.gdop == pytest.approx(pair.gdop, rel=1e-9)


# --------------------------------------------------------------------------- covariance / GDOP


def _det_tolerance(covariance: np.ndarray) -> float:
    """
    Return the relative tolerance of sqrt(det) of a computed 2 x 2 covariance: 1e-6.

    Unless the matrix is so ill-conditioned (noise ratios of 600 and rays 60 m long reach a
    condition number of 1e11) that rounding alone moves its determinant further: then
    4 eps cond, the error bound of a determinant at that condition number.
    """
    return max(1e-6, 4.0 * np.finfo(float).eps * float(np.linalg.cond(covariance)))


@settings(max_examples=300, deadline=None)
@given(point, point, point, sigma, sigma)
def test_covariance_determinant_equals_paper_gdop(a, b, p, sig_a, sig_b):
    # Derived in the module docstring: sqrt(det Sigma) = sigma_a sigma_b U, constant exactly 1.
    # Rays closer to parallel than 3 (sigma_a + sigma_b) are refused (tested below).
    noisiest = max(sig_a, sig_b)
    assume(good_geometry(a, b, p, min_sin=max(0.02, 1.001 * math.sin(
        float(parallel_limit_rad(DEFAULT_MIN_ANGLE_RAD, noisiest, noisiest))))))
    u = paper_u(a, b, p)
    ta, tb = bearing_rad(a, p), bearing_rad(b, p)
    for s_a, s_b in ((sig_a, sig_a), (sig_a, sig_b)):
        fix = triangulate_pair(a, ta, b, tb, s_a, s_b)
        assert math.sqrt(np.linalg.det(fix.covariance)) == pytest.approx(
            s_a * s_b * u, rel=_det_tolerance(fix.covariance))
        assert fix.gdop == pytest.approx(u, rel=1e-6)
        cov = pair_covariance(a, b, p, s_a, s_b)
        assert math.sqrt(np.linalg.det(cov)) == pytest.approx(
            s_a * s_b * u, rel=_det_tolerance(cov))
    # The Gauss-Newton path reports the same GDOP for two rays.
    assert triangulate(np.stack([a, b]), [ta, tb], sig_a).gdop == pytest.approx(u, rel=1e-6)


@pytest.mark.parametrize('n_sensors', [2, 3, 4])
def test_covariance_is_inverse_numeric_information(n_sensors):
    rng = np.random.default_rng(n_sensors)
    for sensors, target in random_geometries(rng, 10, n_sensors, min_sin=0.1):
        sig = rng.uniform(1e-3, 2e-2, n_sensors)
        fix = triangulate(sensors, bearing_rad(sensors, target), sig)
        info = numeric_information(sensors, target, sig)
        np.testing.assert_allclose(fix.covariance, np.linalg.inv(info), rtol=1e-5)
        gram = numeric_information(sensors, target, np.ones(n_sensors))
        assert fix.gdop == pytest.approx(1 / math.sqrt(np.linalg.det(gram)), rel=1e-5)


def test_pair_covariance_broadcasts_and_matches_scalar_fix():
    rng = np.random.default_rng(3)
    geoms = random_geometries(rng, 50, 2, min_sin=0.1)
    a = np.array([g[0][0] for g in geoms])
    b = np.array([g[0][1] for g in geoms])
    p = np.array([g[1] for g in geoms])
    cov = pair_covariance(a, b, p, 1e-3, np.linspace(1e-3, 1e-2, 50))
    assert cov.shape == (50, 2, 2)
    for k in (0, 17, 49):
        fix = triangulate_pair(a[k], bearing_rad(a[k], p[k]), b[k], bearing_rad(b[k], p[k]),
                               1e-3, np.linspace(1e-3, 1e-2, 50)[k])
        np.testing.assert_allclose(cov[k], fix.covariance, rtol=1e-8)
    with pytest.raises(TriangulationError):
        pair_covariance([0, 0], [2, 0], [1, 0], 1e-3, 1e-3)  # collinear: infinite
    with pytest.raises(TriangulationError):
        pair_covariance([0, 0], [2, 0], [0, 0], 1e-3, 1e-3)  # on the sensor
    with pytest.raises(InvalidRequestError):
        pair_covariance([0, np.nan], [2, 0], [1, 1], 1e-3, 1e-3)
    with pytest.raises(InvalidRequestError):
        pair_covariance([0, 0], [2, 0], [1, 1], 0.0, 1e-3)


def test_gauss_newton_reaches_a_weighted_least_squares_minimum():
    rng = np.random.default_rng(7)
    for sensors, target in random_geometries(rng, 10, 4, min_sin=0.1):
        sig = rng.uniform(5e-3, 3e-2, 4)
        theta = bearing_rad(sensors, target) + rng.normal(0, sig)
        fix = triangulate(sensors, theta, sig)

        def cost(q):
            return float(np.sum((wrap_angle_rad(theta - bearing_rad(sensors, q)) / sig) ** 2))
        assert fix.chi2 == pytest.approx(cost(fix.position), rel=1e-9)
        # Stationary: the Gauss-Newton step J^-1 H^T R^-1 r left at the estimate is below a few
        # times the 1e-9 m tolerance (and far below the 1-sigma size of the fix).
        d = fix.position - sensors
        r2 = (d ** 2).sum(axis=1)
        big_h = np.c_[-d[:, 1] / r2, d[:, 0] / r2]
        grad = big_h.T @ (fix.residuals_rad / sig ** 2)
        remaining = np.linalg.solve(big_h.T @ (big_h / sig[:, None] ** 2), grad)
        assert np.linalg.norm(remaining) <= 1e-8
        # A minimum: no nearby point on a ring of 1-sigma-ellipse size does better.
        radius = math.sqrt(np.trace(fix.covariance))
        for ang in np.linspace(0, 2 * np.pi, 16, endpoint=False):
            q = fix.position + radius * np.array([math.cos(ang), math.sin(ang)])
            assert cost(q) > fix.chi2


def test_bearings_across_the_branch_cut():
    # The robot is left of every camera: bearings near +-pi, noise crosses the cut.
    target = np.array([-5.0, 0.0])
    sensors = np.array([[5.0, 0.5], [6.0, -0.7], [4.0, 3.0], [4.0, -3.5]])
    theta = bearing_rad(sensors, target)
    rng = np.random.default_rng(0)
    straddles = 0
    for _ in range(20):
        noisy = wrap_angle_rad(theta + rng.normal(0, 0.01, 4))
        straddles += bool(np.any(noisy > 3.0) and np.any(noisy < -3.0))
        fix = triangulate(sensors, noisy, 0.01)
        assert np.linalg.norm(fix.position - target) < 1.0
        assert np.abs(fix.residuals_rad).max() < 0.05
    assert straddles >= 10  # the case is really exercised
    # Exactly at the cut: a bearing of pi and of -pi are the same ray.
    fix_a = triangulate_pair([0, 0], math.pi, [-5, -5], math.pi / 2, 1e-3, 1e-3)
    fix_b = triangulate_pair([0, 0], -math.pi, [-5, -5], math.pi / 2, 1e-3, 1e-3)
    np.testing.assert_allclose(fix_a.position, [-5, 0], atol=1e-12)
    np.testing.assert_allclose(fix_b.position, [-5, 0], atol=1e-12)


def test_wrap_angle_range_and_identity():
    a = np.array([-7 * np.pi, -np.pi, -1e-300, 0.0, 1.0, np.pi, 3 * np.pi, 100.0])
    w = wrap_angle_rad(a)
    assert np.all(w > -np.pi) and np.all(w <= np.pi)
    np.testing.assert_allclose(np.cos(w), np.cos(a), atol=1e-12)
    np.testing.assert_allclose(np.sin(w), np.sin(a), atol=1e-12)
    assert w[1] == pytest.approx(np.pi) and w[5] == pytest.approx(np.pi)


# --------------------------------------------------------------------------- Monte Carlo


def test_monte_carlo_pair_nees_and_sample_covariance():
    rng = np.random.default_rng(20260101)
    n_geom, n = 20, 2000
    sig = 1e-3
    geoms = random_geometries(rng, n_geom, 2)
    low_g, high_g = chi2_band(2 * n, 1e-3 / n_geom)  # Bonferroni over the geometries
    all_nees = []
    for sensors, target in geoms:
        a = np.broadcast_to(sensors[0], (n, 2))
        b = np.broadcast_to(sensors[1], (n, 2))
        sig_ab = sig * np.array([1.0, rng.uniform(0.5, 2.0)])
        ta = bearing_rad(sensors[0], target) + rng.normal(0, sig_ab[0], n)
        tb = bearing_rad(sensors[1], target) + rng.normal(0, sig_ab[1], n)
        pos, cov, valid = batch_triangulate_pairs(a, ta, b, tb, sig_ab[0], sig_ab[1])
        assert valid.all()
        err = pos - target
        nees = np.einsum('ni,nij,nj->n', err, np.linalg.inv(cov), err)
        assert low_g <= nees.sum() <= high_g, (nees.mean(), low_g / n, high_g / n)
        all_nees.append(nees)
        # Sample covariance about the truth versus the first-order covariance at the truth.
        true_cov = pair_covariance(sensors[0], sensors[1], target, sig_ab[0], sig_ab[1])
        sample = err.T @ err / n
        fro = np.linalg.norm(true_cov)
        # Wishart: E|S - Sigma|_F^2 = (|Sigma|_F^2 + tr(Sigma)^2) / n; 4 RMS is a < 1e-4 tail.
        band = 4 * math.sqrt((fro ** 2 + np.trace(true_cov) ** 2) / n) / fro
        assert np.linalg.norm(sample - true_cov) / fro <= band
        # The covariance reported at the noisy estimates is the one at the truth to first order.
        assert np.abs(cov.mean(axis=0) - true_cov).max() <= 0.02 * fro
    total = np.concatenate(all_nees)
    low, high = chi2_band(2 * total.size, 1e-3)
    assert low <= total.sum() <= high


def test_monte_carlo_n_rays_nees_and_sample_covariance():
    rng = np.random.default_rng(4242)
    n_geom, n = 8, 600
    geoms = random_geometries(rng, n_geom // 2, 3) + random_geometries(rng, n_geom // 2, 4)
    low_g, high_g = chi2_band(2 * n, 1e-3 / n_geom)
    total = []
    for sensors, target in geoms:
        k = len(sensors)
        sig = rng.uniform(0.5e-3, 2e-3, k)
        theta = bearing_rad(sensors, target)
        err = np.empty((n, 2))
        nees = np.empty(n)
        chi2 = np.empty(n)
        for i in range(n):
            fix = triangulate(sensors, theta + rng.normal(0, sig), sig)
            err[i] = fix.position - target
            nees[i] = err[i] @ np.linalg.solve(fix.covariance, err[i])
            chi2[i] = fix.chi2
        assert low_g <= nees.sum() <= high_g, nees.mean()
        true_cov = np.linalg.inv(numeric_information(sensors, target, sig))
        fro = np.linalg.norm(true_cov)
        band = 4 * math.sqrt((fro ** 2 + np.trace(true_cov) ** 2) / n) / fro
        assert np.linalg.norm(err.T @ err / n - true_cov) / fro <= band
        # The least-squares residual sum is chi2(N - 2).
        lo_c, hi_c = chi2_band((k - 2) * n, 1e-3 / n_geom)
        assert lo_c <= chi2.sum() <= hi_c
        total.append(nees)
    total = np.concatenate(total)
    low, high = chi2_band(2 * total.size, 1e-3)
    assert low <= total.sum() <= high


# --------------------------------------------------------------------------- degenerate input


def test_fewer_than_two_bearings():
    with pytest.raises(InvalidRequestError):
        triangulate([[0.0, 0.0]], [0.3], [1e-3])
    with pytest.raises(InvalidRequestError):
        triangulate(np.zeros((0, 2)), [], [])


@pytest.mark.parametrize('sensors, bearings, stddevs', [
    ([[0, 0], [1, 0], [0, 1]], [0.1, 0.2], [1e-3, 1e-3, 1e-3]),
    ([[0, 0], [1, 0]], [0.1, 0.2, 0.3], [1e-3, 1e-3]),
    ([[0, 0], [1, 0]], [0.1, 0.2], [1e-3, 1e-3, 1e-3]),
    ([[0, 0, 0], [1, 0, 0]], [0.1, 0.2], [1e-3, 1e-3]),
    ([0.0, 1.0], [0.1, 0.2], [1e-3, 1e-3]),
    ([[0, 0], [1, 0]], [[0.1, 0.2]], [1e-3, 1e-3]),
])
def test_mismatched_shapes(sensors, bearings, stddevs):
    with pytest.raises(InvalidRequestError):
        triangulate(sensors, bearings, stddevs)


@pytest.mark.parametrize('bad', [np.nan, np.inf, -np.inf])
def test_non_finite_input(bad):
    good_s, good_t, good_sd = [[0.0, 0.0], [10.0, 0.0]], [math.pi / 4, 3 * math.pi / 4], 1e-3
    with pytest.raises(InvalidRequestError):
        triangulate([[bad, 0.0], [10.0, 0.0]], good_t, good_sd)
    with pytest.raises(InvalidRequestError):
        triangulate(good_s, [bad, 1.0], good_sd)
    with pytest.raises(InvalidRequestError):
        triangulate(good_s, good_t, [bad, 1e-3])
    with pytest.raises(InvalidRequestError):
        triangulate_pair((0.0, bad), 0.7, (10.0, 0.0), 2.3, 1e-3, 1e-3)
    with pytest.raises(InvalidRequestError):
        triangulate_pair((0.0, 0.0), bad, (10.0, 0.0), 2.3, 1e-3, 1e-3)
    with pytest.raises(InvalidRequestError):
        triangulate_pair((0.0, 0.0), 0.7, (10.0, 0.0), 2.3, 1e-3, bad)


def test_bearings_beyond_a_million_radians_are_refused_below_it_compared_modulo_2_pi():
    # 1e300 rad had been reduced exactly by the pair path (a fix) and lost in the N-ray
    # path's residuals (the same rays refused as behind a camera): no double that large is a
    # measured angle.
    sensors, target = np.array([[0.0, 0.0], [10.0, 0.0], [5.0, 10.0]]), np.array([4.0, 3.0])
    theta = bearing_rad(sensors, target)
    for bad in (1e300, -1e17, 2.0 * MAX_BEARING_ABS_RAD):
        with pytest.raises(InvalidRequestError, match=r'bearing_a_rad .* beyond \+-1e\+06 rad'):
            triangulate_pair(sensors[0], bad, sensors[1], theta[1], 1e-3, 1e-3)
        with pytest.raises(InvalidRequestError, match=r'camera\(s\) cam_b are beyond'):
            triangulate(sensors, [theta[0], bad, theta[2]], 1e-3,
                        names=['cam_a', 'cam_b', 'cam_c'])
        _, _, valid, status = batch_triangulate_pairs(
            sensors[:1], [bad], sensors[1:2], theta[1:2], 1e-3, 1e-3, return_status=True)
        assert not valid[0] and status[0] == PAIR_INVALID_INPUT
    # Up to the bound a bearing is an angle modulo 2 pi: whole turns change nothing.
    turns = 2.0 * math.pi * 159_000
    assert abs(theta[0] + turns) <= MAX_BEARING_ABS_RAD
    pair = triangulate_pair(sensors[0], theta[0] + turns, sensors[1], theta[1] - turns,
                            1e-3, 1e-3)
    np.testing.assert_allclose(pair.position, target, atol=1e-8)
    fix = triangulate(sensors, theta + np.array([turns, -turns, 0.0]), 1e-3)
    np.testing.assert_allclose(fix.position, target, atol=1e-8)
    assert fix.chi2 < 1e-6


def test_bad_stddevs_and_limits():
    with pytest.raises(InvalidRequestError):
        triangulate_pair((0, 0), 0.7, (10, 0), 2.3, 0.0, 1e-3)
    with pytest.raises(InvalidRequestError):
        triangulate_pair((0, 0), 0.7, (10, 0), 2.3, 1e-3, -1e-3)
    with pytest.raises(InvalidRequestError):
        triangulate([[0, 0], [10, 0]], [0.7, 2.3], [1e-3, 0.0])
    with pytest.raises(InvalidRequestError):
        triangulate_pair((0, 0), 0.7, (10, 0), 2.3, 1e-3, 1e-3, min_angle_rad=0.0)
    with pytest.raises(InvalidRequestError):
        triangulate_pair((0, 0, 0), 0.7, (10, 0), 2.3, 1e-3, 1e-3)
    with pytest.raises(InvalidRequestError):
        triangulate([[0, 0], [10, 0]], [0.7, 2.3], 1e-3, max_iterations=0)


@pytest.mark.parametrize('offset', [0.0, math.pi, 0.5 * DEFAULT_MIN_ANGLE_RAD,
                                    math.pi - 0.5 * DEFAULT_MIN_ANGLE_RAD])
def test_parallel_and_anti_parallel_rays(offset):
    # Both cameras on the x axis; a looks at 0.3 rad, b at 0.3 + offset.
    with pytest.raises(TriangulationError, match='parallel'):
        triangulate_pair((0, 0), 0.3, (5, 1), 0.3 + offset, 1e-3, 1e-3)
    with pytest.raises(TriangulationError):
        triangulate([[0, 0], [5, 1]], [0.3, 0.3 + offset], 1e-3)
    _, _, valid, status = batch_triangulate_pairs(
        [[0, 0]], [0.3], [[5, 1]], [0.3 + offset], 1e-3, 1e-3, return_status=True)
    assert not valid[0] and status[0] == PAIR_PARALLEL


@pytest.mark.parametrize('sigma_rad, accepted', [(1e-3, True), (1e-2, False), (5e-3, True)])
def test_rays_must_be_several_bearing_sigmas_from_parallel(sigma_rad, accepted):
    # Rays 0.05 rad from parallel: 3 (sigma_a + sigma_b) is 0.006, 0.06 and 0.03 rad.  At
    # sigma = 0.01 rad the first-order covariance of such a fix is far too small (16 % of
    # the fixes 0.025 rad from parallel fell outside their 3-sigma ellipse).
    a, b, angle = (0.0, 0.0), (10.0, 0.0), 0.05
    ta, tb = 0.5 * angle, math.pi - 0.5 * angle  # they meet above the baseline's middle
    limit = float(parallel_limit_rad(DEFAULT_MIN_ANGLE_RAD, sigma_rad, sigma_rad))
    assert limit == pytest.approx(max(DEFAULT_MIN_ANGLE_RAD, 6.0 * sigma_rad))
    _, _, valid, status = batch_triangulate_pairs(
        [a], [ta], [b], [tb], sigma_rad, sigma_rad, return_status=True)
    assert bool(valid[0]) == accepted
    if accepted:
        fix = triangulate_pair(a, ta, b, tb, sigma_rad, sigma_rad)
        np.testing.assert_allclose(fix.position, [5.0, 5.0 * math.tan(0.5 * angle)])
        return
    assert status[0] == PAIR_PARALLEL
    with pytest.raises(TriangulationError,
                       match=r'the rays of cam_00 and cam_01 are \(anti-\)parallel: 0.05 rad '
                             r'from parallel < 0.06 rad'):
        triangulate_pair(a, ta, b, tb, sigma_rad, sigma_rad, names=('cam_00', 'cam_01'))
    with pytest.raises(TriangulationError, match='no pair of the 2 rays'):
        triangulate([a, b], [ta, tb], sigma_rad)
    # Cameras noisier than pi/12 together never triangulate: the limit is pi/2.
    assert float(parallel_limit_rad(DEFAULT_MIN_ANGLE_RAD, 0.3, 0.3)) == math.pi / 2


@pytest.mark.parametrize('stddev', [1e200, 1e-200, 4.0, 0.0, -1e-3])
def test_stddevs_outside_the_accepted_range_are_refused(stddev):
    # 1e200 had overflowed in (sigma t)**2 (OverflowError), 1e-200 had given a zero
    # covariance; the range is the node parameter's, [1e-9, pi] rad.
    with pytest.raises(InvalidRequestError, match=r'must be in \[1e-09, pi\] rad'):
        triangulate_pair((0, 0), 0.7, (10, 0), 2.3, 1e-3, stddev)
    with pytest.raises(InvalidRequestError, match=r'must be in \[1e-09, pi\] rad'):
        triangulate([[0, 0], [10, 0], [5, 10]], [0.7, 2.3, -1.5], [1e-3, stddev, 1e-3])
    _, _, valid, status = batch_triangulate_pairs(
        [[0, 0]], [0.7], [[10, 0]], [2.3], 1e-3, stddev, return_status=True)
    assert not valid[0] and status[0] == PAIR_INVALID_INPUT
    assert bearing_stddev_problem(stddev) is not None
    assert bearing_stddev_problem(MIN_BEARING_STDDEV_RAD) is None
    assert bearing_stddev_problem(MAX_BEARING_STDDEV_RAD) is None


# Four cameras see the robot at (2, 7); camera 3's bearing is 0.3 rad (30 sigma) off.  The
# best-conditioned pair, (0, 3), meets at (5.44, 4.42), behind camera 2 (whose bearing
# residual there is -2.77 rad), which had been the answer: 'the seed intersection lies
# behind camera(s) [2]'.  The next, (1, 3), fails too; the third, (1, 2), meets at (2, 7).
FAR_OFF_CAMERAS = np.array([[6.0, 4.0], [6.0, 1.0], [4.0, 6.0], [8.0, 4.0]])
FAR_OFF_ROBOT = np.array([2.0, 7.0])


def spoiled_bearings():
    """Return the bearings of FAR_OFF_CAMERAS to FAR_OFF_ROBOT, camera 3's 0.3 rad off."""
    bearings = bearing_rad(FAR_OFF_CAMERAS, FAR_OFF_ROBOT)
    bearings[3] += 0.3
    return bearings


def test_a_far_off_bearing_that_spoils_the_best_start_is_fixed_from_the_next_start():
    bearings = spoiled_bearings()
    position, _, valid = batch_triangulate_pairs(
        FAR_OFF_CAMERAS[[0]], bearings[[0]], FAR_OFF_CAMERAS[[3]], bearings[[3]], 0.01, 0.01)
    assert valid[0]                 # (0, 3) meets validly for those two rays ...
    np.testing.assert_allclose(position[0], [5.44, 4.42], atol=0.01)
    fix = triangulate(FAR_OFF_CAMERAS, bearings, 0.01)
    # ... but behind camera 2; the fix is started from the third pair, (1, 2).
    assert fix.seed_pair == (1, 2)
    assert np.hypot(*(fix.position - FAR_OFF_ROBOT)) < 0.25
    # Camera 3 keeps most of its 0.3 rad; the chi2 is the residuals' (826 for 2 dof: the
    # consistency test of localize refuses it, where it had not been reached).
    assert fix.residuals_rad[3] == pytest.approx(0.276, abs=1e-3)
    assert fix.chi2 == pytest.approx(float(np.sum((fix.residuals_rad / 0.01) ** 2)), rel=1e-12)
    assert fix.chi2 > 800.0
    # The same bearings without the far-off one: the best pair starts it, as always.
    clean = triangulate(FAR_OFF_CAMERAS, bearing_rad(FAR_OFF_CAMERAS, FAR_OFF_ROBOT), 0.01)
    np.testing.assert_allclose(clean.position, FAR_OFF_ROBOT, atol=1e-9)


def test_only_max_seeds_starts_are_tried_and_the_best_starts_error_is_given(monkeypatch):
    monkeypatch.setattr(triangulation, 'MAX_SEEDS', 1)
    with pytest.raises(TriangulationError,
                       match=r'^the seed intersection lies behind camera\(s\) \[2\] '):
        triangulate(FAR_OFF_CAMERAS, spoiled_bearings(), 0.01)


def test_far_off_bearings_tests_each_bearing_against_the_fix_of_the_others():
    # Cameras at the corners of a 10 m square see the robot at (5, 5); the fourth's bearing is
    # 0.1 rad off.  Without it the other three are exact: their fix is (5, 5), with
    # J = 1e4 * [[0.03, -0.01], [-0.01, 0.03]] (each Jacobian row (+-0.1, +-0.1) at range^2
    # 50), so Sigma = [[3.75e-3, 1.25e-3], [1.25e-3, 3.75e-3]].  The fourth's row at (5, 5)
    # is (0.1, 0.1): h Sigma h = 1e-4, and with sigma^2 = 1e-4 the prediction variance is
    # 2e-4, so 0.1 rad is 0.1 / sqrt(2e-4) = 5 sqrt(2) sigma, p = erfc(5).
    cameras = np.array([[0.0, 0.0], [10.0, 0.0], [10.0, 10.0], [0.0, 10.0]])
    bearings = bearing_rad(cameras, np.array([5.0, 5.0]))
    bearings[3] += 0.1
    found = far_off_bearings(cameras, bearings, 0.01, 1e-3)
    # Cameras 0 and 2 see the robot along one line (the diagonal), so without camera 1 the
    # fix of 0, 2 and 3 lies where the far-off ray crosses that line, with no residual to
    # fail its own test, and camera 1 is off from there too; the fourth comes first.
    assert [bearing.index for bearing in found] == [3, 1]
    position = found[1].fix_without.position
    assert position[0] == pytest.approx(position[1], abs=1e-9)
    assert found[1].sigmas < found[0].sigmas
    np.testing.assert_allclose(found[0].fix_without.position, [5.0, 5.0], atol=1e-12)
    assert found[0].residual_rad == pytest.approx(0.1, abs=1e-12)
    assert found[0].sigmas == pytest.approx(5.0 * math.sqrt(2.0), rel=1e-9)
    assert found[0].p_value == pytest.approx(math.erfc(5.0), rel=1e-6)
    # 0.1 rad is not far off at a level below p = erfc(5); exact bearings never are.
    assert far_off_bearings(cameras, bearings, 0.01, 1e-12) == []
    assert far_off_bearings(cameras, bearing_rad(cameras, np.array([5.0, 5.0])), 0.01,
                            1e-3) == []
    with pytest.raises(InvalidRequestError, match='need at least 3 bearings'):
        far_off_bearings(cameras[:2], bearings[:2], 0.01, 1e-3)


def test_far_off_bearings_puts_first_the_one_without_which_the_others_agree_best():
    # Camera 1's bearing is 0.36 rad off the robot at (3, 9), the others within 0.007 rad.
    # Without camera 3 the three left still hold camera 1's ray and bend to it (chi2 1.52),
    # so camera 3 looks 62 sigma off; without camera 1 the others meet at (3.0, 8.95)
    # (chi2 0.007), from where camera 1 is 17.9 sigma off.  Largest sigmas first had put
    # camera 3 first.
    cameras = np.array([[5.7, 4.8], [6.7, 8.5], [6.1, 3.5], [2.9, 8.2]])
    found = far_off_bearings(cameras, [2.149, 3.37, 2.088, 1.444], 0.01, 1e-3)
    assert [bearing.index for bearing in found] == [1, 3]
    assert found[1].sigmas > found[0].sigmas > 17.0
    assert found[0].fix_without.chi2 < 0.01 < 1.0 < found[1].fix_without.chi2
    np.testing.assert_allclose(found[0].fix_without.position, [3.0, 8.95], atol=0.01)


def test_messages_name_the_cameras_they_are_given():
    with pytest.raises(TriangulationError, match='behind camera cam_07'):
        triangulate_pair((0, 0), 5 * math.pi / 4, (10, 0), 3 * math.pi / 4, 1e-3, 1e-3,
                         names=('cam_07', 'cam_03'))
    sensors = [[0, 0], [10, 0], [5, -10]]
    bearings = bearing_rad(np.array(sensors, float), np.array([5.0, 5.0]))
    bearings[2] += math.pi
    with pytest.raises(TriangulationError, match=r'behind camera\(s\) door'):
        triangulate(sensors, bearings, 1e-3, names=['left', 'right', 'door'])
    with pytest.raises(TriangulationError, match=r'behind camera\(s\) \[2\] '):
        triangulate(sensors, bearings, 1e-3)


@pytest.mark.parametrize('chi2, dof, p_value', [
    # Tabulated 0.05 and 0.001 quantiles of chi2(dof).
    (3.841458820694124, 1, 0.05), (5.991464547107979, 2, 0.05), (7.814727903251178, 3, 0.05),
    (9.487729036781154, 4, 0.05), (10.827566170662733, 1, 0.001),
    (16.26623619623813, 3, 0.001), (79.08194, 60, 0.05), (88.37942, 60, 0.01),
    # Closed forms: chi2(2) is exp(-x/2); chi2(1) is erfc(sqrt(x/2)).
    (2.0, 2, math.exp(-1.0)), (1.0, 1, math.erfc(math.sqrt(0.5))),
    (0.0, 5, 1.0), (1e9, 61, 0.0)])
def test_chi2_p_value_matches_the_tables(chi2, dof, p_value):
    assert chi2_p_value(chi2, dof) == pytest.approx(p_value, rel=2e-3, abs=1e-300)


def test_collinear_anti_parallel_facing_cameras():
    # Two cameras looking at each other along the x axis: every point between fits.
    with pytest.raises(TriangulationError):
        triangulate_pair((0, 0), 0.0, (10, 0), math.pi, 1e-3, 1e-3)
    with pytest.raises(TriangulationError):
        triangulate([[0, 0], [10, 0], [20, 0]], [0.0, math.pi, math.pi], 1e-3)


@pytest.mark.parametrize('factor, accepted', [(1.001, True), (0.999, False)])
def test_min_angle_is_respected_just_above(factor, accepted):
    # Ray a runs along the x axis from (0, 0), ray b from (0, 1) at -delta: they meet at
    # (1 / tan(delta), 0).  At 1e-3 rad the limit is min_angle_rad itself (3 x 2e-3 < 1e-2).
    delta = factor * DEFAULT_MIN_ANGLE_RAD
    _, _, valid, status = batch_triangulate_pairs(
        [[0.0, 0.0]], [0.0], [[0.0, 1.0]], [-delta], 1e-3, 1e-3, return_status=True)
    assert bool(valid[0]) == accepted
    if not accepted:
        assert status[0] == PAIR_PARALLEL
        with pytest.raises(TriangulationError, match='parallel'):
            triangulate_pair((0, 0), 0.0, (0, 1), -delta, 1e-3, 1e-3)
        return
    fix = triangulate_pair((0, 0), 0.0, (0, 1), -delta, 1e-3, 1e-3)
    np.testing.assert_allclose(fix.position, [1.0 / math.tan(delta), 0.0], rtol=1e-12,
                               atol=1e-12)


@pytest.mark.parametrize('ta, tb, camera', [
    (5 * math.pi / 4, 3 * math.pi / 4, 'a'),
    (math.pi / 4, -math.pi / 4, 'b'),
    (5 * math.pi / 4, -math.pi / 4, 'a'),
])
def test_intersection_behind_a_camera(ta, tb, camera):
    # The lines meet at (5, 5) but behind the named camera.
    with pytest.raises(TriangulationError, match=f'behind camera {camera}'):
        triangulate_pair((0, 0), ta, (10, 0), tb, 1e-3, 1e-3)
    with pytest.raises(TriangulationError):
        triangulate([[0, 0], [10, 0]], [ta, tb], 1e-3)


def test_intersection_at_a_camera():
    # Ray b passes exactly through camera a.
    with pytest.raises(TriangulationError, match='too close'):
        triangulate_pair((0, 0), 0.0, (0, -10), math.pi / 2, 1e-3, 1e-3)


def test_n_rays_estimate_behind_a_camera():
    target = np.array([2.0, 3.0])
    sensors = np.array([[0.0, 0.0], [6.0, 0.0], [1.0, 8.0]])
    theta = bearing_rad(sensors, target)
    flipped = theta.copy()
    flipped[2] += math.pi  # camera 2 reports the opposite ray
    with pytest.raises(TriangulationError, match='behind'):
        triangulate(sensors, flipped, 1e-3)
    # Every camera looks away: the three pairs meet behind a camera.
    with pytest.raises(TriangulationError, match=r'no pair of the 3 rays intersects validly '
                                                 r'\(0 pair\(s\) \(anti-\)parallel, 3 behind'):
        triangulate(sensors, theta + math.pi, 1e-3)
    # Three parallel rays: no pair meets at all.
    with pytest.raises(TriangulationError, match=r'no pair of the 3 rays intersects validly '
                                                 r'\(3 pair\(s\) \(anti-\)parallel, 0 behind'):
        triangulate(sensors, [theta[0], theta[0], theta[0]], 1e-3)


def test_non_convergence_is_an_error():
    rng = np.random.default_rng(1)
    sensors, target = random_geometries(rng, 1, 4, min_sin=0.2)[0]
    theta = bearing_rad(sensors, target) + rng.normal(0, 0.05, 4)
    with pytest.raises(TriangulationError, match='converge'):
        triangulate(sensors, theta, 1e-3, tolerance_m=0.0, max_iterations=1)


@settings(max_examples=60, deadline=None)
@given(st.integers(min_value=0, max_value=2 ** 32 - 1))
def test_batch_flags_the_same_rows_as_the_scalar_path(seed):
    rng = np.random.default_rng(seed)
    m = 40
    a = rng.uniform(-10, 10, (m, 2))
    b = rng.uniform(-10, 10, (m, 2))
    ta = rng.uniform(-np.pi, np.pi, m)  # random rays: a mix of valid and behind
    tb = rng.uniform(-np.pi, np.pi, m)
    sd_a = np.full(m, 1e-3)
    sd_b = rng.uniform(1e-3, 1e-2, m)
    tb[0:3] = ta[0:3]                   # parallel
    tb[3:6] = ta[3:6] + np.pi           # anti-parallel
    a[6, 1] = np.nan
    tb[7] = np.inf
    sd_b[8] = 0.0
    sd_a[9] = np.nan
    pos, cov, valid, status = batch_triangulate_pairs(a, ta, b, tb, sd_a, sd_b,
                                                      return_status=True)
    assert pos.shape == (m, 2) and cov.shape == (m, 2, 2) and valid.shape == (m,)
    np.testing.assert_array_equal(valid, status == PAIR_OK)
    assert (status[:6] == PAIR_PARALLEL).all() and (status[6:10] == PAIR_INVALID_INPUT).all()
    assert np.isfinite(pos[valid]).all() and np.isfinite(cov[valid]).all()
    assert np.isnan(pos[~valid]).all() and np.isnan(cov[~valid]).all()
    for k in range(m):
        try:
            fix = triangulate_pair(a[k], ta[k], b[k], tb[k], sd_a[k], sd_b[k])
        except InvalidRequestError:
            assert status[k] == PAIR_INVALID_INPUT
        except TriangulationError as exc:
            assert status[k] == (PAIR_PARALLEL if 'parallel' in str(exc) else PAIR_BEHIND)
        else:
            assert valid[k]
            np.testing.assert_allclose(pos[k], fix.position, rtol=1e-9, atol=1e-9)
            np.testing.assert_allclose(cov[k], fix.covariance, rtol=1e-7,
                                       atol=1e-12 * np.abs(fix.covariance).max())


def test_batch_shape_errors():
    with pytest.raises(InvalidRequestError):
        batch_triangulate_pairs(np.zeros((3, 2)), np.zeros(3), np.zeros((2, 2)), np.zeros(3),
                                1e-3, 1e-3)
    with pytest.raises(InvalidRequestError):
        batch_triangulate_pairs(np.zeros((3, 2)), np.zeros(4), np.zeros((3, 2)), np.zeros(3),
                                1e-3, 1e-3)
    with pytest.raises(InvalidRequestError):
        batch_triangulate_pairs(np.zeros((3, 2)), np.zeros(3), np.zeros((3, 2)), np.zeros(3),
                                np.full(2, 1e-3), 1e-3)
    pos, cov, valid = batch_triangulate_pairs(np.zeros((0, 2)), [], np.zeros((0, 2)), [],
                                              1e-3, 1e-3)
    assert pos.shape == (0, 2) and cov.shape == (0, 2, 2) and valid.shape == (0,)


# --------------------------------------------------------------------------- pose covariance


def test_pose_covariance_layout():
    cov = np.array([[4.0, 1.5], [1.5, 9.0]])
    out = covariance_to_pose_covariance(cov)
    assert isinstance(out, list) and len(out) == 36
    assert all(isinstance(v, float) for v in out)
    assert (out[0], out[1], out[6], out[7]) == (4.0, 1.5, 1.5, 9.0)
    assert all(v == 0.0 for i, v in enumerate(out) if i not in (0, 1, 6, 7))
    full = np.array(out).reshape(6, 6)
    np.testing.assert_array_equal(full[:2, :2], cov)
    fix = triangulate_pair((0, 0), math.pi / 4, (10, 0), 3 * math.pi / 4, 0.01, 0.01)
    assert fix.pose_covariance() == covariance_to_pose_covariance(fix.covariance)


@pytest.mark.parametrize('bad', [
    [[np.nan, 0.0], [0.0, 1.0]],
    [[1.0, 0.0], [0.0, np.inf]],
    [[1.0, 0.5], [0.2, 1.0]],
    [[-1.0, 0.0], [0.0, 1.0]],
    [[1.0, 2.0], [2.0, 1.0]],
    [1.0, 0.0, 0.0, 1.0],
    np.eye(3),
])
def test_pose_covariance_rejects_bad_input(bad):
    with pytest.raises(InvalidRequestError):
        covariance_to_pose_covariance(bad)


def test_the_seed_pair_search_in_slices_finds_the_same_pair(monkeypatch):
    """Slices of one pair each (bounded memory for any N) give the whole search's answer."""
    from sensor_placement_ros.core import triangulation
    rng = np.random.default_rng(3)
    sensors = rng.uniform(-10.0, 10.0, (12, 2))
    robot = np.array([0.5, -0.25])
    bearings = np.arctan2(robot[1] - sensors[:, 1], robot[0] - sensors[:, 0])
    bearings += rng.normal(0.0, 0.01, len(sensors))
    whole = triangulation.triangulate(sensors, bearings, 0.01)
    monkeypatch.setattr(triangulation, 'SEED_PAIRS_PER_SLICE', 1)
    sliced = triangulation.triangulate(sensors, bearings, 0.01)
    assert sliced.seed_pair == whole.seed_pair
    assert np.array_equal(sliced.position, whole.position)
    assert np.array_equal(sliced.covariance, whole.covariance)
