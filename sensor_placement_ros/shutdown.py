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
Ctrl-C or failure: what an RCLError from an rclpy wait means.

On SIGINT rclpy shuts its contexts down and raises KeyboardInterrupt in the main thread.
When that exception lands in a destructor (``Exception ignored in Future.__del__``) it is
lost, and the executor's next wait set fails on the shut-down context with an RCLError
("the given context is not valid") instead.  placement_node, placement_operator, the demo
and the tests' client take that error for the shutdown it is; on a context still valid it is
a real failure and is raised.
"""

from rclpy.context import Context
from rclpy.executors import Executor, ExternalShutdownException
from rclpy.impl.implementation_singleton import rclpy_implementation

__all__ = ['is_shutdown_error', 'spin_until_shutdown']


def is_shutdown_error(error: BaseException, context: Context) -> bool:
    """Return True when ``error`` is rclpy's RCLError and ``context`` is shut down."""
    return isinstance(error, rclpy_implementation.RCLError) and not context.ok()


def spin_until_shutdown(executor: Executor) -> None:
    """Spin ``executor`` until Ctrl-C or the shutdown of its context, and return then."""
    try:
        executor.spin()
    except (KeyboardInterrupt, ExternalShutdownException):
        pass
    except rclpy_implementation.RCLError as error:
        if not is_shutdown_error(error, executor.context):
            raise
