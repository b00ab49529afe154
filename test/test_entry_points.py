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
The installed commands: Ctrl-C while they import their modules is a quiet end, no traceback.

The real console scripts of the venv run; the Ctrl-C is sent once numpy's (or rclpy's)
extension is loaded (seen in /proc/<pid>/maps), so while the command imports its libraries.
"""

import os
from pathlib import Path
import signal
import subprocess
import sys
import time

import pytest

REPO = Path(__file__).resolve().parents[1]
SCRIPTS = Path(sys.executable).parent


def _interrupt_while_importing(command, library: str, env=None) -> subprocess.CompletedProcess:
    """Run ``command``, send SIGINT once ``library`` is mapped; return the result."""
    process = subprocess.Popen(command, stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                               text=True, cwd=REPO, env=env)
    deadline = time.monotonic() + 60
    try:
        while time.monotonic() < deadline and process.poll() is None:
            try:
                if library in Path(f'/proc/{process.pid}/maps').read_text():
                    break
            except OSError:
                pass
            time.sleep(0.001)
        assert process.poll() is None, f'the command ended before it loaded {library}'
        process.send_signal(signal.SIGINT)
        out, err = process.communicate(timeout=60)
    finally:
        process.kill()
        process.wait()
    return subprocess.CompletedProcess(command, process.returncode, out, err)


@pytest.mark.parametrize('script, args, library, code, lines', [
    # numpy's extension: the command's module is importing (numpy, shapely, the core).
    ('sensor-placement', ['solve', 'config/default_workspace.yaml', '--quiet'],
     '_multiarray_umath', 130, ['sensor-placement: interrupted']),
    ('placement_node', [], '_multiarray_umath', 0, None),
    # rclpy's extension: the operator's main is importing rclpy.  The second line is the
    # operator's own after it, should the imports end before the signal.
    ('placement_operator', ['status'], '_rclpy_pybind11', 130,
     ['placement_operator: interrupted (Ctrl-C)',
      'placement_operator: status: interrupted (Ctrl-C) before an answer came']),
    # libyaml's extension: the operator module's own imports, before its main (a traceback
    # and exit -2 while setup.py named operator:main).
    ('placement_operator', ['status'], '_yaml', 130,
     ['placement_operator: interrupted (Ctrl-C)']),
])
def test_ctrl_c_during_the_imports_ends_the_command_without_a_traceback(
        script, args, library, code, lines, tmp_path):
    # Before: 'Traceback (most recent call last): ... from sensor_placement_ros.cli import
    # main ... KeyboardInterrupt', exit -2 (the same for the node and the operator, in
    # rclpy's modules).
    env = dict(os.environ, ROS_DOMAIN_ID='231', ROS_AUTOMATIC_DISCOVERY_RANGE='LOCALHOST',
               ROS_HOME=str(tmp_path))
    result = _interrupt_while_importing([str(SCRIPTS / script)] + args, library, env)
    assert result.returncode == code, result.stderr
    assert 'Traceback' not in result.stderr and 'KeyboardInterrupt' not in result.stderr
    if lines is not None:
        assert result.stderr.splitlines() in [[line] for line in lines], result.stderr
    assert result.stdout == ''


def test_a_ctrl_c_in_the_imports_gives_the_commands_line_and_code(tmp_path):
    # A module that is interrupted while it loads, as numpy or rclpy may be.
    (tmp_path / 'interrupted_module.py').write_text(
        'import os, signal, time\n'
        'os.kill(os.getpid(), signal.SIGINT)\n'
        'time.sleep(30)\n'
        'def main():\n'
        '    return 0\n', encoding='utf-8')
    program = ('import signal, sys\n'
               'from sensor_placement_ros import entry_points\n'
               'code = entry_points._run("interrupted_module", "demo: interrupted", 130)\n'
               'assert signal.getsignal(signal.SIGINT) is signal.default_int_handler\n'
               'sys.exit(code)\n')
    env = dict(os.environ, PYTHONPATH=os.pathsep.join([str(tmp_path), str(REPO)]))
    started = time.monotonic()
    result = subprocess.run([sys.executable, '-c', program], capture_output=True, text=True,
                            timeout=60, env=env)
    assert result.returncode == 130 and result.stderr == 'demo: interrupted\n', result.stderr
    assert time.monotonic() - started < 25      # not after the module's 30 s sleep
