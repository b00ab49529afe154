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
placement_operator as a user runs it: separate processes against a real placement_node.

The node runs in the namespace ``/ops`` so the operator's ``--namespace`` is exercised and no
other test's node answers.  Output is parsed as YAML, exactly what a user would pipe on.
"""

import math
import subprocess

from node_client import lose_ctrl_c, placement_node, SMALL_INSTANCE
import pytest
from ros_helpers import isolated_env, REPO_ROOT, ROS_PYTHON
from sensor_placement_interfaces.srv import Localize
import yaml

pytestmark = pytest.mark.ros_graph

NAMESPACE = 'ops'


def operator(*args, timeout_s=120.0):
    """Run ``placement_operator --namespace ops ARGS``; return the CompletedProcess."""
    return subprocess.run(
        [ROS_PYTHON, '-m', 'sensor_placement_ros.operator', '--namespace', NAMESPACE, *args],
        env=isolated_env(), cwd=REPO_ROOT, capture_output=True, text=True, timeout=timeout_s)


def documents(stdout):
    """Return the YAML documents of an operator's output (separated by ---)."""
    return [document for document in yaml.safe_load_all(stdout) if document is not None]


@pytest.fixture(scope='module')
def node(tmp_path_factory):
    """Run a placement_node in /ops for the module."""
    path = str(tmp_path_factory.mktemp('operator') / 'deployment.json')
    with placement_node(path, namespace='/' + NAMESPACE) as process:
        yield process


@pytest.fixture(scope='module')
def instance_file(tmp_path_factory):
    """Write the small room as an instance file."""
    path = tmp_path_factory.mktemp('operator_instance') / 'room.yaml'
    path.write_text(yaml.safe_dump(SMALL_INSTANCE))
    return str(path)


@pytest.fixture(scope='module')
def computed(node, instance_file):
    """Deploy the small room through the operator; return its parsed response."""
    run = operator('compute', instance_file, '--algorithm', 'greedy', '--time-limit', '20')
    assert run.returncode == 0, run.stderr
    assert run.stdout.rstrip().endswith('---')
    (response,) = documents(run.stdout)
    return response


def test_echo_times_out_before_a_network_exists(node):
    run = operator('--timeout', '2', 'echo', '--once')
    assert run.returncode == 3
    assert run.stderr.count('\n') == 1 and 'no message on /ops/deployed_sensors' in run.stderr


def test_status_before_a_network_exists_exits_1_with_the_warning(node):
    run = subprocess.run(
        [ROS_PYTHON, '-m', 'sensor_placement_ros.operator', 'status', '--ros-args', '-r',
         f'__ns:=/{NAMESPACE}'],
        env=isolated_env(), cwd=REPO_ROOT, capture_output=True, text=True, timeout=60.0)
    assert run.returncode == 1, run.stderr
    statuses = {document['name']: document for document in documents(run.stdout)}
    assert list(statuses) == ['ops/placement_node: network', 'ops/placement_node: planner',
                              'ops/placement_node: queries', 'ops/placement_node: parameters']
    network = statuses['ops/placement_node: network']
    assert network['level'] == 'WARN' and network['values']['sensors'] == '0'
    assert statuses['ops/placement_node: planner']['level'] == 'OK'
    assert run.stderr == f'status: ops/placement_node: network: WARN: {network["message"]}\n'


def test_status_of_a_node_that_is_not_there_times_out(node):
    run = operator('--timeout', '2', '--node-name', 'other_node', 'status')
    assert run.returncode == 3
    assert run.stderr.count('\n') == 1 and 'no status of ops/other_node' in run.stderr


def test_status_after_the_deployment_is_ok(computed):
    run = operator('status')
    assert run.returncode == 0, run.stderr
    network = documents(run.stdout)[0]
    assert network['level'] == 'OK'
    assert network['values']['sensors'] == str(len(computed['placement']['sensors']))
    assert run.stderr == ''


