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

"""Tests of workspace validation, orientation, free space and grid sampling."""

import math
import re

from hypothesis import assume, given, settings
from hypothesis import strategies as st
import numpy as np
import pytest
from sensor_placement_ros.core.coverage import check_placement
from sensor_placement_ros.core.errors import (
    InvalidRequestError, InvalidWorkspaceError, TooLargeError)
from sensor_placement_ros.core.instance import make_instance
from sensor_placement_ros.core.workspace import (
    estimate_grid_size, grid_points, polygon_from_coordinates, unique_rows, Workspace)
import shapely
from shapely.geometry import Polygon

UNIT_SQUARE = [[0.0, 0.0], [1.0, 0.0], [1.0, 1.0], [0.0, 1.0]]
SMALL_HOLE = [[-1.5, -1.0], [1.0, -1.5], [1.5, 1.0], [-1.0, 1.5]]


def _square(x0, y0, x1, y1):
    return [[x0, y0], [x1, y0], [x1, y1], [x0, y1]]


@pytest.mark.parametrize('boundary, pattern', [
    ([[0, 0], [1, 0]], 'at least 3 distinct vertices'),
    ([[0, 0], [1, 0], [1, 0], [0, 0]], 'at least 3 distinct vertices'),
    ([[0, 0], [1, 0], [0, 0], [1, 0], [0, 0]], 'at least 3 distinct vertices'),
    ([[0, 0], [1, 0], [math.nan, 1]], 'finite'),
    ([[0, 0], [1, 0], [1, math.inf], [0, 1]], 'finite'),
    ([[0, 0], [1, 1], [2, 2]], 'zero area'),
    ([[0, 0], [1, 1], [3, 3], [2, 2]], 'zero area'),
    ([[0, 0], [1, 1], [1, 0], [0, 1]], 'Self-intersection'),           # bowtie
    ([[0, 0], [2, 0], [2, 2], [1, -1], [0, 2]], 'Self-intersection'),   # edge crossing
    ([[0, 0, 0], [1, 0, 0], [1, 1, 0]], 'shape'),
    ([[0, 0], [1, 0], [1]], 'not numbers'),
    ('abc', 'not numbers'),
    ([[0, 0], [1e200, 0], [0, 1e200]], 'too large'),
])
def test_invalid_boundary(boundary, pattern):
    with pytest.raises(InvalidWorkspaceError, match=pattern) as caught:
        Workspace.from_coordinates(boundary)
    assert str(caught.value).startswith('boundary:')
    assert isinstance(caught.value, InvalidRequestError)


def test_bowtie_message_is_shapelys_explanation():
    bowtie = [[0, 0], [1, 1], [1, 0], [0, 1]]
    with pytest.raises(InvalidWorkspaceError) as caught:
        polygon_from_coordinates(bowtie, 'boundary')
    assert shapely.is_valid_reason(Polygon(bowtie)) in str(caught.value)


def test_invalid_obstacle_is_named_by_index():
    obstacles = [_square(0.1, 0.1, 0.2, 0.2), [[0.5, 0.5], [0.6, 0.6], [0.6, 0.5], [0.5, 0.6]]]
    with pytest.raises(InvalidWorkspaceError, match=r'^obstacle 1: .*Self-intersection'):
        Workspace.from_coordinates(UNIT_SQUARE, obstacles)
    with pytest.raises(InvalidWorkspaceError, match=r'^obstacle 0: .*finite'):
        Workspace.from_coordinates(UNIT_SQUARE, [[[0.1, 0.1], [0.2, math.nan], [0.2, 0.2]]])


@pytest.mark.parametrize('obstacle', [
    _square(2.0, 2.0, 3.0, 3.0),        # far away
    _square(1.0, 0.0, 2.0, 1.0),        # shares the boundary's right edge, from outside
    _square(1.0, 1.0, 2.0, 2.0),        # touches the boundary at a corner only
])
def test_obstacle_outside_boundary_rejected(obstacle):
    with pytest.raises(InvalidWorkspaceError, match='obstacle 0 lies entirely outside'):
        Workspace.from_coordinates(UNIT_SQUARE, [obstacle])


@pytest.mark.parametrize('obstacles', [
    [_square(-1.0, -1.0, 2.0, 2.0)],
    [_square(0.0, 0.0, 1.0, 1.0)],
    [_square(0.0, 0.0, 0.5, 1.0), _square(0.5, 0.0, 1.0, 1.0)],
])
def test_obstacles_covering_everything(obstacles):
    with pytest.raises(InvalidWorkspaceError, match='no free space'):
        Workspace.from_coordinates(UNIT_SQUARE, obstacles)


