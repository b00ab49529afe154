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
The instance and geometry review: instance files, huge and degenerate workspaces, grazing.

What test_instance, test_workspace, test_visibility and test_review_geometry leave out:
the workspace of an instance file is built once; values no file holds but a Python caller
can pass; coordinates so far from the origin that floats cannot hold the grid asked for;
visibility at exact contacts on a lattice (segments along edges, through vertices).
"""

import math

from hypothesis import given, HealthCheck, settings
from hypothesis import strategies as st
import numpy as np
import pytest
from sensor_placement_ros.core.errors import InvalidRequestError, InvalidWorkspaceError
from sensor_placement_ros.core.instance import (
    check_instance_format, instance_from_dict, make_instance)
from sensor_placement_ros.core.visibility import visibility_matrix
from sensor_placement_ros.core.workspace import (
    finest_grid_spacing, grid_points, polygon_from_coordinates, Workspace)
import shapely

ROOM = [[0.0, 0.0], [10.0, 0.0], [10.0, 8.0], [0.0, 8.0]]
FILE = {'boundary': ROOM, 'obstacles': [[[4, 3], [6, 3], [6, 5], [4, 5]]],
        'target_spacing': 1.0, 'candidate_spacing': 2.0, 'max_uncertainty': 50.0}


def test_an_instance_file_builds_its_workspace_once(monkeypatch):
    # The format check and make_instance each built it (about 5.6 ms at 2,000 vertices,
    # 0.4 s for 650 small obstacles); the check's workspace is now the instance's.
    built = []
    real = Workspace.from_coordinates.__func__

    def counted(cls, *args, **kwargs):
        workspace = real(cls, *args, **kwargs)
        built.append(workspace)
        return workspace

    monkeypatch.setattr(Workspace, 'from_coordinates', classmethod(counted))
    instance = instance_from_dict(FILE)
    assert len(built) == 1 and instance.workspace is built[0]
    assert instance.num_targets == 80 + 4 - 4     # 80 cells and 4 corners, 4 cells blocked
    assert check_instance_format(FILE) is None


@pytest.mark.parametrize('obstacles', [np.array(1.0), np.float64(2.0), np.int64(3), 5, None,
                                       {f'key{k}': k for k in range(100_000)}])
def test_obstacles_that_are_no_list_are_a_workspace_error_with_a_short_message(obstacles):
    # A 0-d array is Iterable by its type, and list() of it raised TypeError; a mapping was
    # shown whole in the message.
    for build in (lambda: Workspace.from_coordinates(ROOM, obstacles),
                  lambda: make_instance(ROOM, obstacles, target_spacing_m=1.0,
                                        candidate_spacing_m=2.0, max_uncertainty=50.0)):
        with pytest.raises(InvalidWorkspaceError, match='obstacles: expected a list of '
                                                        'polygons') as caught:
            build()
        assert len(str(caught.value)) < 120


def test_a_grid_floats_cannot_hold_at_far_coordinates_is_refused_naming_the_spacing():
    # At 1e16 m from the origin floats are 2 m apart: a 1 m target grid of a 10 m x 8 m
    # room held 44 points 2 m apart (of 84), and the checker's 0.25 m grid 196 of 1,284
    # points, while both reported their requested spacing.
    far = [[1e16 + x, y] for x, y in ROOM]
    with pytest.raises(InvalidRequestError, match=r'target_spacing: a grid of 1 m cannot be '
                                                  r'laid at coordinates up to 1e\+16 m'):
        instance_from_dict(dict(FILE, boundary=far, obstacles=[]))
    with pytest.raises(InvalidRequestError, match='candidate_spacing: a grid of 2 m'):
        instance_from_dict(dict(FILE, boundary=far, obstacles=[], targets=[[1e16 + 4, 4]]))
    with pytest.raises(InvalidRequestError, match='must be at least 2048 m'):
        grid_points(shapely.Polygon(far), 1.0)
    assert finest_grid_spacing((0.0, 0.0, 10.0, 8.0)) < 1e-11


@settings(max_examples=60, deadline=None)
@given(st.integers(0, 17), st.sampled_from([0.25, 0.5, 1.0, 2.0]), st.booleans())
def test_property_a_grid_away_from_the_origin_is_the_grid_at_the_origin_or_refused(
        exponent, spacing, negative):
    """Shifted by up to 1e17 m, a grid has the origin's points, shifted, or is refused."""
    offset = (-1.0 if negative else 1.0) * 10.0 ** exponent
    here = grid_points(shapely.Polygon(ROOM), spacing)
    region = shapely.Polygon([[offset + x, offset + y] for x, y in ROOM])
    try:
        there = grid_points(region, spacing)
    except InvalidRequestError as error:
        assert 'cannot be laid at coordinates' in str(error)
        assert spacing < finest_grid_spacing(region.bounds)
        return
    assert len(there) == len(here)
    np.testing.assert_allclose(there - offset, here, rtol=0.0, atol=spacing / 1000.0)


