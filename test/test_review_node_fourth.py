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
placement_node's fourth review: hostile fields of the requests, answered in the node.

A PlacementNode runs in the test process (its own namespace and context, in the session's
isolated domain) with a surveyed network deployed; its callbacks get the requests a
misbehaving robot or operator could send.
"""

from node_client import in_process_node, localize_request
import numpy as np
import pytest
from rclpy.time import Time
from sensor_placement_interfaces.srv import Localize
from sensor_placement_ros.core.deployment import Deployment
from test_node import bearings_from, evaluation_instance, SIGMA, SURVEYED

pytestmark = pytest.mark.ros_graph

IDS = ['door_left', 'window_right']
ROBOT = (2.5, 7.5)


@pytest.fixture
def node(tmp_path):
    """Return a PlacementNode in /fourth_review with the surveyed network deployed."""
    with in_process_node(str(tmp_path / 'deployment.json'), '/fourth_review') as placement:
        placement._deploy(Deployment.from_placement(
            evaluation_instance(SURVEYED), np.array(list(SURVEYED.values())),
            max_uncertainty=60.0, bearing_stddev_rad=SIGMA, ids=list(SURVEYED)), persist=False)
        yield placement


def _localize(node, sec, nanosec):
    request = localize_request(IDS, bearings_from(SURVEYED, IDS, ROBOT))
    request.header.stamp.sec, request.header.stamp.nanosec = sec, nanosec
    return node._on_localize(request, Localize.Response())


@pytest.mark.parametrize('sec,nanosec', [(-1, 0), (-1, 4294967295), (5, 1_000_000_000),
                                         (0, 4294967295)])
def test_a_stamp_that_is_no_time_is_refused_and_the_network_serves_on(node, sec, nanosec):
    # The pose was stamped with it as sent: (-1 s, 0 ns) is a pose that rclpy's
    # Time.from_msg ('Seconds value must not be negative') and rclcpp::Time refuse, and
    # 4294967295 ns is no builtin_interfaces/Time (nanosec is below 1e9).
    network = node.deployment
    refused = _localize(node, sec, nanosec)
    assert not refused.success
    assert refused.result == Localize.Response.RESULT_INVALID_REQUEST, refused.message
    assert 'header.stamp' in refused.message and f'{sec} s, {nanosec} ns' in refused.message
    assert refused.network_id == network.network_id
    assert node.deployment is network
    fix = _localize(node, 1_700_000_000, 999_999_999)
    assert fix.success, fix.message
    assert Time.from_msg(fix.pose.header.stamp).nanoseconds == 1_700_000_000_999_999_999
    assert fix.pose.pose.pose.position.x == pytest.approx(ROBOT[0], abs=1e-6)
    assert fix.pose.pose.pose.position.y == pytest.approx(ROBOT[1], abs=1e-6)
