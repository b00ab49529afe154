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
The geometry core review: lines of sight to points a rounding error outside the free space.

Points computed on an obstacle's edge (a fraction along it) round to either side of it.  One
on the obstacle's side is outside the closed free space, and sees nothing: whichever way the
segment runs, and whether segments_in_free_space decides it with shapely (up to 64 segments)
or with its orientation tests (more).  GEOS 3.11 (Ubuntu 24.04's shapely 2.0.3, a normal ROS 2
Jazzy install) ``covers`` some such segments in one direction only, so these tests fail there
on a rule of ``covers`` alone; run them with ``make test-ubuntu-libraries``' venv too.
"""

from hypothesis import given, settings
from hypothesis import strategies as st
import numpy as np
import pytest
from sensor_placement_ros.core.errors import InvalidWorkspaceError
from sensor_placement_ros.core.naming import sensor_id_problem
from sensor_placement_ros.core.visibility import segments_in_free_space, visibility_matrix
from sensor_placement_ros.core.workspace import Workspace

ROOM = [[0.0, 0.0], [10.0, 0.0], [10.0, 10.0], [0.0, 10.0]]
#: The triangle hypothesis found (test_visibility's random geometry under GEOS 3.11).
TRIANGLE = [[2.0, 2.0], [0.5000000000000002, 2.866025403784439],
            [0.49999999999999956, 1.1339745962155616]]


def _both_ways(workspace, starts, ends):
    """Return segments_in_free_space of the segments, of them reversed, and padded past 64."""
    starts, ends = np.asarray(starts, float), np.asarray(ends, float)
    padded = 65 // len(starts) + 1
    return (segments_in_free_space(workspace, starts, ends),
            segments_in_free_space(workspace, ends, starts),
            segments_in_free_space(workspace, np.tile(starts, (padded, 1)),
                                   np.tile(ends, (padded, 1)))[:len(starts)])


def test_a_segment_to_a_point_just_inside_an_obstacle_is_seen_neither_way():
    workspace = Workspace.from_coordinates(ROOM, [TRIANGLE])
    a, b = np.array(TRIANGLE[1]), np.array(TRIANGLE[0])
    outside = a + 0.25 * (b - a)            # (0.875, 2.6495...): rounded into the triangle
    assert not workspace.contains(outside)[0]
    corner = np.array([0.0, 10.0])          # GEOS 3.11 covered corner -> outside, not back
    for result in _both_ways(workspace, [corner, [0.0, 0.0]], [outside, outside]):
        assert result.tolist() == [False, False]
    assert not visibility_matrix(workspace, [outside], [corner]).any()


@settings(max_examples=100, deadline=None)
@given(st.floats(0.0, 6.283), st.floats(0.3, 2.0), st.integers(0, 2 ** 32 - 1))
def test_property_few_segments_are_the_many_segments_rule_both_ways(turn, radius, seed):
    rng = np.random.default_rng(seed)
    angles = turn + np.array([0.0, 2.1, 4.2])
    triangle = np.column_stack([5.0 + radius * np.cos(angles), 5.0 + radius * np.sin(angles)])
    workspace = Workspace.from_coordinates(ROOM, [triangle.tolist()])
    edges = workspace.edges()[-3:]          # the triangle's (after the room's four)
    chosen = rng.integers(0, 3, 8)
    fractions = rng.choice([0.1, 0.25, 0.3, 0.5, 0.7, 0.75, 0.9], size=(8, 1))
    on_edges = np.vstack([edges[:, 0], edges[chosen, 0] + fractions *
                          (edges[chosen, 1] - edges[chosen, 0])])
    others = np.vstack([ROOM, rng.uniform(0.0, 10.0, (4, 2))])   # GEOS 3.11 erred from walls
    starts = np.repeat(others, len(on_edges), axis=0)
    ends = np.tile(on_edges, (len(others), 1))
    inside = workspace.contains(starts) & workspace.contains(ends)
    for index in range(0, len(starts), 16):
        part = slice(index, index + 16)
        forward, backward, many = _both_ways(workspace, starts[part], ends[part])
        assert np.array_equal(forward, backward)
        assert np.array_equal(forward, many)
        assert not forward[~inside[part]].any()


@pytest.mark.parametrize('name, problem', [
    (5, '5 (int) is not a string'), (None, 'None (NoneType) is not a string'),
    (b'cam', "b'cam' (bytes) is not a string"), ('', "'' is not a non-empty string")])
def test_a_sensor_id_that_is_no_string_is_named_as_what_it_is(name, problem):
    # str() had been shown instead: 5 was "'5' is not a non-empty string", a string in quotes
    assert sensor_id_problem(name) == problem
    assert sensor_id_problem('cam_05') is None


@pytest.mark.parametrize('boundary, obstacles, message', [
    ([[0, 0], [5, 0], [5, None], [0, 5]], [],
     'boundary: vertices must be finite, vertex 2 is [5, None]'),
    ([[0, 0], [5, 0], [0, 5]], [[[1, 1], [2, 1], [1, 2]], [[3, 1], [3, 2], [1e400, 1]]],
     'obstacle 1: vertices must be finite, vertex 2 is [inf, 1]'),
])
def test_a_vertex_that_is_no_finite_number_is_named_as_given(boundary, obstacles, message):
    # A YAML null or 1e400 had been 'vertices must be finite (found NaN or inf)': no vertex,
    # and a NaN the file does not hold.
    with pytest.raises(InvalidWorkspaceError) as error:
        Workspace.from_coordinates(boundary, obstacles)
    assert str(error.value) == message