def _one_by_one(boundary, obstacles):
    """Return the obstacles as the rule says, obstacle by obstacle (or the first error)."""
    outer = polygon_from_coordinates(boundary, 'boundary')
    polygons = []
    for index, obstacle in enumerate(obstacles):
        polygon = polygon_from_coordinates(obstacle, f'obstacle {index}')
        if polygon.intersection(outer).area == 0.0:
            raise InvalidWorkspaceError(
                f'obstacle {index} lies entirely outside the boundary; check its frame')
        polygons.append(polygon)
    return polygons


_SHAPES = st.sampled_from([
    [[0, 0], [1, 0], [0, 1]], [[0, 0], [0, 1], [1, 0]],             # both orientations
    [[0, 0], [1, 0], [1, 1], [0, 1], [0, 0]],                        # closed
    [[0, 0], [1, 0], [1, 0], [1, 1], [0, 1]],                        # a repeated vertex
    [[0, 0], [1, 1], [1, 0], [0, 1]], [[0, 0], [2, 2], [2, 0], [0, 1]],  # bowties
    [[0, 0], [1, 0], [2, 0]],                                        # collinear
    [[0, 0], [1, 0], [1, 1e-12]],                                    # (almost) no area
    [[0, 0], [1, 0]], [[0, 0], [1e200, 0], [0, 1e200]], 'junk'])


