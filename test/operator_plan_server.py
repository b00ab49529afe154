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
A stand-in plan_placement action server for placement_operator's tests.

Usage: ``python operator_plan_server.py NAMESPACE [--late S] [--run S]``.  Each goal says
how the server treats it in its ``header.frame_id`` (the operator's ``--frame-id``), a
dash-separated tag whose words are:

* ``late``: the answer to the goal request comes ``--late`` seconds late (default 2.5);
* ``reject``: the goal is rejected, else accepted;
* ``never``: the goal request is never answered;
* ``stubborn``: a cancel is accepted but the goal runs on;
* ``abort``: the goal ends ABORTED, its result saying success (a server not placement_node);
* ``raise``: the execute callback raises, so that rclpy aborts the goal with an empty result.

An accepted goal runs ``--run`` seconds (default 3) and succeeds (a real node would have
deployed its network), unless a cancel stops it.  The server prints one line per event,
ending in the goal's tag, so that a test can await it: ``plan server: ready``, ``goal request
received: TAG``, ``goal accepted: TAG`` / ``goal rejected: TAG``, ``goal executing: TAG``
(the acceptance has been sent), ``cancel request received: TAG``, ``outcome: canceled: TAG`` /
``outcome: succeeded: TAG`` / ``outcome: aborted: TAG`` / ``outcome: raised: TAG``.

"""

import argparse
import sys
import threading
import time

import rclpy
from rclpy.action import ActionServer, CancelResponse, GoalResponse
from rclpy.callback_groups import ReentrantCallbackGroup
from rclpy.executors import MultiThreadedExecutor
from sensor_placement_interfaces.action import PlanPlacement
from sensor_placement_ros.shutdown import spin_until_shutdown


_PRINTING = threading.Lock()


def say(text: str) -> None:
    """Print one event line (whole: the callbacks run in several threads)."""
    with _PRINTING:
        sys.stdout.write(f'plan server: {text}\n')
        sys.stdout.flush()


def main() -> None:
    """Serve plan_placement in the namespace until interrupted."""
    parser = argparse.ArgumentParser()
    parser.add_argument('namespace')
    parser.add_argument('--late', type=float, default=2.5)
    parser.add_argument('--run', type=float, default=3.0)
    args = parser.parse_args()
    rclpy.init()
    node = rclpy.create_node('placement_node', namespace=args.namespace)
    never = threading.Event()      # never set: what a 'never' goal request waits for

    def on_goal(goal: PlanPlacement.Goal) -> GoalResponse:
        tag = goal.header.frame_id
        say(f'goal request received: {tag}')
        words = tag.split('-')
        if 'never' in words:
            never.wait()
        if 'late' in words:
            time.sleep(args.late)
        if 'reject' in words:
            say(f'goal rejected: {tag}')
            return GoalResponse.REJECT
        say(f'goal accepted: {tag}')
        return GoalResponse.ACCEPT

    def on_cancel(handle) -> CancelResponse:
        say(f'cancel request received: {handle.request.header.frame_id}')
        return CancelResponse.ACCEPT

    def execute(handle) -> PlanPlacement.Result:
        tag = handle.request.header.frame_id
        say(f'goal executing: {tag}')
        result = PlanPlacement.Result()
        end = time.monotonic() + args.run
        while time.monotonic() < end:
            if handle.is_cancel_requested and 'stubborn' not in tag.split('-'):
                handle.canceled()
                say(f'outcome: canceled: {tag}')
                result.result = PlanPlacement.Result.RESULT_CANCELED
                result.message = 'canceled'
                return result
            time.sleep(0.02)
        if 'raise' in tag.split('-'):
            say(f'outcome: raised: {tag}')
            raise RuntimeError('the execute callback failed')
        result.success = True
        result.message = 'deployed'
        if 'abort' in tag.split('-'):
            handle.abort()
            say(f'outcome: aborted: {tag}')
            return result
        handle.succeed()
        say(f'outcome: succeeded: {tag}')
        return result

    # Goals blocked in on_goal ('never', 'late') hold a thread each.
    server = ActionServer(node, PlanPlacement, 'plan_placement', execute_callback=execute,
                          goal_callback=on_goal, cancel_callback=on_cancel,
                          callback_group=ReentrantCallbackGroup())
    executor = MultiThreadedExecutor(num_threads=8)
    executor.add_node(node)
    say('ready')
    try:
        spin_until_shutdown(executor)
    finally:
        server.destroy()
        node.destroy_node()
        rclpy.try_shutdown()


if __name__ == '__main__':
    main()
