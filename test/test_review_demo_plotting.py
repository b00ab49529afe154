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

import os
import signal
import threading
import time

import pytest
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
        assert time.monotonic() - started < 3.0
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
        assert time.monotonic() - started < 5.0
        with pytest.raises(RuntimeError,
                           match='exited with code -9 before get_assignment answered'):
            graph.call(graph.assign, GetAssignment.Request(), 60.0)
    finally:
        if graph is not None:
            graph.close()
        demo._stop_node(process)
