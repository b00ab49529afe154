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

import pytest
from sensor_placement_ros.core.errors import InvalidRequestError
from sensor_placement_ros.core.triangulation import chi2_p_value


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
