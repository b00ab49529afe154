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
placement_operator as found in the field review: options where a user puts them, foreign servers.

Each test runs the operator as a user does (a separate process) in a namespace where no
placement_node runs, or against a stand-in of the wrong type.
"""

import os
import subprocess
import textwrap

import pytest
from ros_helpers import isolated_env, REPO_ROOT, ros_process, ROS_PYTHON

pytestmark = pytest.mark.ros_graph


def operator(*args, timeout_s=60.0):
    """Run ``placement_operator ARGS``; return the CompletedProcess."""
    return subprocess.run([ROS_PYTHON, '-m', 'sensor_placement_ros.operator', *args],
                          env=isolated_env(), cwd=REPO_ROOT, capture_output=True, text=True,
                          timeout=timeout_s)


@pytest.mark.parametrize('args, line', [
    # (the module docstring's own example; it was 'unrecognized arguments: --timeout 1.5')
    (['echo', '--once', '--timeout', '1.5', '--namespace', 'nowhere'],
     'no message on /nowhere/deployed_sensors within 1.5 s (is a network deployed?)'),
    (['--timeout', '30', 'assign', '1', '2', '--timeout', '0.5', '--namespace', 'nowhere'],
     'service /nowhere/get_assignment is not available after 0.5 s (is placement_node '
     'running, in this ROS_DOMAIN_ID and namespace?)'),
    (['--namespace', 'nowhere', 'status', '--timeout', '1', '--node-name', 'other'],
     'no status of nowhere/other on /diagnostics within 1 s (is placement_node running, with '
     'diagnostics_period > 0?)'),
])
def test_the_common_options_work_after_the_command_too(args, line):
    run = operator(*args)
    assert (run.returncode, run.stdout) == (3, '')
    assert run.stderr == f'placement_operator: {line}\n'


#: A program of another package under placement_node's names in /foreign: its get_assignment
#: is a std_srvs/Trigger, its deployed_sensors a std_msgs/String.
FOREIGN_SERVER = textwrap.dedent("""
    import rclpy
    from rclpy.executors import SingleThreadedExecutor
    from sensor_placement_ros.shutdown import spin_until_shutdown
    from std_msgs.msg import String
    from std_srvs.srv import Trigger

    rclpy.init()
    node = rclpy.create_node('placement_node', namespace='/foreign')
    service = node.create_service(Trigger, 'get_assignment', lambda request, response: response)
    publisher = node.create_publisher(String, 'deployed_sensors', 1)
    publisher.publish(String(data='not a network'))
    print('foreign server: ready', flush=True)
    executor = SingleThreadedExecutor()
    executor.add_node(node)
    spin_until_shutdown(executor)