def test_status_takes_an_absolute_node_name(computed):
    # /ops/placement_node, whatever --namespace says (it had looked for ops//ops/...).
    for extra in ([], ['--namespace', 'elsewhere']):
        run = subprocess.run(
            [ROS_PYTHON, '-m', 'sensor_placement_ros.operator', *extra, '--timeout', '10',
             '--node-name', f'/{NAMESPACE}/placement_node', 'status'],
            env=isolated_env(), cwd=REPO_ROOT, capture_output=True, text=True, timeout=60.0)
        assert run.returncode == 0, run.stderr
        assert documents(run.stdout)[0]['name'] == f'{NAMESPACE}/placement_node: network'


def test_ros_arguments_apply_a_namespace_remap(computed):
    run = subprocess.run(
        [ROS_PYTHON, '-m', 'sensor_placement_ros.operator', '--timeout', '5', 'assign', '2.5',
         '7.5', '--ros-args', '-r', f'__ns:=/{NAMESPACE}'],
        env=isolated_env(), cwd=REPO_ROOT, capture_output=True, text=True, timeout=60.0)
    assert run.returncode == 0, run.stderr
    (response,) = documents(run.stdout)
    assert response['success'] is True and len(response['sensor_ids']) == 2


def test_compute_waits_for_the_node_time_limit(node, instance_file, monkeypatch):
    from rcl_interfaces.msg import Parameter, ParameterType, ParameterValue
    from rcl_interfaces.srv import SetParameters
    from sensor_placement_ros.operator import (_compute, _Operator, ASSUMED_TIME_LIMIT_S,
                                               build_parser)
    helper = _Operator(NAMESPACE)
    try:
        def set_time_limit(value):
            parameter = Parameter(name='time_limit', value=ParameterValue(
                type=ParameterType.PARAMETER_DOUBLE, double_value=value))
            helper.call(SetParameters, 'placement_node/set_parameters',
                        SetParameters.Request(parameters=[parameter]), 10.0, 10.0)

        set_time_limit(12.5)
        try:
            assert helper.node_time_limit('placement_node', 10.0) == 12.5
            # compute without --time-limit waits 3 x the node's limit + 60 s.  The compute
            # call itself is caught before it reaches the node (it would redeploy the
            # module's network); the time limit is read from the real node.
            waits = []
            real_call = _Operator.call

            def call(self, service_type, name, request, timeout_s, answer_timeout_s):
                if name != 'compute_placement':
                    return real_call(self, service_type, name, request, timeout_s,
                                     answer_timeout_s)
                waits.append((request.time_limit, answer_timeout_s))
                return service_type.Response(success=False, message='not sent')

            monkeypatch.setattr(_Operator, 'call', call)
            args = build_parser().parse_args(['--namespace', NAMESPACE, 'compute',
                                              instance_file])
            assert _compute(helper, args, 10.0) == 1
            args = build_parser().parse_args(['--namespace', NAMESPACE, 'compute',
                                              instance_file, '--time-limit', '2'])
            assert _compute(helper, args, 10.0) == 1
            assert waits == [(0.0, 3 * 12.5 + 60.0), (2.0, 3 * 2.0 + 60.0)]
        finally:
            monkeypatch.undo()
            set_time_limit(30.0)
        assert helper.node_time_limit('no_such_node', 1.0) == ASSUMED_TIME_LIMIT_S
    finally:
        helper.close()


def test_compute_prints_the_response_as_yaml(computed):
    assert computed['success'] is True
    assert computed['result'] in (0, 1)
    sensors = computed['placement']['sensors']
    assert [s['id'] for s in sensors] == [f'cam_{k:02d}' for k in range(len(sensors))]
    assert computed['placement']['model'] == 'gdop'
    assert 'deployed' in computed['message']


def test_echo_once_prints_the_latched_network_like_ros2_topic_echo(computed):
    run = operator('echo', '--once')
    assert run.returncode == 0, run.stderr
    lines = run.stdout.splitlines()
    assert lines[:5] == ['header:', '  stamp:', lines[2], lines[3], '  frame_id: map']
    assert lines[5] == 'sensors:' and lines[6] == '- id: cam_00'
    assert lines[7] == '  position:' and lines[8].startswith('    x: ')
    assert '  heading: .nan' in lines
    assert lines[-1] == '---'
    (message,) = documents(run.stdout)
    assert [s['id'] for s in message['sensors']] == \
        [s['id'] for s in computed['placement']['sensors']]
    assert math.isnan(message['sensors'][0]['heading'])
    assert message['max_uncertainty'] == pytest.approx(computed['max_uncertainty'])


