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
Tests of the query fast paths: they must answer exactly what the general code answers.

* ``_FreeSpaceEdges.clearly_covered`` (the scalar sight-line test of ``localize``) may say
  "not shown" for a visible segment, never "visible" for one shapely's exact ``covers``
  refuses: checked by hand in the 10 m room with a pillar, and against shapely on random
  rooms whose points are snapped to a half-metre grid (vertices, walls, collinear lines).
* ``Deployment.localize`` with two bearings (``_localize_two``) returns the same fix,
  uncertainty and ids, and raises the same errors, as the general path.
* ``fill_localize_response`` writes the same covariance as ``covariance_to_pose_covariance``
  and refuses what it refuses.
"""

import dataclasses
import math
from unittest import mock

from hypothesis import assume, given, settings
from hypothesis import strategies as st
import numpy as np
import pytest
from sensor_placement_interfaces.srv import Localize
from sensor_placement_ros.conversions import fill_localize_response
from sensor_placement_ros.core.deployment import _FreeSpaceEdges, Deployment, Localization
from sensor_placement_ros.core.errors import InvalidRequestError, SensorPlacementError
from sensor_placement_ros.core.instance import make_instance
from sensor_placement_ros.core.triangulation import (bearing_rad, covariance_to_pose_covariance,
                                                     triangulate_pair)
from sensor_placement_ros.core.workspace import Workspace
import shapely
from shapely.geometry import LineString

ROOM = [[0.0, 0.0], [10.0, 0.0], [10.0, 10.0], [0.0, 10.0]]
PILLAR = [[4.0, 4.0], [6.0, 4.0], [6.0, 6.0], [4.0, 6.0]]
#: Corner cameras, a wall camera (0, 4) and one on the pillar's corner (6, 6).
CAMERAS = np.array([[1.0, 1.0], [9.0, 1.0], [9.0, 9.0], [1.0, 9.0], [0.0, 4.0], [6.0, 6.0]])


def room_edges():
    """Return the scalar edges of the room with the pillar."""
    edges = _FreeSpaceEdges.of(Workspace.from_coordinates(ROOM, [PILLAR]))
    assert edges is not None and len(edges.edges) == 8
    return edges


def covers(workspace, p, s):
    """Return shapely's exact answer: does the segment p-s lie in the closed free space."""
    return bool(shapely.covers(workspace.free_space, LineString([p, s])))


@pytest.mark.parametrize('p, s, expected', [
    ((2.5, 7.5), (1.0, 9.0), True),       # open view
    ((2.5, 7.5), (0.0, 4.0), True),       # to a camera on the wall
    ((2.5, 7.5), (0.0, 0.0), True),       # to the room's corner, passing left of the pillar
    ((8.0, 8.0), (6.0, 6.0), True),       # to a camera on the pillar's corner
    ((2.0, 5.0), (8.0, 5.0), False),      # through the pillar
    ((3.0, 3.0), (7.0, 7.0), False),      # through the pillar's diagonal
    ((-1.0, 5.0), (1.0, 5.0), False),     # from outside the room
    ((0.0, 2.0), (0.0, 8.0), False),      # along a wall: covered, but not "clearly" (declined)
    ((2.0, 4.0), (8.0, 4.0), False),      # along the pillar's side: declined as well
    ((5.0, 5.0), (1.0, 1.0), False),      # from inside the pillar
    ((4.0, 7.0), (6.0, 6.0), False),      # from beside the pillar to its corner: declined
])
def test_clearly_covered_by_hand(p, s, expected):
    workspace = Workspace.from_coordinates(ROOM, [PILLAR])
    assert room_edges().clearly_covered(*p, *s) is expected
    if expected:
        assert covers(workspace, p, s)


def test_clearly_covered_declines_large_workspaces():
    # A comb of 30 thin obstacles: too many edges for the scalar test, shapely decides.
    teeth = [[[x, 2.0], [x + 0.2, 2.0], [x + 0.2, 8.0], [x, 8.0]]
             for x in np.arange(0.5, 9.5, 0.3)]
    assert _FreeSpaceEdges.of(Workspace.from_coordinates(ROOM, teeth)) is None


grid = st.integers(0, 20).map(lambda k: 0.5 * k)
point = st.one_of(st.tuples(grid, grid),
                  st.tuples(st.floats(-1.0, 11.0), st.floats(-1.0, 11.0)))
