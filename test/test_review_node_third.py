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
placement_node's third review: what a computation thread and a deploy swap can see.

The node's executor thread sets parameters and answers queries while a computation runs in
a worker thread and may swap in a new network; these tests run a PlacementNode in the test
process (its own namespace and context, in the session's isolated domain) and drive those
two threads against each other.
"""

import math
import sys
import threading
import time

import pytest
import rclpy
from rclpy.context import Context
from rclpy.parameter import Parameter
from ros_helpers import DOMAIN_ID
from sensor_placement_ros.node import PlacementNode

pytestmark = pytest.mark.ros_graph

#: Two model set-ups, each usable on its own; a mixture of them (gdop without U*) is not.
GDOP = {'model': 'gdop', 'max_uncertainty': 60.0, 'min_angle': 0.3, 'max_distance': 5.0}
CONSTRAINED = {'model': 'constrained', 'max_uncertainty': 0.0, 'min_angle': math.pi / 6.0,
               'max_distance': 8.0}


@pytest.fixture
def node(tmp_path):
    """Return a PlacementNode in /third_review, in a context of its own."""
    context = Context()
    rclpy.init(context=context, domain_id=DOMAIN_ID)
    placement = PlacementNode(context=context, namespace='/third_review', parameter_overrides=[
        Parameter('deployment_file', value=str(tmp_path / 'deployment.json')),
        Parameter('diagnostics_period', value=0.0)])
    try:
        yield placement
    finally:
        placement.destroy_node()
        rclpy.try_shutdown(context=context)


def _setting(defaults):
    return {'model': defaults.model, 'max_uncertainty': defaults.max_uncertainty,
            'min_angle': defaults.min_angle_rad, 'max_distance': defaults.max_distance_m}


def test_a_computation_never_sees_half_of_an_atomic_parameter_set(node):
    # The post-set callback wrote the parameters one by one into the mapping a computation
    # thread reads: a computation starting meanwhile could take model gdop with the old
    # max_uncertainty 0 (a set the node had refused as a whole) and fail, or plan with a
    # mixture nobody configured.
    stop = threading.Event()

    def flip():
        while not stop.is_set():
            for setting in (GDOP, CONSTRAINED):
                result = node.set_parameters_atomically(
                    [Parameter(name, value=value) for name, value in setting.items()])
                assert result.successful, result.reason

    interval = sys.getswitchinterval()
    sys.setswitchinterval(1e-6)         # thread switches between any two bytecodes
    setter = threading.Thread(target=flip, daemon=True)
    setter.start()
    seen = []
    deadline = time.monotonic() + 3.0     # (the old code mixed about 1 read in 200)
    try:
        while time.monotonic() < deadline:
            seen.append(_setting(node._defaults()))
    finally:
        stop.set()
        setter.join(10.0)
        sys.setswitchinterval(interval)
    mixed = [setting for setting in seen if setting not in (GDOP, CONSTRAINED)]
    assert not mixed, f'{len(mixed)} of {len(seen)} reads mixed two sets, e.g. {mixed[0]}'
