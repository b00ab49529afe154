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
A tiny node for the DDS round-trip test: serves GetAssignment and answers from the request.

Usage: ``python ros_echo_server.py SERVICE_NAME``. Prints ``READY <pid>`` once the service
exists. The response carries ``sensor_ids = [request.header.frame_id, 'pid:<pid>']`` and
``uncertainty = x + 10 y + 100 z`` of the requested position, so the caller can tell that
another process computed it from what was sent.

"""

import os
import sys

import rclpy
from rclpy.executors import SingleThreadedExecutor
from rclpy.node import Node
from sensor_placement_interfaces.srv import GetAssignment
from sensor_placement_ros.shutdown import spin_until_shutdown


class EchoServer(Node):
    """Serves GetAssignment with an answer derived from the request."""

    def __init__(self, service_name: str) -> None:
        super().__init__('sensor_placement_echo_server')
        self._service = self.create_service(GetAssignment, service_name, self._on_request)

    def _on_request(self, request: GetAssignment.Request,
                    response: GetAssignment.Response) -> GetAssignment.Response:
        position = request.position
        response.success = True
        response.result = GetAssignment.Response.RESULT_SUCCESS
        response.message = 'echo'
        response.sensor_ids = [request.header.frame_id, f'pid:{os.getpid()}']
        response.uncertainty = position.x + 10.0 * position.y + 100.0 * position.z
        return response


def main(args=None) -> None:
    """Serve until interrupted."""
    rclpy.init(args=args)
    node = EchoServer(sys.argv[1] if len(sys.argv) > 1 else 'echo_assignment')
    print(f'READY {os.getpid()}', flush=True)
    executor = SingleThreadedExecutor()
    executor.add_node(node)
    try:
        spin_until_shutdown(executor)
    finally:
        node.destroy_node()
        rclpy.try_shutdown()


if __name__ == '__main__':
    main()