@settings(max_examples=150, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(st.lists(st.tuples(_SHAPES, st.floats(-12.0, 12.0), st.floats(-10.0, 10.0),
                          st.floats(0.01, 3.0)), max_size=12))
def test_property_obstacles_are_the_polygons_and_first_error_of_one_by_one(shapes):
    """The obstacles are tested all at once: the same polygons and first error as one by one."""
    obstacles = [shape if shape == 'junk' else (np.array(shape, dtype=float) * scale +
                                                [dx, dy]).tolist()
                 for shape, dx, dy, scale in shapes]
    try:
        expected = _one_by_one(ROOM, obstacles)
    except InvalidWorkspaceError as error:
        with pytest.raises(InvalidWorkspaceError) as caught:
            Workspace.from_coordinates(ROOM, obstacles)
        assert str(caught.value) == str(error) or 'no free space' in str(caught.value)
        return
    try:
        workspace = Workspace.from_coordinates(ROOM, obstacles)
    except InvalidWorkspaceError as error:
        assert 'no free space' in str(error)
        return
    assert [list(o.exterior.coords) for o in workspace.obstacles] == \
        [list(shapely.geometry.polygon.orient(p, 1.0).exterior.coords) for p in expected]
    assert all(o.exterior.is_ccw for o in workspace.obstacles)


def test_a_null_model_is_the_default_as_every_other_null_key_is():
    # 'model: null' was 'unknown model None' for sensor-placement, while placement_operator
    # sends the same file with the node's model (as for a missing key), and every other key
    # reads null as missing.
    assert instance_from_dict(dict(FILE, model=None)).model.name == 'gdop'
    with pytest.raises(InvalidRequestError, match="unknown model 'gdp'"):
        instance_from_dict(dict(FILE, model='gdp'))


@settings(max_examples=25, deadline=None)
@given(st.lists(st.tuples(st.integers(0, 7), st.integers(0, 7), st.integers(1, 3),
                          st.integers(1, 3), st.booleans()), max_size=5),
       st.sampled_from([0.0, 0.5236]), st.sampled_from([0.0, 1e5]))
def test_property_lines_of_sight_at_exact_contacts_are_shapelys_covers(boxes, turn, shift):
    """
    On a lattice, segments run along walls and obstacle edges and through their corners.

    Obstacles are lattice boxes and diamonds (touching each other, the walls and the L's
    reflex corner); the probes are every half-lattice point, so most contacts are exact.
    Rotated by 30 degrees and shifted 100 km too.  The vectorised test must be the closed
    free space's covers, the README's rule, pair for pair.
    """
    rotation = np.array([[math.cos(turn), -math.sin(turn)], [math.sin(turn), math.cos(turn)]])

    def placed(points):
        return (np.asarray(points, dtype=float) @ rotation.T + shift).tolist()

    room = [[0, 0], [8, 0], [8, 4], [4, 4], [4, 8], [0, 8]]
    obstacles = []
    for x, y, w, h, diamond in boxes:
        ring = [[x + w / 2, y], [x + w, y + h / 2], [x + w / 2, y + h], [x, y + h / 2]] \
            if diamond else [[x, y], [x + w, y], [x + w, y + h], [x, y + h]]
        obstacles.append(placed(ring))
    try:
        workspace = Workspace.from_coordinates(placed(room), obstacles)
    except InvalidWorkspaceError:       # outside the L, or covering it
        return
    probes = np.array(placed([[x / 2, y / 2] for x in range(17) for y in range(17)]))
    probes = probes[workspace.contains(probes)]
    visible = visibility_matrix(workspace, probes, probes)
    pairs = np.stack(np.broadcast_arrays(probes[:, None], probes[None, :]), axis=2)
    pairs = pairs.reshape(-1, 2, 2)
    same = np.all(pairs[:, 0] == pairs[:, 1], axis=1)
    expected = np.ones(len(pairs), dtype=bool)
    expected[~same] = shapely.covers(workspace.free_space, shapely.linestrings(pairs[~same]))
    assert np.array_equal(visible, expected.reshape(visible.shape))


def test_obstacles_are_oriented_without_shapely_2_1(monkeypatch):
    # Ubuntu 24.04 (ROS 2 Jazzy's) ships shapely 2.0.3, without shapely.orient_polygons
    # (2.1): the obstacle check of 301cf46 called it, so every workspace with an obstacle
    # failed there with AttributeError (found running the core tests under numpy 1.26.4 and
    # shapely 2.0.3).
    monkeypatch.delattr(shapely, 'orient_polygons', raising=False)
    clockwise = [[1.0, 1.0], [1.0, 2.0], [2.0, 2.0], [2.0, 1.0]]
    counter = [[5.0, 5.0], [6.0, 5.0], [6.0, 6.0]]
    workspace = Workspace.from_coordinates([[0, 0], [10, 0], [10, 10], [0, 10]],
                                           [clockwise, counter])
    assert [obstacle.exterior.is_ccw for obstacle in workspace.obstacles] == [True, True]
    assert list(workspace.obstacles[0].exterior.coords) == \
        [(1.0, 1.0), (2.0, 1.0), (2.0, 2.0), (1.0, 2.0), (1.0, 1.0)]
    assert list(workspace.obstacles[1].exterior.coords)[:3] == [(5, 5), (6, 5), (6, 6)]
    assert workspace.free_space.area == pytest.approx(100.0 - 1.0 - 0.5)