@pytest.mark.parametrize('obstacles', [5, 'abc', None])
def test_obstacles_not_a_list(obstacles):
    with pytest.raises(InvalidWorkspaceError, match=r'^obstacles: expected a list of polygons '
                                                    r'\[\[\[x, y\], \.\.\.\], \.\.\.\], got '):
        Workspace.from_coordinates(UNIT_SQUARE, obstacles)


def test_orientation_is_normalised():
    clockwise = UNIT_SQUARE[::-1]
    assert not Polygon(clockwise).exterior.is_ccw
    workspace = Workspace.from_coordinates(clockwise, [_square(0.4, 0.4, 0.6, 0.6)[::-1]])
    assert workspace.boundary.exterior.is_ccw
    assert all(o.exterior.is_ccw for o in workspace.obstacles)
    assert workspace.free_space.exterior.is_ccw
    assert len(workspace.free_space.interiors) == 1
    assert not workspace.free_space.interiors[0].is_ccw
    assert workspace.area_m2 == pytest.approx(1.0 - 0.04)
    assert workspace.bounds == (0.0, 0.0, 1.0, 1.0)


def test_closing_and_repeated_vertices_accepted():
    closed = UNIT_SQUARE + [UNIT_SQUARE[0]]
    workspace = Workspace.from_coordinates(closed)
    assert workspace.area_m2 == pytest.approx(1.0)
    assert len(workspace.boundary.exterior.coords) == 5   # 4 vertices + closing point
    repeated = [[0, 0], [1, 0], [1, 0], [1, 1], [0, 1], [0, 1]]
    assert Workspace.from_coordinates(repeated).area_m2 == pytest.approx(1.0)
    assert len(Workspace.from_coordinates(repeated).boundary_vertices()) == 4


@pytest.mark.parametrize('obstacles, free_area', [
    ([_square(0.5, 0.5, 1.5, 1.5)], 0.75),                       # clipped by the boundary
    ([_square(0.25, 0.25, 0.75, 0.75)], 0.75),                    # a hole
    ([_square(0.0, 0.0, 0.5, 0.5), _square(0.25, 0.25, 0.75, 0.75)], 1 - 0.4375),  # overlap
    ([[[-1.0, 0.5], [2.0, 0.5], [0.5, 2.0]]], 0.5),               # triangle over the top half
    ([_square(0.0, 0.4, 1.0, 0.6)], 0.8),                         # splits the room in two
])
def test_free_space_area(obstacles, free_area):
    # The triangle's slanted edges are y = x + 1.5 and y = 2.5 - x: both above the square, so
    # it covers the whole band 0.5 ≤ y ≤ 1.
    workspace = Workspace.from_coordinates(UNIT_SQUARE, obstacles)
    assert workspace.area_m2 == pytest.approx(free_area, abs=1e-12)
    points = workspace.sample_grid(0.05)
    for obstacle in workspace.obstacles:
        assert not shapely.contains_properly(obstacle, shapely.points(points)).any()


def test_split_free_space_is_multipolygon():
    workspace = Workspace.from_coordinates(UNIT_SQUARE, [_square(0.0, 0.4, 1.0, 0.6)])
    assert workspace.free_space.geom_type == 'MultiPolygon'
    assert len(workspace.free_space.geoms) == 2
    assert all(part.exterior.is_ccw for part in workspace.free_space.geoms)
    assert workspace.edges().shape == (8, 2, 2)


def test_unit_square_grid_counts():
    workspace = Workspace.from_coordinates(UNIT_SQUARE)
    points = workspace.sample_grid(0.1)
    assert points.shape == (100, 2)
    # Cell centres 0.05, 0.15, ..., 0.95 on both axes.
    expected = 0.05 + 0.1 * np.arange(10)
    assert np.allclose(np.unique(np.round(points[:, 0], 12)), expected)
    assert np.allclose(np.unique(np.round(points[:, 1], 12)), expected)
    with_corners = workspace.sample_grid(0.1, include_boundary_vertices=True)
    assert with_corners.shape == (104, 2)
    corners = {(0.0, 0.0), (1.0, 0.0), (1.0, 1.0), (0.0, 1.0)}
    assert corners <= set(map(tuple, with_corners.tolist()))