""")


def test_a_server_of_another_type_under_the_name_is_named(tmp_path):
    # Its client and subscription never match one of another type, so the operator waited and
    # asked whether placement_node was running in this ROS_DOMAIN_ID and namespace, where a
    # program under the same name was the cause.
    script = tmp_path / 'foreign_server.py'
    script.write_text(FOREIGN_SERVER)
    # (8 s, not 3: a participant that has just started may take up to about 3 s to be
    # discovered, Fast DDS's announcement period; at 3 s 2 runs in 8 had not seen it at all.)
    with ros_process([str(script)]) as server:
        server.wait_for_line('foreign server: ready', timeout_s=30.0)
        assign = operator('--namespace', 'foreign', '--timeout', '8', 'assign', '1', '1')
        echo = operator('--namespace', 'foreign', '--timeout', '8', 'echo', '--once')
    assert (assign.returncode, assign.stdout) == (3, '')
    assert assign.stderr == 'placement_operator: service /foreign/get_assignment is not ' \
        'available after 8 s: it is a std_srvs/srv/Trigger there, not a ' \
        'sensor_placement_interfaces/srv/GetAssignment (another program under that name?)\n'
    assert (echo.returncode, echo.stdout) == (3, '')
    assert echo.stderr == 'placement_operator: no message on /foreign/deployed_sensors within ' \
        '8 s: it is a std_msgs/msg/String there, not a ' \
        'sensor_placement_interfaces/msg/SensorArray (another program under that name?)\n'


@pytest.mark.parametrize('command', ['compute', 'plan'])
def test_compute_and_plan_wait_for_the_node_no_longer_than_the_timeout(command, monkeypatch,
                                                                       capsys):
    # They read the node's time_limit first (up to 5 s for its get_parameters) and only then
    # waited --timeout for the service, so that 'not available after 0.5 s' came after 1 s
    # (10 s + 5 s by default).  Now the time limit is read once the node is there.
    from sensor_placement_ros import operator as operator_module
    asked = []
    monkeypatch.setattr(operator_module._Operator, 'node_time_limit',
                        lambda self, node_name, timeout_s: asked.append(node_name) or 30.0)
    instance = os.path.join(REPO_ROOT, 'config', 'default_workspace.yaml')
    code = operator_module.main(['--namespace', 'nowhere', '--timeout', '0.5', command,
                                 instance])
    kind = 'service /nowhere/compute_placement' if command == 'compute' \
        else 'action /nowhere/plan_placement'
    assert (code, asked) == (3, [])
    assert capsys.readouterr().err == f'placement_operator: {kind} is not available after ' \
        '0.5 s (is placement_node running, in this ROS_DOMAIN_ID and namespace?)\n'


@pytest.mark.parametrize('args, line', [
    (['assign', 'abc', '1'], 'placement_operator assign: error: argument x: invalid float '
     "value: 'abc'"),
    (['compute'], 'placement_operator compute: error: the following arguments are required: '
     'instance_file'),
    (['teleport'], "placement_operator: error: argument command: invalid choice: 'teleport' "
     "(choose from 'compute', 'plan', 'localize', 'assign', 'echo', 'status')"),
    (['echo', '--bogus'], 'placement_operator: error: unrecognized arguments: --bogus')])
def test_a_usage_error_is_one_line(args, line):
    # argparse printed its usage (three to five lines) before the error, where every other
    # error of the operator and all of sensor-placement's are one line.
    run = operator(*args)
    assert (run.returncode, run.stdout) == (2, '')
    assert run.stderr == f'{line} (see --help)\n'


def test_echo_stops_when_its_reader_is_gone_before_a_message_comes():
    # 'echo | head -3' printed its lines and kept running until the next network, maybe
    # hours later: the closed pipe only showed at the next write (found by the README
    # audit).  A pipe closed while echo waits now ends it with 0 within a spin of 0.2 s.
    import time
    process = subprocess.Popen(
        [ROS_PYTHON, '-m', 'sensor_placement_ros.operator', 'echo', '--namespace', 'nowhere'],
        env=isolated_env(), cwd=REPO_ROOT, stdout=subprocess.PIPE, stderr=subprocess.PIPE)
    try:
        time.sleep(3.0)                 # echo is up and waiting (no node publishes here)
        assert process.poll() is None, process.stderr.read()
        process.stdout.close()          # the reader is gone, as after | head
        started = time.monotonic()
        code = process.wait(timeout=20)
        assert code == 0
        assert time.monotonic() - started < 10.0
        assert process.stderr.read() == b''
    finally:
        process.kill()
        process.wait()


def test_python_m_operator_takes_a_ctrl_c_while_it_imports_yaml():
    # Before: a KeyboardInterrupt traceback from the module's 'import yaml' (exit -2); main's
    # own guard covered only its rclpy imports.  The module run as __main__ now goes through
    # entry_points' guard; a signal that lands in main's imports gives the same line.
    from test_entry_points import _interrupt_while_importing
    result = _interrupt_while_importing(
        [ROS_PYTHON, '-m', 'sensor_placement_ros.operator', '--namespace', 'nowhere',
         'status'], '_yaml', isolated_env())
    assert (result.returncode, result.stdout) == (130, ''), result.stderr
    assert result.stderr == 'placement_operator: interrupted (Ctrl-C)\n'


def test_a_ros_that_cannot_start_is_one_line():
    # rcl refuses to create the node when a ROS_STATIC_PEERS host does not resolve: that was
    # rclpy's RuntimeWarning and an RCLError traceback, exit 1 (found reviewing the operator).
    run = subprocess.run(
        [ROS_PYTHON, '-m', 'sensor_placement_ros.operator', '--timeout', '1', 'assign', '1',
         '2'], env=isolated_env({'ROS_STATIC_PEERS': 'no-such-host.invalid'}), cwd=REPO_ROOT,
        capture_output=True, text=True, timeout=60)
    assert (run.returncode, run.stdout) == (2, '')
    assert run.stderr == 'placement_operator: ROS cannot start: error creating node: Unable ' \
        'to resolve peer no-such-host.invalid\n'


def test_a_stderr_that_cannot_be_written_keeps_the_exit_code():
    # 2> /dev/full: the timeout's line raised ENOSPC, and the traceback (lost on the same
    # stderr) made the exit code 1, a service failure, where the node was not there (3).
    with open('/dev/full', 'w') as full:
        run = subprocess.run(
            [ROS_PYTHON, '-m', 'sensor_placement_ros.operator', '--namespace', 'nowhere',
             '--timeout', '0.5', 'assign', '1', '2'], env=isolated_env(), cwd=REPO_ROOT,
            stdout=subprocess.PIPE, stderr=full, text=True, timeout=60)
    assert (run.returncode, run.stdout) == (3, '')


@pytest.mark.parametrize('command', ['compute', 'plan'])
@pytest.mark.parametrize('value', ['nan', '-1', 'inf', 'abc'])
def test_an_invalid_time_limit_is_a_usage_error(command, value, capsys):
    # nan, -1 and inf went to the node, which refused them (exit 1) after the wait for the
    # service (--timeout, exit 3 without a node; found reviewing the operator); abc was
    # argparse's 'invalid float value'.  Now they are usage errors before ROS starts.
    from sensor_placement_ros import operator as operator_module
    instance = os.path.join(REPO_ROOT, 'config', 'default_workspace.yaml')
    with pytest.raises(SystemExit) as stop:
        operator_module.main(['--namespace', 'nowhere', '--timeout', '30', command, instance,
                              '--time-limit', value])
    assert stop.value.code == 2
    assert capsys.readouterr().err == f'placement_operator {command}: error: argument ' \
        '--time-limit: must be a finite number of seconds >= 0 (0: the node parameter), got ' \
        f'{value!r} (see --help)\n'
