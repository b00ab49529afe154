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
Tests of the faster paths of the heuristic placements, against the computations they replace.

The two-stage set cover finds each target's useful candidates without the pair table, and
place_sensors finds the nearest center on finer grids: both must answer exactly as the table
and a brute-force search do.
"""

import math

from hypothesis import given, HealthCheck, settings
from hypothesis import strategies as st
import numpy as np
import pytest

from sensor_placement_ros.core.coverage import build_coverage
from sensor_placement_ros.core.instance import make_instance
from sensor_placement_ros.core.placement import constant_factor, greedy
from sensor_placement_ros.core.placement.constant_factor import (
    _bounds, _CELL_MARGIN, _grid_keys, _nearest_center, _removal_limit, place_sensors)
from sensor_placement_ros.core.placement.greedy import (
    build_pair_table, packing_lower_bound, two_stage_set_cover)

SQUARE = [[0.0, 0.0], [1.0, 0.0], [1.0, 1.0], [0.0, 1.0]]
OBSTACLE = [[0.4, 0.4], [0.6, 0.4], [0.6, 0.6], [0.4, 0.6]]


def table_useful(table):
    """Return the (T, C) useful-candidate mask read off the pair table."""
    useful = np.zeros((table.num_targets, table.num_candidates), dtype=bool)
    useful[table.target, table.first] = True
    useful[table.target, table.second] = True
    return useful


@st.composite
def window_instances(draw):
    """Instances of a window model, on a coarse lattice (exact 45° and 90° angles) or not."""
    lattice = draw(st.sampled_from([0, 4, 8]))
    if lattice:
        coordinate = st.integers(0, lattice).map(lambda i: i / lattice)
    else:
        coordinate = st.floats(0.0, 1.0, allow_nan=False)
    spot = st.tuples(coordinate, coordinate)
    obstacles = [OBSTACLE] if draw(st.booleans()) else []

    def free(p):
        return not (obstacles and 0.4 < p[0] < 0.6 and 0.4 < p[1] < 0.6)

    targets = draw(st.lists(spot.filter(free), min_size=1, max_size=15, unique=True))
    candidates = draw(st.lists(spot.filter(free), min_size=2, max_size=14, unique=True))
    alpha = draw(st.sampled_from([math.pi / 4, math.pi / 3, 0.3, 1.2]))
    distance = draw(st.sampled_from([0.3, 0.5, 1.5]))
    if draw(st.booleans()):
        # range: U = 1/sin∠, so U* = √2 puts the edge at 45° exactly, as the lattice does.
        return make_instance(SQUARE, obstacles, targets=targets, candidates=candidates,
                             model='range', max_uncertainty=draw(st.sampled_from(
                                 [math.sqrt(2.0), 1.2, 2.0])),
                             min_angle_rad=alpha, max_distance_m=distance)
    return make_instance(SQUARE, obstacles, targets=targets, candidates=candidates,
                         model='constrained', min_angle_rad=alpha, max_distance_m=distance)


@settings(max_examples=150, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(window_instances(), st.sampled_from([1, 5, 2_000_000]))
def test_useful_candidates_are_those_of_the_pair_table(instance, chunk):
    coverage = build_coverage(instance)
    table = build_pair_table(coverage)
    expected = table_useful(table)
    np.testing.assert_array_equal(greedy._useful_candidates(coverage, chunk_pairs=chunk),
                                  expected)
    assert greedy._packing_bound(expected) == packing_lower_bound(table)


def test_useful_candidates_by_hand():
    # Target 0 sees a right-angle pair (0, 1) and candidate 2 on the line of candidate 0
    # (0° with 0, 90° with 1); target 1, far from the rest, sees candidate 3 only.
    instance = make_instance(SQUARE, [], targets=[[0.2, 0.2], [0.9, 0.9]],
                             candidates=[[0.4, 0.2], [0.2, 0.4], [0.0, 0.2], [0.9, 0.8]],
                             model='constrained', min_angle_rad=math.pi / 4,
                             max_distance_m=0.25)
    useful = greedy._useful_candidates(build_coverage(instance))
    np.testing.assert_array_equal(useful, [[True, True, True, False],
                                           [False, False, False, False]])


def test_two_stage_does_not_build_the_pair_table(monkeypatch):
    # It needs only the useful candidates of each target: a limit on the table's size (the
    # fast mode's) does not apply to it.  It had built the table, 3.6-5 s at 2,000 × 800.
    targets = [[x, y] for x in (0.3, 0.5, 0.7) for y in (0.3, 0.5, 0.7)]
    candidates = [[x, y] for x in (0.1, 0.4, 0.6, 0.9) for y in (0.1, 0.4, 0.6, 0.9)]
    instance = make_instance(SQUARE, [], targets=targets, candidates=candidates,
                             model='constrained', min_angle_rad=math.pi / 4,
                             max_distance_m=0.6)
    expected = two_stage_set_cover(instance)
    monkeypatch.setattr(greedy, 'MAX_TABLE_PAIRS', 0)
    with pytest.raises(greedy.TooLargeError):
        build_pair_table(build_coverage(instance))
    result = two_stage_set_cover(instance)
    np.testing.assert_array_equal(result.candidate_indices, expected.candidate_indices)
    assert result.lower_bound == expected.lower_bound
    assert result.message == expected.message


def nearest_by_brute_force(points, centers, limit):
    """Return the nearest center of each point: least d², then first in cell order, index."""
    low, high = _bounds(np.vstack([points, centers]))
    keys, _ = _grid_keys(centers, low, high, math.sqrt(limit) * (1.0 + _CELL_MARGIN))
    dx = points[:, None, 0] - centers[None, :, 0]
    dy = points[:, None, 1] - centers[None, :, 1]
    squared = dx * dx + dy * dy
    lowest = squared.min(axis=1, keepdims=True)
    cost = np.where(squared == lowest, keys[None, :] * len(centers) + np.arange(len(centers)),
                    np.iinfo(np.int64).max)
    return np.argmin(cost, axis=1), np.sqrt(lowest[:, 0])


@settings(max_examples=80, deadline=None)
@given(st.integers(1, 150), st.integers(1, 60), st.sampled_from([0.05, 0.5, 3.0, 20.0]),
       st.integers(0, 2 ** 32 - 1), st.sampled_from([1, 7, 1_000_000]), st.booleans())
def test_nearest_center_on_finer_grids_agrees_with_brute_force(num_points, num_centers, radius,
                                                               seed, chunk, lattice):
    """Centers packed far closer than 2R (finer grids), duplicates and exact ties too."""
    rng = np.random.default_rng(seed)
    centers = rng.uniform(0.0, 4.0, (num_centers, 2))
    points = np.vstack([centers, rng.uniform(0.0, 4.0, (num_points, 2))])
    if lattice:
        centers, points = np.round(centers * 2.0) / 2.0, np.round(points * 2.0) / 2.0
    centers = np.vstack([centers, centers[: num_centers // 3]])
    limit = _removal_limit(radius)
    points = points[nearest_by_brute_force(points, centers, limit)[1] ** 2 < limit]
    # (The grid, hence the order of ties, depends on the bounding box of the points passed.)
    index, distance = nearest_by_brute_force(points, centers, limit)
    found, found_distance = _nearest_center(points, centers, limit, chunk)
    np.testing.assert_array_equal(found, index)
    np.testing.assert_array_equal(found_distance, distance)


def test_place_sensors_with_packed_centers_compares_each_target_with_a_few_centers(
        monkeypatch):
    # 16,000 targets, each its own center, all in one 2R cell: every target had been compared
    # with every center (256 million comparisons, 3-4.5 s); on the finer grids each target
    # meets the centers of its 3 x 3 cells there, a few dozen.  Counted, not timed: the
    # comparisons are the centers in the 3 x 3 cells around each point of every call.
    comparisons = []
    nearest_in_cells = constant_factor._nearest_in_cells

    def counting(xs, ys, keys, row, center_xs, center_ys, sorted_keys, *rest):
        around = keys[:, None] + np.array([-row, 0, row])[None, :]
        comparisons.append(int((np.searchsorted(sorted_keys, around + 1, side='right')
                                - np.searchsorted(sorted_keys, around - 1)).sum()))
        return nearest_in_cells(xs, ys, keys, row, center_xs, center_ys, sorted_keys, *rest)

    monkeypatch.setattr(constant_factor, '_nearest_in_cells', counting)
    points = np.random.default_rng(0).uniform(0.0, 10.0, (16000, 2))
    sensors, radii = place_sensors(points, points, 10.0)
    assert 0 < sum(comparisons) < 100 * len(points), comparisons
    np.testing.assert_array_equal(radii, np.full(len(points), 10.0))