def test_grid_counts_with_obstacles():
    # A hole over the cell centres 0.25 and 0.35 on both axes removes 4 points.
    workspace = Workspace.from_coordinates(UNIT_SQUARE, [_square(0.2, 0.2, 0.4, 0.4)])
    points = workspace.sample_grid(0.1)
    assert len(points) == 96
    assert not shapely.intersects(workspace.obstacles[0], shapely.points(points)).any()
    # An obstacle over the corner (1, 1) drops that corner and the centre (0.95, 0.95).
    workspace = Workspace.from_coordinates(UNIT_SQUARE, [_square(0.9, 0.9, 1.1, 1.1)])
    assert len(workspace.boundary_vertices()) == 3
    assert len(workspace.sample_grid(0.1, include_boundary_vertices=True)) == 99 + 3


def test_grid_counts_rectangle_and_uneven_spacing():
    workspace = Workspace.from_coordinates(_square(0.0, 0.0, 2.0, 1.0))
    points = workspace.sample_grid(0.5)
    assert sorted(map(tuple, points.tolist())) == sorted(
        (x, y) for x in (0.25, 0.75, 1.25, 1.75) for y in (0.25, 0.75))
    # 1 m at 0.3 m: 4 cells covering 1.2 m, centred, so points at 0.05, 0.35, 0.65, 0.95.
    points = Workspace.from_coordinates(UNIT_SQUARE).sample_grid(0.3)
    assert np.allclose(np.unique(np.round(points[:, 0], 12)), [0.05, 0.35, 0.65, 0.95])
    # 2.1 m and 2.7 m at 0.3 m are 7 and 9 spacings, though 2.1 / 0.3 = 7.000000000000001
    # and 2.7 / 0.3 = 9.000000000000002: 7 x 9 cell centres, not an extra row and column
    # that would put points on the walls.
    points = Workspace.from_coordinates(_square(0.0, 0.0, 2.1, 2.7)).sample_grid(0.3)
    assert len(points) == 7 * 9
    assert np.allclose(np.unique(np.round(points[:, 0], 12)), 0.15 + 0.3 * np.arange(7))
    assert np.allclose(np.unique(np.round(points[:, 1], 12)), 0.15 + 0.3 * np.arange(9))
    # A spacing larger than the room still gives its centre.
    assert np.allclose(Workspace.from_coordinates(UNIT_SQUARE).sample_grid(5.0), [[0.5, 0.5]])


def test_grid_on_a_triangle_stays_inside():
    workspace = Workspace.from_coordinates([[0, 0], [1, 0], [0, 1]])
    points = workspace.sample_grid(0.1)
    # Centres (0.05 + 0.1 i, 0.05 + 0.1 j): the 45 with i + j ≤ 8 lie strictly inside; the 10
    # with i + j = 9 lie on the hypotenuse, where rounding decides.
    assert 45 <= len(points) <= 55
    assert np.all(points.sum(axis=1) <= 1.0 + 1e-12)
    strictly_inside = {(i, j) for i in range(10) for j in range(10) if i + j <= 8}
    found = {tuple(np.round((p - 0.05) / 0.1).astype(int).tolist()) for p in points}
    assert strictly_inside <= found


@pytest.mark.parametrize('spacing', [0.0, -0.1, math.nan, math.inf])
def test_grid_spacing_must_be_positive(spacing):
    workspace = Workspace.from_coordinates(UNIT_SQUARE)
    with pytest.raises(InvalidRequestError, match='spacing'):
        workspace.sample_grid(spacing)


@pytest.mark.parametrize('spacing', [1e-5, 1e-160, 1e-300, 5e-324])
def test_grid_too_large_is_refused_before_allocating(spacing):
    workspace = Workspace.from_coordinates(UNIT_SQUARE)
    with pytest.raises(TooLargeError, match='limit of 1000000'):
        workspace.sample_grid(spacing, max_points=1_000_000)
    with pytest.raises(TooLargeError):
        grid_points(workspace.free_space, spacing, max_points=1_000_000)
    assert estimate_grid_size(1.0, spacing) > 1_000_000


