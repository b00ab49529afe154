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

from node_client import in_process_node, localize_request
import numpy as np
import pytest
from rclpy.parameter import Parameter
from sensor_placement_interfaces.srv import GetAssignment, Localize
from sensor_placement_ros.core.deployment import Deployment
from test_node import (assignment_request, bearings_from, evaluation_instance, SIGMA,
                       SURVEYED)

pytestmark = pytest.mark.ros_graph

#: Two model set-ups, each usable on its own; a mixture of them (gdop without U*) is not.
GDOP = {'model': 'gdop', 'max_uncertainty': 60.0, 'min_angle': 0.3, 'max_distance': 5.0}
CONSTRAINED = {'model': 'constrained', 'max_uncertainty': 0.0, 'min_angle': math.pi / 6.0,
               'max_distance': 8.0}


@pytest.fixture
def node(tmp_path):
    """Return a PlacementNode in /third_review, in a context of its own."""
    with in_process_node(str(tmp_path / 'deployment.json'), '/third_review') as placement:
        yield placement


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


class _SwappedDuringTheQuery:
    """A deployed network whose query a deploy overtakes: ``after`` is swapped in meanwhile."""

    def __init__(self, node, network, after) -> None:
        self._node, self._network, self._after = node, network, after

    def __getattr__(self, name):
        return getattr(self._network, name)

    def localize(self, *args, **kwargs):
        self._node._deployment = self._after
        return self._network.localize(*args, **kwargs)

    def assign(self, *args, **kwargs):
        self._node._deployment = self._after
        return self._network.assign(*args, **kwargs)


def _survey(names):
    positions = {name: SURVEYED[name] for name in names}
    return Deployment.from_placement(evaluation_instance(positions),
                                     np.array(list(positions.values())), max_uncertainty=60.0,
                                     bearing_stddev_rad=SIGMA, ids=list(positions))


def test_a_refusal_carries_the_id_of_the_network_that_refused_it(node):
    # A refusal took the network_id of whichever network was deployed when it was written,
    # read again after the query: a deploy swapping in another network meanwhile made
    # "unknown sensor 'west_wall'" arrive with the id of a network that has a west_wall.
    old = _survey([name for name in SURVEYED if name != 'west_wall'])
    new = _survey(list(SURVEYED))
    ids = ['door_left', 'west_wall']
    node._deployment = _SwappedDuringTheQuery(node, old, new)
    fix = node._on_localize(localize_request(ids, bearings_from(SURVEYED, ids, (2.5, 2.5))),
                            Localize.Response())
    assert fix.result == Localize.Response.RESULT_UNKNOWN_SENSOR, fix.message
    assert 'west_wall' in fix.message
    assert fix.network_id == old.network_id != new.network_id
    # RESULT_NETWORK_CHANGED names the network it compared with; the id field is that one.
    node._deployment = _SwappedDuringTheQuery(node, old, new)
    request = assignment_request(2.5, 2.5)
    request.network_id = new.network_id
    original = node._check_network

    def check_then_swap(network_id, deployment):
        node._deployment = new
        original(network_id, deployment)

    node._check_network = check_then_swap
    pair = node._on_get_assignment(request, GetAssignment.Response())
    assert pair.result == GetAssignment.Response.RESULT_NETWORK_CHANGED, pair.message
    assert repr(old.network_id) in pair.message
    assert pair.network_id == old.network_id
    # No network deployed when the query came: the refusal names none.
    node._deployment = None
    none = node._on_get_assignment(assignment_request(2.5, 2.5), GetAssignment.Response())
    assert none.result == GetAssignment.Response.RESULT_NO_DEPLOYMENT and none.network_id == ''
