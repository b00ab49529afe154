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

"""Messages <-> core types, without a ROS graph (the messages are plain Python objects)."""

import dataclasses
import math

from geometry_msgs.msg import Point
import numpy as np
import pytest
from sensor_placement_interfaces.msg import SensorArray
from sensor_placement_interfaces.srv import ComputePlacement, GetAssignment, Localize
from sensor_placement_ros.conversions import (deployment_to_markers,
                                              deployment_to_sensor_array, deployment_to_tf,
                                              error_message,
                                              instance_dict_to_request, message_to_yaml,
                                              PlacementDefaults, request_options,
                                              request_to_instance, result_code, result_name,
                                              stamp_to_time, time_to_seconds)
from sensor_placement_ros.core.deployment import Deployment
from sensor_placement_ros.core.errors import (DeploymentFileError, InfeasibleError,
                                              InvalidRequestError, NoDeploymentError,
                                              NotCoveredError, OutsideWorkspaceError,
                                              SolverError, TooLargeError, TriangulationError,
                                              UnknownSensorError)
from sensor_placement_ros.core.instance import make_instance, SizeLimits
from visualization_msgs.msg import Marker
import yaml

ROOM = [[0.0, 0.0], [10.0, 0.0], [10.0, 10.0], [0.0, 10.0]]
PILLAR = [[4.0, 4.0], [6.0, 4.0], [6.0, 6.0], [4.0, 6.0]]
DEFAULTS = PlacementDefaults(model='constrained', max_uncertainty=0.0, min_angle_rad=0.5,
                             max_distance_m=7.0, target_spacing_m=1.0, candidate_spacing_m=2.0,
                             algorithm='greedy', time_limit_s=12.0)


def request_for(**data):
    """Return a ComputePlacement request of the room plus ``data``."""
    return instance_dict_to_request({'boundary': ROOM, 'obstacles': [PILLAR], **data})


def test_empty_model_takes_the_node_model_set_up():
    instance = request_to_instance(request_for(), DEFAULTS)
    assert instance.model.name == 'constrained'
    assert instance.min_angle_rad == 0.5 and instance.max_distance_m == 7.0
    assert instance.max_uncertainty == math.inf
    assert instance.target_spacing_m == 1.0 and instance.candidate_spacing_m == 2.0
    assert len(instance.workspace.obstacles) == 1
    # A request field that is set wins over the node's parameter.
    instance = request_to_instance(request_for(min_angle=0.2, target_spacing=2.0), DEFAULTS)
    assert instance.min_angle_rad == 0.2 and instance.max_distance_m == 7.0
    assert instance.target_spacing_m == 2.0


def test_a_named_model_takes_its_thresholds_as_sent():
    instance = request_to_instance(request_for(model='gdop', max_uncertainty=30.0), DEFAULTS)
    assert instance.model.name == 'gdop' and instance.max_uncertainty == 30.0
    assert instance.min_angle_rad == 0.0 and instance.max_distance_m == math.inf
    with pytest.raises(InvalidRequestError, match='max_uncertainty'):
        request_to_instance(request_for(model='gdop'), DEFAULTS)


def test_explicit_points():
    request = request_for(targets=[[1.0, 1.0], [8.5, 8.5]],
                          candidates=[[0.5, 0.5], [9.5, 0.5], [0.5, 9.5]])
    instance = request_to_instance(request, DEFAULTS)
    np.testing.assert_array_equal(instance.targets, [[1.0, 1.0], [8.5, 8.5]])
    assert instance.num_candidates == 3


def test_fixed_candidate_headings_go_from_file_to_request_to_instance():
    corners = [[0.5, 0.5], [9.5, 0.5], [9.5, 9.5], [0.5, 9.5]]
    headings = [0.25 * math.pi, 0.75 * math.pi, -0.75 * math.pi, -0.25 * math.pi]
    request = request_for(candidates=corners, field_of_view=math.pi / 2.0,
                          candidate_headings=headings)
    assert list(request.candidate_headings) == headings
    instance = request_to_instance(request, DEFAULTS)
    assert instance.fixed_headings and instance.num_candidates == 4
    np.testing.assert_allclose(instance.candidate_headings_rad,
                               np.mod(headings, 2.0 * math.pi))
    # Without headings the same corners are tried at 8 headings each.
    assert request_to_instance(request_for(candidates=corners, field_of_view=math.pi / 2.0),
                               DEFAULTS).num_candidates == 32
    # A numpy array in the mapping goes through as it is; a set (unordered) is refused.
    assert list(request_for(candidates=corners, field_of_view=math.pi / 2.0,
                            candidate_headings=np.array(headings)).candidate_headings) == \
        headings
    with pytest.raises(InvalidRequestError, match='candidate_headings must be a list'):
        request_for(candidates=corners, candidate_headings=set(headings))
    request.candidate_headings = headings[:3]
    with pytest.raises(InvalidRequestError, match='3 headings for 4 candidates'):
        request_to_instance(request, DEFAULTS)
    request.candidate_headings = [0.0] * 5
    few = PlacementDefaults(limits=SizeLimits(max_candidates=4))
    with pytest.raises(TooLargeError, match='5 candidate_headings exceed the limit of 4'):
        request_to_instance(request, few)


