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
``plan``'s waits for a node slow to take (or to stop) a goal run against a stand-in action
server in ``/opsplan`` (``operator_plan_server.py``).
"""

import contextlib
import math
import os
import shutil
import signal
import subprocess
import time

from node_client import lose_ctrl_c, placement_node, SMALL_INSTANCE
import pytest
from ros_helpers import isolated_env, REPO_ROOT, ros_process, ROS_PYTHON
from sensor_placement_interfaces.action import PlanPlacement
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
                # (a function: the time limit is read once the service is there)
                waits.append((request.time_limit, answer_timeout_s()))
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


@pytest.mark.parametrize('number, code, cause', [(signal.SIGTERM, 143, 'signal SIGTERM'),
                                                 (signal.SIGHUP, 129, 'signal SIGHUP'),
                                                 (signal.SIGINT, 130, 'Ctrl-C')])
def test_a_signal_that_stops_a_command_gives_128_plus_its_number(monkeypatch, capsys, number,
                                                                 code, cause):
    # SIGTERM (timeout, systemd, kill) takes Ctrl-C's path, but it had exited 130 as well.
    from sensor_placement_ros import operator as operator_module

    def signalled(operator, args, timeout_s):
        os.kill(os.getpid(), number)
        time.sleep(10.0)
        raise AssertionError('the signal did not stop the command')

    monkeypatch.setattr(operator_module, '_assign', signalled)
    assert operator_module.main(['--namespace', 'nobody', 'assign', '1', '1']) == code
    assert capsys.readouterr().err == \
        f'placement_operator: assign: interrupted ({cause}) before an answer came\n'
    # echo's way to stop is an interrupt: exit 0.
    monkeypatch.setattr(operator_module, '_echo', signalled)
    assert operator_module.main(['--namespace', 'nobody', 'echo']) == 0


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
    # A camera of the pair looks away from the network's x axis (were none to, the check
    # below would not tell the two frames apart, and it had then been skipped silently).
    assert any(abs(sensors[i]['heading']) > 1e-6 for i in ids), [sensors[i] for i in ids]
    # (refused: outside a camera's view, or behind it; or a fix somewhere else)
    assert plain.returncode == 1 or documents(plain.stdout)[0]['pose']['pose']['pose'][
        'position'] != position


# plan against a stand-in action server (operator_plan_server.py): a node slow to take a goal,
# one that never does, one slow to stop.  Each goal's --frame-id tells the server what to do.

PLAN_NAMESPACE = 'opsplan'
PLAN_SERVER = os.path.join(os.path.dirname(os.path.abspath(__file__)),
                           'operator_plan_server.py')
#: How late the server answers a 'late' goal request: past the operator's --timeout of 3 s
#: and the half second the old code waited after it.
LATE_S = 4.0


@pytest.fixture(scope='module')
def plan_server():
    """Run the stand-in plan_placement server in /opsplan for the module."""
    with ros_process([PLAN_SERVER, '/' + PLAN_NAMESPACE, '--late', str(LATE_S),
                      '--run', '1.5']) as server:
        server.wait_for_line('plan server: ready', timeout_s=30.0)
        yield server


def start_plan(instance_file, tag, *options, prefix=()):
    """Start ``placement_operator plan`` for a goal tagged ``tag``; return the Popen."""
    return subprocess.Popen(
        [*prefix, ROS_PYTHON, '-m', 'sensor_placement_ros.operator', '--namespace',
         PLAN_NAMESPACE, *options, 'plan', instance_file, '--time-limit', '1', '--quiet',
         '--frame-id', tag],
        env=isolated_env(), cwd=REPO_ROOT, stdin=subprocess.DEVNULL, stdout=subprocess.PIPE,
        stderr=subprocess.PIPE, text=True, preexec_fn=catch_ctrl_c)


def catch_ctrl_c():
    """Let Ctrl-C through (a job started in the background with & inherits it ignored)."""
    signal.signal(signal.SIGINT, signal.SIG_DFL)


def outcome(server, tag, timeout_s=10.0):
    """Wait for the server's outcome of the goal tagged ``tag``: 'canceled' or 'succeeded'."""
    deadline = time.monotonic() + timeout_s
    while time.monotonic() < deadline:
        for line in server.output.splitlines():
            if line.startswith('plan server: outcome: ') and line.endswith(f': {tag}'):
                return line.split(': ')[2]
        time.sleep(0.05)
    raise AssertionError(f'no outcome of {tag} within {timeout_s} s:\n{server.output}')


