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
placement_node over real DDS: a node process, a client in the test process, isolated domain.

One node process serves most tests (module fixture); the restart, corruption and start-up
tests run their own.  Numbers are checked against the core called directly in the test
(triangulation, coverage.assign), never against the node itself.
"""

import json
import math
import os
import signal
import time

from diagnostic_msgs.msg import DiagnosticStatus
from geometry_msgs.msg import Point
from node_client import (CONFIG, ids_of, localize_request, lose_ctrl_c, NodeClient, PILLAR,
                         placement_node, ROOM, sensor_positions, SMALL_INSTANCE, solver_pid,
                         status_values, timed)
import numpy as np
import pytest
from rcl_interfaces.msg import Parameter as ParameterMessage
from rcl_interfaces.msg import ParameterType, ParameterValue
from rcl_interfaces.srv import DescribeParameters, GetParameters, SetParameters, \
    SetParametersAtomically
import rclpy
from rclpy.qos import DurabilityPolicy
from ros_helpers import DOMAIN_ID
from sensor_placement_interfaces.msg import SensorArray
from sensor_placement_interfaces.srv import ComputePlacement, GetAssignment, Localize
from sensor_placement_ros.conversions import (instance_dict_to_request,
                                              instance_from_request_data, message_to_yaml,
                                              PlacementDefaults, request_data,
                                              time_to_seconds)
from sensor_placement_ros.core.coverage import assign as core_assign, check_placement
from sensor_placement_ros.core.deployment import load_deployment
from sensor_placement_ros.core.instance import make_instance
from sensor_placement_ros.core.triangulation import (covariance_to_pose_covariance,
                                                     triangulate, triangulate_pair)
from sensor_placement_ros.node import SOLVER_NICENESS
from visualization_msgs.msg import Marker, MarkerArray
import yaml

pytestmark = pytest.mark.ros_graph

SIGMA = 0.01      # bearing_stddev in config/placement_node.yaml [rad]


def compute_request(data=None, algorithm='greedy', deploy=True, time_limit=20.0, **fields):
    """Return a ComputePlacement request for an instance mapping (default: the small room)."""
    request = instance_dict_to_request(dict(data or SMALL_INSTANCE), algorithm=algorithm,
                                       time_limit_s=time_limit, deploy=deploy)
    for name, value in fields.items():
        setattr(request, name, value)
    return request


def assignment_request(x, y, frame_id=''):
    """Return a GetAssignment request."""
    request = GetAssignment.Request()
    request.header.frame_id = frame_id
    request.position = Point(x=float(x), y=float(y), z=0.0)
    return request


def bearings_from(positions, ids, point):
    """Return the noiseless bearings [rad] from the sensors ``ids`` to ``point``."""
    return [math.atan2(point[1] - positions[i][1], point[0] - positions[i][0]) for i in ids]


def evaluation_instance(positions):
    """Return the core instance that evaluates the small room's pairs."""
    return make_instance(ROOM, [PILLAR], targets=[[1.0, 1.0]],
                         candidates=list(positions.values()), model='gdop',
                         max_uncertainty=60.0)


@pytest.fixture(scope='module')
def deployment_path(tmp_path_factory):
    """Return the deployment file of the shared node (it does not exist at start)."""
    return str(tmp_path_factory.mktemp('placement_node') / 'deployment.json')


@pytest.fixture(scope='module')
def node(deployment_path):
    """Run one placement_node for the module."""
    with placement_node(deployment_path) as process:
        yield process


@pytest.fixture(scope='module')
def client(node):
    """Return a client of the shared node."""
    helper = NodeClient()
    yield helper
    helper.close()


def deploy_small_room(client):
    """Compute and deploy the small room through ``client``; return the response."""
    response = client.call(ComputePlacement, 'compute_placement', compute_request(),
                           timeout_s=120.0)
    assert response.success, response.message
    return response


@pytest.fixture(scope='module')
def deployed(client):
    """Compute and deploy the small room once; return the response."""
    return deploy_small_room(client)


def test_no_network_before_the_first_deployment(client):
    response = client.call(Localize, 'localize',
                           localize_request(['cam_00', 'cam_01'], [0.0, 1.0]))
    assert not response.success
    assert response.result == Localize.Response.RESULT_NO_DEPLOYMENT
    assert 'compute_placement' in response.message
    response = client.call(GetAssignment, 'get_assignment', assignment_request(1.0, 1.0))
    assert response.result == GetAssignment.Response.RESULT_NO_DEPLOYMENT
    assert client.no_message(SensorArray, 'deployed_sensors', wait_s=1.0)


def test_diagnostics_before_the_first_deployment_warn_that_no_network_is_deployed(client):
    assert not client.call(Localize, 'localize',
                           localize_request(['cam_00', 'cam_01'], [0.0, 1.0])).success
    assert not client.call(GetAssignment, 'get_assignment',
                           assignment_request(1.0, 1.0)).success
    network = client.diagnostic_status('placement_node: network')
    assert network.level == DiagnosticStatus.WARN
    assert 'no network deployed' in network.message and 'RESULT_NO_DEPLOYMENT' in network.message
    assert status_values(network)['sensors'] == '0'
    planner = client.diagnostic_status('placement_node: planner')
    assert planner.level == DiagnosticStatus.OK and planner.message == 'idle'
    assert status_values(planner)['solver_process'].startswith('running, pid ')
    # The refused calls are counted.
    queries = client.diagnostic_status(
        'placement_node: queries',
        accept=lambda status: int(status_values(status)['get_assignment_refused']) >= 1)
    values = status_values(queries)
    assert int(values['localize_refused']) >= 1 and int(values['get_assignment_refused']) >= 1
    assert 'compute_placement' in values['localize_last_refusal']
    assert network.hardware_id == planner.hardware_id != ''


def test_compute_deploys_and_a_late_subscriber_gets_the_network(client, deployed,
                                                                deployment_path):
    assert deployed.result in (ComputePlacement.Response.RESULT_OPTIMAL,
                               ComputePlacement.Response.RESULT_FEASIBLE)
    placement = deployed.placement
    count = len(placement.sensors)
    assert count >= 3
    assert ids_of(placement) == [f'cam_{k:02d}' for k in range(count)]
    assert placement.header.frame_id == 'map' and placement.model == 'gdop'
    assert deployed.num_targets > 90 and deployed.num_candidates > 20
    assert 0.0 < deployed.max_uncertainty <= 60.0 * (1 + 1e-9)
    assert 1 <= deployed.lower_bound <= count
    assert deployed.gap == pytest.approx((count - deployed.lower_bound) / count)
    # The subscription is created after the publish: TRANSIENT_LOCAL delivers it.
    latched = client.first_message(SensorArray, 'deployed_sensors')
    assert ids_of(latched) == ids_of(placement)
    assert sensor_positions(latched) == sensor_positions(placement)
    sensor = latched.sensors[0]
    assert math.isnan(sensor.heading)
    assert sensor.field_of_view == pytest.approx(2.0 * math.pi)
    assert sensor.bearing_stddev == SIGMA and sensor.max_range == 0.0
    assert latched.max_uncertainty == pytest.approx(deployed.max_uncertainty)
    markers = client.first_message(MarkerArray, 'placement_markers')
    assert markers.markers[0].action == Marker.DELETEALL
    spaces = {m.ns for m in markers.markers[1:]}
    assert spaces == {'boundary', 'obstacles', 'sensors', 'sensor_ids', 'uncertainty'}
    texts = sorted(m.text for m in markers.markers if m.ns == 'sensor_ids')
    assert texts == ids_of(placement)
    cloud = next(m for m in markers.markers if m.ns == 'uncertainty')
    assert cloud.type == Marker.CUBE_LIST and len(cloud.points) == len(cloud.colors) > 500
    # Persisted atomically, with its backup copy.
    document = json.loads(open(deployment_path, encoding='utf-8').read())
    assert [s['id'] for s in document['deployment']['sensors']] == ids_of(placement)
    assert os.path.exists(deployment_path + '.bak')


def test_the_response_states_the_verification_between_the_targets(client, deployed):
    """The verification fields are the checker's, run here on the deployed positions."""
    instance = instance_from_request_data(request_data(compute_request(), PlacementDefaults()),
                                          PlacementDefaults())
    positions = np.array([[s.position.x, s.position.y] for s in deployed.placement.sensors])
    check = check_placement(instance, positions)
    assert deployed.verification_points == check.verification_points > 4 * deployed.num_targets
    assert deployed.verification_no_pair == check.verification_no_pair
    assert deployed.verification_above_threshold == check.verification_above_threshold
    assert deployed.verification_worst_uncertainty == pytest.approx(
        check.verification_worst_uncertainty, rel=1e-12)
    # 1 m targets: a grid of 0.25 m, not coarsened.
    assert deployed.verification_spacing == pytest.approx(0.25)
    assert not deployed.verification_coarsened
    if check.verification_above_threshold:
        assert deployed.verification_worst_uncertainty > 60.0
    assert f'{check.verification_points} points uncovered' in deployed.message


#: The type hash of tf2_msgs/msg/TFMessage in ROS 2 Jazzy: a real tf2 listener takes only it.
TF_MESSAGE_HASH = 'RIHS01_e369d0f05a23ae52508854b66f6aa0437f3449d652e8cbf22d5abe85d020f087'


def test_the_deployed_cameras_are_static_frames_on_tf_static(client, deployed):
    placement = deployed.placement
    ids = ids_of(placement)
    frames = client.static_frames(lambda frames: set(ids) <= set(frames))
    for sensor in placement.sensors:
        transform = frames[sensor.id]
        assert transform.header.frame_id == 'map'
        assert transform.header.stamp == placement.header.stamp
        translation = transform.transform.translation
        assert (translation.x, translation.y, translation.z) == (
            sensor.position.x, sensor.position.y, 0.0)
        rotation = transform.transform.rotation       # omnidirectional: no yaw
        assert (rotation.x, rotation.y, rotation.z, rotation.w) == (0.0, 0.0, 0.0, 1.0)
    publishers = [info for info in client.node.get_publishers_info_by_topic('/tf_static')
                  if (info.node_namespace, info.node_name) == ('/', 'placement_node')]
    assert len(publishers) == 1
    assert publishers[0].topic_type == 'tf2_msgs/msg/TFMessage'
    assert str(publishers[0].topic_type_hash) == TF_MESSAGE_HASH
    assert publishers[0].qos_profile.durability == DurabilityPolicy.TRANSIENT_LOCAL