def test_limits_are_checked_before_anything_is_built():
    circle = [[5 + 5 * math.cos(a), 5 + 5 * math.sin(a)]
              for a in np.linspace(0.0, 2 * math.pi, 50, endpoint=False)]
    small = PlacementDefaults(limits=SizeLimits(max_vertices=40))
    with pytest.raises(TooLargeError, match='50 vertices, more than the limit of 40'):
        request_to_instance(instance_dict_to_request({'boundary': circle}), small)
    # A max_vertices above the core's default of 2,000 holds for the whole build: the request
    # check read the node's parameter, the instance build SizeLimits' own 2,000.
    ring = [[5 + 5 * math.cos(a), 5 + 5 * math.sin(a)]
            for a in np.linspace(0.0, 2 * math.pi, 2500, endpoint=False)]
    request = instance_dict_to_request({'boundary': ring, 'targets': [[5.0, 5.0]],
                                        'candidates': [[4.0, 5.0], [5.0, 4.0]]})
    large = PlacementDefaults(limits=SizeLimits(max_vertices=3000))
    assert request_to_instance(request, large).workspace.boundary_vertices().shape == (2500, 2)
    with pytest.raises(TooLargeError, match='2500 vertices, more than the limit of 2000'):
        request_to_instance(request, PlacementDefaults())
    few = PlacementDefaults(limits=SizeLimits(max_targets=1, max_candidates=2))
    with pytest.raises(TooLargeError, match='2 targets exceed the limit of 1'):
        request_to_instance(request_for(targets=[[1.0, 1.0], [2.0, 2.0]]), few)


def test_request_options():
    request = request_for()
    assert request_options(request, DEFAULTS) == ('greedy', 12.0)
    request.algorithm, request.time_limit = 'exact', 3.5
    assert request_options(request, DEFAULTS) == ('exact', 3.5)
    for algorithm, limit in (('fast', 1.0), ('exact', -1.0), ('exact', math.nan),
                             ('exact', math.inf)):
        request.algorithm, request.time_limit = algorithm, limit
        with pytest.raises(InvalidRequestError):
            request_options(request, DEFAULTS)


def test_instance_dict_to_request_rejects_non_numbers():
    with pytest.raises(InvalidRequestError, match='boundary'):
        instance_dict_to_request({'obstacles': []})
    with pytest.raises(InvalidRequestError, match='not a number'):
        instance_dict_to_request({'boundary': [[0, 0], [1, 'x'], [1, 1]]})
    request = instance_dict_to_request({'boundary': ROOM, 'model': 'range',
                                        'max_uncertainty': 2.0}, algorithm='exact',
                                       time_limit_s=5.0, deploy=False, frame_id='floor1')
    assert (request.model, request.max_uncertainty) == ('range', 2.0)
    assert request.algorithm == 'exact' and request.time_limit == 5.0
    assert request.deploy is False and request.header.frame_id == 'floor1'


def test_a_polygon_vertex_that_float32_would_move_is_refused_not_rounded():
    # geometry_msgs/Polygon holds Point32 (float32): at 5e6 m (UTM northings) floats are 0.5 m
    # apart, and 5000000.3 had gone out as 5000000.5 without a word (reported by the
    # deployment and conversions review).  Integers below 2**24 and halves there fit.
    room = [[0.0, 0.0], [10.0, 0.0], [10.0, 8.0], [0.0, 8.0]]
    far = [[x + 5e6, y] for x, y in room]
    assert instance_dict_to_request({'boundary': far}).boundary.points[1].x == 5000010.0
    assert instance_dict_to_request({'boundary': [[5000000.5, 0.0]] + far[1:]})
    with pytest.raises(InvalidRequestError,
                       match=r'^the vertex \(5000000.3, 0\) does not fit the float32 of a '
                             r'geometry_msgs/Polygon within 1 mm .*a frame whose origin is near'):
        instance_dict_to_request({'boundary': [[5000000.3, 0.0]] + far[1:]})
    with pytest.raises(InvalidRequestError, match=r'the vertex \(2, 1e\+39\) does not fit'):
        instance_dict_to_request({'boundary': room, 'obstacles': [[[1, 1], [2, 1e39], [2, 2]]]})
    # 0.1 m is no float32 either, but within 1 mm of one: rooms near the origin are unchanged.
    request = instance_dict_to_request({'boundary': [[0.1, 0.1], [10.1, 0.1], [10.1, 8.1]]})
    assert request.boundary.points[0].x == pytest.approx(0.1, abs=1e-7)


