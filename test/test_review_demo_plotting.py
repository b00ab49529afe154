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
Tests from the review of the demo and the pictures.

The demo's waits on the node, its clean-up on Ctrl-C, SIGTERM and errors, its option bounds
and the units it prints; the heat map of a model whose U is 0 somewhere.
"""

import io
import math
import os
import signal
import subprocess
import sys
import threading
import time

import pytest
import ros_helpers
from sensor_placement_ros import demo


def _interrupt_after(delay_s: float, signum: int = signal.SIGINT) -> threading.Timer:
    """Send ``signum`` to this process after ``delay_s`` (Python raises it in the main thread)."""
    timer = threading.Timer(delay_s, os.kill, (os.getpid(), signum))
    timer.start()
    return timer


# ----------------------------------------------------------------------------- waits

@pytest.mark.ros_graph
def test_ctrl_c_during_a_pending_call_is_raised_at_once():
    # A signal is handled only when the middleware's wait returns: one wait of the whole
    # timeout (3 x the time limit + 60 s for compute_placement) had kept Ctrl-C waiting that
    # long (42 s for a 40 s solve), the demo's node running all along.
    from sensor_placement_interfaces.srv import GetAssignment
    graph = demo._Graph()
    try:
        nobody = graph.node.create_client(GetAssignment, 'review_demo_nobody_serves_this')
        timer = _interrupt_after(0.5)
        started = time.monotonic()
        with pytest.raises(KeyboardInterrupt):
            graph.call(nobody, GetAssignment.Request(), 20.0)
        timer.join()
        assert time.monotonic() - started < 10.0     # not the call's 20 s (a loaded VM is slow)
    finally:
        graph.close()


@pytest.mark.ros_graph
def test_a_node_that_dies_during_a_call_is_reported_at_once(tmp_path):
    # The demo had waited out the call's timeout for a node that was gone (a compute with
    # --time-limit 86400: three days).
    from sensor_placement_interfaces.srv import GetAssignment
    process = demo._start_node(tmp_path, tmp_path / 'node.log')
    graph = None
    try:
        graph = demo._Graph(process)
        graph.wait_for_services(60.0)
        nobody = graph.node.create_client(GetAssignment, 'review_demo_nobody_serves_this')
        killer = threading.Timer(0.5, os.killpg, (process.pid, signal.SIGKILL))
        killer.start()
        started = time.monotonic()
        with pytest.raises(RuntimeError, match=r'^placement_node exited with code -9 before '
                           r'review_demo_nobody_serves_this answered$'):
            graph.call(nobody, GetAssignment.Request(), 60.0)
        killer.join()
        assert time.monotonic() - started < 30.0     # not the call's 60 s
        with pytest.raises(RuntimeError,
                           match='exited with code -9 before get_assignment answered'):
            graph.call(graph.assign, GetAssignment.Request(), 60.0)
    finally:
        if graph is not None:
            graph.close()
        demo._stop_node(process)


# ----------------------------------------------------------------------------- clean-up

# A stand-in for a node that is slow to stop: it ignores SIGINT and SIGTERM and has a child
# in its process group (the node's solver worker).
_STUBBORN = ('import signal, subprocess, sys, time\n'
             'signal.signal(signal.SIGINT, signal.SIG_IGN)\n'
             'signal.signal(signal.SIGTERM, signal.SIG_IGN)\n'
             'subprocess.Popen([sys.executable, "-c", "import time; time.sleep(120)"])\n'
             'print("ready", flush=True)\n'
             'time.sleep(120)\n')


def _kill_group(pid: int) -> None:
    try:
        os.killpg(pid, signal.SIGKILL)
    except ProcessLookupError:
        pass


def test_a_second_ctrl_c_while_the_node_stops_kills_its_group():
    # The demo gives the node 10 s for SIGINT and 5 s for SIGTERM; a second Ctrl-C in those
    # waits had left _stop_node before its SIGKILL: node and solver worker kept running.
    from test_demo import _processes_in_group
    process = subprocess.Popen([sys.executable, '-c', _STUBBORN], stdout=subprocess.PIPE,
                               text=True, start_new_session=True)
    try:
        assert process.stdout.readline() == 'ready\n'
        assert len(_processes_in_group(process.pid)) == 2
        timer = _interrupt_after(0.5)
        started = time.monotonic()
        with pytest.raises(KeyboardInterrupt):
            demo._stop_node(process)
        timer.join()
        assert time.monotonic() - started < 8.0      # not on to the 10 s SIGINT wait
        assert process.returncode == -signal.SIGKILL
        deadline = time.monotonic() + 5.0        # the orphaned child is reaped by init
        while _processes_in_group(process.pid) and time.monotonic() < deadline:
            time.sleep(0.05)
        assert _processes_in_group(process.pid) == []
    finally:
        _kill_group(process.pid)
        process.wait()
        process.stdout.close()


@pytest.mark.ros_graph
def test_the_node_is_stopped_when_closing_the_demo_graph_fails(tmp_path, monkeypatch,
                                                               capsys):
    from test_demo import _processes_in_group
    for name in ('ROS_DOMAIN_ID', 'ROS_AUTOMATIC_DISCOVERY_RANGE', 'ROS_HOME', 'ROS_LOG_DIR',
                 'PYTHONUNBUFFERED', 'MPLCONFIGDIR'):
        monkeypatch.setenv(name, os.environ.get(name, ''))   # restored after the test
    started = []
    start_node = demo._start_node
    close = demo._Graph.close

    def recording_start(work_dir, log_path):
        started.append(start_node(work_dir, log_path))
        return started[-1]

    def failing_start_up(graph, timeout_s):
        raise RuntimeError('the services did not come up')

    def failing_close(graph):
        close(graph)
        raise RuntimeError('closing the graph failed')

    monkeypatch.setattr(demo, '_start_node', recording_start)
    monkeypatch.setattr(demo._Graph, 'wait_for_services', failing_start_up)
    monkeypatch.setattr(demo._Graph, 'close', failing_close)
    try:
        assert demo.main(['--quick', '--output', str(tmp_path / 'out'), '--domain-id',
                          str(ros_helpers.DOMAIN_ID)]) == 1
        assert capsys.readouterr().err == 'demo: error: closing the graph failed\n'
        assert len(started) == 1 and started[0].poll() is not None
        assert _processes_in_group(started[0].pid) == []
    finally:
        for process in started:
            _kill_group(process.pid)
            process.wait()


@pytest.mark.ros_graph
@pytest.mark.parametrize('signum, when', [(signal.SIGTERM, '== Driving'),
                                          (signal.SIGHUP, '   node pid')])
def test_sigterm_and_sighup_stop_the_node_too(signum, when, tmp_path):
    # Their default action had ended the demo at once and left the node (in a session of its
    # own) and its solver worker running, with the temporary directory they use.
    from test_demo import _processes_in_group
    process = subprocess.Popen(
        [sys.executable, '-m', 'sensor_placement_ros.demo', '--quick', '--steps', '20000',
         '--output', str(tmp_path / 'out'), '--domain-id', str(ros_helpers.DOMAIN_ID)],
        stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, cwd=demo._REPO_DIR,
        env=ros_helpers.isolated_env())
    node_pid = None
    try:
        for line in process.stdout:
            if line.startswith('   node pid '):
                node_pid = int(line.split()[-1])
            if line.startswith(when):
                break
        assert node_pid is not None and _processes_in_group(node_pid)
        process.send_signal(signum)
        _, err = process.communicate(timeout=60)
        assert process.returncode == 128 + signum
        assert err == f'demo: terminated by {signal.Signals(signum).name}; the node was stopped\n'
        assert _processes_in_group(node_pid) == []
    finally:
        if process.poll() is None:
            process.kill()
        process.communicate()
        if node_pid is not None:
            _kill_group(node_pid)


# ----------------------------------------------------------------------------- the report

def test_the_table_gives_the_unit_of_u():
    # U had no unit where every other column has one ([m]).  (The plan line's unit is checked
    # by test_demo's end-to-end run.)
    row = {'step': 3, 'true_x': 1.0, 'true_y': 2.0, 'pair': 'cam_00 + cam_01', 'fix_x': 1.01,
           'fix_y': 1.98, 'error_m': 0.0224, 'rms_radius_m': 0.05, 'nees': 0.5,
           'mahalanobis': math.sqrt(0.5), 'uncertainty': 12.5, 'note': ''}
    failed = dict(row, step=4, pair='-', fix_x=None, note='get_assignment: no pair')
    for unit, last in (('m^2', 'U [m^2]'), ('', 'U')):     # as cli.uncertainty_unit_text
        out = io.StringIO()
        demo._print_table([row, failed], out, unit)
        header, rule, line, note = out.getvalue().splitlines()
        assert header.endswith(f'sqrt(NEES)  {last:>7}') and len(rule) == len(header)
        assert line == ('   3     1.00    2.00  cam_00 + cam_01    1.010   1.980     0.0224'
                        '          0.0500    0.50        0.71     12.5')
        assert len(line) == len(header)
        assert note == '   4     1.00    2.00  -                get_assignment: no pair'
