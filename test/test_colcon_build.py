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
Both packages build with colcon in a temporary workspace, with the venv's ROS as underlay.

This is what a user with a ROS 2 Jazzy install does (``colcon build --base-paths .
interfaces``); here the underlay is the project's ``.venv``, laid out like a ROS prefix by
the ROS wheels (``<prefix>/share/<pkg>/cmake``, ``<prefix>/lib``, the ament index in
``<prefix>/share/ament_index``). The result is then imported in a fresh process from the
colcon install space, not from the venv.

"""

import json
import os
import subprocess
import sys
import sysconfig
import textwrap

import pytest

REPO_ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
UNDERLAY = sys.prefix
PACKAGES = ('sensor_placement_interfaces', 'sensor_placement_ros')
SITE_SUFFIX = os.path.relpath(sysconfig.get_paths()['purelib'], sys.prefix)

pytestmark = [pytest.mark.colcon, pytest.mark.timeout(900)]


def _underlay_env(workspace: str) -> dict:
    """Return an environment like a shell that sourced the underlay's setup script."""
    env = dict(os.environ)
    for name in ('COLCON_PREFIX_PATH', 'PYTHONPATH', 'COLCON_DEFAULTS_FILE'):
        env.pop(name, None)
    env.update({
        'AMENT_PREFIX_PATH': UNDERLAY,
        'CMAKE_PREFIX_PATH': UNDERLAY,
        'VIRTUAL_ENV': UNDERLAY,
        'PATH': os.path.join(UNDERLAY, 'bin') + os.pathsep + env.get('PATH', ''),
        'COLCON_HOME': os.path.join(workspace, 'colcon_home'),
        'COLCON_LOG_LEVEL': 'warning',
    })
    return env


def _overlay_env(env: dict, install: str) -> dict:
    """Return ``env`` with the merged install space ``install`` sourced on top."""
    env = dict(env)
    env['AMENT_PREFIX_PATH'] = install + os.pathsep + env['AMENT_PREFIX_PATH']
    env['CMAKE_PREFIX_PATH'] = install + os.pathsep + env['CMAKE_PREFIX_PATH']
    env['PYTHONPATH'] = os.path.join(install, SITE_SUFFIX)
    env['LD_LIBRARY_PATH'] = os.pathsep.join(
        part for part in (os.path.join(install, 'lib'), env.get('LD_LIBRARY_PATH')) if part)
    return env


# Runs in the overlay: reports where everything came from, as JSON on the last line.
PROBE = textwrap.dedent("""
    import importlib.metadata
    import json

    from ament_index_python.packages import get_package_prefix
    from rclpy.serialization import deserialize_message, serialize_message
    import sensor_placement_interfaces.srv as srv
    import sensor_placement_ros

    request = srv.ComputePlacement.Request(model='gdop', max_uncertainty=2.0)
    request.header.frame_id = 'map'
    restored = deserialize_message(serialize_message(request), srv.ComputePlacement.Request)
    with open('/proc/self/maps') as maps:
        libraries = sorted({line.split()[-1] for line in maps
                            if 'libsensor_placement_interfaces__' in line})
    distribution = importlib.metadata.distribution('sensor_placement_ros')
    print(json.dumps({
        'interfaces_file': srv.__file__,
        'package_file': sensor_placement_ros.__file__,
        'round_trip': restored == request,
        'constant': srv.ComputePlacement.Response.RESULT_DEPLOY_FAILED,
        'libraries': libraries,
        'prefixes': {name: get_package_prefix(name)
                     for name in ('sensor_placement_interfaces', 'sensor_placement_ros')},
        'entry_points': sorted(f'{e.name} = {e.value}' for e in distribution.entry_points
                               if e.group == 'console_scripts'),
        'distribution_files': str(distribution.locate_file('')),
    }))
""")