@pytest.mark.parametrize('service,error,name', [
    (ComputePlacement, InvalidRequestError('x'), 'RESULT_INVALID_REQUEST'),
    (ComputePlacement, InfeasibleError('x'), 'RESULT_INFEASIBLE'),
    (ComputePlacement, TooLargeError('x'), 'RESULT_TOO_LARGE'),
    (ComputePlacement, DeploymentFileError('x'), 'RESULT_DEPLOY_FAILED'),
    (ComputePlacement, SolverError('x'), 'RESULT_INTERNAL_ERROR'),
    (ComputePlacement, RuntimeError('x'), 'RESULT_INTERNAL_ERROR'),
    (Localize, InvalidRequestError('x'), 'RESULT_INVALID_REQUEST'),
    (Localize, UnknownSensorError('x'), 'RESULT_UNKNOWN_SENSOR'),
    (Localize, TriangulationError('x'), 'RESULT_DEGENERATE_GEOMETRY'),
    (Localize, OutsideWorkspaceError('x'), 'RESULT_OUTSIDE_WORKSPACE'),
    (Localize, NoDeploymentError('x'), 'RESULT_NO_DEPLOYMENT'),
    (Localize, ZeroDivisionError('x'), 'RESULT_INTERNAL_ERROR'),
    (GetAssignment, NotCoveredError('x'), 'RESULT_NOT_COVERED'),
    (GetAssignment, OutsideWorkspaceError('x'), 'RESULT_OUTSIDE_WORKSPACE'),
    (GetAssignment, NoDeploymentError('x'), 'RESULT_NO_DEPLOYMENT'),
    (GetAssignment, TriangulationError('x'), 'RESULT_INTERNAL_ERROR'),
])
def test_result_codes(service, error, name):
    assert result_code(service, error) == getattr(service.Response, name)


def test_error_messages():
    assert error_message(UnknownSensorError('unknown sensor id(s) cam_09')) == \
        'unknown sensor id(s) cam_09'
    assert error_message(KeyError('k')) == "internal error: KeyError: 'k'"


def test_stamps_round_trip():
    stamp = stamp_to_time(1700000000.25)
    assert (stamp.sec, stamp.nanosec) == (1700000000, 250000000)
    assert time_to_seconds(stamp) == pytest.approx(1700000000.25)
    assert stamp_to_time(math.nan).sec == 0 and stamp_to_time(-5.0).sec == 0
    assert stamp_to_time(0.9999999999).nanosec <= 999_999_999


def deployment():
    """Return a four-camera deployment of the room."""
    instance = make_instance(ROOM, [PILLAR], target_spacing_m=1.0, candidate_spacing_m=1.0,
                             model='gdop', max_uncertainty=200.0)
    cameras = np.array([[1.0, 1.0], [9.0, 1.0], [9.0, 9.0], [1.0, 9.0]])
    return Deployment.from_placement(instance, cameras, 12.5, 0.02, frame_id='floor',
                                     stamp_s=10.5)


def test_sensor_array():
    message = deployment_to_sensor_array(deployment())
    assert message.header.frame_id == 'floor'
    assert (message.header.stamp.sec, message.header.stamp.nanosec) == (10, 500000000)
    assert [s.id for s in message.sensors] == ['cam_00', 'cam_01', 'cam_02', 'cam_03']
    assert message.sensors[2].position == Point(x=9.0, y=9.0, z=0.0)
    assert math.isnan(message.sensors[0].heading)
    assert message.sensors[0].bearing_stddev == 0.02
    assert message.model == 'gdop' and message.max_uncertainty == 12.5