def test_diagnostics_report_the_deployed_network_and_the_calls(client, deployed):
    count = len(deployed.placement.sensors)
    network = client.diagnostic_status(
        'placement_node: network', accept=lambda status: status.level == DiagnosticStatus.OK)
    values = status_values(network)
    assert network.message.startswith(f'{count} sensors deployed (gdop, max U ')
    assert values['sensors'] == str(count) and values['frame_id'] == 'map'
    assert float(values['max_uncertainty']) == pytest.approx(deployed.max_uncertainty,
                                                             rel=1e-5)
    assert int(values['lower_bound']) == deployed.lower_bound
    assert values['source'] == 'compute_placement'
    planner = client.diagnostic_status('placement_node: planner')
    assert planner.level == DiagnosticStatus.OK and planner.message.startswith('idle; last: ')
    assert status_values(planner)['last_result'] in ('RESULT_OPTIMAL', 'RESULT_FEASIBLE')
    # 20 good get_assignment calls: the queries status counts them and stays OK.
    before = int(status_values(client.diagnostic_status('placement_node: queries'))[
        'get_assignment_calls'])
    for _ in range(20):
        assert client.call(GetAssignment, 'get_assignment', assignment_request(2.5, 7.5)).success
    queries = client.diagnostic_status(
        'placement_node: queries',
        accept=lambda status: int(status_values(status)['get_assignment_calls']) >= before + 20)
    assert queries.level == DiagnosticStatus.OK
    assert int(status_values(queries)['get_assignment_calls']) == before + 20
    # Positions outside the room are not servable, not refused: still OK.
    unserved = int(status_values(queries)['get_assignment_not_servable'])
    refused = int(status_values(queries)['get_assignment_refused'])
    for _ in range(5):
        answer = client.call(GetAssignment, 'get_assignment', assignment_request(20.0, 20.0))
        assert answer.result == GetAssignment.Response.RESULT_OUTSIDE_WORKSPACE
    queries = client.diagnostic_status(
        'placement_node: queries',
        accept=lambda status: int(status_values(status)['get_assignment_not_servable'])
        >= unserved + 5)
    assert queries.level == DiagnosticStatus.OK
    assert int(status_values(queries)['get_assignment_refused']) == refused


def test_network_id_guards_cached_sensor_ids(client, deployed):
    network_id = deployed.placement.network_id
    assert len(network_id) == 16
    assert client.first_message(SensorArray, 'deployed_sensors').network_id == network_id
    positions = sensor_positions(deployed.placement)
    point = (2.5, 7.5)
    request = assignment_request(*point)
    request.network_id = network_id
    pair = client.call(GetAssignment, 'get_assignment', request)
    assert pair.success and pair.network_id == network_id, pair.message
    ids = list(pair.sensor_ids)
    good = localize_request(ids, bearings_from(positions, ids, point))
    good.network_id = network_id
    answer = client.call(Localize, 'localize', good)
    assert answer.success and answer.network_id == network_id, answer.message
    # A robot that cached the ids of another network: refused, never a wrong fix.
    stale = localize_request(ids, bearings_from(positions, ids, point))
    stale.network_id = '0123456789abcdef'
    answer = client.call(Localize, 'localize', stale)
    assert answer.result == Localize.Response.RESULT_NETWORK_CHANGED
    assert f"deployed network '{network_id}'" in answer.message
    assert answer.network_id == network_id      # failures name the deployed network too
    request.network_id = '0123456789abcdef'
    pair = client.call(GetAssignment, 'get_assignment', request)
    assert pair.result == GetAssignment.Response.RESULT_NETWORK_CHANGED
    assert pair.network_id == network_id
    outside = client.call(GetAssignment, 'get_assignment', assignment_request(-5.0, -5.0))
    assert not outside.success and outside.network_id == network_id


def test_localize_noiseless_bearings(client, deployed):
    positions = sensor_positions(deployed.placement)
    point = (2.5, 7.5)
    pair = client.call(GetAssignment, 'get_assignment', assignment_request(*point))
    assert pair.success, pair.message
    ids = list(pair.sensor_ids)
    before = time.time()
    response = client.call(Localize, 'localize',
                           localize_request(ids, bearings_from(positions, ids, point)))
    after = time.time()
    assert response.success, response.message
    assert response.result == Localize.Response.RESULT_SUCCESS
    pose = response.pose
    assert pose.header.frame_id == 'map'
    # A request without a stamp gets the node's time of the answer; one with a stamp keeps it.
    stamp = pose.header.stamp.sec + 1e-9 * pose.header.stamp.nanosec
    assert before - 0.01 <= stamp <= after + 0.01
    stamped = localize_request(ids, bearings_from(positions, ids, point))
    stamped.header.stamp.sec, stamped.header.stamp.nanosec = 1234, 5678
    kept = client.call(Localize, 'localize', stamped).pose.header.stamp
    assert (kept.sec, kept.nanosec) == (1234, 5678)
    assert pose.pose.pose.position.x == pytest.approx(point[0], abs=1e-9)
    assert pose.pose.pose.position.y == pytest.approx(point[1], abs=1e-9)
    assert pose.pose.pose.orientation.w == 1.0
    reference = triangulate_pair(positions[ids[0]], bearings_from(positions, ids, point)[0],
                                 positions[ids[1]], bearings_from(positions, ids, point)[1],
                                 SIGMA, SIGMA)
    expected = covariance_to_pose_covariance(reference.covariance)
    np.testing.assert_allclose(np.asarray(pose.pose.covariance), expected, rtol=1e-9,
                               atol=1e-18)
    assert [k for k, v in enumerate(pose.pose.covariance) if v != 0.0] == [0, 1, 6, 7]
    assert list(response.used_sensor_ids) == ids
    # U of the pair at the (exact) estimate = the U get_assignment reports at the point, and
    # sqrt(det Sigma) = sigma^2 U (the triangulation identity).
    assert response.uncertainty == pytest.approx(pair.uncertainty, rel=1e-9)
    assert math.sqrt(np.linalg.det(reference.covariance)) == pytest.approx(
        SIGMA ** 2 * response.uncertainty, rel=1e-9)


def test_localize_noisy_bearings_and_request_stddevs(client, deployed):
    positions = sensor_positions(deployed.placement)
    rng = np.random.default_rng(7)
    point = (7.5, 2.0)
    ids = list(client.call(GetAssignment, 'get_assignment',
                           assignment_request(*point)).sensor_ids)
    stddevs = [0.004, 0.02]
    bearings = np.array(bearings_from(positions, ids, point)) + rng.normal(0.0, 0.004, 2)
    response = client.call(Localize, 'localize', localize_request(ids, bearings, stddevs))
    assert response.success, response.message
    reference = triangulate_pair(positions[ids[0]], bearings[0], positions[ids[1]],
                                 bearings[1], stddevs[0], stddevs[1])
    position = response.pose.pose.pose.position
    np.testing.assert_allclose([position.x, position.y], reference.position, atol=1e-12)
    np.testing.assert_allclose(np.asarray(response.pose.pose.covariance),
                               covariance_to_pose_covariance(reference.covariance),
                               rtol=1e-9, atol=1e-18)
    assert math.dist((position.x, position.y), point) < 0.5


#: Points of the small room, in free space, where a third camera may see the robot.
WLS_POINTS = [(2.0, 2.0), (8.0, 2.0), (8.0, 8.0), (2.0, 8.0), (2.5, 7.5), (7.5, 2.0),
              (5.0, 2.0), (2.0, 5.0), (8.0, 5.0), (5.0, 8.0)]


def test_localize_with_more_bearings_is_the_weighted_least_squares_fix(client, deployed):
    positions = sensor_positions(deployed.placement)
    instance = evaluation_instance(positions)
    # The first point that three or more sensors see (the core's visibility), so that the
    # all-bearing fix and its chi-square test run whatever placement the greedy returns
    # (this test had skipped when only two sensors saw its one point).
    from sensor_placement_ros.core.visibility import visibility_matrix
    order = list(positions)
    seen = visibility_matrix(instance.workspace, np.array(WLS_POINTS),
                             np.array([positions[i] for i in order]))
    chosen = [k for k, row in enumerate(seen) if row.sum() >= 3]
    assert chosen, f'no point of {WLS_POINTS} is seen by three sensors of {positions}'
    point = WLS_POINTS[chosen[0]]
    pair = client.call(GetAssignment, 'get_assignment', assignment_request(*point))
    assert pair.success, pair.message
    ids = list(pair.sensor_ids)
    extra = [i for i, visible in zip(order, seen[chosen[0]]) if visible and i not in ids]
    assert extra and all(seen[chosen[0]][order.index(i)] for i in ids), (point, ids, extra)
    used = ids + extra[:2]
    assert len(used) >= 3
    rng = np.random.default_rng(5)
    noise = rng.normal(0.0, SIGMA, len(used))
    bearings = np.array(bearings_from(positions, used, point)) + noise
    response = client.call(Localize, 'localize', localize_request(used, bearings))
    assert response.success, response.message
    reference = triangulate(np.array([positions[i] for i in used]), bearings,
                            np.full(len(used), SIGMA))
    position = response.pose.pose.pose.position
    np.testing.assert_allclose([position.x, position.y], reference.position, atol=1e-9)
    np.testing.assert_allclose(np.asarray(response.pose.pose.covariance),
                               covariance_to_pose_covariance(reference.covariance),
                               rtol=1e-6, atol=1e-15)
    assert list(response.used_sensor_ids) == used
    # One bearing 30 sigma (0.3 rad) off: refused at consistency_p_value, by the chi-square
    # test of the all-bearing fix or, when the bearing draws that fix onto a camera (as in
    # the small room's placement of the fast mode), by the fix of the others.
    bearings[-1] += 30.0 * SIGMA
    response = client.call(Localize, 'localize', localize_request(used, bearings))
    assert response.result == Localize.Response.RESULT_INCONSISTENT_BEARINGS, response.message
    assert not response.success and 'disagree beyond their stddevs' in response.message


def test_get_assignment_is_the_cores_assign(client, deployed):
    positions = sensor_positions(deployed.placement)
    order = list(positions)
    instance = evaluation_instance(positions)
    sensors = np.array([positions[i] for i in order])
    rng = np.random.default_rng(1)
    points = rng.uniform(0.1, 9.9, size=(30, 2))
    points = points[instance.workspace.contains(points)]
    for point in points:
        pair, value = core_assign(instance, sensors, point)
        response = client.call(GetAssignment, 'get_assignment', assignment_request(*point))
        if pair is None:
            assert response.result == GetAssignment.Response.RESULT_NOT_COVERED
            continue
        assert response.success, response.message
        assert list(response.sensor_ids) == sorted(order[k] for k in pair)
        assert response.uncertainty == pytest.approx(value, rel=1e-12)