@contextlib.contextmanager
def killed_at_the_end(*processes):
    """Kill what still runs of ``processes`` when the block exits."""
    try:
        yield
    finally:
        for process in processes:
            if process.poll() is None:
                process.kill()
                process.communicate()


def test_plan_cancels_a_goal_the_node_takes_after_the_timeout(plan_server, instance_file):
    # The goal had been left to run and deploy when its acceptance came more than half a
    # second after --timeout (the operator had exited 3 saying only that it was not taken).
    accepted = start_plan(instance_file, 'late', '--timeout', '3')
    rejected = start_plan(instance_file, 'late-reject', '--timeout', '3')
    with killed_at_the_end(accepted, rejected):
        out, err = accepted.communicate(timeout=60.0)
        out_rejected, err_rejected = rejected.communicate(timeout=60.0)
    assert (accepted.returncode, out) == (3, ''), err
    assert outcome(plan_server, 'late') == 'canceled', err
    assert 'cancel request received: late\n' in plan_server.output
    assert err == f'placement_operator: action /{PLAN_NAMESPACE}/plan_placement did not take ' \
        'the goal within 3 s; the node accepted it later and the goal was canceled ' \
        '(nothing deployed)\n'
    assert (rejected.returncode, out_rejected) == (3, ''), err_rejected
    assert err_rejected == f'placement_operator: action /{PLAN_NAMESPACE}/plan_placement did ' \
        'not take the goal within 3 s; the node rejected it later\n'


def test_plan_says_when_the_node_never_answers_the_goal(plan_server, instance_file,
                                                        monkeypatch):
    from rclpy.action import ActionClient
    from sensor_placement_ros import operator as operator_module
    monkeypatch.setattr(operator_module, 'CANCEL_WAIT_S', 0.5)
    args = operator_module.build_parser().parse_args(
        ['--namespace', PLAN_NAMESPACE, 'plan', instance_file, '--time-limit', '1', '--quiet',
         '--frame-id', 'never-timeout'])
    helper = operator_module._Operator(PLAN_NAMESPACE, ros_signal_handlers=False)
    try:
        # Discovery first, so that the 1 s of the timeout are all the goal request's.
        client = ActionClient(helper.node, PlanPlacement, 'plan_placement')
        assert client.wait_for_server(timeout_sec=30.0)
        with pytest.raises(operator_module._Timeout) as timeout:
            operator_module._plan(helper, args, 1.0)
    finally:
        helper.close()
    assert str(timeout.value) == f'action /{PLAN_NAMESPACE}/plan_placement did not take the ' \
        'goal within 1 s; no answer came in 0.5 s more either, so no cancel could be sent: ' \
        'if the node takes it, it runs and may deploy'
    assert 'goal request received: never-timeout\n' in plan_server.output