def test_static_frames_of_the_cameras():
    network = deployment()
    frames = deployment_to_tf(network, 'floor2/').transforms
    assert [t.child_frame_id for t in frames] == [f'floor2/cam_0{k}' for k in range(4)]
    assert {t.header.frame_id for t in frames} == {'floor'}
    assert {(t.header.stamp.sec, t.header.stamp.nanosec) for t in frames} == {(10, 500000000)}
    third = frames[2].transform
    assert (third.translation.x, third.translation.y, third.translation.z) == (9.0, 9.0, 0.0)
    assert (third.rotation.x, third.rotation.y, third.rotation.z, third.rotation.w) == \
        (0.0, 0.0, 0.0, 1.0)                    # omnidirectional (heading NaN): no yaw
    # A heading of pi/2 is the yaw quaternion (0, 0, sin(pi/4), cos(pi/4)); no prefix at the
    # root namespace (a prefix of '/' is dropped); a camera named like the network's frame is
    # left out.  (A surveyed id may not start with '/': see test_deployment.)
    sensors = list(network.sensors)
    sensors[0] = dataclasses.replace(sensors[0], heading_rad=math.pi / 2.0)
    sensors[1] = dataclasses.replace(sensors[1], sensor_id='floor')
    sensors[2] = dataclasses.replace(sensors[2], sensor_id='door')
    surveyed = dataclasses.replace(network, sensors=tuple(sensors))
    for prefix in ('', '/'):
        frames = deployment_to_tf(surveyed, prefix).transforms
        assert [t.child_frame_id for t in frames] == ['cam_00', 'door', 'cam_03']
    rotation = frames[0].transform.rotation
    assert (rotation.x, rotation.y) == (0.0, 0.0)
    assert rotation.z == pytest.approx(math.sqrt(0.5)) and \
        rotation.w == pytest.approx(math.sqrt(0.5))


def test_markers():
    markers = deployment_to_markers(deployment(), max_points=400).markers
    assert markers[0].action == Marker.DELETEALL
    by_ns = {}
    for marker in markers[1:]:
        by_ns.setdefault(marker.ns, []).append(marker)
    (boundary,) = by_ns['boundary']
    assert boundary.type == Marker.LINE_STRIP and len(boundary.points) == 5
    assert boundary.points[0] == boundary.points[-1]
    (obstacles,) = by_ns['obstacles']
    assert obstacles.type == Marker.LINE_LIST and len(obstacles.points) == 8
    (sensors,) = by_ns['sensors']
    assert len(sensors.points) == 4
    assert [m.text for m in by_ns['sensor_ids']] == ['cam_00', 'cam_01', 'cam_02', 'cam_03']
    assert len({m.id for m in by_ns['sensor_ids']}) == 4
    (cloud,) = by_ns['uncertainty']
    assert cloud.type == Marker.CUBE_LIST and len(cloud.points) == len(cloud.colors) > 300
    assert all(m.header.frame_id == 'floor' for m in markers[1:])
    # Uncovered points are magenta, covered ones run green -> red with U.
    colors = {(c.r, c.g, c.b) for c in cloud.colors}
    assert all(b == 0.0 or (r, g, b) == (1.0, 0.0, 1.0) for r, g, b in colors)
    # Stamped 0, the latest transform: a late viewer in another fixed frame still draws them.
    assert {(m.header.stamp.sec, m.header.stamp.nanosec) for m in markers} == {(0, 0)}
    assert deployment_to_markers(None).markers[0].action == \
        Marker.DELETEALL


def test_message_to_yaml_is_what_ros2_topic_echo_prints():
    message = deployment_to_sensor_array(deployment())
    text = message_to_yaml(message)
    lines = text.splitlines()
    assert lines[:6] == ['header:', '  stamp:', '    sec: 10', '    nanosec: 500000000',
                         '  frame_id: floor', 'sensors:']
    assert lines[6:14] == ['- id: cam_00', '  position:', '    x: 1.0', '    y: 1.0',
                           '    z: 0.0', '  heading: .nan',
                           '  field_of_view: 6.283185307179586', '  max_range: 0.0']
    assert lines[-3:] == ['model: gdop', 'max_uncertainty: 12.5',
                          f'network_id: {deployment().network_id}']
    parsed = yaml.safe_load(text)
    assert [s['id'] for s in parsed['sensors']] == ['cam_00', 'cam_01', 'cam_02', 'cam_03']
    assert message_to_yaml(SensorArray()).splitlines()[-4:] == [
        'sensors: []', "model: ''", 'max_uncertainty: 0.0', "network_id: ''"]
    response = Localize.Response()
    covariance = yaml.safe_load(message_to_yaml(response))['pose']['pose']['covariance']
    assert covariance == [0.0] * 36


def test_long_messages_are_cut():
    text = error_message(InvalidRequestError('m' * 1_000_000))
    assert len(text) <= 2000 and text.endswith('(1000000 chars)')


def test_result_names():
    assert result_name(Localize, Localize.Response.RESULT_UNKNOWN_SENSOR) == \
        'RESULT_UNKNOWN_SENSOR'
    assert result_name(Localize, 200) == 'RESULT_200'