@pytest.mark.parametrize('size_m', [100.0, 1e5])
def test_a_notch_of_any_size_makes_the_room_not_convex(size_m):
    # A V notch 0.9e-6 of the room's side deep in the bottom wall: its area is below 1e-12
    # of the room's, which had counted as convex, and visibility_matrix then skipped the
    # occlusion test for the sight line across it.
    from sensor_placement_ros.core.visibility import segments_in_free_space, visibility_matrix
    depth, half = 0.9e-6 * size_m, 1e-6 * size_m
    middle = 0.5 * size_m
    ring = [[0.0, 0.0], [middle - half, 0.0], [middle, depth], [middle + half, 0.0],
            [size_m, 0.0], [size_m, size_m], [0.0, size_m]]
    workspace = Workspace.from_coordinates(ring)
    assert not workspace.is_convex
    assert Workspace.from_coordinates(_square(0.0, 0.0, size_m, size_m)).is_convex
    # Target and sensor on the wall either side of the notch: the spike of wall between
    # them blocks the line along the wall.
    target = np.array([[middle - 2.0 * half, 0.0]])
    sensor = np.array([[middle + 2.0 * half, 0.0]])
    assert workspace.contains(np.vstack([target, sensor])).all()
    assert not visibility_matrix(workspace, target, sensor)[0, 0]
    assert not segments_in_free_space(workspace, target, sensor)[0]


@pytest.mark.parametrize('obstacle', [
    [[2, 2], [True, 2], [True, True], [2, True]],
    [[2, 2], [True, 2.5], [1.0, 1.0], [2, 1.0]],          # numpy would read 1.0 silently
])
def test_boolean_coordinates_are_refused(obstacle):
    with pytest.raises(InvalidWorkspaceError, match='booleans are not coordinates'):
        Workspace.from_coordinates(_square(0, 0, 4, 4), [obstacle])
    with pytest.raises(InvalidWorkspaceError, match='booleans are not coordinates'):
        Workspace.from_coordinates(obstacle)


CORRIDOR_ROOM = [[0.0, 0.0], [100.0, 0.0], [100.0, 100.0], [0.0, 100.0]]
CORRIDOR_BLOCK = [[1.0, 1.0], [99.0, 1.0], [99.0, 99.0], [1.0, 99.0]]


def test_the_point_limit_counts_the_points_in_the_region_not_in_its_bounding_box():
    # A 1 m corridor round a block: 396 m^2 of free space in a 10^4 m^2 box.  At 0.05 m the
    # box holds 2,000 x 2,000 cells, the corridor 20 rows of 2,000 at the bottom and the top
    # and 20 columns of 1,960 at the sides (no grid point lies on the block's edges, at
    # 0.975 and 1.025 m).  It had been refused as 4e+06 points.
    workspace = Workspace.from_coordinates(CORRIDOR_ROOM, [CORRIDOR_BLOCK])
    points = grid_points(workspace.free_space, 0.05, max_points=200_000)
    assert len(points) == 2 * 20 * 2000 + 2 * 20 * 1960
    # The same points, in the same order, as testing every cell of the box.
    np.testing.assert_array_equal(points, grid_points(workspace.free_space, 0.05,
                                                      max_points=10_000_000))
    with pytest.raises(TooLargeError, match='more than 1.5.e\\+05 points, more than the '
                                            'limit of 100000'):
        grid_points(workspace.free_space, 0.05, max_points=100_000)


def test_instances_and_their_check_on_a_corridor_are_not_too_large():
    # 0.15 m gives 18,484 targets (limit 20,000): refused before; the checker's grid
    # four times finer had been refused on every solve, after the solver had run.
    instance = make_instance(CORRIDOR_ROOM, [CORRIDOR_BLOCK], target_spacing_m=0.15,
                             candidate_spacing_m=2.0, model='gdop', max_uncertainty=100.0)
    assert instance.num_targets == 18_484
    small = make_instance(CORRIDOR_ROOM, [CORRIDOR_BLOCK], target_spacing_m=0.5,
                          candidate_spacing_m=2.0, model='gdop', max_uncertainty=100.0)
    assert not check_placement(small, small.candidates[:4]).valid


@settings(max_examples=60, deadline=None)
@given(st.integers(3, 8), st.floats(0.02, 0.3), st.integers(0, 2 ** 32 - 1))
def test_the_sparse_grid_path_gives_the_dense_paths_points(vertices, relative_spacing, seed):
    rng = np.random.default_rng(seed)
    angles = np.sort(rng.uniform(0.0, 2.0 * math.pi, vertices))
    radii = rng.uniform(0.2, 1.0, vertices)
    ring = np.column_stack([radii * np.cos(angles), radii * np.sin(angles)]) * 10.0
    try:
        workspace = Workspace.from_coordinates(ring.tolist(), [SMALL_HOLE])
    except InvalidWorkspaceError:
        assume(False)
    spacing = 10.0 * relative_spacing
    dense = grid_points(workspace.free_space, spacing, max_points=10 ** 9)
    # A limit of exactly the points in the region takes the sparse path whenever the box
    # holds more cells than that.
    sparse = grid_points(workspace.free_space, spacing, max_points=max(1, len(dense)))
    np.testing.assert_array_equal(sparse, dense.reshape(-1, 2))