def test_a_second_ctrl_c_says_whether_the_cancel_was_sent(plan_server, instance_file):
    # Before the node took the goal, no cancel can go out (it had said 'the cancel was sent').
    process = start_plan(instance_file, 'never-twice', '--timeout', '10')
    with killed_at_the_end(process):
        plan_server.wait_for_line('goal request received: never-twice', timeout_s=30.0)
        process.send_signal(signal.SIGINT)
        assert process.stderr.readline() == 'plan_placement: Ctrl-C, canceling the goal\n'
        process.send_signal(signal.SIGINT)
        out, err = process.communicate(timeout=30.0)
    assert (process.returncode, out) == (1, ''), err
    assert err == 'plan_placement: Ctrl-C again before the node took the goal; no cancel ' \
        'could be sent: if the node takes it, it runs and may deploy\n'
    assert 'cancel request received: never-twice' not in plan_server.output
    # After it took the goal the cancel is sent; a second Ctrl-C does not wait for its end.
    process = start_plan(instance_file, 'stubborn-twice', '--timeout', '10')
    with killed_at_the_end(process):
        plan_server.wait_for_line('goal accepted: stubborn-twice', timeout_s=30.0)
        process.send_signal(signal.SIGINT)
        plan_server.wait_for_line('cancel request received: stubborn-twice', timeout_s=10.0)
        process.send_signal(signal.SIGINT)
        out, err = process.communicate(timeout=30.0)
    assert (process.returncode, out) == (1, ''), err
    assert err == 'plan_placement: Ctrl-C, canceling the goal\nplan_placement: Ctrl-C ' \
        'again; the cancel was sent, its result not awaited\n'


def test_a_ctrl_c_as_the_goal_is_sent_still_cancels_it(plan_server, instance_file,
                                                       monkeypatch, capsys):
    # A Ctrl-C raised where plan does not expect it (here: as rclpy's send_goal_async
    # returns; inside it, or while a response is handled, it would lose the goal) had
    # escaped plan's cancel: exit 130, and the goal ran on and deployed.
    from rclpy.action import ActionClient
    from sensor_placement_ros import operator as operator_module
    send_goal_async = ActionClient.send_goal_async

    def send_and_ctrl_c(self, *args, **kwargs):
        future = send_goal_async(self, *args, **kwargs)
        signal.raise_signal(signal.SIGINT)
        return future

    monkeypatch.setattr(ActionClient, 'send_goal_async', send_and_ctrl_c)
    previous = signal.signal(signal.SIGINT, signal.default_int_handler)   # (see catch_ctrl_c)
    try:
        code = operator_module.main(['--namespace', PLAN_NAMESPACE, 'plan', instance_file,
                                     '--time-limit', '1', '--quiet', '--frame-id', 'sent'])
    finally:
        signal.signal(signal.SIGINT, previous)
    captured = capsys.readouterr()
    assert code == 1, captured.err
    assert captured.err == 'plan_placement: Ctrl-C, canceling the goal\nplan_placement ' \
        'failed: RESULT_CANCELED: canceled\n'
    assert documents(captured.out)[0]['result'] == PlanPlacement.Result.RESULT_CANCELED
    assert outcome(plan_server, 'sent') == 'canceled'


def test_plan_under_nohup_is_not_canceled_by_a_hang_up(plan_server, instance_file):
    # SIGHUP cancels the goal (the terminal went away), but not under nohup: the goal had
    # been canceled all the same.
    hung_up = start_plan(instance_file, 'hup')
    nohup = start_plan(instance_file, 'nohup', prefix=[shutil.which('nohup')])
    with killed_at_the_end(hung_up, nohup):
        for tag, process in (('hup', hung_up), ('nohup', nohup)):
            plan_server.wait_for_line(f'goal accepted: {tag}', timeout_s=30.0)
            process.send_signal(signal.SIGHUP)
        out, err = hung_up.communicate(timeout=30.0)
        out_nohup, err_nohup = nohup.communicate(timeout=30.0)
    assert hung_up.returncode == 1, err
    assert err == 'plan_placement: signal SIGHUP, canceling the goal\nplan_placement failed: ' \
        'RESULT_CANCELED: canceled\n'
    assert documents(out)[0]['result'] == PlanPlacement.Result.RESULT_CANCELED
    assert nohup.returncode == 0, err_nohup
    assert documents(out_nohup)[0]['success'] is True
    assert 'cancel request received: nohup' not in plan_server.output
    assert outcome(plan_server, 'nohup') == 'succeeded'
    assert outcome(plan_server, 'hup') == 'canceled'


