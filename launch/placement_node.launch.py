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
Start placement_node with the package's parameter file (or yours), optionally namespaced.

    ros2 launch sensor_placement_ros placement_node.launch.py
    ros2 launch sensor_placement_ros placement_node.launch.py namespace:=floor1 \
        params_file:=/path/to/my_floor.yaml use_sim_time:=true log_level:=debug

The shipped ``config/placement_node.yaml`` keys its values with ``/**``, so they apply under
any namespace; a file of your own should do the same (or name ``/<namespace>/placement_node``).
"""

from launch import LaunchDescription
from launch.actions import DeclareLaunchArgument
from launch.substitutions import LaunchConfiguration, PathJoinSubstitution
from launch_ros.actions import Node
from launch_ros.substitutions import FindPackageShare

PACKAGE = 'sensor_placement_ros'


def generate_launch_description() -> LaunchDescription:
    """Return the launch description: four arguments and the node."""
    default_params = PathJoinSubstitution(
        [FindPackageShare(PACKAGE), 'config', 'placement_node.yaml'])
    return LaunchDescription([
        DeclareLaunchArgument(
            'namespace', default_value='',
            description='Namespace of the node, its services and topics (one per floor)'),
        DeclareLaunchArgument(
            'params_file', default_value=default_params,
            description='Parameter file of placement_node (YAML, keyed /** or by node name)'),
        DeclareLaunchArgument(
            'use_sim_time', default_value='false',
            description='Use the /clock topic (simulation, bag replay) instead of the wall clock'),
        DeclareLaunchArgument(
            'log_level', default_value='info',
            description='Logging level: debug, info, warn, error or fatal'),
        Node(
            package=PACKAGE, executable='placement_node', name='placement_node',
            namespace=LaunchConfiguration('namespace'),
            parameters=[LaunchConfiguration('params_file'),
                        {'use_sim_time': LaunchConfiguration('use_sim_time')}],
            ros_arguments=['--log-level', LaunchConfiguration('log_level')],
            output='screen', emulate_tty=True),
    ])