def test_estimate_grid_size_is_an_upper_bound():
    workspace = Workspace.from_coordinates(UNIT_SQUARE, [_square(0.2, 0.2, 0.4, 0.4)])
    for spacing in (0.3, 0.1, 0.07, 0.013):
        assert len(workspace.sample_grid(spacing)) <= estimate_grid_size(
            workspace.area_m2, spacing) + 4 * (1.0 / spacing + 1)


def test_contains_is_closed():
    workspace = Workspace.from_coordinates(UNIT_SQUARE, [_square(0.4, 0.4, 0.6, 0.6)])
    mask = workspace.contains(np.array([
        [0.0, 0.0], [0.5, 0.0], [0.4, 0.5], [0.5, 0.5], [1.0001, 0.5], [0.1, 0.1]]))
    assert mask.tolist() == [True, True, True, False, False, True]


def test_contains_agrees_with_covers_on_vertices_edges_and_inside():
    workspace = Workspace.from_coordinates(
        [[0, 0], [2, 0], [2, 1], [1, 1.5], [0, 1]],
        [_square(0.4, 0.4, 0.6, 0.6), _square(1.5, -0.5, 2.5, 0.5)])
    edges = workspace.edges()
    rng = np.random.default_rng(3)
    points = np.vstack([edges[:, 0], 0.5 * (edges[:, 0] + edges[:, 1]),
                        edges[:, 0] + rng.random((len(edges), 1)) * (edges[:, 1] - edges[:, 0]),
                        rng.uniform(-0.5, 2.5, size=(2000, 2)), [[np.nan, 0.5]]])
    expected = shapely.covers(workspace.free_space, shapely.points(points))
    assert np.array_equal(workspace.contains(points), expected)
    assert expected[:2 * len(edges)].all() and not expected[-1]
    assert not edges.flags.writeable


half_steps = st.integers(-3, 3).map(lambda v: v / 2.0)


@settings(max_examples=100, deadline=None)
@given(st.lists(st.tuples(half_steps, half_steps), max_size=30))
def test_property_unique_rows_is_numpys_unique(rows):
    points = np.array(rows, dtype=float).reshape(-1, 2)
    assert np.array_equal(unique_rows(points), np.unique(points, axis=0))


@st.composite
def star_polygons(draw):
    """Draw a star-shaped simple polygon around the origin and return its vertices."""
    count = draw(st.integers(min_value=3, max_value=12))
    gaps = np.array(draw(st.lists(st.floats(min_value=0.2, max_value=1.0), min_size=count,
                                  max_size=count)))
    # Normalise the angular gaps to 2π; every gap is below 2π/3 so that the polygon holds
    # the disk of radius 0.5·cos(π/3) = 0.25 around the origin.
    gaps = gaps / gaps.sum() * 2.0 * math.pi
    if gaps.max() >= 2.0 * math.pi / 3.0:
        gaps = np.full(count, 2.0 * math.pi / count)
    angles = np.cumsum(gaps) + draw(st.floats(min_value=0.0, max_value=2 * math.pi))
    radii = np.array(draw(st.lists(st.floats(min_value=0.5, max_value=2.0), min_size=count,
                                   max_size=count)))
    return np.column_stack([radii * np.cos(angles), radii * np.sin(angles)])


@settings(max_examples=80, deadline=None)
@given(star_polygons(), st.booleans(), st.floats(min_value=0.05, max_value=0.5))
def test_property_star_polygons_are_valid_workspaces(vertices, clockwise, spacing):
    boundary = vertices[::-1] if clockwise else vertices
    obstacle = _square(-0.1, -0.1, 0.1, 0.1)
    workspace = Workspace.from_coordinates(boundary.tolist(), [obstacle])
    shoelace = 0.5 * abs(np.dot(vertices[:, 0], np.roll(vertices[:, 1], -1))
                         - np.dot(vertices[:, 1], np.roll(vertices[:, 0], -1)))
    assert workspace.boundary.area == pytest.approx(shoelace, rel=1e-9)
    assert workspace.area_m2 == pytest.approx(shoelace - 0.04, rel=1e-9)
    assert workspace.boundary.exterior.is_ccw
    points = workspace.sample_grid(spacing, include_boundary_vertices=True)
    assert len(points) >= len(vertices)
    assert shapely.covers(workspace.free_space, shapely.points(points)).all()
    assert workspace.contains(points).all()
    assert not shapely.contains_properly(workspace.obstacles[0], shapely.points(points)).any()