def bowtie():
    """Return a self-crossing boundary."""
    return dict(SMALL_INSTANCE, boundary=[[0, 0], [10, 10], [10, 0], [0, 10]],
                obstacles=[])


# Eight cameras already mounted in the small room: the corners facing its middle, the
# middles of the walls facing across it (90 deg cameras, constrained model).
MOUNTS = [[0.5, 0.5], [9.5, 0.5], [9.5, 9.5], [0.5, 9.5],
          [5.0, 0.5], [9.5, 5.0], [5.0, 9.5], [0.5, 5.0]]
MOUNT_HEADINGS = [0.25 * math.pi, 0.75 * math.pi, 1.25 * math.pi, 1.75 * math.pi,
                  0.5 * math.pi, math.pi, 1.5 * math.pi, 0.0]
FIXED_INSTANCE = {'boundary': ROOM, 'obstacles': [PILLAR],
                  'targets': [[2.0, 2.0], [8.0, 2.0], [8.0, 8.0], [2.0, 8.0], [5.0, 2.0],
                              [8.0, 5.0], [5.0, 8.0], [2.0, 5.0]],
                  'candidates': MOUNTS, 'model': 'constrained', 'min_angle': math.pi / 6.0,
                  'max_distance': 15.0, 'field_of_view': 0.5 * math.pi,
                  'candidate_headings': MOUNT_HEADINGS}

BAD_COMPUTE = [
    ('self-crossing boundary', bowtie(), {}, 'RESULT_INVALID_REQUEST', 'not simple'),
    ('NaN vertex', dict(SMALL_INSTANCE, boundary=[[0, 0], [10, 0], [math.nan, 10]]), {},
     'RESULT_INVALID_REQUEST', 'finite'),
    ('two vertices', dict(SMALL_INSTANCE, boundary=[[0, 0], [10, 0]]), {},
     'RESULT_INVALID_REQUEST', '3 distinct'),
    ('obstacle outside', dict(SMALL_INSTANCE, obstacles=[[[20, 20], [21, 20], [21, 21]]]),
     {}, 'RESULT_INVALID_REQUEST', 'outside the boundary'),
    ('unknown model', dict(SMALL_INSTANCE, model='sonar'), {}, 'RESULT_INVALID_REQUEST',
     'sonar'),
    ('unknown algorithm', SMALL_INSTANCE, {'algorithm': 'magic'}, 'RESULT_INVALID_REQUEST',
     'magic'),
    ('negative time limit', SMALL_INSTANCE, {'time_limit': -1.0}, 'RESULT_INVALID_REQUEST',
     'time_limit'),
    # The service cannot be cancelled: a limit of years would hold the planner.
    ('time limit over a day', SMALL_INSTANCE, {'time_limit': 1e9}, 'RESULT_INVALID_REQUEST',
     'up to 86400'),
    # inf would read as no limit at all (0 is how a request says none).
    ('infinite max_distance', SMALL_INSTANCE, {'max_distance': math.inf},
     'RESULT_INVALID_REQUEST', 'max_distance must be finite'),
    ('NaN threshold', dict(SMALL_INSTANCE, max_uncertainty=math.nan), {},
     'RESULT_INVALID_REQUEST', 'max_uncertainty'),
    ('target grid too fine', dict(SMALL_INSTANCE, target_spacing=0.0005), {},
     'RESULT_TOO_LARGE', 'limit'),
    ('too many vertices', dict(SMALL_INSTANCE, obstacles=[], boundary=[
        [5 + 5 * math.cos(a), 5 + 5 * math.sin(a)]
        for a in np.linspace(0, 2 * math.pi, 2500, endpoint=False)]), {},
     'RESULT_TOO_LARGE', '2000'),
    ('infeasible threshold', dict(SMALL_INSTANCE, max_uncertainty=0.01), {},
     'RESULT_INFEASIBLE', '100 of 100 targets have no valid pair of candidates'),
    ('frame with a leading slash', SMALL_INSTANCE, {'header.frame_id': '/map'},
     'RESULT_INVALID_REQUEST', "use 'map'"),
    # Refused like in localize, not deployed as 'map' (localize would refuse 'map ').
    ('frame with a trailing space', SMALL_INSTANCE, {'header.frame_id': 'map '},
     'RESULT_INVALID_REQUEST', 'white space'),
    ('fewer headings than candidates', FIXED_INSTANCE, {'candidate_headings': [0.0, 1.0]},
     'RESULT_INVALID_REQUEST', '2 headings for 8 candidates'),
    ('NaN candidate heading', FIXED_INSTANCE, {'candidate_headings': [0.0] * 7 + [math.nan]},
     'RESULT_INVALID_REQUEST', 'candidate_headings[7] must be a finite number'),
    ('headings of omnidirectional cameras', FIXED_INSTANCE,
     {'candidate_headings': [0.0] * 8, 'field_of_view': 0.0}, 'RESULT_INVALID_REQUEST',
     'need a field_of_view below 2*pi'),
    ('headings of a candidate grid', SMALL_INSTANCE,
     {'candidate_headings': [0.0] * 8, 'field_of_view': 1.0}, 'RESULT_INVALID_REQUEST',
     'need explicit candidates'),
]


@pytest.mark.parametrize('label,data,fields,expected,text', BAD_COMPUTE,
                         ids=[case[0] for case in BAD_COMPUTE])
def test_bad_compute_requests_get_their_result_and_change_nothing(client, deployed, label,
                                                                  data, fields, expected,
                                                                  text):
    request = compute_request(data)
    for name, value in fields.items():
        if name == 'header.frame_id':
            request.header.frame_id = value
        else:
            setattr(request, name, value)
    response = client.call(ComputePlacement, 'compute_placement', request, timeout_s=60.0)
    assert not response.success
    assert response.result == getattr(ComputePlacement.Response, expected), response.message
    assert text in response.message
    # The node still answers, and the deployed network is unchanged.
    latched = client.first_message(SensorArray, 'deployed_sensors')
    assert sensor_positions(latched) == sensor_positions(deployed.placement)


def test_cameras_at_fixed_headings_are_placed_at_those_headings(client, deployed):
    request = compute_request(FIXED_INSTANCE, algorithm='exact', deploy=False)
    assert list(request.candidate_headings) == MOUNT_HEADINGS
    response = client.call(ComputePlacement, 'compute_placement', request, timeout_s=60.0)
    assert response.success, response.message
    assert response.result == ComputePlacement.Response.RESULT_OPTIMAL
    assert response.num_candidates == 8        # each mount once, at its own heading
    mounts = {(x, y): heading for (x, y), heading in zip(MOUNTS, MOUNT_HEADINGS)}
    for sensor in response.placement.sensors:
        assert sensor.heading == pytest.approx(mounts[(sensor.position.x, sensor.position.y)])
        assert sensor.field_of_view == pytest.approx(0.5 * math.pi)
    latched = client.first_message(SensorArray, 'deployed_sensors')
    assert sensor_positions(latched) == sensor_positions(deployed.placement)


def test_deploy_false_reports_without_replacing(client, deployed):
    other = dict(SMALL_INSTANCE, max_uncertainty=400.0)
    response = client.call(ComputePlacement, 'compute_placement',
                           compute_request(other, deploy=False), timeout_s=60.0)
    assert response.success, response.message
    assert len(response.placement.sensors) <= len(deployed.placement.sensors)
    latched = client.first_message(SensorArray, 'deployed_sensors')
    assert sensor_positions(latched) == sensor_positions(deployed.placement)


BAD_LOCALIZE = [
    ('unknown id', ['cam_00', 'cam_77'], [0.1, 0.2], [], '', 'RESULT_UNKNOWN_SENSOR',
     'cam_77'),
    ('mismatched lengths', ['cam_00', 'cam_01'], [0.1], [], '', 'RESULT_INVALID_REQUEST',
     'bearings'),
    ('mismatched stddevs', ['cam_00', 'cam_01'], [0.1, 0.2], [0.01], '',
     'RESULT_INVALID_REQUEST', 'stddevs'),
    ('one bearing', ['cam_00'], [0.1], [], '', 'RESULT_INVALID_REQUEST', 'at least 2'),
    ('NaN bearing', ['cam_00', 'cam_01'], [0.1, math.nan], [], '', 'RESULT_INVALID_REQUEST',
     'finite'),
    ('infinite stddev', ['cam_00', 'cam_01'], [0.1, 0.2], [0.01, math.inf], '',
     'RESULT_INVALID_REQUEST', 'stddev'),
    # 1e200 had overflowed: RESULT_INTERNAL_ERROR with a traceback in the log on every call.
    ('overflowing stddev', ['cam_00', 'cam_01'], [0.1, 0.2], [0.01, 1e200], '',
     'RESULT_INVALID_REQUEST', 'the bearing stddev of cam_01 must be in [1e-09, pi] rad'),
    ('vanishing stddev', ['cam_00', 'cam_01', 'cam_02'], [0.1, 0.2, 0.3], [1e-200, 0.01, 0.01],
     '', 'RESULT_INVALID_REQUEST', 'the bearing stddev of cam_00 must be in'),
    ('duplicate id', ['cam_00', 'cam_00'], [0.1, 0.2], [], '', 'RESULT_INVALID_REQUEST',
     'twice'),
    ('other frame', ['cam_00', 'cam_01'], [0.1, 0.2], [], 'odom', 'RESULT_INVALID_REQUEST',
     'odom'),
    ('frame with a leading slash', ['cam_00', 'cam_01'], [0.1, 0.2], [], '/map',
     'RESULT_INVALID_REQUEST', 'no leading "/"'),
]


@pytest.mark.parametrize('label,ids,bearings,stddevs,frame,expected,text', BAD_LOCALIZE,
                         ids=[case[0] for case in BAD_LOCALIZE])
def test_bad_localize_requests(client, deployed, label, ids, bearings, stddevs, frame,
                               expected, text):
    response = client.call(Localize, 'localize',
                           localize_request(ids, bearings, stddevs, frame))
    assert not response.success
    assert response.result == getattr(Localize.Response, expected), response.message
    assert text in response.message
    good = client.call(GetAssignment, 'get_assignment', assignment_request(2.5, 7.5))
    assert good.success, good.message


