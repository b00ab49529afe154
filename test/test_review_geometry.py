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
Properties of the geometry on random polygons (workspace, visibility, sampled points).

Rooms are star-shaped polygons around the origin (simple by construction) with up to three
small star-shaped obstacles, some of them crossing the wall.  The properties: a line of
sight is symmetric and is shapely's ``covers`` of the segment; in a convex room every
segment between two of its points is seen, by the vectorised test too (not only by the
convex shortcut); nothing depends on where a ring starts or which way it runs; the sampled
targets and candidates lie in the free space on a lattice of their spacing.
"""

import math

from hypothesis import assume, given, settings
from hypothesis import strategies as st
import numpy as np
from sensor_placement_ros.core.errors import InvalidWorkspaceError
from sensor_placement_ros.core.instance import make_instance
from sensor_placement_ros.core.visibility import segments_in_free_space, visibility_matrix
from sensor_placement_ros.core.workspace import Workspace
import shapely


def _star(rng, count, radius_low, radius_high, centre=(0.0, 0.0)):
    """Return the vertices of a star-shaped polygon around ``centre`` (a simple ring)."""
    angles = np.sort(rng.uniform(0.0, 2.0 * math.pi, count))
    angles = angles + 0.05 * np.arange(count)         # distinct angles
    angles = 2.0 * math.pi * angles / (angles[-1] + 0.05)
    radii = rng.uniform(radius_low, radius_high, count)
    return np.column_stack([centre[0] + radii * np.cos(angles),
                            centre[1] + radii * np.sin(angles)])


@st.composite
def rooms(draw, convex=False):
    """Draw (boundary, obstacles) as arrays; the room is about 10 m across."""
    rng = np.random.default_rng(draw(st.integers(0, 2 ** 32 - 1)))
    count = draw(st.integers(3, 10))
    if convex:
        # Points on a circle in angular order: a convex polygon.
        angles = np.sort(rng.uniform(0.0, 2.0 * math.pi, count))
        boundary = 5.0 * np.column_stack([np.cos(angles), np.sin(angles)])
        return boundary, []
    boundary = _star(rng, count, 2.0, 5.0)
    obstacles = [_star(rng, int(rng.integers(3, 6)), 0.2, 0.8,
                       centre=rng.uniform(-3.0, 3.0, 2))
                 for _ in range(draw(st.integers(0, 3)))]
    return boundary, obstacles


def _workspace(boundary, obstacles):
    try:
        return Workspace.from_coordinates(boundary.tolist(), [o.tolist() for o in obstacles])
    except InvalidWorkspaceError:   # a degenerate draw, or an obstacle outside the room
        assume(False)


def _probe_points(workspace, rng, count=40):
    """
    Return random points of the free space, its vertices and points on its edges.

    An edge's midpoint is rounded, so it may lie a rounding error outside the free space;
    the caller sees which with ``workspace.contains``.
    """
    low, high = np.array(workspace.bounds[:2]), np.array(workspace.bounds[2:])
    inside = rng.uniform(low, high, size=(4 * count, 2))
    inside = inside[workspace.contains(inside)][:count]
    edges = workspace.edges()
    chosen = rng.integers(0, len(edges), 6)
    middles = 0.5 * (edges[chosen, 0] + edges[chosen, 1])
    return np.vstack([inside, edges[rng.integers(0, len(edges), 6), 0], middles])


@settings(max_examples=60, deadline=None)
@given(rooms(), st.integers(0, 2 ** 32 - 1))
def test_property_a_line_of_sight_is_symmetric(room, seed):
    workspace = _workspace(*room)
    points = _probe_points(workspace, np.random.default_rng(seed))
    visible = visibility_matrix(workspace, points, points)
    assert np.array_equal(visible, visible.T)
    # Every point of the free space sees itself, and only those are seen at all.
    inside = workspace.contains(points)
    assert np.array_equal(visible.diagonal(), inside)
    assert not visible[~inside].any()
    # And it is shapely's covers of the segment (of the point, for a point and itself).
    pairs = np.stack(np.broadcast_arrays(points[:, None], points[None, :]), axis=2)
    pairs = pairs.reshape(-1, 2, 2)
    same = np.all(pairs[:, 0] == pairs[:, 1], axis=1)
    expected = np.zeros(len(pairs), dtype=bool)
    expected[~same] = shapely.covers(workspace.free_space, shapely.linestrings(pairs[~same]))
    expected[same] = workspace.contains(pairs[same, 0])
    # (and both end points in it: GEOS 3.11's covers holds for some segments to a point a
    # rounding error outside the free space, one way round only)
    expected &= (inside[:, None] & inside[None, :]).ravel()
    assert np.array_equal(visible, expected.reshape(visible.shape))


@settings(max_examples=40, deadline=None)
@given(rooms(convex=True), st.integers(0, 2 ** 32 - 1))
def test_property_in_a_convex_room_every_segment_is_seen(room, seed):
    workspace = _workspace(*room)
    assert workspace.is_convex
    rng = np.random.default_rng(seed)
    points = _probe_points(workspace, rng)
    points = points[workspace.contains(points)]
    assert visibility_matrix(workspace, points, points).all()
    # The vectorised edge test (more than 64 segments), not only the convex shortcut.
    first, second = np.meshgrid(np.arange(len(points)), np.arange(len(points)))
    assert segments_in_free_space(workspace, points[first.ravel()],
                                  points[second.ravel()]).all()


@settings(max_examples=50, deadline=None)
@given(rooms(), st.integers(0, 2 ** 32 - 1), st.integers(0, 20), st.booleans(),
       st.booleans())
def test_property_nothing_depends_on_where_a_ring_starts_or_which_way_it_runs(
        room, seed, shift, reverse_boundary, reverse_obstacles):
    boundary, obstacles = room
    workspace = _workspace(boundary, obstacles)
    other_boundary = np.roll(boundary, shift % len(boundary), axis=0)
    if reverse_boundary:
        other_boundary = other_boundary[::-1]
    other_obstacles = [np.roll(o, shift % len(o), axis=0)[::-1 if reverse_obstacles else 1]
                       for o in obstacles[::-1]]
    other = _workspace(other_boundary, other_obstacles)
    assert other.boundary.exterior.is_ccw and workspace.boundary.exterior.is_ccw
    assert shapely.equals(workspace.free_space, other.free_space)
    assert other.area_m2 == workspace.area_m2 or \
        math.isclose(other.area_m2, workspace.area_m2, rel_tol=1e-12)
    np.testing.assert_array_equal(workspace.sample_grid(0.7, include_boundary_vertices=True),
                                  other.sample_grid(0.7, include_boundary_vertices=True))
    points = _probe_points(workspace, np.random.default_rng(seed))
    assert np.array_equal(visibility_matrix(workspace, points, points),
                          visibility_matrix(other, points, points))


@settings(max_examples=50, deadline=None)
@given(rooms(), st.floats(0.3, 2.0), st.booleans())
def test_property_sampled_points_lie_in_the_free_space(room, spacing, corners):
    boundary, obstacles = room
    workspace = _workspace(boundary, obstacles)
    assume(len(workspace.sample_grid(spacing)) > 0 and
           len(workspace.sample_grid(2.0 * spacing, corners)) >= 2)
    instance = make_instance(boundary.tolist(), [o.tolist() for o in obstacles],
                             target_spacing_m=spacing, candidate_spacing_m=2.0 * spacing,
                             max_uncertainty=100.0, include_boundary_vertices=corners)
    for points, step in ((instance.targets, spacing), (instance.candidates, 2.0 * spacing)):
        assert shapely.covers(workspace.free_space, shapely.points(points)).all()
        for obstacle in workspace.obstacles:
            assert not shapely.contains_properly(obstacle, shapely.points(points)).any()
        # The grid points (all but the corners) sit on one lattice of the spacing.
        grid = points[~_is_boundary_vertex(points, workspace)] if corners else points
        if len(grid) > 1:
            offsets = (grid - grid[0]) / step
            np.testing.assert_allclose(offsets, np.round(offsets), atol=1e-6)
        assert len(np.unique(points, axis=0)) == len(points)
    if corners:
        vertices = workspace.boundary_vertices()
        found = {tuple(p) for p in instance.targets.tolist()}
        assert {tuple(v) for v in vertices.tolist()} <= found


def _is_boundary_vertex(points, workspace):
    vertices = np.asarray(workspace.boundary.exterior.coords)[:-1]
    return (points[:, None, :] == vertices[None, :, :]).all(axis=2).any(axis=1)
