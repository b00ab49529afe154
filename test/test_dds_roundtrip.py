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

"""A service call between two processes over real DDS, with this project's interface."""

import os

from geometry_msgs.msg import Point
import pytest
import rclpy
from rclpy.context import Context
from ros_helpers import call_service, DOMAIN_ID, ros_process
from sensor_placement_interfaces.srv import GetAssignment

pytestmark = pytest.mark.ros_graph

SERVER = os.path.join(os.path.dirname(os.path.abspath(__file__)), 'ros_echo_server.py')


@pytest.fixture
def client_node():
    """Yield an rclpy node in a private context, in this session's isolated domain."""
    context = Context()
    rclpy.init(context=context, domain_id=DOMAIN_ID)
    node = rclpy.create_node('dds_roundtrip_client', context=context)
    try:
        yield node
    finally:
        node.destroy_node()
        rclpy.try_shutdown(context=context)


def test_service_call_crosses_processes(client_node):
    service = f'/dds_roundtrip_{os.getpid()}'
    with ros_process([SERVER, service]) as server:
        ready = server.wait_for_line('READY', timeout_s=30.0)
        server_pid = int(ready.split()[1])
        assert server_pid != os.getpid()

        client = client_node.create_client(GetAssignment, service)
        request = GetAssignment.Request()
        request.header.frame_id = 'map'
        request.position = Point(x=1.5, y=-2.0, z=0.25)
        response = call_service(client_node, client, request, timeout_s=30.0)

        assert response.success
        assert response.result == GetAssignment.Response.RESULT_SUCCESS
        assert list(response.sensor_ids) == ['map', f'pid:{server_pid}']
        assert response.uncertainty == pytest.approx(1.5 - 20.0 + 25.0)

        # A second call on the same connection gets its own answer.
        request.position = Point(x=0.0, y=0.0, z=1.0)
        assert call_service(client_node, client, request).uncertainty == pytest.approx(100.0)

        # The server shuts down cleanly on Ctrl-C (spin_until_shutdown, as placement_node).
        assert server.interrupt(timeout_s=15.0) == 0, server.output


def test_isolated_domain_is_not_the_default():
    assert 1 <= DOMAIN_ID <= 101
    assert os.environ['ROS_DOMAIN_ID'] == str(DOMAIN_ID)
    assert os.environ['ROS_AUTOMATIC_DISCOVERY_RANGE'] == 'LOCALHOST'