small_int = st.integers(min_value=-3, max_value=3)


@settings(max_examples=300, deadline=None)
@given(st.lists(st.tuples(small_int, small_int), min_size=4, max_size=8))
def test_property_random_rings_accepted_iff_simple(vertices):
    """Random rings on a small lattice (often crossing): accepted exactly when simple."""
    ring = np.array(vertices, dtype=float)
    distinct = len(np.unique(ring, axis=0))
    polygon = Polygon(ring)
    flat = np.linalg.matrix_rank(ring - ring.mean(axis=0)) < 2
    simple = distinct >= 3 and polygon.is_valid and polygon.area > 0.0
    try:
        workspace = Workspace.from_coordinates(vertices)
    except InvalidWorkspaceError as error:
        message = str(error)
        assert not simple, message
        assert message.startswith('boundary:')
        if distinct < 3:
            assert 'distinct vertices' in message
        elif flat:
            assert 'zero area' in message
        else:
            assert 'not simple: ' + shapely.is_valid_reason(polygon).split('[')[0] in message
        return
    assert simple
    assert workspace.area_m2 == pytest.approx(polygon.area)
    assert workspace.boundary.exterior.is_ccw


finite_or_not = st.floats(allow_nan=True, allow_infinity=True)
on_lattice = st.integers(-3, 3).map(float)
boxes = st.tuples(on_lattice, on_lattice, st.integers(1, 4), st.integers(1, 4)).map(
    lambda box: _square(box[0], box[1], box[0] + box[2], box[1] + box[3]))
#: A box or a ring of lattice points (often crossing itself), or a ring of any floats at all.
rings = st.one_of(boxes, st.lists(st.tuples(on_lattice, on_lattice), min_size=3, max_size=6),
                  st.lists(st.tuples(finite_or_not, finite_or_not), max_size=6))
rooms = st.one_of(st.just(_square(-3.0, -3.0, 3.0, 3.0)), rings)


@settings(max_examples=200, deadline=None)
@given(rooms, st.lists(st.one_of(boxes, rings), max_size=2))
def test_property_arbitrary_numbers_give_typed_errors(boundary, obstacles):
    # Any numbers: a workspace whose free area is shapely's, or an InvalidWorkspaceError that
    # names the part at fault.  (The rings had been any floats alone: none of 200 examples
    # built a workspace, so the area was never checked.)
    try:
        workspace = Workspace.from_coordinates(boundary, obstacles)
    except InvalidWorkspaceError as error:
        assert re.match(r'(boundary|obstacle \d+)[: ]|the obstacles cover the whole boundary',
                        str(error)), str(error)
        return
    free = Polygon(boundary)
    for obstacle in obstacles:
        free = free.difference(Polygon(obstacle))
    assert workspace.area_m2 == pytest.approx(free.area, rel=1e-12) and free.area > 0.0
    assert len(workspace.obstacles) == len(obstacles)


def test_max_vertices_counts_the_boundary_and_every_obstacle_before_building():
    obstacles = (square for square in [_square(0.1, 0.1, 0.2, 0.2), _square(0.5, 0.5, 0.6, 0.6)])
    with pytest.raises(TooLargeError, match='the boundary and 2 obstacles have 12 vertices, '
                                            'more than the limit of 11'):
        Workspace.from_coordinates(UNIT_SQUARE, obstacles, max_vertices=11)
    # A generator of obstacles is read once: counted, then built.
    obstacles = (square for square in [_square(0.1, 0.1, 0.2, 0.2), _square(0.5, 0.5, 0.6, 0.6)])
    workspace = Workspace.from_coordinates(UNIT_SQUARE, obstacles, max_vertices=12)
    assert len(workspace.obstacles) == 2
    # The count comes first: a bad polygon beyond the limit is too large, not invalid.
    with pytest.raises(TooLargeError):
        Workspace.from_coordinates([[0, 0], [1, 1], [1, 0], [0, 1]], [], max_vertices=3)
    # What is no list of vertices counts as none and is refused by the validation.
    with pytest.raises(InvalidWorkspaceError, match='obstacle 0'):
        Workspace.from_coordinates(UNIT_SQUARE, [5], max_vertices=4)
