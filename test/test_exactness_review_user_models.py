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
Exactness review: user models whose U is not symmetric in the two sensors.

The checker tries the pairs of a placement in sensor order, (i, j) with i < j, and a placement
lists its sensors by candidate index.  ``Coverage.pair_valid`` evaluated U in the order it was
given, so for U(a, b) != U(b, a) the cut oracle's per-target pair matrix (both orders) said
"covered" where the checker and ``CutOracle.uncovered`` (i < j) said "uncovered": the lazy cut
raised ValueError out of solve_exact, and ``coverable_targets`` (probes in any order) passed
targets that no placement covers.
"""

import numpy as np
import pytest

from sensor_placement_ros.core.coverage import build_coverage, evaluate_placement
from sensor_placement_ros.core.errors import InfeasibleError
from sensor_placement_ros.core.instance import make_instance
from sensor_placement_ros.core.models import make_model, pair_geometry
from sensor_placement_ros.core.placement.exact import available_solvers, solve_exact
from sensor_placement_ros.core.placement.result import STATUS_OPTIMAL
from small_instances import brute_force, SQUARE, WALL


def _nearer_first(sensor_a, sensor_b, targets):
    """Return 1/|sin| when sensor_a is the nearer one, else 3/|sin| (not symmetric)."""
    distance_a, distance_b, angle = pair_geometry(sensor_a, sensor_b, targets)
    with np.errstate(divide='ignore'):
        return np.where(distance_a < distance_b, 1.0, 3.0) / np.abs(np.sin(angle))


NEARER_FIRST = make_model('nearer_first', _nearer_first)


def _instance(seed):
    rng = np.random.default_rng(seed)
    points = rng.uniform(0.02, 0.98, size=(60, 2))
    points = points[~((np.abs(points[:, 0] - 0.5) < 0.06) & (np.abs(points[:, 1] - 0.5) < 0.21))]
    return make_instance(SQUARE, [WALL], targets=points[:int(rng.integers(3, 9))],
                         candidates=points[20:20 + int(rng.integers(5, 9))],
                         model=NEARER_FIRST, max_uncertainty=2.0, min_angle_rad=0.2)


def test_a_pair_valid_in_one_order_only_is_the_checkers_order():
    # Candidate 0 is the farther one: U(c0, c1) = 3 > U* = 2, U(c1, c0) = 1.  The checker
    # tries (c0, c1) and leaves the target uncovered, so no placement covers it.
    instance = make_instance([[-3.0, -3.0], [3.0, -3.0], [3.0, 3.0], [-3.0, 3.0]],
                             targets=[[0.0, 0.0]], candidates=[[2.0, 0.0], [0.0, 1.0]],
                             model=NEARER_FIRST, max_uncertainty=2.0)
    assert not evaluate_placement(instance, instance.candidates).covered[0]
    coverage = build_coverage(instance)
    assert not coverage.pair_valid(0, 0, 1) and not coverage.pair_valid(0, 1, 0)
    assert coverage.coverable_targets().tolist() == [False]
    with pytest.raises(InfeasibleError):
        solve_exact(instance)


@pytest.mark.parametrize('solver', [name for name in ('bc', 'highs', 'cpsat')
                                    if name in available_solvers()])
def test_asymmetric_user_models_match_brute_force(solver):
    solved = 0
    for seed in range(12):
        instance = _instance(seed)
        coverage = build_coverage(instance)
        t, i, j = np.meshgrid(np.arange(instance.num_targets),
                              np.arange(instance.num_candidates),
                              np.arange(instance.num_candidates), indexing='ij')
        valid = coverage.pair_valid(t, i, j)
        assert np.array_equal(valid, valid.transpose(0, 2, 1))
        # Each pair alone through the checker (sensors in index order) is the same verdict.
        for a, b in zip(*np.triu_indices(instance.num_candidates, k=1)):
            alone = evaluate_placement(instance, instance.candidates[[a, b]]).covered
            assert alone.tolist() == valid[:, a, b].tolist()
        if not coverage.coverable_targets().all():
            with pytest.raises(InfeasibleError):
                solve_exact(instance, solver=solver)
            continue
        result = solve_exact(instance, solver=solver, time_limit_s=30.0)
        assert result.status == STATUS_OPTIMAL and result.check.valid
        assert result.num_sensors == brute_force(instance)[0] == result.lower_bound
        solved += 1
    assert solved >= 4
