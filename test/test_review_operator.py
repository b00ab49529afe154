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
placement_operator as found in the field review: options where a user puts them, foreign servers.

Each test runs the operator as a user does (a separate process) in a namespace where no
placement_node runs, or against a stand-in of the wrong type.
"""

import subprocess

import pytest
from ros_helpers import isolated_env, REPO_ROOT, ROS_PYTHON

pytestmark = pytest.mark.ros_graph


def operator(*args, timeout_s=60.0):
    """Run ``placement_operator ARGS``; return the CompletedProcess."""
    return subprocess.run([ROS_PYTHON, '-m', 'sensor_placement_ros.operator', *args],
                          env=isolated_env(), cwd=REPO_ROOT, capture_output=True, text=True,
                          timeout=timeout_s)


@pytest.mark.parametrize('args, line', [
    # (the module docstring's own example; it was 'unrecognized arguments: --timeout 1.5')
    (['echo', '--once', '--timeout', '1.5', '--namespace', 'nowhere'],
     'no message on /nowhere/deployed_sensors within 1.5 s (is a network deployed?)'),
    (['--timeout', '30', 'assign', '1', '2', '--timeout', '0.5', '--namespace', 'nowhere'],
     'service /nowhere/get_assignment is not available after 0.5 s (is placement_node '
     'running, in this ROS_DOMAIN_ID and namespace?)'),
    (['--namespace', 'nowhere', 'status', '--timeout', '1', '--node-name', 'other'],
     'no status of nowhere/other on /diagnostics within 1 s (is placement_node running, with '
     'diagnostics_period > 0?)'),
])
def test_the_common_options_work_after_the_command_too(args, line):
    run = operator(*args)
    assert (run.returncode, run.stdout) == (3, '')
    assert run.stderr == f'placement_operator: {line}\n'
