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


"""Small random instances with a wall, and their brute-forced optima, for the solver tests."""

import itertools

import numpy as np

from sensor_placement_ros.core.coverage import build_coverage, evaluate_placement
from sensor_placement_ros.core.instance import make_instance

SQUARE = [[0.0, 0.0], [1.0, 0.0], [1.0, 1.0], [0.0, 1.0]]
WALL = [[0.45, 0.3], [0.55, 0.3], [0.55, 0.7], [0.45, 0.7]]


def random_instance(seed: int, model: tuple, num_targets: int, num_candidates: int):
    """
    Return a random instance in the unit square with a wall, or None if some target is uncoverable.

    ``model`` is (model name, U*, α* [rad], D* [m]); targets and candidates are uniform in the
    free space.

    """
    rng = np.random.default_rng(seed)
    name, u_star, alpha, d_star = model

    def free_points(count):
        points = rng.uniform(0.02, 0.98, size=(4 * count, 2))
        inside = (np.abs(points[:, 0] - 0.5) < 0.06) & (np.abs(points[:, 1] - 0.5) < 0.21)
        return points[~inside][:count]

    instance = make_instance(SQUARE, [WALL], targets=free_points(num_targets),
                             candidates=free_points(num_candidates), model=name,
                             max_uncertainty=u_star, min_angle_rad=alpha,
                             max_distance_m=d_star)
    if not build_coverage(instance).coverable_targets().all():
        return None
    return instance


def brute_force(instance):
    """
    Return (optimum, one optimal subset) by enumeration with ``evaluate_placement``.

    Subsets are tried by increasing size; the judge is the checker's core, which shares no
    code with the solvers or the cut oracle.

    """
    count = instance.num_candidates
    for size in range(2, count + 1):
        for subset in itertools.combinations(range(count), size):
            if evaluate_placement(instance, instance.candidates[list(subset)]).covered.all():
                return size, np.array(subset, dtype=np.int64)
    raise AssertionError('even all candidates leave a target uncovered')
