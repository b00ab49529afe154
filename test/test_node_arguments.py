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

"""placement_node refuses ROS arguments, domain ids, environments rcl refuses: one line, exit 2."""

import subprocess

import pytest
from ros_helpers import isolated_env, REPO_ROOT, ROS_PYTHON

pytestmark = pytest.mark.ros_graph

# They had ended in rclpy.init's RCLError or UnknownROSArgsError traceback (exit 1), or, for a
# domain id above 232, in Fast DDS's port errors.
CASES = [
    (['--ros-args', '-p', 'deployment_file:='],
     "Failed to parse ROS arguments: Couldn't parse parameter override rule: "
     "'-p deployment_file:='", {}),
    (['--ros-args', '-r', 'foo'],
     "Failed to parse ROS arguments: Couldn't parse remap rule: '-r foo'", {}),
    (['--ros-args', '--params-file', '/nonexistent/params.yaml'],
     "Failed to parse ROS arguments: Couldn't parse params file: "
     "'--params-file /nonexistent/params.yaml'", {}),
    (['--ros-args', '--bogus'], "unknown ROS arguments: ['--bogus']", {}),
    ([], "environment variable ROS_DOMAIN_ID '300': must be an integer from 0 to 232",
     {'ROS_DOMAIN_ID': '300'}),
    ([], "environment variable ROS_DOMAIN_ID 'abc': must be an integer from 0 to 232",
     {'ROS_DOMAIN_ID': 'abc'}),
    # rcl reads 010 as octal: the node had come up in domain 8.
    ([], "environment variable ROS_DOMAIN_ID '010': must be an integer from 0 to 232 without "
     'leading zeros (rcl reads 010 as octal: domain 8)', {'ROS_DOMAIN_ID': '010'}),
    # rcl cannot create the node: an RCLError traceback after rclpy's RuntimeWarning, exit 1.
    ([], 'ROS cannot start: error creating node: Unable to resolve peer no-such-host.invalid',
     {'ROS_STATIC_PEERS': 'no-such-host.invalid'}),
]


def test_bad_ros_arguments_and_domain_ids_are_one_line_and_exit_2():
    runs = [subprocess.Popen([ROS_PYTHON, '-m', 'sensor_placement_ros.node', *arguments],
                             env=isolated_env(extra), cwd=REPO_ROOT, stdout=subprocess.PIPE,
                             stderr=subprocess.PIPE, text=True)
            for arguments, _, extra in CASES]
    try:
        outputs = [run.communicate(timeout=60.0) for run in runs]
    finally:
        for run in runs:
            if run.poll() is None:
                run.kill()
    for run, (out, err), (arguments, message, _) in zip(runs, outputs, CASES):
        assert (run.returncode, out, err) == (2, '', f'placement_node: {message}\n'), arguments
