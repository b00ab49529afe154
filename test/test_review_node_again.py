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
placement_node in the field, over real DDS: one node process in /review_again.

Run-time parameter changes (refused with a reason and the old value kept, applied to the
next computation, not to the deployed network), bad queries while it serves, a localize
burst during a deploy, and the solver process SIGKILLed in the middle of a solve.
"""

import math
import os
import signal
import threading
import time

from node_client import (localize_request, NodeClient, placement_node, sensor_positions,
                         solver_pid, status_values)
import pytest
from rcl_interfaces.msg import Parameter as ParameterMessage
from rcl_interfaces.msg import ParameterType, ParameterValue
from rcl_interfaces.srv import GetParameters, SetParameters
from sensor_placement_interfaces.msg import SensorArray
from sensor_placement_interfaces.srv import ComputePlacement, GetAssignment, Localize
from sensor_placement_ros.core.errors import SolverError
from sensor_placement_ros.node import SERVICE_QOS
from sensor_placement_ros.solver_worker import SolverWorker
from test_node import (_long_instance, assignment_request, bearings_from, compute_request,
                       deploy_small_room)
from test_solver_worker import big_instance, small_instance

pytestmark = pytest.mark.ros_graph

NAMESPACE = 'review_again'
NODE = f'/{NAMESPACE}/placement_node'


@pytest.fixture(scope='module')
def node(tmp_path_factory):
    """Run one placement_node in /review_again for the module."""
    path = str(tmp_path_factory.mktemp('review_again') / 'deployment.json')
    with placement_node(path, namespace='/' + NAMESPACE) as process:
        yield process


@pytest.fixture(scope='module')
def client(node):
    """Return a client in /review_again."""
    helper = NodeClient('review_again_client', namespace=NAMESPACE)
    yield helper
    helper.close()


@pytest.fixture(scope='module')
def deployed(client):
    """Deploy the small room once; return the response."""
    return deploy_small_room(client)


def _value(value):
    if isinstance(value, bool):
        return ParameterValue(type=ParameterType.PARAMETER_BOOL, bool_value=value)
    if isinstance(value, str):
        return ParameterValue(type=ParameterType.PARAMETER_STRING, string_value=value)
    if isinstance(value, int):
        return ParameterValue(type=ParameterType.PARAMETER_INTEGER, integer_value=value)
    return ParameterValue(type=ParameterType.PARAMETER_DOUBLE, double_value=float(value))


def _set(client, name, value):
    request = SetParameters.Request(parameters=[ParameterMessage(name=name,
                                                                 value=_value(value))])
    return client.call(SetParameters, f'{NODE}/set_parameters', request).results[0]


def _get(client, name):
    value = client.call(GetParameters, f'{NODE}/get_parameters',
                        GetParameters.Request(names=[name])).values[0]
    return {ParameterType.PARAMETER_BOOL: value.bool_value,
            ParameterType.PARAMETER_INTEGER: value.integer_value,
            ParameterType.PARAMETER_DOUBLE: value.double_value,
            ParameterType.PARAMETER_STRING: value.string_value}[value.type]


@pytest.mark.parametrize('name,value,text', [
    ('max_distance', math.nan, 'out of range'),
    ('max_distance', math.inf, 'out of range'),
    ('workspace_tolerance', -1.0, 'out of range'),
    ('consistency_p_value', 0.9, 'out of range'),
    ('diagnostics_period', 0.05, 'at least 0.1 s'),
    ('max_distance', 5, 'Wrong parameter type'),         # ros2 param set ... 5 (an integer)
    ('frame_id', 'x' * 300, 'frame_id'),
    ('publish_tf', False, 'read-only'),
    ('camera_frame_prefix', 'elsewhere/', 'read-only'),
    ('workspace_file', '/tmp/room.yaml', 'read-only'),
])
def test_a_bad_run_time_value_is_refused_with_a_reason_and_the_old_value_kept(
        client, name, value, text):
    before = _get(client, name)
    result = _set(client, name, value)
    assert not result.successful
    assert text in result.reason, result.reason
    assert _get(client, name) == before


def test_a_run_time_frame_id_applies_to_the_next_network_not_the_deployed_one(
        client, deployed):
    assert deployed.placement.header.frame_id == 'map'
    assert _set(client, 'frame_id', 'floor_map').successful
    try:
        # The deployed network keeps its frame: queries in it still answer.
        answer = client.call(GetAssignment, 'get_assignment',
                             assignment_request(2.5, 7.5, 'map'))
        assert answer.success, answer.message
        refused = client.call(GetAssignment, 'get_assignment',
                              assignment_request(2.5, 7.5, 'floor_map'))
        assert refused.result == GetAssignment.Response.RESULT_INVALID_REQUEST
        assert "'map'" in refused.message
        preview = client.call(ComputePlacement, 'compute_placement',
                              compute_request(deploy=False), timeout_s=60.0)
        assert preview.success, preview.message
        assert preview.placement.header.frame_id == 'floor_map'
    finally:
        assert _set(client, 'frame_id', 'map').successful


@pytest.mark.parametrize('ids,bearings,stddevs,network_id,expected', [
    ([], [], [], '', 'RESULT_INVALID_REQUEST'),
    (['cam_00', 'cam_01'], [0.1, 0.2], [math.nan, 0.01], '', 'RESULT_INVALID_REQUEST'),
    (['cam_00', 'cam_01'], [math.inf, 0.2], [], '', 'RESULT_INVALID_REQUEST'),
    (['cam_00', 'cam_01', 'cam_02'], [0.1, 0.2], [0.01, 0.01, 0.01], '',
     'RESULT_INVALID_REQUEST'),
    (['', 'cam_01'], [0.1, 0.2], [], '', 'RESULT_INVALID_REQUEST'),
    (['cam_00', 'cam_01'], [0.1, 0.2], [], 'a' * 100, 'RESULT_NETWORK_CHANGED'),
])
def test_bad_localize_input_gets_a_code_and_a_message_and_the_node_serves_on(
        client, deployed, ids, bearings, stddevs, network_id, expected):
    request = localize_request(ids, bearings, stddevs)
    request.network_id = network_id
    response = client.call(Localize, 'localize', request)
    assert not response.success
    assert response.result == getattr(Localize.Response, expected), response.message
    assert response.message and 'Traceback' not in response.message
    assert response.network_id        # the network to read the ids of
    good = client.call(GetAssignment, 'get_assignment', assignment_request(2.5, 7.5))
    assert good.success, good.message


def test_a_localize_burst_during_a_deploy_is_answered_whole(client, deployed):
    positions = sensor_positions(deployed.placement)
    point = (2.5, 7.5)
    ids = list(client.call(GetAssignment, 'get_assignment',
                           assignment_request(*point)).sensor_ids)
    request = localize_request(ids, bearings_from(positions, ids, point))
    # A client whose response history holds the whole burst (the default keeps 10).
    localize = client.node.create_client(Localize, 'localize', qos_profile=SERVICE_QOS)
    assert localize.wait_for_service(timeout_sec=10.0)
    _, computed = client.call_async(ComputePlacement, 'compute_placement', compute_request())
    calls = [localize.call_async(request) for _ in range(200)]
    assert computed.wait(60.0)
    deadline = time.monotonic() + 30.0
    while not all(call.done() for call in calls) and time.monotonic() < deadline:
        time.sleep(0.05)
    answered = [call.result() for call in calls if call.done()]
    assert len(answered) == len(calls), f'{len(calls) - len(answered)} calls unanswered'
    assert all(answer.success for answer in answered), {a.message for a in answered}
    latched = client.first_message(SensorArray, 'deployed_sensors')
    answer = client.call(GetAssignment, 'get_assignment', assignment_request(*point))
    assert answer.network_id == latched.network_id


def _wait_for(condition, timeout_s, what):
    deadline = time.monotonic() + timeout_s
    while True:
        value = condition()
        if value:
            return value
        assert time.monotonic() < deadline, what
        time.sleep(0.1)


def _other_solver(node_pid, old):
    try:
        pid = solver_pid(node_pid)
    except (AssertionError, OSError):    # none yet, or the killed one not reaped yet
        return None
    return pid if pid != old else None


def test_a_sigkilled_solver_is_reported_replaced_at_once_and_the_network_kept(
        node, client, deployed):
    latched = client.first_message(SensorArray, 'deployed_sensors')
    node_pid = node.popen.pid
    old = solver_pid(node_pid)
    future, done = client.call_async(
        ComputePlacement, 'compute_placement',
        compute_request(_long_instance(), algorithm='exact', deploy=True, time_limit=30.0))
    time.sleep(2.0)
    assert not done.is_set(), 'the solve finished before the kill'
    os.kill(old, signal.SIGKILL)
    assert done.wait(20.0), 'no answer after the solver process was killed'
    response = future.result()
    assert response.result == ComputePlacement.Response.RESULT_INTERNAL_ERROR
    assert 'the solver process died (killed by SIGKILL' in response.message, response.message
    # A replacement is started at once (it warms up while nobody waits for it), so the
    # node's health says a solver process runs and the next computation does not wait.
    replacement = _wait_for(lambda: _other_solver(node_pid, old), 10.0,
                            'no new solver process within 10 s of the crash')
    status = client.diagnostic_status(
        f'{NAMESPACE}/placement_node: planner', timeout_s=10.0,
        accept=lambda s: 'pid' in status_values(s)['solver_process'])
    assert status.level == status.WARN and 'the solver process died' in status.message
    assert status_values(status)['solver_process'] == f'running, pid {replacement}'
    # The deployed network stays, on the topic and in the answers.
    answer = client.call(GetAssignment, 'get_assignment', assignment_request(2.5, 7.5))
    assert answer.success and answer.network_id == latched.network_id
    assert client.first_message(SensorArray, 'deployed_sensors').network_id == \
        latched.network_id
    again = client.call(ComputePlacement, 'compute_placement', compute_request(deploy=False),
                        timeout_s=60.0)
    assert again.success, again.message
    assert solver_pid(node_pid) == replacement


def test_a_worker_replaces_a_killed_child_at_once():
    worker = SolverWorker()
    try:
        worker.solve(small_instance(), 'constant_factor', 'auto', 30.0)     # ready
        pid = worker.pid
        killer = threading.Timer(0.3, lambda: os.kill(pid, signal.SIGKILL))
        killer.start()
        with pytest.raises(SolverError, match='died .*a new one was started'):
            worker.solve(big_instance(), 'constant_factor', 'auto', 60.0)
        killer.join()
        assert worker.pid is not None and worker.pid != pid
    finally:
        worker.stop()


def test_stop_during_a_job_fails_the_job_with_a_solver_error_and_starts_no_child():
    # stop() is what the node calls as it shuts down, while a computation thread waits: the
    # wait read the connection stop() had cleared (AttributeError: 'NoneType' ... 'recv').
    worker = SolverWorker()
    try:
        worker.solve(small_instance(), 'constant_factor', 'auto', 30.0)     # ready
        stopper = threading.Timer(0.5, worker.stop)
        stopper.start()
        with pytest.raises(SolverError, match='stopped'):
            worker.solve(big_instance(), 'constant_factor', 'auto', 60.0)
        stopper.join()
        time.sleep(0.5)
        assert worker.pid is None
        assert worker.solve(small_instance(), 'constant_factor', 'auto', 30.0).num_sensors >= 2
    finally:
        worker.stop()