rectangle = st.tuples(grid, grid, st.integers(1, 8), st.integers(1, 8)).map(
    lambda r: [[r[0], r[1]], [r[0] + 0.5 * r[2], r[1]], [r[0] + 0.5 * r[2], r[1] + 0.5 * r[3]],
               [r[0], r[1] + 0.5 * r[3]]])
triangle = st.lists(st.tuples(st.floats(0.5, 9.5), st.floats(0.5, 9.5)), min_size=3,
                    max_size=3).map(lambda t: [list(v) for v in t])


@settings(max_examples=300, deadline=None)
@given(obstacles=st.lists(st.one_of(rectangle, triangle), max_size=3),
       pairs=st.lists(st.tuples(point, point), min_size=1, max_size=10))
def test_clearly_covered_never_accepts_what_shapely_refuses(obstacles, pairs):
    try:
        workspace = Workspace.from_coordinates(ROOM, obstacles)
    except SensorPlacementError:
        assume(False)
    edges = _FreeSpaceEdges.of(workspace)
    assume(edges is not None)
    for p, s in pairs:
        if not workspace.contains(np.array(s))[0]:
            continue                         # the test's precondition: a camera in free space
        if edges.clearly_covered(*p, *s):
            assert covers(workspace, p, s), (obstacles, p, s)


def make_deployment(model='gdop', threshold=200.0):
    """Return a deployment of CAMERAS in the room with the pillar."""
    instance = make_instance(ROOM, [PILLAR], target_spacing_m=1.0, candidate_spacing_m=1.0,
                             model=model, max_uncertainty=threshold)
    return Deployment.from_placement(instance, CAMERAS, max_uncertainty=12.5,
                                     bearing_stddev_rad=0.01, frame_id='map')


def make_directional_deployment():
    """Return CAMERAS as 150 deg cameras facing the room's centre."""
    instance = make_instance(ROOM, [PILLAR], target_spacing_m=1.0, candidate_spacing_m=1.0,
                             model='gdop', max_uncertainty=200.0,
                             field_of_view_rad=math.radians(150.0))
    headings = np.arctan2(5.0 - CAMERAS[:, 1], 5.0 - CAMERAS[:, 0])
    return Deployment.from_placement(instance, CAMERAS, max_uncertainty=12.5,
                                     bearing_stddev_rad=0.01, frame_id='map',
                                     headings_rad=headings)


DEPLOYMENTS = {'gdop': make_deployment(), 'range': make_deployment('range', 2.0),
               'directional': make_directional_deployment()}


def answer(deployment, *args, **kwargs):
    """Return what localize gives: the result fields, or the error type and message."""
    try:
        result = deployment.localize(*args, **kwargs)
    except SensorPlacementError as error:
        return type(error).__name__, str(error)
    return (result.fix.position.tolist(), result.fix.covariance.tolist(), result.used_ids,
            result.uncertainty, result.mode, result.pair_ids)


ids = st.sampled_from(['cam_00', 'cam_01', 'cam_02', 'cam_03', 'cam_04', 'cam_05',
                       'cam_09', '', 'cam_00'])


@settings(max_examples=300, deadline=None)
@given(model=st.sampled_from(sorted(DEPLOYMENTS)), pair=st.tuples(ids, ids),
       position=st.tuples(st.floats(-2.0, 12.0), st.floats(-2.0, 12.0)),
       noise=st.lists(st.floats(-0.2, 0.2), min_size=2, max_size=2),
       bad=st.sampled_from([None, 'nan', 'inf_stddev', 'zero_stddev', 'three', 'one_stddev']),
       stddevs=st.one_of(st.just(()), st.tuples(st.floats(1e-4, 0.2), st.floats(1e-4, 0.2))),
       mode=st.sampled_from(['all', 'best_pair', 'bogus']),
       tolerance=st.sampled_from([0.0, 3.0]))
