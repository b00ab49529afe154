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
The plan_placement action over real DDS: feedback, result, cancellation, busy, bad goals.

A node process in the namespace ``/planning`` serves the module; the client is an rclpy
ActionClient in the test process, and ``placement_operator plan`` runs as a user runs it.
The long computation is the paper-style grid room of 500 targets x 300 candidates (seed 1),
whose exact proof takes the tree tens of seconds: it is canceled long before it ends.
"""

import os
import signal
import subprocess
import threading
import time

from benchmarks.instances import make_benchmark_instance
from geometry_msgs.msg import Point32, Polygon
from node_client import NodeClient, placement_node, SMALL_INSTANCE, solver_pid
import pytest
from rclpy.action import ActionClient
from ros_helpers import isolated_env, REPO_ROOT, ROS_PYTHON
from sensor_placement_interfaces.action import PlanPlacement
from sensor_placement_interfaces.msg import SensorArray
from sensor_placement_interfaces.srv import ComputePlacement
from sensor_placement_ros.conversions import instance_dict_to_request, request_to_goal
from sensor_placement_ros.core.instance import instance_to_dict
from sensor_placement_ros.node import SOLVER_NICENESS
import yaml

pytestmark = pytest.mark.ros_graph

NAMESPACE = 'planning'
Result = PlanPlacement.Result
Feedback = PlanPlacement.Feedback
# action_msgs/GoalStatus values.
SUCCEEDED, CANCELED, ABORTED = 4, 5, 6


def small_goal(**fields):
    """Return the goal of the small room (greedy, deploy)."""
    request = instance_dict_to_request(dict(SMALL_INSTANCE), algorithm='greedy', deploy=True,
                                       time_limit_s=20.0)
    for name, value in fields.items():
        setattr(request, name, value)
    return request_to_goal(request)


@pytest.fixture(scope='module')
def hard_instance():
    """Return the instance mapping of a room whose exact solve runs for tens of seconds."""
    return instance_to_dict(make_benchmark_instance(500, 300, seed=1, sampling='grid'))


@pytest.fixture(scope='module')
def node(tmp_path_factory):
    """Run a placement_node in /planning for the module."""
    path = str(tmp_path_factory.mktemp('plan_action') / 'deployment.json')
    with placement_node(path, namespace='/' + NAMESPACE) as process:
        yield process


class Goal:
    """One goal sent with an ActionClient: its feedback, handle and result."""

    def __init__(self, client: ActionClient, goal) -> None:
        self.feedback = []
        self.first_feedback = {}
        self.changed = threading.Event()
        sent = client.send_goal_async(goal, feedback_callback=self._on_feedback)
        self.handle = _wait(sent, 20.0, 'the goal was not taken')
        assert self.handle.accepted

    def _on_feedback(self, message) -> None:
        feedback = message.feedback
        self.feedback.append(feedback)
        self.first_feedback.setdefault(feedback.stage, time.monotonic())
        self.changed.set()

    def wait_for_stage(self, stage: str, timeout_s: float) -> None:
        """Wait until a feedback of ``stage`` arrived."""
        deadline = time.monotonic() + timeout_s
        while stage not in self.first_feedback:
            assert time.monotonic() < deadline, f'no {stage} feedback within {timeout_s} s'
            self.changed.wait(0.1)
            self.changed.clear()

    def result(self, timeout_s: float = 60.0):
        """Return (status, result) once the goal ended."""
        answer = _wait(self.handle.get_result_async(), timeout_s, 'no result')
        return answer.status, answer.result


def _wait(future, timeout_s: float, what: str):
    deadline = time.monotonic() + timeout_s
    while not future.done():
        assert time.monotonic() < deadline, f'{what} within {timeout_s} s'
        time.sleep(0.01)
    return future.result()


@pytest.fixture(scope='module')
def helper(node):
    """Return (NodeClient, ActionClient) in /planning."""
    client = NodeClient('plan_client', namespace=NAMESPACE)
    action = ActionClient(client.node, PlanPlacement, 'plan_placement')
    assert action.wait_for_server(timeout_sec=30.0)
    yield client, action
    action.destroy()
    client.close()


def test_a_goal_reports_its_stages_and_deploys_its_network(helper):
    client, action = helper
    goal = Goal(action, small_goal())
    status, result = goal.result()
    assert status == SUCCEEDED
    assert result.success and result.result in (Result.RESULT_OPTIMAL, Result.RESULT_FEASIBLE)
    assert result.message.startswith('deployed: ')
    stages = [feedback.stage for feedback in goal.feedback]
    assert stages[0] == Feedback.STAGE_BUILDING and stages[-1] == Feedback.STAGE_DEPLOYING
    assert Feedback.STAGE_SOLVING in stages
    solving = [feedback for feedback in goal.feedback if feedback.stage == 'solving']
    # The small room: 10 x 10 targets at 1 m spacing, as the compute service plans it.
    assert solving[0].num_targets == result.num_targets == 100
    assert solving[0].num_candidates == result.num_candidates > 0
    # The result carries the checker's verification as the service's response does (1 m
    # targets: a 0.25 m grid of 1,540 points in the room round the pillar).
    assert result.verification_spacing == pytest.approx(0.25)
    assert result.verification_points == 1540
    assert result.verification_no_pair + result.verification_above_threshold <= 1540
    assert result.verification_worst_uncertainty >= result.max_uncertainty > 0.0
    elapsed = [feedback.elapsed_s for feedback in goal.feedback]
    assert elapsed == sorted(elapsed) and 0.0 <= elapsed[0] < elapsed[-1] < 20.0
    latched = client.first_message(SensorArray, 'deployed_sensors')
    assert latched.network_id == result.placement.network_id
    assert [s.id for s in latched.sensors] == [s.id for s in result.placement.sensors]


def test_cancel_stops_the_solve_and_keeps_the_network(node, helper, hard_instance):
    client, action = helper
    before = client.first_message(SensorArray, 'deployed_sensors').network_id
    request = instance_dict_to_request(hard_instance, algorithm='exact', deploy=True,
                                       time_limit_s=120.0)
    goal = Goal(action, request_to_goal(request))
    goal.wait_for_stage(Feedback.STAGE_SOLVING, 60.0)
    # The solver's own progress lines come through while it runs.
    deadline = time.monotonic() + 30.0
    while not any('incumbent' in f.message or 'bound' in f.message for f in goal.feedback):
        assert time.monotonic() < deadline, [f.message for f in goal.feedback]
        time.sleep(0.1)
    # Meanwhile the node refuses another computation at once, by service and by goal.
    busy = client.call(ComputePlacement, 'compute_placement',
                       instance_dict_to_request(dict(SMALL_INSTANCE), algorithm='greedy'))
    assert busy.result == ComputePlacement.Response.RESULT_BUSY
    second = Goal(action, small_goal())
    status, result = second.result(20.0)
    assert status == ABORTED and result.result == Result.RESULT_BUSY
    assert 'another placement is being computed' in result.message
    canceled_at = time.monotonic()
    response = _wait(goal.handle.cancel_goal_async(), 10.0, 'no cancel response')
    assert response.return_code == 0            # ERROR_NONE: accepted
    status, result = goal.result(30.0)
    took = time.monotonic() - canceled_at
    assert status == CANCELED and not result.success
    assert result.result == Result.RESULT_CANCELED
    assert 'canceled' in result.message and 'nothing was deployed' in result.message
    assert took < 10.0, took             # not the 120 s time limit
    assert client.first_message(SensorArray, 'deployed_sensors').network_id == before
    # The solver process is replaced at once, and the new one lives on: goals back to back
    # all run in it (one started from the computation's thread had died with that thread).
    replacement = solver_pid(node.popen.pid)
    # ... at the solver's lowest priority from its start, as the first one was (it had
    # run its warm-up and the next solve at normal priority).
    assert (os.getpriority(os.PRIO_PROCESS, replacement),
            os.sched_getscheduler(replacement)) == (SOLVER_NICENESS, os.SCHED_IDLE)
    for _ in range(3):
        status, result = Goal(action, small_goal(deploy=False)).result(120.0)
        assert status == SUCCEEDED and result.success, result.message
        assert solver_pid(node.popen.pid) == replacement


@pytest.mark.parametrize('label,boundary,max_uncertainty,expected,text', [
    ('self-crossing boundary', [[0, 0], [10, 10], [10, 0], [0, 10]], 60.0,
     Result.RESULT_INVALID_REQUEST, 'not simple'),
    ('infeasible threshold', None, 0.01, Result.RESULT_INFEASIBLE, 'no valid pair'),
])
def test_a_bad_goal_is_aborted_with_its_reason(helper, label, boundary, max_uncertainty,
                                               expected, text):
    client, action = helper
    before = client.first_message(SensorArray, 'deployed_sensors').network_id
    request = instance_dict_to_request(dict(SMALL_INSTANCE, max_uncertainty=max_uncertainty),
                                       algorithm='greedy', deploy=True, time_limit_s=20.0)
    if boundary is not None:
        request.boundary = Polygon(points=[Point32(x=float(x), y=float(y))
                                           for x, y in boundary])
    status, result = Goal(action, request_to_goal(request)).result()
    assert status == ABORTED and not result.success
    assert result.result == expected, result.message
    assert text in result.message, result.message
    assert client.first_message(SensorArray, 'deployed_sensors').network_id == before


def _operator(*args):
    return [ROS_PYTHON, '-m', 'sensor_placement_ros.operator', '--namespace', NAMESPACE,
            *args]


def test_operator_plan_prints_feedback_and_the_result(helper, tmp_path):
    room = tmp_path / 'room.yaml'
    room.write_text(yaml.safe_dump(SMALL_INSTANCE))
    run = subprocess.run(_operator('plan', str(room), '--algorithm', 'greedy', '--no-deploy'),
                         env=isolated_env(), cwd=REPO_ROOT, capture_output=True, text=True,
                         timeout=120.0)
    assert run.returncode == 0, run.stderr
    (result,) = [document for document in yaml.safe_load_all(run.stdout) if document]
    assert result['success'] is True and result['num_targets'] == 100
    lines = run.stderr.splitlines()
    assert lines and all(line.startswith('plan_placement [') for line in lines), run.stderr
    assert any('] solving: 100 targets' in line for line in lines)


# SIGTERM is what timeout, systemd and kill send: the operator had died at once (exit -15)
# and left its goal to deploy later.
@pytest.mark.parametrize('number, cause', [(signal.SIGINT, 'Ctrl-C'),
                                           (signal.SIGTERM, 'signal SIGTERM')])
def test_operator_plan_cancels_its_goal_on_ctrl_c_and_sigterm(helper, hard_instance, tmp_path,
                                                              number, cause):
    client, _ = helper
    before = client.first_message(SensorArray, 'deployed_sensors').network_id
    room = tmp_path / 'hard.yaml'
    room.write_text(yaml.safe_dump(hard_instance))
    process = subprocess.Popen(
        _operator('plan', str(room), '--algorithm', 'exact', '--time-limit', '120'),
        env=isolated_env(), cwd=REPO_ROOT, stdout=subprocess.PIPE, stderr=subprocess.PIPE,
        text=True)
    try:
        # Wait for the solver's progress on stderr, then press Ctrl-C (or send SIGTERM).
        deadline = time.monotonic() + 90.0
        seen = []
        for line in process.stderr:
            seen.append(line)
            if '] solving: ' in line and ('bound' in line or 'incumbent' in line):
                break
            assert time.monotonic() < deadline, seen
        process.send_signal(number)
        out, err = process.communicate(timeout=40.0)
    finally:
        if process.poll() is None:
            process.kill()
    assert process.returncode == 1, ''.join(seen) + err
    assert f'plan_placement: {cause}, canceling the goal' in err
    assert 'plan_placement failed: RESULT_CANCELED' in err
    (result,) = [document for document in yaml.safe_load_all(out) if document]
    assert result['result'] == Result.RESULT_CANCELED and result['success'] is False
    assert client.first_message(SensorArray, 'deployed_sensors').network_id == before


def test_operator_compute_stops_at_ctrl_c_and_exits_130(helper, hard_instance, tmp_path):
    # compute has no goal to cancel: Ctrl-C must end the wait at once, with a failure code
    # (it had waited for the node's answer and then exited 0).
    client, _ = helper
    planner = f'{NAMESPACE}/placement_node: planner'
    room = tmp_path / 'hard.yaml'
    room.write_text(yaml.safe_dump(hard_instance))
    process = subprocess.Popen(
        _operator('compute', str(room), '--algorithm', 'exact', '--time-limit', '5',
                  '--no-deploy'),
        env=isolated_env(), cwd=REPO_ROOT, stdout=subprocess.PIPE, stderr=subprocess.PIPE,
        text=True)
    try:
        client.diagnostic_status(planner, timeout_s=60.0,
                                 accept=lambda status: 'computing' in status.message)
        process.send_signal(signal.SIGINT)
        interrupted_at = time.monotonic()
        out, err = process.communicate(timeout=30.0)
        waited_s = time.monotonic() - interrupted_at
    finally:
        if process.poll() is None:
            process.kill()
    assert process.returncode == 130, err
    assert waited_s < 3.0, err
    assert err.strip() == 'placement_operator: compute: interrupted (Ctrl-C) before an ' \
        'answer came' and not out
    # The node finishes its computation on its own and is idle again.
    client.diagnostic_status(planner, timeout_s=90.0,
                             accept=lambda status: status.message.startswith('idle'))