def closed_pipe():
    """Return the write end of a pipe whose reader is gone (``| head`` done, ``| tee`` ended)."""
    read_end, write_end = os.pipe()
    os.close(read_end)
    return write_end


def test_plan_cancels_its_goal_when_its_output_pipe_is_gone(plan_server, instance_file):
    # plan ... 2>&1 | tee log, then Ctrl-C: tee dies with it, and the operator's first line
    # on stderr ('canceling the goal') raised BrokenPipeError: a traceback (into the closed
    # pipe), and the goal ran on and deployed.
    write_end = closed_pipe()
    try:
        process = subprocess.Popen(
            [ROS_PYTHON, '-m', 'sensor_placement_ros.operator', '--namespace',
             PLAN_NAMESPACE, 'plan', instance_file, '--time-limit', '1', '--frame-id', 'piped'],
            env=isolated_env(), cwd=REPO_ROOT, stdin=subprocess.DEVNULL, stdout=write_end,
            stderr=write_end, preexec_fn=catch_ctrl_c)
    finally:
        os.close(write_end)
    with killed_at_the_end(process):
        plan_server.wait_for_line('goal accepted: piped', timeout_s=30.0)
        process.send_signal(signal.SIGINT)
        assert process.wait(timeout=30.0) == 1
    assert 'cancel request received: piped\n' in plan_server.output
    assert outcome(plan_server, 'piped') == 'canceled'


def test_plan_fails_when_the_server_aborts_the_goal_whatever_its_result_says(plan_server,
                                                                             instance_file):
    # Only the result message decided: a goal that the server ABORTED with a result saying
    # success exited 0, and one whose execute callback raised (rclpy aborts it with an empty
    # result, whose result 0 reads RESULT_OPTIMAL) said 'plan_placement failed:
    # RESULT_OPTIMAL: ' and nothing more.
    aborted = start_plan(instance_file, 'abort')
    raised = start_plan(instance_file, 'raise')
    with killed_at_the_end(aborted, raised):
        out, err = aborted.communicate(timeout=60.0)
        out_raised, err_raised = raised.communicate(timeout=60.0)
    assert outcome(plan_server, 'abort') == 'aborted'
    assert (aborted.returncode, err) == (1, 'plan_placement failed: the goal ended ABORTED, '
                                            'though its result says success: RESULT_OPTIMAL: '
                                            'deployed\n')
    assert documents(out)[0]['success'] is True    # (the result is printed as it came)
    assert outcome(plan_server, 'raise') == 'raised'
    assert (raised.returncode, err_raised) == (1, 'plan_placement failed: the goal ended '
                                                  'ABORTED with an empty result (the action '
                                                  'server failed?)\n')
    assert documents(out_raised)[0]['message'] == ''


def test_echo_stops_with_0_when_its_reader_is_gone(computed):
    # echo | head: once head had read enough, echo died in BrokenPipeError's traceback (exit 1).
    write_end = closed_pipe()
    try:
        run = subprocess.run(
            [ROS_PYTHON, '-m', 'sensor_placement_ros.operator', '--namespace', NAMESPACE,
             'echo'], env=isolated_env(), cwd=REPO_ROOT, stdin=subprocess.DEVNULL,
            stdout=write_end, stderr=subprocess.PIPE, text=True, timeout=60.0)
    finally:
        os.close(write_end)
    assert (run.returncode, run.stderr) == (0, '')


@pytest.mark.parametrize('args', [['echo', '--once'], ['assign', '1.0', '1.0'], ['status']])
def test_a_full_disk_on_stdout_is_one_line_and_exit_1(computed, args):
    # > /dev/full: write_to_stream raises ENOSPC, which ended the command in an OSError
    # traceback (exit 1 for a failure it did not name; echo's from inside rclpy's spin).
    with open('/dev/full', 'w') as full:
        run = subprocess.run(
            [ROS_PYTHON, '-m', 'sensor_placement_ros.operator', '--namespace', NAMESPACE, *args],
            env=isolated_env(), cwd=REPO_ROOT, stdout=full, stderr=subprocess.PIPE, text=True,
            timeout=60.0)
    assert run.returncode == 1
    assert run.stderr == 'placement_operator: cannot write to stdout: No space left on device\n'