def test_two_bearing_fast_path_answers_like_the_general_path(model, pair, position, noise,
                                                             bad, stddevs, mode, tolerance):
    deployment = DEPLOYMENTS[model]
    request_ids = list(pair)
    index = {name: k for k, name in enumerate(deployment.ids)}
    bearings = [float(bearing_rad(CAMERAS[index[name]], np.asarray(position)))
                + noise[k] if name in index else 0.3 for k, name in enumerate(request_ids)]
    stddevs = list(stddevs)
    if bad == 'nan':
        bearings[1] = math.nan
    elif bad == 'inf_stddev':
        stddevs = [0.01, math.inf]
    elif bad == 'zero_stddev':
        stddevs = [0.0, 0.01]
    elif bad == 'three':
        request_ids.append('cam_02')
        bearings.append(1.0)
    elif bad == 'one_stddev':
        stddevs = [0.01]
    arguments = (request_ids, bearings, stddevs)
    options = {'mode': mode, 'tolerance_sigma': tolerance}
    fast = answer(deployment, *arguments, **options)
    with mock.patch.object(Deployment, '_localize_two', return_value=None):
        general = answer(deployment, *arguments, **options)
    assert fast == general


@pytest.mark.parametrize('model', sorted(DEPLOYMENTS))
def test_fast_path_on_a_grid_of_positions_and_every_pair(model):
    deployment = DEPLOYMENTS[model]
    rng = np.random.default_rng(7)
    successes = 0
    for x in np.arange(-0.5, 10.6, 1.25):
        for y in np.arange(-0.5, 10.6, 1.25):
            for a in range(len(CAMERAS)):
                for b in range(len(CAMERAS)):
                    if a == b:
                        continue
                    request = ([deployment.ids[a], deployment.ids[b]],
                               (bearing_rad(CAMERAS[[a, b]], np.array([x, y]))
                                + rng.normal(0.0, 0.01, 2)).tolist())
                    fast = answer(deployment, *request)
                    with mock.patch.object(Deployment, '_localize_two', return_value=None):
                        assert fast == answer(deployment, *request)
                    successes += isinstance(fast[0], list)
    assert successes > 500             # most of the grid is seen by most pairs


def test_the_fast_path_is_taken_for_a_plain_pair():
    deployment = DEPLOYMENTS['gdop']
    point = (2.5, 7.5)
    bearings = bearing_rad(CAMERAS[[3, 4]], np.asarray(point)).tolist()
    with mock.patch.object(Deployment, '_check_fix', side_effect=AssertionError):
        result = deployment.localize(['cam_03', 'cam_04'], bearings)   # scalar test decides
    assert result.fix.position == pytest.approx(point, abs=1e-9)
    assert result.uncertainty == pytest.approx(result.fix.gdop)


def localization(covariance):
    """Return a Localization whose fix has ``covariance``."""
    fix = triangulate_pair((0.0, 0.0), math.pi / 4, (10.0, 0.0), 3 * math.pi / 4, 0.01, 0.01)
    fix = dataclasses.replace(fix, covariance=np.asarray(covariance, dtype=float))
    return Localization(fix=fix, used_ids=['cam_00', 'cam_01'], uncertainty=5.0, mode='all')


entry = st.one_of(st.floats(-10.0, 10.0), st.sampled_from([0.0, math.nan, math.inf]))


@settings(max_examples=300, deadline=None)
@given(entries=st.tuples(entry, entry, entry, entry), symmetric=st.booleans())
def test_fill_writes_the_pose_covariance_the_core_gives(entries, symmetric):
    a, b, c, d = entries
    covariance = [[abs(a), b], [b if symmetric else c, abs(d)]]
    deployment = DEPLOYMENTS['gdop']
    response = Localize.Response()
    try:
        expected = covariance_to_pose_covariance(covariance)
    except InvalidRequestError:
        with pytest.raises(InvalidRequestError):
            fill_localize_response(response, localization(covariance), deployment,
                                   response.pose.header.stamp)
        return
    fill_localize_response(response, localization(covariance), deployment,
                           response.pose.header.stamp)
    assert response.pose.pose.covariance.tolist() == pytest.approx(expected, rel=1e-12,
                                                                   abs=1e-300)


def test_fill_by_hand():
    response = fill_localize_response(Localize.Response(), localization([[4.0, 1.0], [1.0, 1.0]]),
                                      DEPLOYMENTS['gdop'], Localize.Response().pose.header.stamp)
    covariance = response.pose.pose.covariance
    assert covariance[[0, 1, 6, 7]].tolist() == [4.0, 1.0, 1.0, 1.0]
    assert np.count_nonzero(covariance) == 4
    # Major axis: sqrt of the top eigenvalue of [[4, 1], [1, 1]] = sqrt(2.5 + sqrt(3.25)).
    assert f'{math.sqrt(2.5 + math.sqrt(3.25)):.3g} m' in response.message
    assert response.used_sensor_ids == ['cam_00', 'cam_01'] and response.success