@pytest.fixture(scope='module')
def colcon_install(tmp_path_factory):
    """Build both packages with colcon once; return (install space, environment)."""
    workspace = str(tmp_path_factory.mktemp('colcon_ws'))
    build, install, log = (os.path.join(workspace, name) for name in ('build', 'install', 'log'))
    env = _underlay_env(workspace)
    command = [
        sys.executable, os.path.join(UNDERLAY, 'bin', 'colcon'), '--log-base', log,
        'build', '--base-paths', REPO_ROOT, os.path.join(REPO_ROOT, 'interfaces'),
        '--build-base', build, '--install-base', install, '--merge-install',
        '--event-handlers', 'console_cohesion+', 'summary+',
        '--cmake-args', '-DBUILD_TESTING=OFF', f'-DPython3_EXECUTABLE={sys.executable}',
    ]
    result = subprocess.run(command, cwd=workspace, env=env, stdin=subprocess.DEVNULL,
                            stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True,
                            timeout=850)
    assert result.returncode == 0, f'colcon build failed:\n{result.stdout[-20000:]}'
    return install, _overlay_env(env, install), result.stdout


def test_in_a_workspace_the_readmes_base_paths_find_both_packages(tmp_path):
    # README: with the repository at src/sensor_placement_ros, `colcon build --base-paths src
    # src/sensor_placement_ros/interfaces`; src alone finds only the root package.
    source = tmp_path / 'src'
    source.mkdir()
    os.symlink(REPO_ROOT, source / 'sensor_placement_ros')
    env = _underlay_env(str(tmp_path))

    def listed(*paths):
        result = subprocess.run(
            [sys.executable, os.path.join(UNDERLAY, 'bin', 'colcon'), 'list', '--names-only',
             '--base-paths', *paths], cwd=str(tmp_path), env=env, stdin=subprocess.DEVNULL,
            stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True, timeout=120)
        assert result.returncode == 0, result.stdout
        return sorted(result.stdout.split())

    assert listed('src', 'src/sensor_placement_ros/interfaces') == sorted(PACKAGES)
    assert listed('src') == ['sensor_placement_ros']


def test_colcon_finds_and_builds_both_packages(colcon_install):
    install, _, output = colcon_install
    assert 'Summary: 2 packages finished' in output, output
    for package in PACKAGES:
        marker = os.path.join(install, 'share', 'ament_index', 'resource_index', 'packages',
                              package)
        assert os.path.isfile(marker), marker
        assert os.path.isfile(os.path.join(install, 'share', package, 'package.xml'))


def test_overlay_imports_from_the_install_space(colcon_install, tmp_path):
    install, env, _ = colcon_install
    result = subprocess.run(
        [sys.executable, '-c', PROBE], cwd=str(tmp_path), env=env, stdin=subprocess.DEVNULL,
        stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True, timeout=120)
    assert result.returncode == 0, result.stdout
    report = json.loads(result.stdout.strip().splitlines()[-1])

    site = os.path.join(install, SITE_SUFFIX)
    assert report['interfaces_file'].startswith(site + os.sep), report
    assert report['package_file'].startswith(site + os.sep), report
    assert report['round_trip'] is True
    assert report['constant'] == 7
    # The generated C libraries that were loaded are the ones colcon built.
    assert report['libraries'], report
    assert all(path.startswith(os.path.join(install, 'lib') + os.sep)
               for path in report['libraries']), report
    assert report['prefixes'] == {name: install for name in PACKAGES}, report
    assert report['entry_points'] == [
        'placement_node = sensor_placement_ros.entry_points:node',
        'placement_operator = sensor_placement_ros.entry_points:operator',
        'sensor-placement = sensor_placement_ros.entry_points:cli',
    ], report
    assert report['distribution_files'].startswith(site), report


def test_console_scripts_are_where_ros2_run_looks(colcon_install):
    install, _, _ = colcon_install
    for script in ('placement_node', 'placement_operator', 'sensor-placement'):
        path = os.path.join(install, 'lib', 'sensor_placement_ros', script)
        assert os.path.isfile(path) and os.access(path, os.X_OK), path


@pytest.mark.parametrize('directory', ['config', 'launch'])
def test_config_and_launch_files_are_installed(colcon_install, directory):
    install, _, _ = colcon_install
    source = sorted(name for name in os.listdir(os.path.join(REPO_ROOT, directory))
                    if not name.startswith('.'))
    installed_dir = os.path.join(install, 'share', 'sensor_placement_ros', directory)
    installed = sorted(os.listdir(installed_dir)) if os.path.isdir(installed_dir) else []
    assert source and installed == source
