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
Review of the localize path: the triangulation core's tests and Deployment.localize.

Each test here failed on the code before the fix it names (see the commit messages).
"""

import math

import numpy as np
import pytest
from sensor_placement_ros.core.deployment import Deployment
from sensor_placement_ros.core.errors import InconsistentBearingsError, InvalidRequestError
from sensor_placement_ros.core.instance import make_instance
from sensor_placement_ros.core.triangulation import (
    bearing_rad, chi2_p_value, far_off_bearings, standardised_residuals, triangulate,
    triangulate_pair)


@pytest.mark.parametrize('dof', [1, 2, 3, 4, 62])
def test_an_infinite_chi2_has_p_value_0_for_every_dof(dof):
    # inf had given 1.0 (the test passed) for every dof but 1: exp(0 * inf - inf) is NaN,
    # and min(1.0, NaN) is 1.0.
    assert chi2_p_value(math.inf, dof) == 0.0


@pytest.mark.parametrize('chi2, dof, message', [
    (math.nan, 2, 'chi2 is NaN'),              # had been p = 1.0: the test passed
    ('x', 2, 'chi2 must be a number'),         # had been a ValueError traceback
    (3.0, 1.5, 'dof must be an integer'),      # had been cut to 1 dof
    (3.0, math.nan, 'dof must be an integer'),  # had been a ValueError traceback
    (3.0, None, 'dof must be an integer')])    # had been a TypeError traceback
def test_a_chi2_test_that_cannot_be_made_is_refused(chi2, dof, message):
    with pytest.raises(InvalidRequestError, match=message):
        chi2_p_value(chi2, dof)


SENSORS = np.array([[0.0, 0.0], [5.0, 0.0], [0.0, 5.0]])
TARGET = np.array([2.0, 1.5])


@pytest.mark.parametrize('bearings, stddevs, level, message', [
    # A bearing short: had been an IndexError traceback.
    (bearing_rad(SENSORS, TARGET)[:2], 0.01, 0.01, r'bearings must have shape \(3,\)'),
    # Two stddevs for three bearings: had been a numpy ValueError traceback.
    (bearing_rad(SENSORS, TARGET), [0.01, 0.01], 0.01, r'stddevs must be a scalar or have'),
    # A level outside (0, 1): 5 had named every bearing far off, NaN none of them.
    (bearing_rad(SENSORS, TARGET), 0.01, 5.0, r'level must be a number in \(0, 1\)'),
    (bearing_rad(SENSORS, TARGET), 0.01, math.nan, r'level must be a number in \(0, 1\)'),
    (bearing_rad(SENSORS, TARGET), 0.01, 0.0, r'level must be a number in \(0, 1\)')])
def test_far_off_bearings_refuses_input_it_cannot_test(bearings, stddevs, level, message):
    with pytest.raises(InvalidRequestError, match=message):
        far_off_bearings(SENSORS, bearings, stddevs, level)


def test_far_off_bearings_still_names_the_bearing_the_others_contradict():
    sensors = np.vstack([SENSORS, [[5.0, 5.0]]])
    bearings = bearing_rad(sensors, TARGET)
    bearings[3] += 0.2                                  # 20 sigma
    ranked = far_off_bearings(sensors, bearings, 0.01, 1e-3)
    assert ranked[0].index == 3
    assert ranked[0].residual_rad == pytest.approx(0.2, abs=1e-9)


def test_standardised_residuals_refuses_stddevs_that_do_not_match():
    fix = triangulate(SENSORS, bearing_rad(SENSORS, TARGET) + [0.01, -0.01, 0.0], 0.01)
    # Had been a numpy broadcast ValueError traceback.
    with pytest.raises(InvalidRequestError, match=r'stddevs must be a scalar or have'):
        standardised_residuals(SENSORS, fix, [0.01, 0.01])
    # With one degree of freedom the three standardised residuals are equal.
    values = standardised_residuals(SENSORS, fix, 0.01)
    assert values == pytest.approx(np.full(3, values[0]), rel=1e-6)


HUGE = 10 ** 400          # a Python int no float holds: float() raises OverflowError


@pytest.mark.parametrize('call, message', [
    (lambda: triangulate_pair((0.0, 0.0), HUGE, (5.0, 0.0), 2.0, 0.01, 0.01),
     'bearing_a_rad must be a number'),
    (lambda: triangulate_pair((0.0, 0.0), 1.0, (5.0, 0.0), 2.0, HUGE, 0.01),
     r'stddev_a_rad must be a number, got 10{36}\.\.\.$'),
    (lambda: triangulate_pair((HUGE, 0.0), 1.0, (5.0, 0.0), 2.0, 0.01, 0.01),
     'sensor_a_xy must be a pair of numbers'),
    (lambda: triangulate(SENSORS, [HUGE, 1.0, 2.0], 0.01), 'inputs must be numeric'),
    (lambda: triangulate(SENSORS, bearing_rad(SENSORS, TARGET), [HUGE, 0.01, 0.01]),
     'inputs must be numeric')])
def test_a_number_no_float_holds_is_a_request_error_not_a_traceback(call, message):
    # Each had been an OverflowError traceback.
    with pytest.raises(InvalidRequestError, match=message):
        call()


@pytest.mark.parametrize('ids, bearings, stddevs, message', [
    (['cam_00', 'cam_01'], [HUGE, 1.0], None, 'bearings must be numbers'),
    (['cam_00', 'cam_01', 'cam_02'], [HUGE, 1.0, 2.0], None, 'bearings must be numbers'),
    (['cam_00', 'cam_01'], [1.0, 2.0], [HUGE, 0.01], 'bearing stddevs must be numbers'),
    (['cam_00', 'cam_01', 'cam_02'], [1.0, 2.0, 3.0], [HUGE, 0.01, 0.01],
     'bearing stddevs must be numbers')])
@pytest.mark.parametrize('camera_frames', [False, True])
def test_localize_refuses_a_number_no_float_holds(ids, bearings, stddevs, message,
                                                  camera_frames):
    with pytest.raises(InvalidRequestError, match=message):
        _room().localize(ids, bearings, stddevs, camera_frames=camera_frames)


def _room():
    """Return a four-camera network in an empty 10 m x 10 m room (sigma 0.01 rad)."""
    instance = make_instance([[0.0, 0.0], [10.0, 0.0], [10.0, 10.0], [0.0, 10.0]], [],
                             target_spacing_m=1.0, candidate_spacing_m=1.0, model='gdop',
                             max_uncertainty=200.0)
    cameras = np.array([[1.0, 1.0], [9.0, 1.0], [9.0, 9.0], [1.0, 9.0]])
    return Deployment.from_placement(instance, cameras, max_uncertainty=200.0,
                                     bearing_stddev_rad=0.01)


@pytest.mark.parametrize('ids', ['cam_00', 'ab', b'cam_00'])
def test_localize_refuses_one_string_for_the_list_of_ids(ids):
    # list() had split the string: 'cam_00' was '6 sensor ids but 2 bearings', 'ab' the
    # unknown sensors 'a' and 'b'.
    with pytest.raises(InvalidRequestError, match='sensor ids must be a list of strings'):
        _room().localize(ids, [0.5, 2.5])


@pytest.mark.parametrize('names', [3, 'ab'])
def test_triangulate_pair_refuses_names_that_are_no_pair(names):
    # 3 had been a TypeError traceback (len() of an int); 'ab' named the cameras a and b.
    with pytest.raises(InvalidRequestError, match='names must be a pair of camera names'):
        triangulate_pair((0.0, 0.0), 0.3, (5.0, 1.0), 2.0, 1e-3, 1e-3, names=names)


def test_thirty_degree_pair_covariance_is_the_hand_derived_inverse_information():
    # a = (0, 0) sees p = (4, 0) along u_a = (1, 0), d_a = 4; b = p - 6 u_b with u_b at 30 deg
    # from u_a, d_b = 6.  H rows perp(u)/d: h_a = (0, 1)/4, h_b = (-1/2, sqrt(3)/2)/6, and
    # (H^T H)^-1 = 64 u_b u_b^T + 144 u_a u_a^T = [[192, 16 sqrt 3], [16 sqrt 3, 16]]
    # (det 2304 = 48^2, and 48 = d_a d_b / sin 30 deg, the paper's U).
    sigma = 0.02
    u_b = np.array([math.cos(math.pi / 6), math.sin(math.pi / 6)])
    a, p = np.zeros(2), np.array([4.0, 0.0])
    b = p - 6.0 * u_b
    fix = triangulate_pair(a, 0.0, b, math.pi / 6, sigma, sigma)
    expect = sigma ** 2 * np.array([[192.0, 16.0 * math.sqrt(3)], [16.0 * math.sqrt(3), 16.0]])
    np.testing.assert_allclose(fix.position, p, atol=1e-12)
    np.testing.assert_allclose(fix.covariance, expect, rtol=1e-12)
    assert math.sqrt(np.linalg.det(fix.covariance)) == pytest.approx(sigma ** 2 * 48.0)
    assert fix.gdop == pytest.approx(48.0)
    h = np.array([[0.0, 0.25], [-0.5 / 6.0, math.sqrt(3) / 12.0]])
    np.testing.assert_allclose(fix.covariance, np.linalg.inv(h.T @ h / sigma ** 2),
                               rtol=1e-12)
    # The N-ray path gives the same covariance for the same two rays.
    np.testing.assert_allclose(triangulate([a, b], [0.0, math.pi / 6], sigma).covariance,
                               expect, rtol=1e-9)


def test_the_consistency_test_refuses_consistent_bearings_at_its_level():
    # Five cameras, sigma 0.01 rad, Gaussian bearing noise: localize's chi2 test (3 degrees
    # of freedom) must refuse a fraction consistency_p of the requests, and the fixes it
    # accepts must have NEES ~ chi2(2).  A wrong dof (N - 1 or N - 3) or a covariance off by
    # 20 % lands outside these 4.5-sigma bands.
    cameras = np.array([[1.0, 1.0], [9.0, 1.0], [9.0, 9.0], [1.0, 9.0], [5.0, 0.5]])
    instance = make_instance([[0.0, 0.0], [10.0, 0.0], [10.0, 10.0], [0.0, 10.0]], [],
                             target_spacing_m=1.0, candidate_spacing_m=1.0, model='gdop',
                             max_uncertainty=200.0)
    deployment = Deployment.from_placement(instance, cameras, max_uncertainty=200.0,
                                           bearing_stddev_rad=0.01)
    rng = np.random.default_rng(20)
    target = np.array([3.0, 6.0])
    truth = bearing_rad(cameras, target)
    draws, level = 2000, 0.05
    refused, nees = 0, []
    for _ in range(draws):
        try:
            fix = deployment.localize(deployment.ids, truth + rng.normal(0.0, 0.01, 5),
                                      consistency_p=level).fix
        except InconsistentBearingsError:
            refused += 1
            continue
        error = fix.position - target
        nees.append(float(error @ np.linalg.solve(fix.covariance, error)))
    spread = 4.5 * math.sqrt(level * (1.0 - level) * draws)
    assert abs(refused - level * draws) <= spread, refused
    # NEES of the accepted fixes: mean 2, standard error 2 / sqrt(n) (the test's selection
    # barely touches the position error, which is independent of the residuals).
    assert abs(np.mean(nees) - 2.0) <= 4.5 * 2.0 / math.sqrt(len(nees)), np.mean(nees)
