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
from sensor_placement_ros.core.errors import InvalidRequestError
from sensor_placement_ros.core.triangulation import (
    bearing_rad, chi2_p_value, far_off_bearings, standardised_residuals, triangulate)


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
