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
Tests of visibility: hand cases, range, field of view, and exactness against shapely.

The reference is ``shapely.covers(free_space, segment)`` with both end points in the free space:
the segment lies in the closed free space.  A degenerate segment (sensor on the target) is
visible when its point is in free space.
"""

import math

from hypothesis import given, settings
from hypothesis import strategies as st
import numpy as np
import pytest
from sensor_placement_ros.core.errors import InvalidRequestError
from sensor_placement_ros.core.visibility import (
    in_field_of_view, segments_in_free_space, visibility_matrix)
from sensor_placement_ros.core.workspace import Workspace
import shapely

ROOM = [[0.0, 0.0], [3.0, 0.0], [3.0, 3.0], [0.0, 3.0]]
BOX = [[1.0, 1.0], [2.0, 1.0], [2.0, 2.0], [1.0, 2.0]]
L_ROOM = [[0.0, 0.0], [2.0, 0.0], [2.0, 1.0], [1.0, 1.0], [1.0, 2.0], [0.0, 2.0]]


def _visible(workspace, start, end):
    result = segments_in_free_space(workspace, np.array([start], float), np.array([end], float))
    return bool(result[0])


def _reference(workspace, start, end):
    start, end = np.asarray(start, float), np.asarray(end, float)
    if np.array_equal(start, end):
        return bool(workspace.free_space.covers(shapely.Point(start)))
    return bool(workspace.free_space.covers(shapely.LineString([start, end])))


BOX_CASES = [
    # (start, end, visible, what)
    ((0.5, 1.5), (2.5, 1.5), False, 'straight through the box'),
    ((0.5, 1.0), (2.5, 1.0), True, 'grazing along the bottom edge'),
    ((1.0, 0.5), (1.0, 2.5), True, 'grazing along the left edge'),
    ((1.0, 1.0), (2.0, 1.0), True, 'the edge itself'),
    ((1.0, 1.0), (2.0, 2.0), False, 'diagonal, corner to corner'),
    ((1.0, 2.0), (2.0, 1.0), False, 'other diagonal'),
    ((0.0, 0.0), (3.0, 3.0), False, 'room diagonal through two box corners'),
    ((0.0, 2.0), (2.0, 0.0), True, 'touches the corner (1, 1) only'),
    ((0.5, 2.5), (2.5, 0.5), False, 'cuts the corner region (1.5, 1.5)'),
    ((0.0, 0.5), (2.0, 1.5), False, 'through the vertex (1, 1), then into the box'),
    ((1.0, 1.0), (2.0, 1.5), False, 'from a vertex to an edge, across the box'),
    ((0.0, 1.0), (1.0, 1.0), True, 'ends on a box vertex'),
    ((0.5, 0.5), (0.5, 0.5), True, 'sensor on the target'),
    ((1.5, 1.5), (0.5, 0.5), False, 'sensor inside the obstacle'),
    ((0.5, 0.5), (3.5, 0.5), False, 'target outside the room'),
    ((0.0, 0.0), (3.0, 0.0), True, 'along the outer boundary'),
    ((0.0, 3.0), (3.0, 3.0), True, 'along the top boundary'),
]


@pytest.mark.parametrize('start, end, visible, what', BOX_CASES)
def test_box_obstacle_hand_cases(start, end, visible, what):
    workspace = Workspace.from_coordinates(ROOM, [BOX])
    assert _visible(workspace, start, end) is visible, what
    assert _visible(workspace, end, start) is visible, what + ' (reversed)'
    assert _reference(workspace, start, end) is visible, what + ' (shapely agrees)'


L_CASES = [
    ((0.0, 0.0), (2.0, 0.0), True, 'along the bottom boundary'),
    ((2.0, 1.0), (1.0, 1.0), True, 'along the edge to the reflex corner'),
    ((1.0, 1.0), (1.0, 2.0), True, 'along the edge from the reflex corner'),
    ((2.0, 1.0), (1.0, 2.0), False, 'across the notch, outside the room'),
    ((1.8, 0.9), (0.9, 1.8), False, 'across the reflex corner, outside'),
    ((2.0, 0.5), (0.0, 1.5), True, 'through the reflex corner exactly'),
    ((2.0, 0.0), (0.0, 2.0), True, 'the anti-diagonal passes the reflex corner (1, 1)'),
    ((0.5, 0.5), (1.5, 0.5), True, 'inside the lower arm'),
    ((0.5, 1.5), (1.5, 0.5), True, 'inside, below the reflex corner'),
    ((0.5, 1.9), (1.9, 0.5), False, 'above the reflex corner'),
]


@pytest.mark.parametrize('start, end, visible, what', L_CASES)
def test_l_shaped_room_hand_cases(start, end, visible, what):
    workspace = Workspace.from_coordinates(L_ROOM)
    assert _visible(workspace, start, end) is visible, what
    assert _visible(workspace, end, start) is visible, what + ' (reversed)'
    assert _reference(workspace, start, end) is visible, what + ' (shapely agrees)'


def test_visibility_matrix_hand_case():
    workspace = Workspace.from_coordinates(ROOM, [BOX])
    targets = np.array([[2.5, 1.5], [0.5, 0.5], [1.5, 1.5]])       # last one inside the box
    sensors = np.array([[0.5, 1.5], [2.5, 2.5], [0.0, 0.0]])
    expected = np.array([
        # (2.5, 1.5): blocked from the west; seen from (2.5, 2.5) along x = 2.5; the ray
        # y = 0.6 x from (0, 0) enters the box at (5/3, 1): blocked.
        [False, True, False],
        [True, False, True],     # (0.5, 0.5): (2.5, 2.5) is behind the box
        [False, False, False],   # inside the obstacle: seen by nobody
    ])
    assert visibility_matrix(workspace, targets, sensors).tolist() == expected.tolist()


def test_max_range_is_inclusive():
    workspace = Workspace.from_coordinates(ROOM)
    sensors = np.array([[0.0, 0.0], [3.0, 3.0]])
    targets = np.array([[1.0, 0.0], [0.6, 0.8], [1.0 + 1e-6, 0.0], [3.0, 2.0]])
    visible = visibility_matrix(workspace, targets, sensors, max_range_m=1.0)
    assert visible.tolist() == [[True, False], [True, False], [False, False], [False, True]]
    # Inclusive up to D*·(1 + 1e-12), the slack of pair_is_valid and the checker, no more.
    edge = np.array([[1.0 + 0.5e-12, 0.0], [1.0 + 2e-12, 0.0]])
    assert visibility_matrix(workspace, edge, sensors[:1], max_range_m=1.0)[:, 0].tolist() \
        == [True, False]
    # Per-sensor ranges.
    visible = visibility_matrix(workspace, targets, sensors, max_range_m=np.array([0.5, 5.0]))
    assert visible.tolist() == [[False, True], [False, True], [False, True], [False, True]]
    assert visibility_matrix(workspace, targets, sensors, max_range_m=np.inf).all()


@pytest.mark.parametrize('max_range', [0.0, -1.0, math.nan])
def test_max_range_must_be_positive(max_range):
    workspace = Workspace.from_coordinates(ROOM)
    with pytest.raises(InvalidRequestError, match='max_range_m'):
        visibility_matrix(workspace, np.ones((1, 2)), np.ones((2, 2)), max_range_m=max_range)


def test_field_of_view():
    sensor = np.array([[0.0, 0.0]])
    bearings = np.array([0.0, math.pi / 4, -math.pi / 4, math.pi / 4 + 1e-3, math.pi / 2,
                         math.pi, -3 * math.pi / 4])
    targets = np.column_stack([np.cos(bearings), np.sin(bearings)])
    targets[1] = [1.0, 1.0]       # exactly 45 degrees
    targets[2] = [1.0, -1.0]
    seen = in_field_of_view(sensor, targets, np.array([0.0]), np.array([math.pi / 2]))[:, 0]
    assert seen.tolist() == [True, True, True, False, False, False, False]
    # NaN heading and a 2π field of view are omnidirectional.
    assert in_field_of_view(sensor, targets, np.array([math.nan]), np.array([0.1])).all()
    assert in_field_of_view(sensor, targets, np.array([1.0]), np.array([2 * math.pi])).all()
    # A target on the sensor counts as seen, whatever the heading (its bearing, atan2(0, 0),
    # is 0: a camera facing 0 had seen it anyway, so this checked nothing of the rule).
    for heading in (0.0, 2.0, math.pi, -math.pi / 2):
        assert in_field_of_view(sensor, sensor, np.array([heading]), np.array([0.1])).all()


def test_field_of_view_wraps_around_pi():
    sensor = np.zeros((1, 2))
    heading = math.pi - 0.1
    bearings = np.array([-math.pi + 0.05, -math.pi + 0.15, math.pi - 0.25, math.pi - 0.35])
    targets = np.column_stack([np.cos(bearings), np.sin(bearings)])
    seen = in_field_of_view(sensor, targets, np.array([heading]), np.array([0.5]))[:, 0]
    # Deviations from the heading: 0.15, 0.25, 0.15, 0.25; half-width 0.25 (inclusive).
    assert seen.tolist() == [True, True, True, True]
    seen = in_field_of_view(sensor, targets, np.array([heading]), np.array([0.4]))[:, 0]
    assert seen.tolist() == [True, False, True, False]


def test_visibility_matrix_with_headings():
    workspace = Workspace.from_coordinates(ROOM, [BOX])
    sensors = np.array([[0.5, 0.5], [0.5, 0.5], [0.5, 0.5]])
    targets = np.array([[2.5, 0.5], [0.5, 2.5], [2.5, 2.5]])
    headings = np.array([0.0, math.pi / 2, math.nan])
    fov = np.array([math.pi / 2, math.pi / 2, 0.1])
    visible = visibility_matrix(workspace, targets, sensors, headings_rad=headings,
                                field_of_view_rad=fov)
    # Sensor 0 looks east, 1 north, 2 everywhere; (2.5, 2.5) is behind the box for all.
    assert visible.tolist() == [[True, False, True], [False, True, True],
                                [False, False, False]]
    # Headings without a field of view mean omnidirectional.
    omni = visibility_matrix(workspace, targets, sensors, headings_rad=headings)
    assert omni.tolist() == [[True] * 3, [True] * 3, [False] * 3]


def test_empty_inputs():
    workspace = Workspace.from_coordinates(ROOM)
    assert segments_in_free_space(workspace, np.zeros((0, 2)), np.zeros((0, 2))).shape == (0,)
    assert visibility_matrix(workspace, np.zeros((0, 2)), np.ones((3, 2))).shape == (0, 3)
    assert visibility_matrix(workspace, np.ones((2, 2)), np.zeros((0, 2))).shape == (2, 0)


def _reference_matrix(workspace, targets, sensors):
    pairs = np.stack(np.broadcast_arrays(targets[:, None, :], sensors[None, :, :]), axis=2)
    pairs = pairs.reshape(-1, 2, 2)
    same = np.all(pairs[:, 0] == pairs[:, 1], axis=1)
    result = np.zeros(len(pairs), dtype=bool)
    result[~same] = shapely.covers(workspace.free_space, shapely.linestrings(pairs[~same]))
    result[same] = shapely.covers(workspace.free_space, shapely.points(pairs[same, 0]))
    # Both end points in the free space too: GEOS 3.11's covers holds for some segments to a
    # point a rounding error outside it (one way round only), which sees nothing.
    ends = shapely.covers(workspace.free_space, shapely.points(pairs.reshape(-1, 2)))
    result &= ends.reshape(-1, 2).all(axis=1)
    return result.reshape(len(targets), len(sensors))


def test_sensors_on_walls_are_decided_without_shapely(monkeypatch):
    """
    Sensors inside an edge looking to the free side need no shapely fallback, and agree with it.

    Room 3 m x 3 m with the box [1, 2]^2: sensors at the middle of the room's bottom wall
    (1.5, 0), of its left wall (0, 1.5) and of the box's bottom edge (1.5, 1); random targets
    in free space (no segment passes a vertex) and three by hand: (1.5, 1) sees (1.5, 0.5)
    (straight down, away from the box) and not (1.5, 2.5) (through the box); (1.5, 0) sees
    (0.5, 0.5) and not (1.5, 2.5).  Every segment touches the boundary at its sensor, so the
    old rule sent all of them to shapely.
    """
    from sensor_placement_ros.core import visibility
    workspace = Workspace.from_coordinates(ROOM, [BOX])
    points = np.random.default_rng(7).uniform(0.0, 3.0, size=(200, 2))
    hand = np.array([[1.5, 0.5], [1.5, 2.5], [0.5, 0.5]])
    targets = np.vstack([hand, points[workspace.contains(points)]])
    sensors = np.array([[1.5, 0.0], [0.0, 1.5], [1.5, 1.0]])
    decided_by_shapely = []
    original = visibility._covered_by_free_space

    def counting(*args):
        decided_by_shapely.append(len(args[1]))
        return original(*args)

    monkeypatch.setattr(visibility, '_covered_by_free_space', counting)
    visible = visibility_matrix(workspace, targets, sensors)
    assert sum(decided_by_shapely) == 0
    assert np.array_equal(visible, _reference_matrix(workspace, targets, sensors))
    assert visible[0, 2] and not visible[1, 2]
    assert visible[2, 0] and not visible[1, 0]
    assert 0 < visible.sum() < visible.size


half = st.integers(min_value=0, max_value=16).map(lambda k: k / 2.0)


@st.composite
def lattice_workspaces(draw):
    """
    Draw an 8 m room (square or L) with up to three boxes or triangles on a 0.5 m lattice.

    Each obstacle's corner lies in the room short of its far walls, so that every obstacle
    overlaps the room (one in the L's notch or past a wall had ended the example unchecked:
    25 of 60).
    """
    square = draw(st.booleans())
    room = [[0, 0], [8, 0], [8, 8], [0, 8]] if square else \
        [[0, 0], [8, 0], [8, 4], [4, 4], [4, 8], [0, 8]]
    inside = st.integers(min_value=0, max_value=15).map(lambda k: k / 2.0)
    obstacles = []
    for _ in range(draw(st.integers(min_value=0, max_value=3))):
        x0, y0 = draw(inside), draw(inside)
        if not square and x0 >= 4.0 and y0 >= 4.0:
            x0 -= 4.0                       # from the notch into the L's upper arm
        width = draw(st.integers(min_value=1, max_value=6)) / 2.0
        height = draw(st.integers(min_value=1, max_value=6)) / 2.0
        if draw(st.booleans()):
            obstacles.append([[x0, y0], [x0 + width, y0], [x0 + width, y0 + height],
                              [x0, y0 + height]])
        else:
            obstacles.append([[x0, y0], [x0 + width, y0], [x0, y0 + height]])
    return room, obstacles


@settings(max_examples=60, deadline=None)
@given(lattice_workspaces(), st.lists(st.tuples(half, half), min_size=1, max_size=25),
       st.data())
def test_property_exact_on_lattice(geometry, lattice_points, data):
    """Points on a lattice shared with every vertex: grazing and vertex contacts abound."""
    room, obstacles = geometry
    workspace = Workspace.from_coordinates(room, obstacles)
    vertices = workspace.edges()[:, 0]
    chosen = data.draw(st.lists(st.integers(0, len(vertices) - 1), max_size=8))
    points = np.vstack([np.array(lattice_points, float), vertices[chosen]])
    assert np.array_equal(visibility_matrix(workspace, points, points),
                          _reference_matrix(workspace, points, points))


coordinate = st.floats(min_value=-1.0, max_value=11.0, allow_nan=False, allow_infinity=False)


@st.composite
def random_workspaces(draw):
    """Draw up to four random (rotated) triangles and quadrilaterals for a 10 m room."""
    obstacles = []
    for _ in range(draw(st.integers(min_value=0, max_value=4))):
        centre = np.array([draw(st.floats(1.0, 9.0)), draw(st.floats(1.0, 9.0))])
        count = draw(st.integers(min_value=3, max_value=4))
        # Evenly spread angles, jittered by less than half a gap: a simple polygon.
        jitter = np.array([draw(st.floats(-0.3, 0.3)) for _ in range(count)])
        angles = draw(st.floats(0.0, 2 * math.pi)) + 2 * math.pi * np.arange(count) / count
        angles = angles + jitter
        radii = np.array([draw(st.floats(0.3, 2.5)) for _ in range(count)])
        obstacles.append((centre + radii[:, None] * np.column_stack(
            [np.cos(angles), np.sin(angles)])).tolist())
    return obstacles


@settings(max_examples=60, deadline=None)
@given(random_workspaces(), st.lists(st.tuples(coordinate, coordinate), min_size=1,
                                     max_size=20), st.data())
def test_property_exact_on_random_geometry(obstacles, free_points, data):
    """Random points (some outside), plus obstacle vertices and points on edges."""
    workspace = Workspace.from_coordinates([[0, 0], [10, 0], [10, 10], [0, 10]], obstacles)
    edges = workspace.edges()
    chosen = data.draw(st.lists(st.integers(0, len(edges) - 1), max_size=10))
    fractions = np.array(data.draw(st.lists(st.sampled_from([0.0, 0.5, 0.25]),
                                            min_size=len(chosen), max_size=len(chosen))))
    on_edges = (edges[chosen, 0] + fractions[:, None] * (edges[chosen, 1] - edges[chosen, 0])
                if chosen else np.zeros((0, 2)))
    points = np.vstack([np.array(free_points, float), on_edges])
    assert np.array_equal(visibility_matrix(workspace, points, points),
                          _reference_matrix(workspace, points, points))