def test_compute_gives_up_when_the_node_goes_away_mid_call(tmp_path):
    # The operator had waited out its whole answer timeout (3 x 20 s + 60 s here) for a node
    # that had exited, and then said only that no answer came.
    from benchmarks.instances import make_benchmark_instance
    from sensor_placement_ros.core.instance import instance_to_dict
    room = tmp_path / 'hard.yaml'
    room.write_text(yaml.safe_dump(instance_to_dict(
        make_benchmark_instance(500, 300, seed=1, sampling='grid'))))
    with placement_node(str(tmp_path / 'deployment.json'), namespace='/opsgone') as node:
        process = subprocess.Popen(
            [ROS_PYTHON, '-m', 'sensor_placement_ros.operator', '--namespace', 'opsgone',
             'compute', str(room), '--algorithm', 'exact', '--time-limit', '20', '--no-deploy'],
            env=isolated_env(), cwd=REPO_ROOT, stdin=subprocess.DEVNULL,
            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
        with killed_at_the_end(process):
            node.wait_for_line('compute_placement: 500 targets', timeout_s=60.0)
            node.popen.send_signal(signal.SIGINT)       # (the node exits: Ctrl-C, a crash)
            out, err = process.communicate(timeout=100.0)
    assert (process.returncode, out) == (3, ''), err
    assert err == 'placement_operator: service /opsgone/compute_placement went away before it ' \
        'answered (the node stopped or restarted?)\n'


def test_plan_gives_up_when_the_node_is_killed_and_restarted_mid_goal(instance_file):
    # A restarted node is there again at once, but it knows nothing of the goal: the operator
    # had waited 3 x 1 s + 60 s for its result, then 30 s more for a cancel nobody received.
    server_args = [PLAN_SERVER, '/opsrestart', '--run', '600']
    with ros_process(server_args) as first:
        first.wait_for_line('plan server: ready', timeout_s=30.0)
        process = subprocess.Popen(
            [ROS_PYTHON, '-m', 'sensor_placement_ros.operator', '--namespace', 'opsrestart',
             'plan', instance_file, '--time-limit', '1', '--quiet', '--frame-id', 'restart'],
            env=isolated_env(), cwd=REPO_ROOT, stdin=subprocess.DEVNULL,
            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
        with killed_at_the_end(process):
            first.wait_for_line('goal executing: restart', timeout_s=30.0)
            time.sleep(1.0)     # (for the acceptance, sent, to reach the operator)
            first.popen.kill()
            first.popen.wait()
            with ros_process(server_args) as second:
                second.wait_for_line('plan server: ready', timeout_s=30.0)
                out, err = process.communicate(timeout=150.0)
    assert (process.returncode, out) == (3, ''), err
    assert err == 'placement_operator: action /opsrestart/plan_placement went away before ' \
        'the goal ended (the node stopped or restarted?)\n'


def test_invalid_names_are_usage_errors(instance_file):
    # They had ended in rclpy's NameValidationException traceback (exit 1).
    cases = [
        (['--namespace', 'floor-1', 'assign', '1', '1'], "--namespace 'floor-1': namespace "
         "must not contain characters other than alphanumerics, '_', or '/'"),
        (['--node-name', '9node', 'compute', instance_file], "--node-name '9node': node name "
         'must not start with a number'),
        (['--timeout', '2', 'echo', '--topic', 'bad~topic/x'], "--topic 'bad~topic/x': topic "
         "name must not have tilde '~' unless it is the first character"),
        (['--timeout', '1', '--node-name', '/a//placement_node', 'status'],
         "--node-name '/a//placement_node': namespace must not end with a '/', unless only a "
         "'/'"),
        (['assign', '1', '1', '--ros-args', '-r', 'bad~x:=y'], 'Failed to parse ROS '
         "arguments: Couldn't parse remap rule: '-r bad~x:=y'"),
        # An unknown ROS argument had ended in rclpy's UnknownROSArgsError traceback (exit 1).
        (['assign', '1', '1', '--ros-args', '--bogus'], "unknown ROS arguments: ['--bogus']"),
        # A valid namespace too long for the service names in it (rcl refuses the first).
        (['--namespace', 'a' * 240, '--timeout', '1', 'assign', '1', '1'], 'Invalid service '
         "name: topic length should not exceed '255U - 8U': '/" + 'a' * 240 + '/')]
    runs = [subprocess.Popen([ROS_PYTHON, '-m', 'sensor_placement_ros.operator', *args],
                             env=isolated_env(), cwd=REPO_ROOT, stdout=subprocess.PIPE,
                             stderr=subprocess.PIPE, text=True) for args, _ in cases]
    with killed_at_the_end(*runs):
        outputs = [run.communicate(timeout=60.0) for run in runs]
    for run, (out, err), (args, message) in zip(runs, outputs, cases):
        assert (run.returncode, out) == (2, ''), err
        if message.endswith('/'):   # (the service name follows)
            assert err.startswith(f'placement_operator: {message}') and err.count('\n') == 1
        else:
            assert err == f'placement_operator: {message}\n', args


@pytest.mark.parametrize('value', ['nan', '-1', 'abc'])
def test_an_invalid_timeout_is_a_usage_error(value):
    # nan had ended echo in a ValueError traceback (exit 1) and made assign give up at once
    # ('not available after nan s', exit 3); with -1 echo --once waited for ever, assign
    # gave up at once.
    runs = [subprocess.run([ROS_PYTHON, '-m', 'sensor_placement_ros.operator', '--timeout', value,
                            *command], env=isolated_env(), cwd=REPO_ROOT, capture_output=True,
                           text=True, timeout=60.0)
            for command in (['echo', '--once'], ['assign', '1', '1'])]
    for run in runs:
        assert (run.returncode, run.stdout) == (2, ''), run.stderr
        assert run.stderr == 'placement_operator: error: argument --timeout: must be a ' \
            f'number of seconds >= 0, got {value!r} (see --help)\n'


@pytest.mark.parametrize('value', ['abc', '300', '233', '-1', '1.5', ' '])
def test_an_invalid_ros_domain_id_is_one_line(value):
    # 'abc' had been rcl's RCLError traceback, '300' an exit 1 with only Fast DDS's port
    # errors on stderr, '-1' a run in domain 0 (rcl reads it as the default).
    run = subprocess.run([ROS_PYTHON, '-m', 'sensor_placement_ros.operator', '--timeout', '1',
                          'assign', '1', '1'], env=isolated_env({'ROS_DOMAIN_ID': value}),
                         cwd=REPO_ROOT, stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                         text=True, timeout=60.0)
    assert (run.returncode, run.stdout) == (2, ''), run.stderr
    assert run.stderr == f'placement_operator: environment variable ROS_DOMAIN_ID {value!r}: ' \
        f'must be an integer from 0 to 232\n'


def test_a_valid_ros_domain_id_with_white_space_is_let_through():
    # rcl reads ' 7 ' as 7: it is not refused (the answer is the timeout of a missing node).
    run = subprocess.run([ROS_PYTHON, '-m', 'sensor_placement_ros.operator', '--timeout', '0.5',
                          'assign', '1', '1'], env=isolated_env({'ROS_DOMAIN_ID': ' 7 '}),
                         cwd=REPO_ROOT, stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                         text=True, timeout=60.0)
    assert run.returncode == 3, run.stderr
    assert 'is not available after 0.5 s' in run.stderr
