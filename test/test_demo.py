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
Tests of the demo: its robot path and statistics by hand, and the whole demo end to end.

The end-to-end test runs ``python -m sensor_placement_ros.demo --quick`` as ``make demo``
would (a real placement_node process, DDS on localhost in this session's domain) and checks
what it prints and writes, and that it leaves no process behind.
"""

import csv
import math
import os
from pathlib import Path
import re
import subprocess
import sys

import matplotlib.colors
import matplotlib.image
import numpy as np
import pytest
import ros_helpers
from sensor_placement_ros import demo, plotting
from sensor_placement_ros.core.instance import load_instance, make_instance
from sensor_placement_ros.core.visibility import segments_in_free_space
import shapely
import yaml

REPO = Path(__file__).resolve().parents[1]
DEFAULT_WORKSPACE = REPO / 'config' / 'default_workspace.yaml'
STEPS = 6

# The rooms of config/default_workspace.yaml: (min_x, min_y, max_x, max_y) [m].
ROOMS = {'lab': (0.0, 0.0, 7.9, 5.9), 'office': (0.0, 6.1, 7.9, 12.0),
         'storage': (8.1, 0.0, 13.9, 5.9), 'workshop': (14.1, 0.0, 20.0, 5.9),
         'hall': (8.1, 6.1, 20.0, 12.0)}


def test_sigma_probabilities_are_the_chi_square_2_values():
    # P(chi2_2 <= k^2) = 1 - exp(-k^2 / 2).
    assert demo.SIGMA_PROBABILITIES == pytest.approx((0.393469, 0.864665, 0.988891), abs=1e-6)


def test_nees_and_summary_by_hand():
    covariance = np.diag([1.0, 4.0])     # sigma_x = 1 m, sigma_y = 2 m
    errors = np.array([[1.0, 0.0], [0.0, 2.0], [3.0, 0.0], [0.5, 1.0]])
    # NEES: 1/1, 4/4, 9/1, 0.25 + 1/4 = 0.5.
    assert [demo.nees(e, covariance) for e in errors] == pytest.approx([1.0, 1.0, 9.0, 0.5])
    summary = demo.summarize(errors, np.repeat(covariance[None], 4, axis=0))
    assert summary['count'] == 4
    # Squared errors 1, 4, 9, 1.25: RMS = sqrt(15.25 / 4).
    assert summary['rms_error_m'] == pytest.approx(math.sqrt(15.25 / 4))
    assert summary['max_error_m'] == pytest.approx(3.0)
    assert summary['predicted_rms_m'] == pytest.approx(math.sqrt(5.0))
    assert summary['mean_rms_radius_m'] == pytest.approx(math.sqrt(5.0))
    assert summary['mean_mahalanobis'] == pytest.approx((1.0 + 1.0 + 3.0 + math.sqrt(0.5)) / 4)
    assert summary['mean_nees'] == pytest.approx(11.5 / 4)
    assert summary['within_1_sigma'] == pytest.approx(0.75)
    assert summary['within_2_sigma'] == pytest.approx(0.75)
    assert summary['within_3_sigma'] == pytest.approx(1.0)
    assert demo.summarize(np.zeros((0, 2)), np.zeros((0, 2, 2))) == {'count': 0}


def _wall_distance(instance, geometry) -> np.ndarray:
    """Return the distance [m] from each geometry to the nearest obstacle or outer wall."""
    walls = shapely.union_all([instance.workspace.boundary.exterior,
                               *[obstacle.exterior for obstacle in instance.workspace.obstacles]])
    return shapely.distance(walls, geometry)


def test_robot_path_tours_every_room_without_crossing_a_wall():
    instance = load_instance(DEFAULT_WORKSPACE)
    route = demo.robot_path(instance, 600)
    assert route.shape == (600, 2)
    assert np.all(instance.workspace.contains(route))
    assert np.all(segments_in_free_space(instance.workspace, route[:-1], route[1:]))
    for name, (min_x, min_y, max_x, max_y) in ROOMS.items():
        inside = ((route[:, 0] > min_x) & (route[:, 0] < max_x)
                  & (route[:, 1] > min_y) & (route[:, 1] < max_y))
        assert inside.any(), name
    # Steps are equally spaced along the same tour.
    steps = demo.robot_path(instance, 25)
    gaps = np.hypot(*np.diff(route, axis=0).T)
    assert gaps.max() < 1.5 * np.median(gaps[gaps > 0])
    assert np.allclose(steps[0], route[0]) and np.allclose(steps[-1], route[-1])
    # At least 0.4 m from every wall: the 600 steps, and the whole drawn tour between its
    # vertices (it had held at the grid nodes only: a line 0.1 m from the door jamb x = 7.9).
    assert _wall_distance(instance, shapely.points(route)).min() >= 0.4
    assert _wall_distance(instance, shapely.points(steps)).min() >= 0.4
    tour = demo.robot_tour(instance)
    assert _wall_distance(instance, shapely.LineString(tour)) >= 0.4
    np.testing.assert_allclose(demo.resample(tour, 600), route)


def test_robot_path_links_grid_neighbours_only():
    # Each grid node is linked to its 8 neighbours at most, by a segment 0.4 m from the
    # walls; the old all-pairs offsets were N x N (4,004 nodes: 413 MiB).
    instance = load_instance(DEFAULT_WORKSPACE)
    inner = demo._inner_free_space(instance.workspace, 0.4)
    nodes, heads, tails, lengths = demo._lattice_graph(inner, 0.2)
    assert 4000 < len(nodes) <= 6000
    degree = np.bincount(np.concatenate([heads, tails]), minlength=len(nodes))
    assert degree.max() == 8
    step = nodes[tails] - nodes[heads]
    np.testing.assert_allclose(np.hypot(step[:, 0], step[:, 1]), lengths)
    assert set(np.round(lengths / 0.2, 6).tolist()) == {1.0, round(math.sqrt(2.0), 6)}
    segments = shapely.linestrings(np.stack([nodes[heads], nodes[tails]], axis=1))
    assert _wall_distance(instance, segments).min() >= 0.4


@pytest.mark.parametrize('quanta', [0.3, 0.7, 1.0, 1.2, 1.45, 1.49, 2.4, 2.49, 3.3])
def test_the_shrunk_free_space_keeps_the_clearance_at_every_corner(quanta):
    # GEOS rounds a corner's arc to the nearest whole number of segments of pi / 32, so one
    # segment spans up to 1.5 of them: its chord cuts deeper than a pi / 32 chord (an obstacle
    # corner whose arc is 1.45 x pi / 32 had left 0.3994 m where 0.4 m was promised).
    turn = quanta * math.pi / 32.0
    dip = 2.0 * math.tan(turn / 2.0)       # the corner at (4, 4 - dip) turns the wall by turn
    obstacle = [[2.0, 4.0], [4.0, 4.0 - dip], [6.0, 4.0], [6.0, 5.0], [2.0, 5.0]]
    instance = make_instance([[0.0, 0.0], [8.0, 0.0], [8.0, 8.0], [0.0, 8.0]], [obstacle],
                             target_spacing_m=1.0, candidate_spacing_m=2.0, model='gdop',
                             max_uncertainty=1e9)
    inner = demo._inner_free_space(instance.workspace, 0.4)
    assert shapely.distance(shapely.Polygon(obstacle), inner) >= 0.4 - 1e-12


def test_robot_path_memory_stays_small_on_a_large_floor():
    import tracemalloc
    # 60 m x 60 m at 1 m: 3,600 targets.  All pairs would take 3,600^2 x 24 bytes (311 MB).
    instance = make_instance([[0.0, 0.0], [60.0, 0.0], [60.0, 60.0], [0.0, 60.0]],
                             target_spacing_m=1.0, candidate_spacing_m=30.0, model='gdop',
                             max_uncertainty=1e9)
    tracemalloc.start()
    try:
        route = demo.robot_path(instance, 40)
        peak = tracemalloc.get_traced_memory()[1]
    finally:
        tracemalloc.stop()
    assert peak < 150 * 2 ** 20
    assert route.shape == (40, 2)
    assert _wall_distance(instance, shapely.points(route)).min() >= 0.4


def test_graph_components_by_hooking():
    # Two paths 0-1-2-3 and 5-6, an isolated node 4, and a long chain that needs jumping.
    label = plotting.connected_components(7, np.array([2, 1, 0, 5]), np.array([3, 2, 1, 6]))
    assert label.tolist() == [0, 0, 0, 0, 4, 5, 5]
    chain = np.arange(999)
    label = plotting.connected_components(1000, chain[::-1] + 1, chain[::-1])
    assert np.all(label == 0)


def _processes_in_group(group: int) -> list:
    members = []
    for entry in os.listdir('/proc'):
        if not entry.isdigit():
            continue
        try:
            with open(f'/proc/{entry}/stat', encoding='utf-8') as stream:
                fields = stream.read().rsplit(')', 1)[1].split()
        except OSError:
            continue
        if int(fields[2]) == group and fields[0] != 'Z':
            members.append(int(entry))
    return members


@pytest.mark.ros_graph
def test_demo_end_to_end_quick(tmp_path):
    output = tmp_path / 'demo_output'
    process = subprocess.run(
        [sys.executable, '-m', 'sensor_placement_ros.demo', '--quick', '--steps', str(STEPS),
         '--output', str(output), '--domain-id', str(ros_helpers.DOMAIN_ID)],
        capture_output=True, text=True, timeout=900, cwd=REPO, env=ros_helpers.isolated_env())
    out = process.stdout
    assert process.returncode == 0, out + process.stderr
    assert 'Traceback' not in out + process.stderr

    # The node ran in its own process group and nothing of it is left.
    pid = int(re.search(r'node pid (\d+)', out).group(1))
    assert _processes_in_group(pid) == []
    assert re.search(r'placement_node stopped \(exit code -?\d+\)', out)

    # The computed network, as echo prints it.
    computed = re.search(r'(\d+) cameras, lower bound (\d+), worst-case U on the targets '
                         r'[0-9.e+]+ m\^2, solve time [0-9.]+ s', out)
    num_sensors, lower_bound = int(computed.group(1)), int(computed.group(2))
    assert 2 <= lower_bound <= num_sensors
    echo = out.split('as `ros2 topic echo --full-length /deployed_sensors` shows it:\n',
                     1)[1]
    echo = echo.split('\n---\n', 1)[0]
    network = yaml.safe_load(echo)
    assert list(network) == ['header', 'sensors', 'model', 'max_uncertainty', 'network_id']
    assert len(network['network_id']) == 16
    assert network['header']['frame_id'] == 'map'
    assert network['model'] == 'constrained'
    assert [s['id'] for s in network['sensors']] == [f'cam_{k:02d}' for k in range(num_sensors)]
    assert all(s['bearing_stddev'] > 0.0 and set(s['position']) == {'x', 'y', 'z'}
               for s in network['sensors'])
    assert (output / 'deployed_sensors.yaml').read_text() == echo + '\n---\n'

    # The table: one row per step, fixes close to the truth, sigma and NEES reported.
    with open(output / 'localization.csv', newline='', encoding='utf-8') as stream:
        rows = list(csv.DictReader(stream))
    assert [int(r['step']) for r in rows] == list(range(STEPS))
    located = [r for r in rows if r['fix_x_m']]
    assert len(located) >= STEPS // 2
    for row in located:
        true = np.array([float(row['true_x_m']), float(row['true_y_m'])])
        fix = np.array([float(row['fix_x_m']), float(row['fix_y_m'])])
        assert float(row['error_m']) == pytest.approx(float(np.hypot(*(fix - true))))
        assert 0.0 < float(row['rms_radius_m']) < 1.0
        assert float(row['mahalanobis']) == pytest.approx(math.sqrt(float(row['nees'])))
        assert float(row['error_m']) < 1.0
        assert math.isfinite(float(row['nees'])) and float(row['nees']) >= 0.0
        assert len(row['pair'].split(' + ')) == 2
    assert f'Localized {len(located)} of {STEPS} steps.' in out
    for line in ('RMS position error', 'mean RMS radius, sqrt(trace Sigma)', 'within 1 sigma',
                 'within 2 sigma', 'within 3 sigma', 'mean NEES',
                 'mean sqrt(NEES), error in sigmas (expected 1.25)'):
        assert line in out
    assert '1-sigma' not in out
    header = next(line for line in out.splitlines() if line.startswith('step '))
    assert header.split()[-4:] == ['NEES', 'sqrt(NEES)', 'U', '[m^2]']   # constrained
    assert 'RMS radius [m]' in header

    # The picture.
    picture = output / 'demo_placement.png'
    content = picture.read_bytes()
    assert content[:8] == b'\x89PNG\r\n\x1a\n' and len(content) > 20_000
    # The robot's tour is drawn: pixels of the path colour (no other artist is orange).
    pixels = matplotlib.image.imread(picture)[..., :3]
    orange = np.all(np.abs(pixels - matplotlib.colors.to_rgb(plotting._PATH_COLOUR)) < 0.06,
                    axis=-1)
    assert orange.sum() > 300
    assert (output / 'placement_node.log').is_file()


def test_demo_rejects_a_missing_workspace(tmp_path):
    process = subprocess.run(
        [sys.executable, '-m', 'sensor_placement_ros.demo', '--workspace',
         str(tmp_path / 'none.yaml'), '--output', str(tmp_path / 'out')],
        capture_output=True, text=True, timeout=120, cwd=REPO, env=ros_helpers.isolated_env())
    assert process.returncode != 0
    assert process.stderr.strip().startswith('demo: error: cannot read workspace')
    assert len(process.stderr.strip().splitlines()) == 1


@pytest.mark.ros_graph
def test_ctrl_c_that_rclpy_lost_is_reported_as_an_interrupt_and_a_real_rcl_error_as_an_error(
        tmp_path, monkeypatch, capsys):
    """
    Ctrl-C can shut the demo's context down mid-wait and lose its KeyboardInterrupt.

    The wait then fails with an RCLError on the shut-down context (see shutdown.py): the demo
    says 'interrupted' and exits 130, as for a Ctrl-C it saw, and stops the node it started.
    The same RCLError on a valid context is an error (exit 1).
    """
    from node_client import lose_ctrl_c
    from rclpy.impl.implementation_singleton import rclpy_implementation
    for name in ('ROS_DOMAIN_ID', 'ROS_AUTOMATIC_DISCOVERY_RANGE', 'ROS_HOME', 'ROS_LOG_DIR',
                 'PYTHONUNBUFFERED', 'MPLCONFIGDIR'):
        monkeypatch.setenv(name, os.environ.get(name, ''))   # restored after the test
    for name in ('ROS_LOCALHOST_ONLY', 'ROS_STATIC_PEERS', 'ROS_DISCOVERY_SERVER'):
        monkeypatch.delenv(name, raising=False)
    started = []
    start_node = demo._start_node

    def recording_start(work_dir, log_path):
        started.append(start_node(work_dir, log_path))
        return started[-1]

    def interrupted(graph, timeout_s):
        lose_ctrl_c(graph.context)

    def failing(graph, timeout_s):
        raise rclpy_implementation.RCLError('failed to create a client')

    monkeypatch.setattr(demo, '_start_node', recording_start)
    arguments = ['--quick', '--output', str(tmp_path / 'out'), '--domain-id',
                 str(ros_helpers.DOMAIN_ID)]
    monkeypatch.setattr(demo._Graph, 'wait_for_services', interrupted)
    assert demo.main(arguments) == 130
    assert capsys.readouterr().err == 'demo: interrupted; the node was stopped\n'
    monkeypatch.setattr(demo._Graph, 'wait_for_services', failing)
    assert demo.main(arguments) == 1
    assert capsys.readouterr().err == 'demo: error: failed to create a client\n'
    assert len(started) == 2 and all(process.poll() is not None for process in started)
    assert all(_processes_in_group(process.pid) == [] for process in started)


# ----------------------------------------------------------------------------- bad arguments

@pytest.fixture
def no_node(monkeypatch):
    """Keep the demo from starting a node; restore what _isolate changes in os.environ."""
    for name in ('ROS_DOMAIN_ID', 'ROS_AUTOMATIC_DISCOVERY_RANGE', 'ROS_HOME', 'ROS_LOG_DIR',
                 'PYTHONUNBUFFERED', 'MPLCONFIGDIR', 'ROS_LOCALHOST_ONLY', 'ROS_STATIC_PEERS',
                 'ROS_DISCOVERY_SERVER'):
        if name in os.environ:
            monkeypatch.setenv(name, os.environ[name])
        else:
            monkeypatch.delenv(name, raising=False)
    domains = []

    def refuse(work_dir, log_path):
        domains.append(os.environ.get('ROS_DOMAIN_ID'))
        raise RuntimeError('no node in this test')

    monkeypatch.setattr(demo, '_start_node', refuse)
    return domains


def _one_line_error(capsys, *names) -> str:
    captured = capsys.readouterr()
    lines = captured.err.strip().splitlines()
    assert len(lines) == 1, captured.err
    assert 'Traceback' not in captured.err
    for name in names:
        assert name in lines[0], lines[0]
    return lines[0]


@pytest.mark.parametrize('arguments, names', [
    (['--time-limit', 'inf'], ['--time-limit', 'inf']),
    (['--time-limit', 'nan'], ['--time-limit', 'nan']),
    (['--time-limit', '0'], ['--time-limit']),
    (['--time-limit', '-5'], ['--time-limit']),
    (['--time-limit', '86401'], ['--time-limit', '86400']),
    (['--steps', 'abc'], ['--steps', 'abc']),
    (['--steps', '1'], ['--steps', 'from 2 to 100000']),
    # Unbounded, 10^10 steps had planned the network, then died in a MemoryError traceback.
    (['--steps', '100001'], ['--steps', '100001', 'from 2 to 100000']),
    (['--steps', '10000000000'], ['--steps', '10000000000']),
    (['--seed', '-1'], ['--seed', '-1']),
    (['--seed', '1.5'], ['--seed']),
    (['--domain-id', '300'], ['--domain-id', '300', '101']),
    (['--domain-id', '-1'], ['--domain-id', '-1']),
    (['--domain-id', 'x'], ['--domain-id']),
    (['--algorithm', 'fastest'], ['--algorithm', 'fastest', 'exact']),
])
def test_bad_arguments_are_one_line_before_anything_runs(arguments, names, tmp_path, capsys,
                                                         no_node):
    with pytest.raises(SystemExit) as stopped:
        demo.main(arguments + ['--output', str(tmp_path / 'out')])
    assert stopped.value.code == 2
    _one_line_error(capsys, *names)
    assert no_node == [] and not (tmp_path / 'out').exists()


@pytest.mark.parametrize('value', ['[1]', 'true', '-1', '.inf', '{a: 1}'])
def test_quick_validates_the_workspace_file_before_coarsening_it(value, tmp_path, capsys,
                                                                 no_node):
    text = DEFAULT_WORKSPACE.read_text(encoding='utf-8')
    text = re.sub(r'(?m)^target_spacing:.*$', f'target_spacing: {value}', text)
    workspace = tmp_path / 'bad.yaml'
    workspace.write_text(text, encoding='utf-8')
    assert demo.main(['--quick', '--workspace', str(workspace), '--output',
                      str(tmp_path / 'out')]) == 1
    assert _one_line_error(capsys, 'target_spacing').startswith('demo: error: ')
    assert no_node == []


@pytest.mark.parametrize('quick', [False, True])
@pytest.mark.parametrize('line, name', [('max_uncertainty: 5', 'max_uncertainty'),
                                        ('target_spacing: true', 'target_spacing')])
def test_a_workspace_file_the_cli_refuses_is_refused(quick, line, name, tmp_path, capsys,
                                                     no_node):
    # A key given twice (the last one had won: a plain YAML load) is refused, as
    # sensor-placement and the operator refuse it; so is a boolean for a number (as before).
    text = DEFAULT_WORKSPACE.read_text(encoding='utf-8')
    if name == 'max_uncertainty':
        text += f'\n{line}\n'      # the file sets max_uncertainty: 0.0 already
    else:
        text = re.sub(r'(?m)^target_spacing:.*$', line, text)
    workspace = tmp_path / 'bad.yaml'
    workspace.write_text(text, encoding='utf-8')
    assert demo.main((['--quick'] if quick else []) + [
        '--workspace', str(workspace), '--output', str(tmp_path / 'out')]) == 1
    assert _one_line_error(capsys, name).startswith('demo: error: ')
    assert no_node == []


def test_quick_coarsens_a_valid_workspace_file():
    data = demo._load_workspace(DEFAULT_WORKSPACE, quick=True)
    assert (data['target_spacing'], data['candidate_spacing']) == (2.0, 3.0)
    data = demo._load_workspace(DEFAULT_WORKSPACE, quick=False)
    assert (data['target_spacing'], data['candidate_spacing']) == (1.0, 2.5)


@pytest.mark.parametrize('value', ['300', '-1', 'abc', '1.5'])
def test_a_bad_ros_domain_id_in_the_environment_is_one_line(value, monkeypatch, tmp_path,
                                                            capsys, no_node):
    monkeypatch.setenv('ROS_DOMAIN_ID', value)
    with pytest.raises(SystemExit) as stopped:
        demo.main(['--output', str(tmp_path / 'out')])
    assert stopped.value.code == 2
    _one_line_error(capsys, 'ROS_DOMAIN_ID', value)
    assert no_node == []


def test_the_domain_defaults_to_ros_domain_id_and_the_option_overrides_it(
        monkeypatch, tmp_path, capsys, no_node):
    exported = 2 + (os.getpid() + 7) % 90          # never the fallback 1 + pid % 100
    assert exported != 1 + os.getpid() % 100
    monkeypatch.setenv('ROS_DOMAIN_ID', str(exported))
    assert demo.main(['--output', str(tmp_path / 'out')]) == 1     # the refusing _start_node
    assert no_node == [str(exported)]
    assert f'ROS_DOMAIN_ID={exported},' in capsys.readouterr().out
    assert demo.main(['--output', str(tmp_path / 'out'), '--domain-id', '0']) == 1
    assert no_node[-1] == '0'
    monkeypatch.setenv('ROS_DOMAIN_ID', '')                  # empty: unset, as for rcl
    assert demo.main(['--output', str(tmp_path / 'out')]) == 1
    assert no_node[-1] == str(1 + os.getpid() % 100)