def test_assign_and_localize(computed):
    run = operator('assign', '2.5', '7.5')
    assert run.returncode == 0, run.stderr
    (assignment,) = documents(run.stdout)
    ids = assignment['sensor_ids']
    assert assignment['success'] is True and len(ids) == 2
    positions = {s['id']: s['position'] for s in computed['placement']['sensors']}
    bearings = [math.atan2(7.5 - positions[i]['y'], 2.5 - positions[i]['x']) for i in ids]
    run = operator('localize', '--ids', *ids, '--bearings', *[repr(b) for b in bearings])
    assert run.returncode == 0, run.stderr
    (fix,) = documents(run.stdout)
    position = fix['pose']['pose']['pose']['position']
    assert position['x'] == pytest.approx(2.5, abs=1e-9)
    assert position['y'] == pytest.approx(7.5, abs=1e-9)
    assert len(fix['pose']['pose']['covariance']) == 36
    assert fix['used_sensor_ids'] == ids
    assert fix['uncertainty'] == pytest.approx(assignment['uncertainty'])


def test_a_refused_request_exits_1_with_one_line(computed):
    run = operator('localize', '--ids', 'cam_00', 'cam_99', '--bearings', '0.1', '0.2')
    assert run.returncode == 1
    assert run.stderr.count('\n') == 1
    assert run.stderr.startswith('localize failed: RESULT_UNKNOWN_SENSOR: ')
    assert "'cam_99'" in run.stderr
    (response,) = documents(run.stdout)
    assert response['result'] == Localize.Response.RESULT_UNKNOWN_SENSOR


def test_a_stale_network_id_is_refused_and_the_current_one_accepted(computed):
    network_id = computed['placement']['network_id']
    run = operator('assign', '2.5', '7.5', '--network-id', network_id)
    assert run.returncode == 0, run.stderr
    assert documents(run.stdout)[0]['network_id'] == network_id
    run = operator('assign', '2.5', '7.5', '--network-id', 'ffffffffffffffff')
    assert run.returncode == 1
    assert run.stderr.startswith('get_assignment failed: RESULT_NETWORK_CHANGED: ')


def test_bad_input_files_and_usage(node, tmp_path):
    run = operator('compute', str(tmp_path / 'missing.yaml'))
    assert run.returncode == 1 and run.stderr.count('\n') == 1
    assert 'cannot read' in run.stderr
    broken = tmp_path / 'broken.yaml'
    broken.write_text('boundary: [[0, 0], [1, 0], [1, "x"]]\n')
    run = operator('compute', str(broken))
    assert run.returncode == 1 and run.stderr.count('\n') == 1
    # Refused as sensor-placement refuses them, before anything is sent (they had been
    # deployed: the second boundary, a boolean spacing, a candidate counted twice).
    for name, text, reason in [
            ('twice.yaml', 'boundary: [[0, 0], [9, 0], [9, 9]]\nboundary: [[0, 0], [1, 0], '
             '[0, 1]]\n', "the key 'boundary' appears twice"),
            ('flag.yaml', 'boundary: [[0, 0], [9, 0], [9, 9], [0, 9]]\ntarget_spacing: yes\n',
             'target_spacing must be a number'),
            ('repeated.yaml', 'boundary: [[0, 0], [9, 0], [9, 9], [0, 9]]\n'
             'candidates: [[1, 1], [1, 1], [8, 1], [8, 8]]\n', 'are the same point')]:
        path = tmp_path / name
        path.write_text(text)
        run = operator('compute', str(path))
        assert run.returncode == 1 and run.stderr.count('\n') == 1, run.stderr
        assert reason in run.stderr and str(path) in run.stderr
    run = operator('localize', '--ids', 'cam_00', 'cam_01', '--bearings', '0.1')
    assert run.returncode == 2 and '2 ids but 1 bearings' in run.stderr