def test_localize_degenerate_and_outside(client, deployed):
    positions = sensor_positions(deployed.placement)
    ids = list(positions)[:2]
    a, b = positions[ids[0]], positions[ids[1]]
    along = math.atan2(b[1] - a[1], b[0] - a[0])
    # Both rays along the line a -> b: parallel.
    response = client.call(Localize, 'localize', localize_request(ids, [along, along]))
    assert response.result == Localize.Response.RESULT_DEGENERATE_GEOMETRY, response.message
    # Rays that meet 50 m from the first sensor, beyond the room's corner (10, 10): a fix
    # far outside the room, not a degenerate one (the rays cross at a clear angle).
    far = (a[0] + 30.0, a[1] + 40.0)
    response = client.call(Localize, 'localize',
                           localize_request(ids, bearings_from(positions, ids, far)))
    assert response.result == Localize.Response.RESULT_OUTSIDE_WORKSPACE, response.message
    outside = math.hypot(far[0] - 10.0, far[1] - 10.0)
    assert response.message.startswith(
        f'the estimate ({far[0]:.3f}, {far[1]:.3f}) lies {outside:.1f} m outside the '
        f'workspace free space (tolerance '), response.message
    inside_pillar = (5.0, 5.0)
    response = client.call(Localize, 'localize',
                           localize_request(ids, bearings_from(positions, ids,
                                                               inside_pillar)))
    assert response.result == Localize.Response.RESULT_OUTSIDE_WORKSPACE, response.message


@pytest.mark.parametrize('x,y,frame,expected', [
    (math.nan, 1.0, '', 'RESULT_INVALID_REQUEST'),
    (1.0, math.inf, '', 'RESULT_INVALID_REQUEST'),
    (20.0, 20.0, '', 'RESULT_OUTSIDE_WORKSPACE'),
    (5.0, 5.0, '', 'RESULT_OUTSIDE_WORKSPACE'),
    (1.0, 1.0, 'odom', 'RESULT_INVALID_REQUEST'),
])
def test_bad_get_assignment_requests(client, deployed, x, y, frame, expected):
    response = client.call(GetAssignment, 'get_assignment', assignment_request(x, y, frame))
    assert not response.success
    assert response.result == getattr(GetAssignment.Response, expected), response.message
    assert response.message


def _set_parameter(client, name, value, service='/placement_node/set_parameters'):
    parameter = ParameterMessage(name=name)
    if isinstance(value, str):
        parameter.value = ParameterValue(type=ParameterType.PARAMETER_STRING,
                                         string_value=value)
    elif isinstance(value, int):
        parameter.value = ParameterValue(type=ParameterType.PARAMETER_INTEGER,
                                         integer_value=value)
    else:
        parameter.value = ParameterValue(type=ParameterType.PARAMETER_DOUBLE,
                                         double_value=float(value))
    request = SetParameters.Request(parameters=[parameter])
    return client.call(SetParameters, service, request).results[0]


@pytest.mark.parametrize('name,value,text', [
    ('model', 'sonar', 'model must be one of'),
    ('model', 'gdop', 'max_uncertainty'),            # gdop needs U* > 0, the default is 0
    ('algorithm', 'fastest', 'algorithm must be one of'),
    ('solver', 'nonexistent', 'not installed'),
    # The descriptors' ranges refuse these before the node's own checks (rclpy's text).
    ('time_limit', -1.0, ('Parameter time_limit out of range',
                          'Min: 0.01, Max: 86400.0, value: -1.0')),
    ('min_angle', 1.6, ('Parameter min_angle out of range',
                        'Min: 0.0, Max: 1.5707963267948966, value: 1.6')),
    ('bearing_stddev', 0.0, ('Parameter bearing_stddev out of range',
                             'Min: 1e-09, Max: 3.141592653589793, value: 0.0')),
    ('max_targets', 0, ('Parameter max_targets out of range',
                        'Min: 1, Max: 10000000, value: 0')),
    ('solver_threads', -1, ('Parameter solver_threads out of range',
                            'Min: 0, Max: 64, value: -1')),
    ('solver_threads', 65, ('Parameter solver_threads out of range',
                            'Min: 0, Max: 64, value: 65')),
    ('localize_mode', 'median', 'localize_mode'),
    ('frame_id', '', 'frame_id'),
    ('frame_id', '/map', 'tf2 frame ids have none'),
    ('frame_id', 'my map', 'white space'),
    ('deployment_file', '/tmp/elsewhere.json', 'read-only'),
])
def test_out_of_range_parameters_are_refused_with_a_reason(client, name, value, text):
    result = _set_parameter(client, name, value)
    assert not result.successful
    for phrase in (text,) if isinstance(text, str) else text:
        assert phrase in result.reason, result.reason


def _parameter(name, value):
    if isinstance(value, str):
        return ParameterMessage(name=name, value=ParameterValue(
            type=ParameterType.PARAMETER_STRING, string_value=value))
    return ParameterMessage(name=name, value=ParameterValue(
        type=ParameterType.PARAMETER_DOUBLE, double_value=value))


@pytest.mark.parametrize('changes, text', [
    # U = 1/|sin| >= 1 for the range model: U* = 0.5 with it can never be met.
    ({'max_uncertainty': 0.5, 'model': 'range'}, '>= 1'),
    # The constrained model (the default) with no constraint left: every request that
    # leaves them to the node would be refused.
    ({'min_angle': 0.0, 'max_distance': 0.0}, 'at least one of min_angle'),
])
def test_parameter_sets_that_leave_the_model_unusable_are_refused_atomically(client, changes,
                                                                             text):
    names = ['model', 'max_uncertainty', 'min_angle', 'max_distance']

    def current():
        values = client.call(GetParameters, '/placement_node/get_parameters',
                             GetParameters.Request(names=names)).values
        return [values[0].string_value] + [value.double_value for value in values[1:]]

    before = current()
    request = SetParametersAtomically.Request(
        parameters=[_parameter(name, value) for name, value in changes.items()])
    result = client.call(SetParametersAtomically,
                         '/placement_node/set_parameters_atomically', request).result
    assert not result.successful and text in result.reason
    assert current() == before
    # One at a time, the last change is the one refused.
    *first, last = changes.items()
    for name, value in first:
        assert _set_parameter(client, name, value).successful
    refused = _set_parameter(client, *last)
    assert not refused.successful and text in refused.reason
    for name, value in zip(names, before):
        assert _set_parameter(client, name, value).successful
    assert current() == before


def test_valid_parameter_change_applies(client, deployed):
    # (This test read the value back only, which rclpy itself does: it could not see a
    # change the node stores but never uses.)  The next network's cameras get it; the
    # deployed network keeps its own.
    assert _set_parameter(client, 'bearing_stddev', 0.05).successful
    try:
        response = client.call(GetParameters, '/placement_node/get_parameters',
                               GetParameters.Request(names=['bearing_stddev']))
        assert response.values[0].double_value == 0.05
        preview = client.call(ComputePlacement, 'compute_placement',
                              compute_request(deploy=False), timeout_s=60.0)
        assert preview.success, preview.message
        assert {sensor.bearing_stddev for sensor in preview.placement.sensors} == {0.05}
        latched = client.first_message(SensorArray, 'deployed_sensors')
        assert {sensor.bearing_stddev for sensor in latched.sensors} == {SIGMA}
    finally:
        assert _set_parameter(client, 'bearing_stddev', SIGMA).successful


def test_diagnostics_period_changes_at_run_time_and_zero_stops_them(client):
    assert _set_parameter(client, 'diagnostics_period', 0.0).successful
    try:
        time.sleep(0.3)      # a status already on its way
        with pytest.raises(AssertionError, match='no status'):
            client.diagnostic_status('placement_node: planner', timeout_s=2.5)
        assert _set_parameter(client, 'diagnostics_period', 0.2).successful
        seen = []

        def fifteenth(status):
            seen.append(status)
            return len(seen) >= 15

        # Fifteen statuses within 5 s: the new period (2.8-3 s for fifteen), not the old 1 s
        # (at most six in 5 s) nor one above 1/3 s; the 2 s to spare are for a loaded machine.
        client.diagnostic_status('placement_node: planner', timeout_s=5.0, accept=fifteenth)
    finally:
        assert _set_parameter(client, 'diagnostics_period', 1.0).successful
    assert not _set_parameter(client, 'diagnostics_period', -1.0).successful
    # A timer of microseconds would keep the executor from answering robots.
    refused = _set_parameter(client, 'diagnostics_period', 1e-6)
    assert not refused.successful and 'at least 0.1 s' in refused.reason
    assert _set_parameter(client, 'diagnostics_period', 0.1).successful
    assert _set_parameter(client, 'diagnostics_period', 1.0).successful


def test_parameter_descriptors_say_what_ros2_param_describe_shows(client):
    """Descriptions for all; ranges and the allowed names of the enum-like parameters."""
    names = ['model', 'min_angle', 'algorithm', 'localize_mode', 'solver', 'time_limit',
             'deployment_file']
    response = client.call(DescribeParameters, '/placement_node/describe_parameters',
                           DescribeParameters.Request(names=names))
    described = {d.name: d for d in response.descriptors}
    assert list(described) == names
    assert all(d.description for d in described.values())
    assert described['model'].additional_constraints.startswith(
        'one of: gdop, range, constrained')
    assert described['algorithm'].additional_constraints == \
        'one of: auto, exact, greedy, constant_factor'
    assert described['localize_mode'].additional_constraints == 'one of: all, best_pair'
    assert 'bc' in described['solver'].additional_constraints
    (angle_range,) = described['min_angle'].floating_point_range
    assert (angle_range.from_value, angle_range.to_value) == (0.0, math.pi / 2.0)
    assert 'below pi/2' in described['min_angle'].additional_constraints
    assert described['time_limit'].floating_point_range[0].to_value == 86400.0
    assert described['deployment_file'].read_only


def test_the_shipped_parameter_file_holds_the_node_defaults():
    """config/placement_node.yaml says it lists the defaults: every value is the node's."""
    from sensor_placement_ros.node import _PARAMETERS
    with open(CONFIG, encoding='utf-8') as stream:
        shipped = yaml.safe_load(stream)
    assert list(shipped) == ['/**']
    values = shipped['/**']['ros__parameters']
    defaults = {name: default for name, default, *_ in _PARAMETERS}
    # (their defaults are per namespace)
    assert set(values) == set(defaults) - {'deployment_file', 'camera_frame_prefix'}
    for name, value in values.items():
        assert value == defaults[name] and type(value) is type(defaults[name]), name


