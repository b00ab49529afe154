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
The approximation algorithms' guarantees against proven optima (issue 4).

Lemma 1 says every placement with U ≤ U* at the centers has a camera in each disk D(c, R),
so |C| ≤ OPT for any candidate set; the fast mode may not beat the optimum, and the auto
mode's reported lower bound must never exceed it.
"""

import math
from pathlib import Path

import numpy as np
import pytest

from sensor_placement_ros.core.instance import load_instance, make_instance
from sensor_placement_ros.core.placement import solve
from sensor_placement_ros.core.placement.constant_factor import constant_factor_placement
from sensor_placement_ros.core.placement.exact import solve_exact


def _open_room(width_m: float, height_m: float, u_star: float, seed: int):
    """Return an obstacle-free room whose candidate grid is jittered by the seed."""
    rng = np.random.default_rng(seed)
    xs, ys = np.meshgrid(np.linspace(0.3, width_m - 0.3, 5), np.linspace(0.3, height_m - 0.3, 3))
    candidates = np.column_stack([xs.ravel(), ys.ravel()]) + rng.uniform(-0.2, 0.2, (15, 2))
    boundary = [[0.0, 0.0], [width_m, 0.0], [width_m, height_m], [0.0, height_m]]
    return make_instance(boundary, (), candidates=candidates, target_spacing_m=1.0,
                         model='gdop', max_uncertainty=u_star)


@pytest.mark.parametrize('seed', range(4))
@pytest.mark.parametrize('u_star', [2.0, 4.0])
def test_number_of_centers_is_at_most_the_optimum(seed, u_star):
    instance = _open_room(5.0, 3.0, u_star, seed)
    optimum = solve_exact(instance, time_limit_s=60.0)
    assert optimum.status == 'optimal'
    placement = constant_factor_placement(instance.targets, u_star)
    assert placement.lower_bound == len(placement.centers)
    assert placement.lower_bound <= optimum.num_sensors
    # Lemma 1's argument, directly: no two optimal cameras outside D(c, R) can serve c.
    radius = math.sqrt(u_star)
    for center in placement.centers:
        inside = np.hypot(*(optimum.sensors - center).T) <= radius
        assert inside.any()


@pytest.mark.parametrize('name', ['paper_env1.yaml', 'paper_env2.yaml'])
def test_fast_mode_and_auto_bounds_agree_with_the_optimum(name):
    instance = load_instance(Path(__file__).resolve().parents[1] / 'config' / name)
    optimum = solve(instance, algorithm='exact', time_limit_s=120.0)
    fast = solve(instance, algorithm='greedy')
    auto = solve(instance, algorithm='auto', time_limit_s=120.0)
    assert optimum.status == 'optimal'
    assert fast.num_sensors >= optimum.num_sensors
    assert fast.lower_bound <= optimum.num_sensors
    assert auto.num_sensors == optimum.num_sensors
    assert fast.check.valid and auto.check.valid and optimum.check.valid


def test_the_constant_factor_result_reports_its_verification_grid():
    # Its checker had been given plain points: the report named no spacing, so a grid the
    # point limit had coarsened would not have said so.
    result = solve(_open_room(6.0, 4.0, 4.0, seed=0), algorithm='constant_factor')
    assert result.check.verification_planning_spacing_m == 1.0
    assert result.check.verification_spacing_m == pytest.approx(0.25)
    assert not result.check.verification_coarsened
    assert 'verification grid (0.25 m)' in result.check.message