def test_no_node_in_that_namespace_times_out(node):
    run = subprocess.run(
        [ROS_PYTHON, '-m', 'sensor_placement_ros.operator', '--namespace', 'nowhere',
         '--timeout', '1.5', 'assign', '1', '1'],
        env=isolated_env(), cwd=REPO_ROOT, capture_output=True, text=True, timeout=60.0)
    assert run.returncode == 3
    assert run.stderr.count('\n') == 1
    assert '/nowhere/get_assignment is not available' in run.stderr


def test_a_wait_that_ctrl_c_cut_short_exits_0_or_130_and_a_real_rcl_error_is_raised(
        monkeypatch):
    """Ctrl-C can shut the context down mid-wait and lose its KeyboardInterrupt (see node)."""
    from rclpy.impl.implementation_singleton import rclpy_implementation
    from sensor_placement_ros import operator as operator_module

    def interrupted(operator, args, timeout_s):
        lose_ctrl_c(operator.context)

    def failing(operator, args, timeout_s):
        raise rclpy_implementation.RCLError('failed to create a subscription')

    monkeypatch.setattr(operator_module, '_echo', interrupted)
    assert operator_module.main(['--namespace', 'nobody', 'echo']) == \
        operator_module.EXIT_OK
    # Any other command was cut short before its answer: not a success.
    monkeypatch.setattr(operator_module, '_assign', interrupted)
    assert operator_module.main(['--namespace', 'nobody', 'assign', '1', '1']) == \
        operator_module.EXIT_INTERRUPTED == 130
    monkeypatch.setattr(operator_module, '_echo', failing)
    with pytest.raises(rclpy_implementation.RCLError):
        operator_module.main(['--namespace', 'nobody', 'echo'])


def test_localize_takes_bearings_in_the_cameras_frames(tmp_path):
    """A network of 90 deg cameras: bearings measured from each camera's heading."""
    room = tmp_path / 'room.yaml'
    room.write_text(yaml.safe_dump(dict(SMALL_INSTANCE, field_of_view=math.pi / 2.0)))

    def run(*args):
        return subprocess.run(
            [ROS_PYTHON, '-m', 'sensor_placement_ros.operator', '--namespace', 'opsfov', *args],
            env=isolated_env(), cwd=REPO_ROOT, capture_output=True, text=True, timeout=120.0)

    with placement_node(str(tmp_path / 'deployment.json'), namespace='/opsfov'):
        computed = run('compute', str(room), '--algorithm', 'exact')
        assert computed.returncode == 0, computed.stderr
        (response,) = documents(computed.stdout)
        sensors = {s['id']: s for s in response['placement']['sensors']}
        assignment = run('assign', '2.5', '7.5')
        assert assignment.returncode == 0, assignment.stderr
        ids = documents(assignment.stdout)[0]['sensor_ids']
        relative = [math.atan2(7.5 - sensors[i]['position']['y'],
                               2.5 - sensors[i]['position']['x']) - sensors[i]['heading']
                    for i in ids]
        bearings = ['--bearings', *[repr(b) for b in relative]]
        fixed = run('localize', '--ids', *ids, *bearings, '--camera-frames')
        # The same numbers taken as network-frame bearings point elsewhere.
        plain = run('localize', '--ids', *ids, *bearings)
    assert fixed.returncode == 0, fixed.stderr
    position = documents(fixed.stdout)[0]['pose']['pose']['pose']['position']
    assert (position['x'], position['y']) == (pytest.approx(2.5, abs=1e-9),
                                              pytest.approx(7.5, abs=1e-9))
    if any(abs(sensors[i]['heading']) > 1e-6 for i in ids):
        # (refused: outside a camera's view, or behind it; or a fix somewhere else)
        assert plain.returncode == 1 or documents(plain.stdout)[0]['pose']['pose']['pose'][
            'position'] != position