@pytest.mark.ros_graph
def test_whole_numbers_configure_doubles_and_a_refused_value_is_an_error_on_diagnostics(
        tmp_path):
    # YAML reads 5 and 0 as integers; a double parameter refuses an integer, so the node had
    # silently kept its defaults (max_distance 8.0, min_angle 30 deg).
    document = yaml.safe_load(open(CONFIG, encoding='utf-8'))
    document['/**']['ros__parameters'].update(max_distance=5, min_angle=0, time_limit=12,
                                              max_targets=15000.0, localize_mode='sideways')
    params_file = tmp_path / 'params.yaml'
    params_file.write_text(yaml.safe_dump(document))
    path = str(tmp_path / 'deployment.json')
    with placement_node(path, namespace='/typed',
                        params_file=str(params_file)) as process:
        helper = NodeClient('typed_client', namespace='typed')
        try:
            response = helper.call(
                GetParameters, 'placement_node/get_parameters',
                GetParameters.Request(names=['max_distance', 'min_angle', 'time_limit',
                                             'max_targets', 'localize_mode']))
            values = response.values
            assert (values[0].double_value, values[1].double_value,
                    values[2].double_value) == (5.0, 0.0, 12.0)
            assert values[3].integer_value == 15000
            assert values[4].string_value == 'all'          # refused: the default
            status = helper.diagnostic_status('typed/placement_node: parameters')
            assert status.level == DiagnosticStatus.ERROR
            assert status.message.startswith('1 configured value refused at start-up')
            assert list(status_values(status)) == ['localize_mode']
            assert 'sideways' in status.message
            # Set right at run time: the error is over (it had stayed ERROR).
            assert _set_parameter(helper, 'localize_mode', 'best_pair',
                                  'placement_node/set_parameters').successful
            fixed = helper.diagnostic_status(
                'typed/placement_node: parameters',
                accept=lambda status: status.level == DiagnosticStatus.OK, timeout_s=5.0)
            assert fixed.message == 'every configured value is in use'
        finally:
            helper.close()
        assert process.interrupt() == 0


def test_the_shipped_parameter_file_applies_under_a_namespace(tmp_path):
    """A copy of the shipped file with two values changed configures a namespaced node."""
    with open(CONFIG, encoding='utf-8') as stream:
        text = stream.read()
    for old, new in (('bearing_stddev: 0.01', 'bearing_stddev: 0.02'),
                     ('time_limit: 30.0', 'time_limit: 12.5')):
        assert text.count(old) == 1
        text = text.replace(old, new)
    edited = tmp_path / 'floor.yaml'
    edited.write_text(text, encoding='utf-8')
    with placement_node(str(tmp_path / 'deployment.json'), namespace='/paramsfloor',
                        params_file=str(edited)):
        helper = NodeClient('paramsfloor_client', namespace='paramsfloor')
        try:
            response = helper.call(GetParameters, '/paramsfloor/placement_node/get_parameters',
                                   GetParameters.Request(names=['bearing_stddev',
                                                                'time_limit']))
        finally:
            helper.close()
    assert [value.double_value for value in response.values] == [0.02, 12.5]


def _long_instance():
    """Return an instance whose exact solve takes seconds (a 24 m x 16 m hall)."""
    return {'boundary': [[0.0, 0.0], [24.0, 0.0], [24.0, 16.0], [0.0, 16.0]],
            'obstacles': [[[6.0, 5.0], [7.0, 5.0], [7.0, 11.0], [6.0, 11.0]],
                          [[16.0, 5.0], [17.0, 5.0], [17.0, 11.0], [16.0, 11.0]]],
            'target_spacing': 0.5, 'candidate_spacing': 1.0, 'model': 'gdop',
            'max_uncertainty': 40.0}


def _start_long_solve(helper, time_limit_s, running_s):
    """Send an exact solve of :func:`_long_instance`; return its done event once it runs."""
    _, done = helper.call_async(
        ComputePlacement, 'compute_placement',
        compute_request(_long_instance(), algorithm='exact', deploy=False,
                        time_limit=time_limit_s))
    time.sleep(running_s)
    assert not done.is_set(), 'the solve finished too early to test what runs beside it'
    return done


def _solver_priority(node_pid):
    """Return (niceness, scheduling policy) of the node's solver process (spawn child)."""
    child = solver_pid(node_pid)
    return os.getpriority(os.PRIO_PROCESS, child), os.sched_getscheduler(child)


def _marker_stamps(markers):
    """Return the set of (sec, nanosec) stamps of a MarkerArray's markers after DELETEALL."""
    return {(m.header.stamp.sec, m.header.stamp.nanosec) for m in markers.markers[1:]}


def test_the_solver_process_builds_what_the_node_deploys(tmp_path):
    # The child builds the instance, the deployment, both messages and the file; the node
    # publishes and writes exactly those.  Its own node: the test replaces the network.
    path = str(tmp_path / 'deployment.json')
    with placement_node(path, namespace='/childbuilt') as process:
        helper = NodeClient('childbuilt_client', namespace='childbuilt')
        try:
            before = time.time()
            response = helper.call(ComputePlacement, 'compute_placement', compute_request(),
                                   timeout_s=120.0)
            after = time.time()
            assert response.success, response.message
            # Built in the child, stamped 0 (the latest transform).
            stamps = _marker_stamps(helper.first_message(MarkerArray, 'placement_markers'))
            assert stamps == {(0, 0)}
            latched = helper.first_message(SensorArray, 'deployed_sensors')
            # The network is stamped in the child with the system clock, the node's here.
            assert before <= time_to_seconds(latched.header.stamp) <= after
            assert message_to_yaml(latched) == message_to_yaml(response.placement)
            saved = load_deployment(path)
            assert [(s.sensor_id, s.x_m, s.y_m) for s in saved.sensors] == \
                [(s.id, s.position.x, s.position.y) for s in response.placement.sensors]
            assert saved.stamp_s == pytest.approx(time_to_seconds(latched.header.stamp),
                                                  abs=1e-6)
            # The sizes are reported by the child once it has built the instance.
            assert (f'compute_placement: {response.num_targets} targets, '
                    f'{response.num_candidates} candidates, gdop, greedy') in process.output
            # A request the child refuses: the core's result and message, the same child,
            # the same network.
            pid = solver_pid(process.popen.pid)
            bowtie = [[0.0, 0.0], [10.0, 10.0], [10.0, 0.0], [0.0, 10.0]]
            refused = helper.call(ComputePlacement, 'compute_placement',
                                  compute_request(dict(SMALL_INSTANCE, boundary=bowtie)))
            assert refused.result == ComputePlacement.Response.RESULT_INVALID_REQUEST
            assert 'boundary' in refused.message, refused.message
            assert solver_pid(process.popen.pid) == pid
            again = helper.first_message(SensorArray, 'deployed_sensors')
            assert message_to_yaml(again) == message_to_yaml(latched)
            assert load_deployment(path).to_dict() == saved.to_dict()
        finally:
            helper.close()
        assert process.interrupt() == 0


def test_with_simulated_time_the_network_and_markers_carry_the_node_clock(tmp_path):
    # The child cannot read the simulated clock: the node gives it its clock (0 without a
    # /clock publisher) for the deployment's stamp (response, latched network, file); the
    # rest comes from the child (the markers are stamped 0 in any case).
    path = str(tmp_path / 'deployment.json')
    with placement_node(path, 'use_sim_time:=true', namespace='/simtime') as process:
        helper = NodeClient('simtime_client', namespace='simtime')
        try:
            response = helper.call(ComputePlacement, 'compute_placement', compute_request(),
                                   timeout_s=120.0)
            assert response.success, response.message
            markers = helper.first_message(MarkerArray, 'placement_markers')
            assert _marker_stamps(markers) == {(0, 0)}
            texts = sorted(m.text for m in markers.markers if m.ns == 'sensor_ids')
            assert texts == ids_of(response.placement)
            latched = helper.first_message(SensorArray, 'deployed_sensors')
            assert message_to_yaml(latched) == message_to_yaml(response.placement)
            assert (latched.header.stamp.sec, latched.header.stamp.nanosec) == (0, 0)
            assert load_deployment(path).stamp_s == 0.0
        finally:
            helper.close()
        assert process.interrupt() == 0
    # The solver process built HiGHS models (warm-up, exact solve); their C-level banner
    # does not reach the node's terminal past its logger.
    assert 'Running HiGHS' not in process.output


