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

"""Review of the placement checker: its verification grid and its verdict's text."""

import math
import tracemalloc

import numpy as np
from sensor_placement_ros.core.coverage import (
    _nearest_distances, build_coverage, check_placement, verification_grid)
from sensor_placement_ros.core.instance import make_instance
from sensor_placement_ros.core.workspace import finest_grid_spacing

FAR = 1e13      # floats are 1/512 m apart there: no grid finer than 2 m can be laid


def _far_room(target_spacing_m):
    room = [[FAR, FAR], [FAR + 40.0, FAR], [FAR + 40.0, FAR + 30.0], [FAR, FAR + 30.0]]
    return make_instance(room, target_spacing_m=target_spacing_m, candidate_spacing_m=10.0,
                         model='gdop', max_uncertainty=2000.0)


def test_a_planning_grid_far_from_the_origin_is_verified_on_the_finest_grid_floats_allow():
    # A 6 m planning grid 1e13 m from the origin is laid, but its 1.5 m refinement cannot
    # be: check_placement raised 'a grid of 1.5 m cannot be laid ...', so every solve of
    # the instance failed after solving, on a grid the user never asked for.
    instance = _far_room(6.0)
    finest = finest_grid_spacing(instance.workspace.free_space.bounds)
    assert finest == 2.0
    grid = verification_grid(instance, 4)
    assert grid.spacing_m == finest and grid.planning_spacing_m == 6.0
    assert grid.coarsened and grid.effective_factor == 3.0
    assert len(grid.points) == 20 * 15 + 4     # the 40 m x 30 m room every 2 m, corners
    assert instance.workspace.contains(grid.points).all()
    sensors = np.array([[FAR, FAR], [FAR + 40.0, FAR], [FAR, FAR + 30.0],
                        [FAR + 40.0, FAR + 30.0]])
    check = check_placement(instance, sensors, 4)
    assert check.verification_points == len(grid.points)
    assert check.verification_coarsened and check.verification_spacing_m == 2.0
    assert 'only 3x finer than the planning grid' in check.message
    assert 'float resolution' in check.message
    # Where floats allow the requested factor nothing changes: 8 m planning, 2 m grid.
    fine = verification_grid(_far_room(8.0), 4)
    assert fine.spacing_m == 2.0 and not fine.coarsened


def test_two_headings_at_one_location_are_never_a_pair():
    # pair_valid had tested this apart (a (..., 2) comparison of every pair's locations, a
    # third of its time on a directional instance); the angle test refuses such a pair on its
    # own, as their cross product is exactly 0.  Each of the four headings sees the target.
    instance = make_instance([[0.0, 0.0], [4.0, 0.0], [4.0, 4.0], [0.0, 4.0]],
                             targets=[[2.0, 2.0]], candidates=[[1.0, 1.0], [3.0, 1.0]],
                             model='constrained', max_distance_m=3.0,
                             field_of_view_rad=5.0, num_headings=4)
    coverage = build_coverage(instance)
    assert coverage.visible.all()
    i, j = np.meshgrid(np.arange(8), np.arange(8), indexing='ij')
    same = (i // 4) == (j // 4)
    valid = coverage.pair_valid(0, i, j)
    assert not valid[same].any() and valid[~same].all()


def test_the_boundary_vertices_near_explicit_targets_are_found_in_bounded_memory():
    # The vertices near a target were found on the whole (vertices, targets) offsets at once:
    # 200 MB for this 1,000-vertex round room and 8,000 targets (720 MB, 5.3 s, at 1,500 and
    # 20,000); now a block of vertices at a time, the same vertices kept.
    count = 1000
    turn = np.linspace(0.0, 2.0 * math.pi, count, endpoint=False)
    room = np.column_stack([10.0 + 10.0 * np.cos(turn), 10.0 + 10.0 * np.sin(turn)])
    rng = np.random.default_rng(0)
    targets = rng.uniform(0.0, 20.0, size=(12_000, 2))
    targets = targets[np.hypot(*(targets - 10.0).T) < 9.9][:8000]
    instance = make_instance(room.tolist(), targets=targets, candidates=[[10, 10], [11, 10]],
                             max_uncertainty=100.0)
    tracemalloc.start()
    try:
        grid = verification_grid(instance, 2, max_points=20_000)
        peak = tracemalloc.get_traced_memory()[1]
    finally:
        tracemalloc.stop()
    assert peak < 60e6
    # The vertices kept: those within 2 max(h, own nearest distance) of some target.
    nearest = _nearest_distances(instance.targets)
    reach = 2.0 * np.maximum(grid.planning_spacing_m, nearest) * (1.0 + 1e-9)
    expected = [bool(np.any(np.hypot(*(instance.targets - vertex).T) <= reach))
                for vertex in room]
    kept = {tuple(point) for point in grid.points.tolist()}
    assert [tuple(vertex) in kept for vertex in room.tolist()] == expected
    assert 0 < sum(expected) < count