def test_localize_answers_during_a_long_solve_and_a_second_compute_is_busy(tmp_path):
    # Its own node: the long solve is not waited for, it dies with the node at the end.
    with placement_node(str(tmp_path / 'deployment.json'), namespace='/longsolve') as process:
        helper = NodeClient('longsolve_client', namespace='longsolve')
        try:
            deployed = helper.call(ComputePlacement, 'compute_placement', compute_request(),
                                   timeout_s=120.0)
            assert deployed.success, deployed.message
            positions = sensor_positions(deployed.placement)
            point = (2.5, 7.5)
            ids = list(helper.call(GetAssignment, 'get_assignment',
                                   assignment_request(*point)).sensor_ids)
            request = localize_request(ids, bearings_from(positions, ids, point))
            idle = sorted(timed(helper.call, Localize, 'localize', request)[1]
                          for _ in range(10))
            done = _start_long_solve(helper, time_limit_s=6.0, running_s=1.0)
            busy, elapsed = timed(helper.call, ComputePlacement, 'compute_placement',
                                  compute_request(), 10.0)
            assert busy.result == ComputePlacement.Response.RESULT_BUSY, busy.message
            assert 'another placement is being computed' in busy.message
            assert elapsed < 2.0
            # Parameters answer too (the node's default callback group is not held), and
            # the solver runs at the lowest priority, so it yields the CPU to the node.
            got, elapsed = timed(helper.call, GetParameters,
                                 '/longsolve/placement_node/get_parameters',
                                 GetParameters.Request(names=['time_limit']), 10.0)
            assert got.values[0].double_value == 30.0 and elapsed < 2.0
            assert _solver_priority(process.popen.pid) == (SOLVER_NICENESS, os.SCHED_IDLE)
            during = []
            while not done.is_set() and len(during) < 30:
                response, latency = timed(helper.call, Localize, 'localize', request)
                assert response.success, response.message
                during.append(latency)
            assert len(during) >= 10, 'the solve finished before 10 localize calls'
            median_idle = idle[len(idle) // 2]
            median_during = sorted(during)[len(during) // 2]
            # Generous bounds for a loaded CI machine; the benchmark measures the real ratio.
            assert median_during < max(0.05, 10.0 * median_idle), (idle, during)
        finally:
            helper.close()


def test_a_second_ctrl_c_during_the_shutdown_leaves_no_traceback(tmp_path):
    # An impatient operator presses Ctrl-C twice while a solve runs: the second one had
    # landed in destroy_node as a KeyboardInterrupt traceback, exit status -2.
    with placement_node(str(tmp_path / 'deployment.json'), namespace='/twice') as process:
        helper = NodeClient('twice_client', namespace='twice')
        try:
            _start_long_solve(helper, time_limit_s=30.0, running_s=2.0)
            process.popen.send_signal(signal.SIGINT)
            time.sleep(0.05)
            process.popen.send_signal(signal.SIGINT)
            code = process.popen.wait(timeout=30.0)
        finally:
            helper.close()
    assert code == 0, process.output
    assert 'Traceback' not in process.output and 'KeyboardInterrupt' not in process.output


def test_sigkill_and_restart_serve_the_same_network_at_once(tmp_path):
    path = str(tmp_path / 'deployment.json')
    # Its own namespace, so that the module's node (same domain) does not answer.  Each node
    # process gets a fresh client: a client that knew the SIGKILLed server may still route a
    # first request to its dead endpoints until DDS notices (robots retry on a timeout).
    with placement_node(path, namespace='/restart') as first:
        helper = NodeClient('restart_client', namespace='restart')
        try:
            deployed = helper.call(ComputePlacement, 'compute_placement', compute_request(),
                                   timeout_s=120.0)
        finally:
            helper.close()
        assert deployed.success, deployed.message
        first.popen.kill()                       # SIGKILL: no clean-up at all
        first.popen.wait(10.0)
    positions = sensor_positions(deployed.placement)
    with placement_node(path, namespace='/restart') as second:
        assert 'deployed network loaded from' in second.output
        helper = NodeClient('restart_client', namespace='restart')
        try:
            point = (2.5, 7.5)
            pair = helper.call(GetAssignment, 'get_assignment', assignment_request(*point))
            assert pair.success, pair.message
            ids = list(pair.sensor_ids)
            response = helper.call(Localize, 'localize',
                                   localize_request(ids, bearings_from(positions, ids, point)))
            assert response.success, response.message
            assert response.pose.pose.pose.position.x == pytest.approx(point[0], abs=1e-9)
            latched = helper.first_message(SensorArray, 'deployed_sensors')
            assert sensor_positions(latched) == positions
            assert latched.header.stamp == deployed.placement.header.stamp
        finally:
            helper.close()
        assert second.interrupt() == 0
    # A truncated main file: the node says so and serves the last good copy.
    with open(path, 'r+b') as stream:
        stream.truncate(100)
    with placement_node(path, namespace='/restart') as third:
        third.wait_for_line('deployment file damaged', timeout_s=5.0)
        helper = NodeClient('restart_client', namespace='restart')
        try:
            latched = helper.first_message(SensorArray, 'deployed_sensors')
            network = helper.diagnostic_status('restart/placement_node: network')
        finally:
            helper.close()
        assert sensor_positions(latched) == positions
        # /diagnostics warns: served, but from the .bak copy.
        assert network.level == DiagnosticStatus.WARN
        assert network.message.startswith(f'{len(positions)} sensors deployed')
        assert 'last good copy' in network.message
        assert status_values(network)['source'] == path + '.bak'
        third.interrupt()
    # Both copies unusable: a clear error line, no network, still serving.
    with open(path + '.bak', 'w', encoding='utf-8') as stream:
        stream.write('{"format": "sensor_placement_ros.deployment"')
    with placement_node(path, namespace='/restart') as fourth:
        line = fourth.wait_for_line('deployment file unusable', timeout_s=5.0)
        assert 'starting with no deployed network' in line
        helper = NodeClient('restart_client', namespace='restart')
        try:
            response = helper.call(Localize, 'localize',
                                   localize_request(['cam_00', 'cam_01'], [0.0, 1.0]))
            network = helper.diagnostic_status('restart/placement_node: network')
        finally:
            helper.close()
        assert response.result == Localize.Response.RESULT_NO_DEPLOYMENT
        assert network.level == DiagnosticStatus.ERROR
        assert network.message.startswith('no network deployed: deployment file unusable: ')
        fourth.interrupt()


def test_workspace_file_is_computed_at_start_up_and_not_again_after_a_restart(tmp_path):
    workspace = tmp_path / 'room.yaml'
    workspace.write_text(yaml.safe_dump(SMALL_INSTANCE))
    path = str(tmp_path / 'deployment.json')
    arguments = (f'workspace_file:={workspace}', 'algorithm:=greedy')
    with placement_node(path, *arguments, namespace='/floor1') as first:
        helper = NodeClient('startup_client', namespace='floor1')
        try:
            latched = helper.first_message(SensorArray, 'deployed_sensors', timeout_s=60.0)
        finally:
            helper.close()
        assert len(latched.sensors) >= 3
        first.wait_for_line('deployed', timeout_s=10.0)
        assert first.interrupt() == 0
    with placement_node(path, *arguments, namespace='/floor1') as second:
        assert 'deployed network loaded from' in second.output
        helper = NodeClient('startup_client', namespace='floor1')
        try:
            again = helper.first_message(SensorArray, 'deployed_sensors')
        finally:
            helper.close()
        assert sensor_positions(again) == sensor_positions(latched)
        assert 'computing the placement' not in second.output
        assert second.interrupt() == 0


#: A surveyed network of the small room: its own ids, cameras on the corners and mid-walls.
SURVEYED = {'door_left': (0.0, 0.0), 'door_right': (10.0, 0.0), 'south_wall': (5.0, 0.0),
            'east_wall': (10.0, 5.0), 'window_right': (10.0, 10.0), 'north_wall': (5.0, 10.0),
            'window_left': (0.0, 10.0), 'west_wall': (0.0, 5.0)}


def _deploy_survey(tmp_path, capsys, cameras, *options):
    """Write ``cameras`` {id: (x, y)} with sensor-placement deploy; return (file, network_id)."""
    from sensor_placement_ros import cli
    workspace = tmp_path / 'room.yaml'
    workspace.write_text(yaml.safe_dump(SMALL_INSTANCE))
    survey = tmp_path / 'survey.yaml'
    survey.write_text(yaml.safe_dump({'sensors': [{'id': name, 'x': x, 'y': y}
                                                  for name, (x, y) in cameras.items()]}))
    path = str(tmp_path / 'deployment.json')
    code = cli.main(['deploy', str(workspace), str(survey), '--output', path, '--json',
                     '--quiet', *options])
    written = capsys.readouterr()
    assert code == cli.EXIT_OK, written.err
    return path, json.loads(written.out)['network_id']


def test_a_network_written_by_sensor_placement_deploy_serves_its_ids(tmp_path, capsys):
    path, network_id = _deploy_survey(tmp_path, capsys, SURVEYED)
    with placement_node(path, namespace='/surveyed') as process:
        assert 'deployed network loaded from' in process.output
        helper = NodeClient('surveyed_client', namespace='surveyed')
        try:
            latched = helper.first_message(SensorArray, 'deployed_sensors')
            assert ids_of(latched) == list(SURVEYED)
            assert sensor_positions(latched) == SURVEYED
            assert latched.network_id == network_id
            # Its cameras' frames carry the namespace (another node's cam_00 is not theirs).
            frames = helper.static_frames(
                lambda frames: {f'surveyed/{name}' for name in SURVEYED} <= set(frames))
            for name, (x, y) in SURVEYED.items():
                transform = frames[f'surveyed/{name}']
                assert transform.header.frame_id == 'map'
                assert (transform.transform.translation.x,
                        transform.transform.translation.y) == (x, y)
            point = (2.5, 2.5)
            ids = ['door_left', 'door_right']
            request = localize_request(ids, bearings_from(SURVEYED, ids, point))
            request.network_id = network_id
            response = helper.call(Localize, 'localize', request)
        finally:
            helper.close()
        assert response.success, response.message
        assert response.result == Localize.Response.RESULT_SUCCESS
        assert list(response.used_sensor_ids) == ids and response.network_id == network_id
        position = response.pose.pose.pose.position
        assert position.x == pytest.approx(point[0], abs=1e-6)
        assert position.y == pytest.approx(point[1], abs=1e-6)
        assert response.pose.header.frame_id == 'map'
        # A new network replaces the camera frames: a late subscriber gets only the new ones.
        helper = NodeClient('surveyed_client', namespace='surveyed')
        try:
            computed = helper.call(ComputePlacement, 'compute_placement', compute_request(),
                                   timeout_s=120.0)
            assert computed.success, computed.message
            new_frames = {f'surveyed/{sensor.id}' for sensor in computed.placement.sensors}
            frames = helper.static_frames(lambda frames: new_frames <= set(frames))
        finally:
            helper.close()
        assert not any(name.startswith('surveyed/') for name in set(frames) - new_frames)
        assert process.interrupt() == 0


#: Three cameras on the south wall of the small room: the pillar hides (5, 6.5) from all.
SOUTH_WALL = {'door_left': (0.0, 0.0), 'south_wall': (5.0, 0.0), 'door_right': (10.0, 0.0)}
SHADOW = (5.0, 6.5)


def test_a_spot_no_pair_covers_is_not_covered_and_counted_as_not_servable(tmp_path, capsys):
    from sensor_placement_ros.core.visibility import visibility_matrix
    # By hand: each ray to (5, 6.5) crosses the pillar [4, 6] x [4, 6] (the one from (0, 0)
    # at (4, 5.2), from (10, 0) at (6, 5.2), from (5, 0) at (5, 4)), so no camera sees it;
    # the core agrees, and covers (2, 2) with the two cameras left of it.
    cameras = np.array(list(SOUTH_WALL.values()))
    instance = evaluation_instance(SOUTH_WALL)
    assert not visibility_matrix(instance.workspace, np.array([SHADOW]), cameras).any()
    assert core_assign(instance, cameras, np.array(SHADOW))[0] is None
    pair, value = core_assign(instance, cameras, np.array([2.0, 2.0]))
    assert sorted(list(SOUTH_WALL)[k] for k in pair) == ['door_left', 'south_wall']
    path, network_id = _deploy_survey(tmp_path, capsys, SOUTH_WALL, '--allow-uncovered')
    with placement_node(path, namespace='/shadow') as process:
        helper = NodeClient('shadow_client', namespace='shadow')
        try:
            before = status_values(helper.diagnostic_status('shadow/placement_node: queries'))
            response = helper.call(GetAssignment, 'get_assignment', assignment_request(*SHADOW))
            covered = helper.call(GetAssignment, 'get_assignment', assignment_request(2.0, 2.0))
            after = status_values(helper.diagnostic_status(
                'shadow/placement_node: queries',
                accept=lambda status: int(status_values(status)['get_assignment_calls']) >=
                int(before['get_assignment_calls']) + 2))
        finally:
            helper.close()
        assert process.interrupt() == 0
    assert not response.success
    assert response.result == GetAssignment.Response.RESULT_NOT_COVERED, response.message
    assert response.message == ('no pair of the 3 deployed sensors is valid at (5, 6.5) for '
                                'the gdop model')
    assert response.network_id == network_id and list(response.sensor_ids) == []
    assert covered.success, covered.message
    assert list(covered.sensor_ids) == ['door_left', 'south_wall']
    assert covered.uncertainty == pytest.approx(value, rel=1e-12)
    # A spot the network cannot serve (robots drive there), not a refused request.
    assert int(after['get_assignment_calls']) == int(before['get_assignment_calls']) + 2
    assert int(after['get_assignment_not_servable']) == \
        int(before['get_assignment_not_servable']) + 1
    assert after['get_assignment_refused'] == before['get_assignment_refused'] == '0'


def test_without_publish_tf_the_node_publishes_no_frames_and_a_bad_prefix_is_refused(
        tmp_path):
    with placement_node(str(tmp_path / 'deployment.json'), 'publish_tf:=false',
                        'camera_frame_prefix:=floor 2/', namespace='/notf'):
        helper = NodeClient('notf_client', namespace='notf')
        try:
            response = helper.call(
                GetParameters, 'placement_node/get_parameters',
                GetParameters.Request(names=['publish_tf', 'camera_frame_prefix']))
            status = helper.diagnostic_status('notf/placement_node: parameters')
            publishers = [info.node_namespace for info in
                          helper.node.get_publishers_info_by_topic('/tf_static')]
        finally:
            helper.close()
    assert response.values[0].bool_value is False
    assert response.values[1].string_value == 'notf/'      # refused: the default
    assert status.level == DiagnosticStatus.ERROR
    assert list(status_values(status)) == ['camera_frame_prefix']
    assert "'floor 2/cam_00' holds white space" in status_values(status)['camera_frame_prefix']
    assert '/notf' not in publishers


@pytest.mark.parametrize('configured, reason', [
    (('min_angle:=0.0', 'max_distance:=0.0'), 'the constrained model needs at least one of'),
    (('model:=range', 'max_uncertainty:=0.5'), 'at least 1 for the range model'),
])
def test_configured_model_settings_that_clash_fall_back_to_the_defaults(tmp_path, configured,
                                                                        reason):
    # Each value is fine alone; together they leave the default model unusable.  The node
    # had refused the model's default too and died at start-up.
    names = ['model', 'max_uncertainty', 'min_angle', 'max_distance']
    with placement_node(str(tmp_path / 'deployment.json'), *configured, namespace='/clash'):
        helper = NodeClient('clash_client', namespace='clash')
        try:
            values = helper.call(GetParameters, 'placement_node/get_parameters',
                                 GetParameters.Request(names=names)).values
            status = helper.diagnostic_status('clash/placement_node: parameters')
            # A request that leaves the model to the node gets the defaults it reports (the
            # node had kept computing with the refused values and refused every such request).
            response = helper.call(ComputePlacement, 'compute_placement',
                                   compute_request(deploy=False, model='',
                                                   max_uncertainty=0.0), timeout_s=120.0)
            # One of them set right at run time: the defaults are no longer all in use, so
            # the error saying they are is over (it had stayed ERROR unless 'model' was set).
            assert _set_parameter(helper, 'max_uncertainty', 50.0,
                                  'placement_node/set_parameters').successful
            fixed = helper.diagnostic_status(
                'clash/placement_node: parameters',
                accept=lambda status: status.level == DiagnosticStatus.OK, timeout_s=5.0)
        finally:
            helper.close()
    assert [values[0].string_value] + [value.double_value for value in values[1:]] == \
        ['constrained', 0.0, pytest.approx(math.pi / 6.0), 8.0]
    assert status.level == DiagnosticStatus.ERROR
    assert reason in status_values(status)['model']
    assert fixed.message == 'every configured value is in use'
    assert response.success, response.message
    assert response.placement.model == 'constrained'
    assert all(sensor.max_range == 8.0 for sensor in response.placement.sensors)


def test_a_placement_of_directional_cameras_carries_their_headings(tmp_path):
    request = compute_request(algorithm='exact', time_limit=60.0)
    request.field_of_view = math.pi / 2.0          # 90 deg cameras, 8 headings per location
    with placement_node(str(tmp_path / 'deployment.json'), namespace='/directional'):
        helper = NodeClient('directional_client', namespace='directional')
        try:
            response = helper.call(ComputePlacement, 'compute_placement', request,
                                   timeout_s=120.0)
            assert response.success, response.message
            assert response.num_candidates == 8 * compute_plain_candidates()
            placement = response.placement
            frames = helper.static_frames(lambda frames: {
                f'directional/{sensor.id}' for sensor in placement.sensors} <= set(frames))
            point = (2.5, 7.5)
            assignment = helper.call(GetAssignment, 'get_assignment',
                                     assignment_request(*point))
            positions = sensor_positions(placement)
            ids = list(assignment.sensor_ids)
            bearings = bearings_from(positions, ids, point)
            fix = helper.call(Localize, 'localize', localize_request(ids, bearings))
            turned = helper.call(Localize, 'localize',
                                 localize_request(ids, [bearings[0] + math.pi, bearings[1]]))
            # The same rays from each camera's heading, as the camera measures them.
            headings = {sensor.id: sensor.heading for sensor in response.placement.sensors}
            in_cameras = localize_request(ids, [bearing - headings[name]
                                                for name, bearing in zip(ids, bearings)])
            in_cameras.bearings_in_camera_frames = True
            relative = helper.call(Localize, 'localize', in_cameras)
        finally:
            helper.close()
    headings = [sensor.heading for sensor in placement.sensors]
    assert all(math.isfinite(heading) for heading in headings)
    assert {sensor.field_of_view for sensor in placement.sensors} == {math.pi / 2.0}
    for sensor in placement.sensors:        # the frame's yaw is the heading
        rotation = frames[f'directional/{sensor.id}'].transform.rotation
        assert math.atan2(2.0 * rotation.w * rotation.z,
                          1.0 - 2.0 * rotation.z ** 2) == pytest.approx(
            math.atan2(math.sin(sensor.heading), math.cos(sensor.heading)))
    assert fix.success, fix.message
    assert fix.pose.pose.pose.position.x == pytest.approx(point[0], abs=1e-6)
    assert turned.result == Localize.Response.RESULT_INVALID_REQUEST
    assert 'outside its field of view' in turned.message
    assert relative.success, relative.message
    assert relative.pose.pose.pose.position.y == pytest.approx(point[1], abs=1e-6)


def compute_plain_candidates():
    """Return the number of candidate locations of the small room (omnidirectional)."""
    return instance_from_request_data(request_data(compute_request(), PlacementDefaults()),
                                      PlacementDefaults()).num_candidates


def test_a_bad_workspace_file_is_an_error_on_diagnostics_and_the_node_serves_on(tmp_path):
    workspace = tmp_path / 'crossed.yaml'
    workspace.write_text(yaml.safe_dump(dict(SMALL_INSTANCE, boundary=[
        [0.0, 0.0], [10.0, 10.0], [10.0, 0.0], [0.0, 10.0]])))
    path = str(tmp_path / 'deployment.json')
    with placement_node(path, f'workspace_file:={workspace}', namespace='/crossed') as process:
        helper = NodeClient('crossed_client', namespace='crossed')
        try:
            network = helper.diagnostic_status(
                'crossed/placement_node: network',
                accept=lambda status: status.level == DiagnosticStatus.ERROR)
            assert network.message.startswith(f'no network deployed: workspace_file '
                                              f'{workspace} failed: ')
            assert 'Self-intersection' in network.message
            planner = helper.diagnostic_status('crossed/placement_node: planner')
            assert planner.level == DiagnosticStatus.OK     # the file's fault, not the solver's
            assert status_values(planner)['last_result'] == 'RESULT_INVALID_REQUEST'
            # The node serves on: a good request deploys and clears the error.
            assert helper.call(ComputePlacement, 'compute_placement', compute_request(),
                               timeout_s=120.0).success
            network = helper.diagnostic_status(
                'crossed/placement_node: network',
                accept=lambda status: status.level == DiagnosticStatus.OK)
            assert 'sensors deployed' in network.message
        finally:
            helper.close()
        assert process.interrupt() == 0


def test_an_unwritable_deployment_file_fails_the_deploy_and_keeps_the_old_network(tmp_path):
    blocker = tmp_path / 'not_a_directory'
    blocker.write_text('a file where the deployment directory should be\n')
    path = str(blocker / 'deployment.json')
    with placement_node(path, namespace='/unwritable') as process:
        helper = NodeClient('unwritable_client', namespace='unwritable')
        try:
            response = helper.call(ComputePlacement, 'compute_placement', compute_request(),
                                   timeout_s=120.0)
            assert not response.success
            assert response.result == ComputePlacement.Response.RESULT_DEPLOY_FAILED
            assert 'cannot write deployment file' in response.message
            assert response.message.endswith('; no network is deployed')
            assert len(response.placement.sensors) >= 3     # computed, just not deployed
            answer = helper.call(GetAssignment, 'get_assignment', assignment_request(2.5, 7.5))
            assert answer.result == GetAssignment.Response.RESULT_NO_DEPLOYMENT
            assert helper.no_message(SensorArray, 'deployed_sensors', wait_s=1.0)
            # /diagnostics says so (an ERROR: persistence is broken), under the namespace.
            network = helper.diagnostic_status('unwritable/placement_node: network')
            assert network.level == DiagnosticStatus.ERROR
            assert 'the last deploy failed' in network.message
            assert 'cannot write deployment file' in network.message
            planner = helper.diagnostic_status('unwritable/placement_node: planner')
            assert status_values(planner)['last_result'] == 'RESULT_DEPLOY_FAILED'
            assert planner.level == DiagnosticStatus.OK     # not the planner's fault
        finally:
            helper.close()
        assert process.interrupt() == 0


def test_a_failed_deploy_keeps_the_network_that_is_deployed(tmp_path):
    # The deployment file's directory becomes a regular file after the first deploy (root
    # ignores permissions, so chmod would not do): the next network cannot be written.
    directory = tmp_path / 'state'
    path = str(directory / 'deployment.json')
    with placement_node(path, namespace='/redeploy') as process:
        helper = NodeClient('redeploy_client', namespace='redeploy')
        try:
            first = helper.call(ComputePlacement, 'compute_placement', compute_request(),
                                timeout_s=120.0)
            assert first.success, first.message
            latched = helper.first_message(SensorArray, 'deployed_sensors')
            assert message_to_yaml(latched) == message_to_yaml(first.placement)
            count = len(first.placement.sensors)
            directory.rename(tmp_path / 'state_before')
            directory.write_text('a file where the deployment directory was\n')
            # Another room, so that the network computed (not deployed) is a different one.
            hall = dict(SMALL_INSTANCE, boundary=[[0.0, 0.0], [14.0, 0.0], [14.0, 10.0],
                                                  [0.0, 10.0]])
            second = helper.call(ComputePlacement, 'compute_placement',
                                 compute_request(hall), timeout_s=120.0)
            again = helper.first_message(SensorArray, 'deployed_sensors')
            pair = helper.call(GetAssignment, 'get_assignment', assignment_request(2.5, 7.5))
            far_side = helper.call(GetAssignment, 'get_assignment',
                                   assignment_request(12.0, 5.0))
            network = helper.diagnostic_status(
                'redeploy/placement_node: network',
                accept=lambda status: status.level == DiagnosticStatus.ERROR)
        finally:
            helper.close()
        assert process.interrupt() == 0
    assert not second.success
    assert second.result == ComputePlacement.Response.RESULT_DEPLOY_FAILED, second.message
    assert second.message.startswith(f'placement computed but not deployed: cannot write '
                                     f'deployment file {path}: '), second.message
    assert second.message.endswith(f'; the previous network ({count} sensors) stays '
                                   f'deployed'), second.message
    assert second.placement.network_id != first.placement.network_id
    assert max(s.position.x for s in second.placement.sensors) > 10.0   # computed, not deployed
    # The latched network and the queries are still the first network's (a position in the
    # new hall only is outside the workspace).
    assert message_to_yaml(again) == message_to_yaml(latched)
    assert pair.success and pair.network_id == first.placement.network_id, pair.message
    positions = sensor_positions(first.placement)
    expected, _ = core_assign(evaluation_instance(positions),
                              np.array(list(positions.values())), np.array([2.5, 7.5]))
    assert list(pair.sensor_ids) == sorted(list(positions)[k] for k in expected)
    assert far_side.result == GetAssignment.Response.RESULT_OUTSIDE_WORKSPACE
    assert network.message.startswith('the last deploy failed: cannot write deployment file ')
    assert (f'; the previous network stays deployed: {count} sensors deployed (gdop, max U '
            f'{first.placement.max_uncertainty:.4g}, ') in network.message, network.message


class _StandInExecutor:
    """An executor whose spin() ends as rclpy's does in the SIGINT race (see below)."""

    def __init__(self, context, shut_down_first: bool) -> None:
        self.context = context
        self.shut_down_first = shut_down_first

    def spin(self) -> None:
        from rclpy.impl.implementation_singleton import rclpy_implementation
        if self.shut_down_first:
            lose_ctrl_c(self.context)
        raise rclpy_implementation.RCLError(
            'failed to initialize wait set: the given context is not valid')


def test_spin_until_shutdown_takes_a_wait_set_on_a_shut_down_context_for_the_shutdown():
    """
    Ctrl-C can shut the context down while the executor builds its next wait set.

    The KeyboardInterrupt then lands in a destructor and is lost, and the wait set fails on
    the shut-down context: that RCLError (CI saw it end the echo server with status 1) is the
    shutdown and must end the spin quietly; the same error on a valid context is raised.
    """
    from rclpy.context import Context
    from rclpy.impl.implementation_singleton import rclpy_implementation
    from sensor_placement_ros.shutdown import spin_until_shutdown
    context = Context()
    rclpy.init(context=context)
    spin_until_shutdown(_StandInExecutor(context, shut_down_first=True))
    assert not context.ok()
    context = Context()
    rclpy.init(context=context)
    try:
        with pytest.raises(rclpy_implementation.RCLError):
            spin_until_shutdown(_StandInExecutor(context, shut_down_first=False))
    finally:
        rclpy.shutdown(context=context)


def test_a_computation_cut_short_by_the_node_shutting_down_answers_with_a_reason(tmp_path):
    """
    destroy_node() stops the solver process under a running compute_placement.

    Nobody may be left to read the answer, but it must not claim RESULT_OPTIMAL (0) with an
    empty message: it says internal error and why.
    """
    from rclpy.context import Context
    from rclpy.parameter import Parameter
    from sensor_placement_ros.node import PlacementNode
    context = Context()
    rclpy.init(context=context, domain_id=DOMAIN_ID)
    node = PlacementNode(context=context, parameter_overrides=[
        Parameter('deployment_file', value=str(tmp_path / 'deployment.json'))])
    try:
        def stopped_under_the_solve(*args, **kwargs):
            node._closing = True            # what destroy_node() sets before the stop
            raise RuntimeError('the solver process was stopped')

        node._run_job = stopped_under_the_solve
        response = node._compute(compute_request(), ComputePlacement.Response())
        assert not response.success
        assert response.result == ComputePlacement.Response.RESULT_INTERNAL_ERROR
        assert response.message == 'placement_node is shutting down; the computation stopped'
    finally:
        node.destroy_node()
        rclpy.try_shutdown(context=context)


class _FailingDeployment:
    """A deployed network whose queries fail with an error that is not the core's."""

    def __init__(self, network_id: str) -> None:
        self.network_id = network_id

    def localize(self, *args, **kwargs):
        raise ZeroDivisionError('x')

    def assign(self, *args, **kwargs):
        raise ZeroDivisionError('x')


def test_a_deploy_the_node_cannot_answer_any_more_is_not_committed(tmp_path):
    # SIGTERM during a slow save had committed the new network although its answer could
    # no longer be sent: after a restart the node served a network nobody was told about.
    from rclpy.context import Context
    from rclpy.parameter import Parameter
    from sensor_placement_ros.core.deployment import Deployment, load_deployment
    from sensor_placement_ros.core.errors import DeploymentFileError
    from sensor_placement_ros.node import PlacementNode
    positions = dict(SURVEYED)
    first = Deployment.from_placement(evaluation_instance(positions),
                                      np.array(list(positions.values())),
                                      max_uncertainty=60.0, bearing_stddev_rad=SIGMA,
                                      ids=list(positions))
    second = Deployment.from_placement(evaluation_instance(positions),
                                       np.array(list(positions.values()))[:6],
                                       max_uncertainty=60.0, bearing_stddev_rad=SIGMA,
                                       ids=list(positions)[:6])
    path = tmp_path / 'deployment.json'
    context = Context()
    rclpy.init(context=context, domain_id=DOMAIN_ID)
    node = PlacementNode(context=context, namespace='/closing', parameter_overrides=[
        Parameter('deployment_file', value=str(path))])
    try:
        node._deploy(first)
        saved = path.read_bytes()
        node._closing = True            # what destroy_node sets when the node shuts down
        with pytest.raises(DeploymentFileError, match='the node is shutting down'):
            node._deploy(second)
        served = node._deployment
    finally:
        node.destroy_node()
        rclpy.try_shutdown(context=context)
    assert path.read_bytes() == saved and load_deployment(path) == first
    assert served is first
    assert not list(tmp_path.glob('.deployment.json.*.tmp'))


def test_an_unexpected_error_in_a_query_is_an_internal_error_and_the_node_serves_on(
        tmp_path, capfd):
    from rclpy.context import Context
    from rclpy.parameter import Parameter
    from sensor_placement_ros.core.deployment import Deployment
    from sensor_placement_ros.node import PlacementNode
    positions = dict(SURVEYED)
    network = Deployment.from_placement(evaluation_instance(positions),
                                        np.array(list(positions.values())),
                                        max_uncertainty=60.0, bearing_stddev_rad=SIGMA,
                                        ids=list(positions))
    point = (2.5, 2.5)
    ids = ['door_left', 'door_right']
    good_fix = localize_request(ids, bearings_from(positions, ids, point))
    context = Context()
    rclpy.init(context=context, domain_id=DOMAIN_ID)
    # Its own namespace: the module's node serves the same services at the root.
    node = PlacementNode(context=context, namespace='/inprocess', parameter_overrides=[
        Parameter('deployment_file', value=str(tmp_path / 'deployment.json'))])
    try:
        node._deployment = _FailingDeployment(network.network_id)
        capfd.readouterr()
        fix = node._on_localize(good_fix, Localize.Response())
        pair = node._on_get_assignment(assignment_request(*point), GetAssignment.Response())
        logged = capfd.readouterr().err
        health = node._health
        counts = [(c.calls, c.refused, c.unserved, c.last_refusal)
                  for c in (health.localize, health.get_assignment)]
        # The real network back: the same callbacks answer.
        node._deployment = network
        fixed = node._on_localize(good_fix, Localize.Response())
        assigned = node._on_get_assignment(assignment_request(*point),
                                           GetAssignment.Response())
    finally:
        node.destroy_node()
        rclpy.try_shutdown(context=context)
    for response, interface in ((fix, Localize), (pair, GetAssignment)):
        assert not response.success
        assert response.result == interface.Response.RESULT_INTERNAL_ERROR
        assert response.message == 'internal error: ZeroDivisionError: x'
        assert response.network_id == network.network_id
    # Counted as refusals (not as positions the network cannot serve), logged as errors with
    # the traceback.
    assert counts == [(1, 1, 0, 'internal error: ZeroDivisionError: x')] * 2
    for what in ('localize', 'get_assignment'):
        assert f'{what} failed: internal error: ZeroDivisionError: x' in logged
    assert logged.count('Traceback (most recent call last)') == 2
    assert fixed.success, fixed.message
    assert fixed.pose.pose.pose.position.x == pytest.approx(point[0], abs=1e-6)
    assert fixed.pose.pose.pose.position.y == pytest.approx(point[1], abs=1e-6)
    assert assigned.success and assigned.network_id == network.network_id, assigned.message
    expected, _ = core_assign(evaluation_instance(positions),
                              np.array(list(positions.values())), np.array(point))
    assert list(assigned.sensor_ids) == sorted(list(positions)[k] for k in expected)
