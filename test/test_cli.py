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
Tests of the ``sensor-placement`` command: exit codes, the JSON schema, the PNG, evaluate, deploy.

Most calls run :func:`sensor_placement_ros.cli.main` in-process; a few run the real
``python -m sensor_placement_ros.cli`` to see the process's exit code and its stderr.
"""

import importlib.metadata
import json
import math
from pathlib import Path
import signal
import subprocess
import sys

from hypothesis import given, HealthCheck, settings
from hypothesis import strategies as st
import numpy as np
import pytest
from sensor_placement_ros import cli, entry_points
from sensor_placement_ros.conversions import message_to_yaml
from sensor_placement_ros.core.coverage import check_placement
from sensor_placement_ros.core.deployment import load_deployment
from sensor_placement_ros.core.errors import SensorPlacementError
from sensor_placement_ros.core.instance import load_instance
from sensor_placement_ros.core.naming import sensor_id
import yaml

REPO = Path(__file__).resolve().parents[1]
DEFAULT_WORKSPACE = REPO / 'config' / 'default_workspace.yaml'
PNG_SIGNATURE = b'\x89PNG\r\n\x1a\n'


def _shipped_instances() -> list:
    """Return every YAML file in config/ that is an instance file (has a boundary)."""
    paths = []
    for path in sorted((REPO / 'config').glob('*.yaml')):
        data = yaml.safe_load(path.read_text(encoding='utf-8'))
        if isinstance(data, dict) and 'boundary' in data:
            paths.append(path)
    return paths


SHIPPED = _shipped_instances()


def _run(capsys, *args) -> tuple:
    """Run the CLI in-process; return (exit code, stdout, stderr)."""
    code = cli.main([str(a) for a in args])
    captured = capsys.readouterr()
    return code, captured.out, captured.err


def _write(path: Path, data) -> Path:
    path.write_text(yaml.safe_dump(data) if path.suffix != '.json' else json.dumps(data),
                    encoding='utf-8')
    return path


def _assert_one_error_line(stderr: str, *fragments: str) -> None:
    lines = stderr.strip().splitlines()
    assert len(lines) == 1, stderr
    assert lines[0].startswith('sensor-placement: error: ')
    assert 'Traceback' not in stderr
    for fragment in fragments:
        assert fragment in lines[0]


@pytest.fixture(scope='module')
def solved(tmp_path_factory):
    """Solve the default workspace once: (JSON of --json, placement file, PNG, stderr)."""
    out = tmp_path_factory.mktemp('solved')
    placement, picture = out / 'placement.json', out / 'placement.png'
    process = subprocess.run(
        [sys.executable, '-m', 'sensor_placement_ros.cli', 'solve', str(DEFAULT_WORKSPACE),
         '--json', '--output', str(placement), '--plot', str(picture), '--time-limit', '120'],
        capture_output=True, text=True, timeout=600, cwd=REPO)
    assert process.returncode == 0, process.stderr
    return json.loads(process.stdout), placement, picture, process.stderr


def test_shipped_instances_are_found():
    assert DEFAULT_WORKSPACE in SHIPPED


def test_solve_json_schema_on_the_default_workspace(solved):
    data, _, _, _ = solved
    for key, kind in (('status', str), ('algorithm', str), ('solver', str), ('sensors', list),
                      ('num_sensors', int), ('lower_bound', int), ('gap', float),
                      ('max_uncertainty', float), ('verification_max_uncertainty', float),
                      ('verification_worst_uncertainty', float), ('verification_no_pair', int),
                      ('verification_above_threshold', int), ('verification_spacing', float),
                      ('solve_time', float), ('min_angle_achieved', float), ('valid', bool),
                      ('num_targets', int), ('num_candidates', int), ('model', str)):
        assert isinstance(data[key], kind), key
    assert data['status'] in ('optimal', 'feasible')
    assert data['algorithm'] == 'auto'
    assert data['num_sensors'] == len(data['sensors']) >= 2
    assert [s['id'] for s in data['sensors']] == [sensor_id(k)
                                                  for k in range(data['num_sensors'])]
    assert all(set(s) == {'id', 'x', 'y'} and isinstance(s['x'], float) for s in data['sensors'])
    assert 1 <= data['lower_bound'] <= data['num_sensors']
    assert data['gap'] == pytest.approx((data['num_sensors'] - data['lower_bound'])
                                        / data['num_sensors'])
    assert data['valid'] and data['uncovered_targets'] == []
    assert data['solve_time'] > 0.0
    # The default workspace is meant to be solved to proven optimality within seconds.
    assert data['status'] == 'optimal' and data['gap'] == 0.0


def test_solve_result_passes_the_independent_checker(solved):
    data, _, _, _ = solved
    instance = load_instance(DEFAULT_WORKSPACE)
    sensors = np.array([[s['x'], s['y']] for s in data['sensors']])
    check = check_placement(instance, sensors)
    assert check.valid
    assert data['max_uncertainty'] == pytest.approx(check.max_uncertainty)
    assert data['min_angle_achieved'] >= instance.min_angle_rad - 1e-9
    assert data['min_angle_achieved'] == pytest.approx(check.min_angle_achieved_rad)
    # Every camera stands on a candidate location.
    distance = np.hypot(*(sensors[:, None, :] - instance.candidates[None, :, :]).T)
    assert np.all(distance.min(axis=0) < 1e-9)


def test_solve_reports_progress_on_stderr_and_writes_files(solved):
    data, placement, picture, stderr = solved
    assert 'Traceback' not in stderr
    assert 'solving with auto' in stderr
    assert json.loads(placement.read_text())['sensors'] == data['sensors']
    content = picture.read_bytes()
    assert content[:8] == PNG_SIGNATURE and len(content) > 20_000


def test_evaluate_accepts_the_solve_output(solved, capsys):
    _, placement, _, _ = solved
    code, out, err = _run(capsys, 'evaluate', DEFAULT_WORKSPACE, placement, '--json')
    assert code == cli.EXIT_OK, err
    verdict = json.loads(out)
    assert verdict['valid'] and verdict['num_uncovered_targets'] == 0
    assert verdict['num_sensors'] == json.loads(placement.read_text())['num_sensors']


def test_evaluate_lists_the_uncovered_targets_of_a_bad_placement(solved, tmp_path, capsys):
    data, _, _, _ = solved
    # Drop the first camera: the targets it helped to cover may lose their only valid pair.
    positions = [[s['x'], s['y']] for s in data['sensors']]
    instance = load_instance(DEFAULT_WORKSPACE)
    for drop in range(len(positions)):
        reduced = positions[:drop] + positions[drop + 1:]
        if not check_placement(instance, np.array(reduced)).valid:
            break
    else:
        pytest.fail('every camera of the optimal placement is redundant')
    expected = check_placement(instance, np.array(reduced)).uncovered_targets
    bad = _write(tmp_path / 'bad.yaml', reduced)
    code, out, _ = _run(capsys, 'evaluate', DEFAULT_WORKSPACE, bad, '--json', '--quiet')
    assert code == cli.EXIT_NOT_COVERED
    verdict = json.loads(out)
    assert not verdict['valid']
    assert [t['index'] for t in verdict['uncovered_targets']] == expected.tolist()
    first = verdict['uncovered_targets'][0]
    assert [first['x'], first['y']] == instance.targets[expected[0]].tolist()
    code, out, _ = _run(capsys, 'evaluate', DEFAULT_WORKSPACE, bad, '--quiet')
    assert code == cli.EXIT_NOT_COVERED
    assert 'NOT VALID' in out and f'target {expected[0]:>5}' in out


def test_solve_summary_is_readable(capsys):
    code, out, err = _run(capsys, 'solve', DEFAULT_WORKSPACE, '--algorithm', 'greedy')
    assert code == cli.EXIT_OK, err
    for heading in ('Instance', 'Constraints', 'Algorithm    greedy', 'Status', 'Sensors',
                    'lower bound', 'gap', 'Worst-case U', 'verification grid', 'Min angle',
                    'Solve time', 'cam_00'):
        assert heading in out
    assert 'm^2' in out and 'min angle 30 deg' in out and 'max distance 8 m' in out
    assert 'greedy' in err          # progress is on stderr, not mixed into the summary
    code, _, err = _run(capsys, 'solve', DEFAULT_WORKSPACE, '--algorithm', 'greedy', '--quiet')
    assert code == cli.EXIT_OK and err == ''


@pytest.mark.parametrize('algorithm', ['greedy', 'auto'])
@pytest.mark.parametrize('path', SHIPPED, ids=[p.name for p in SHIPPED])
def test_every_shipped_instance_solves(path, algorithm, capsys):
    code, out, err = _run(capsys, 'solve', path, '--algorithm', algorithm, '--json', '--quiet',
                          '--time-limit', '120')
    assert code == cli.EXIT_OK, err
    data = json.loads(out)
    assert data['valid'] and data['num_sensors'] >= 2 and data['uncovered_targets'] == []
    assert math.isfinite(data['max_uncertainty'])
    assert data['lower_bound'] <= data['num_sensors']
    assert (data['status'] == 'optimal') == (data['lower_bound'] == data['num_sensors'])
    instance = load_instance(path)
    sensors = np.array([[s['x'], s['y']] for s in data['sensors']])
    assert check_placement(instance, sensors).valid


def test_threads_option_gives_the_same_optimum(capsys):
    sizes = []
    for threads in ('1', '2'):
        code, out, err = _run(capsys, 'solve', DEFAULT_WORKSPACE, '--algorithm', 'exact',
                              '--threads', threads, '--json', '--quiet', '--time-limit', '120')
        assert code == cli.EXIT_OK, err
        data = json.loads(out)
        assert data['status'] == 'optimal' and data['valid']
        sizes.append(data['num_sensors'])
    assert sizes[0] == sizes[1]


def _square(**extra) -> dict:
    data = {'boundary': [[0, 0], [10, 0], [10, 10], [0, 10]], 'target_spacing': 2.0,
            'candidate_spacing': 2.5, 'model': 'gdop', 'max_uncertainty': 200.0}
    data.update(extra)
    return data


def test_missing_file_is_invalid_input(tmp_path):
    process = subprocess.run(
        [sys.executable, '-m', 'sensor_placement_ros.cli', 'solve', str(tmp_path / 'no.yaml')],
        capture_output=True, text=True, timeout=120, cwd=REPO)
    assert process.returncode == cli.EXIT_INVALID == 2
    _assert_one_error_line(process.stderr, 'cannot read instance file', 'no.yaml')
    assert process.stdout == ''


def test_self_crossing_boundary_is_invalid_input(tmp_path):
    bow_tie = _write(tmp_path / 'bow_tie.yaml',
                     _square(boundary=[[0, 0], [10, 10], [10, 0], [0, 10]]))
    process = subprocess.run(
        [sys.executable, '-m', 'sensor_placement_ros.cli', 'solve', str(bow_tie), '--json'],
        capture_output=True, text=True, timeout=120, cwd=REPO)
    assert process.returncode == cli.EXIT_INVALID
    _assert_one_error_line(process.stderr, 'boundary')
    assert process.stdout == ''


@pytest.mark.parametrize('content, fragment', [
    ('boundary: [[0, 0], [1, 0]', 'not valid JSON/YAML'),
    ('- just\n- a list\n', 'mapping'),
    ('boundary: [[0, 0], [10, 0], [10, 10]]\ncolour: blue\n', 'unknown instance keys: colour'),
    (yaml.safe_dump(_square(max_uncertainty=float('nan'))), 'max_uncertainty'),
    (yaml.safe_dump(_square(model='sonar')), "unknown model 'sonar'"),
])
def test_bad_instance_files_are_invalid_input(tmp_path, capsys, content, fragment):
    path = tmp_path / 'bad.yaml'
    path.write_text(content, encoding='utf-8')
    code, out, err = _run(capsys, 'solve', path)
    assert code == cli.EXIT_INVALID
    _assert_one_error_line(err, fragment)
    assert out == ''


def test_infeasible_instance_exits_3(tmp_path, capsys):
    # A 10 m x 1 m corridor with both candidates at its west end and D* = 3 m: the targets
    # east of x = 3 m are out of range of every camera.
    corridor = {'boundary': [[0, 0], [10, 0], [10, 1], [0, 1]], 'target_spacing': 1.0,
                'candidates': [[0.0, 0.0], [0.0, 1.0]], 'model': 'constrained',
                'min_angle': 0.3, 'max_distance': 3.0}
    path = _write(tmp_path / 'corridor.json', corridor)
    for algorithm in ('greedy', 'auto'):
        code, out, err = _run(capsys, 'solve', path, '--algorithm', algorithm, '--quiet')
        assert code == cli.EXIT_INFEASIBLE == 3
        _assert_one_error_line(err)
        assert out == ''


def test_too_large_instance_exits_4(tmp_path, capsys):
    path = _write(tmp_path / 'huge.yaml', _square(target_spacing=0.001))
    code, _, err = _run(capsys, 'solve', path)
    assert code == cli.EXIT_TOO_LARGE == 4
    _assert_one_error_line(err, 'limit')


@pytest.mark.parametrize('args, fragment', [
    (['solve'], 'INSTANCE'),
    (['solve', 'x.yaml', '--algorithm', 'magic'], 'magic'),
    (['solve', 'x.yaml', '--time-limit', 'soon'], 'soon'),
    (['solve', 'x.yaml', '--time-limit', '-1'], 'must be > 0 s'),
    (['solve', 'x.yaml', '--time-limit', 'nan'], 'must be > 0 s'),
    (['solve', 'x.yaml', '--threads', '0'], 'threads must be in [1, 64]'),
    (['solve', 'x.yaml', '--threads', 'two'], 'whole number of threads'),
    (['frobnicate'], 'frobnicate'),
    ([], 'COMMAND'),
])
def test_bad_arguments_exit_2_with_one_line(capsys, args, fragment):
    with pytest.raises(SystemExit) as exit_info:
        cli.main(args)
    assert exit_info.value.code == cli.EXIT_INVALID
    err = capsys.readouterr().err
    assert err.strip().splitlines()[-1].startswith('sensor-placement')
    assert fragment in err and 'Traceback' not in err


def test_unknown_solver_is_invalid_input(capsys):
    code, _, err = _run(capsys, 'solve', DEFAULT_WORKSPACE, '--solver', 'nosuchsolver')
    assert code == cli.EXIT_INVALID
    _assert_one_error_line(err, 'nosuchsolver')


def test_evaluate_reads_lists_mappings_and_echo_output(tmp_path, capsys):
    # Two cameras on the bottom corners of an open square cover every target (paper Eq. 1:
    # U = d_a d_b / |sin| <= 200 m^2 here) except the targets collinear with them.
    instance = load_instance(_write(tmp_path / 'square.yaml', _square()))
    corners = [[0.0, 0.0], [10.0, 0.0], [10.0, 10.0], [0.0, 10.0]]
    expected = check_placement(instance, np.array(corners))
    square = tmp_path / 'square.yaml'
    files = {
        'list.yaml': corners,
        'mappings.json': [{'x': x, 'y': y} for x, y in corners],
        'ids.yaml': {'sensors': [{'id': f'north_{k}', 'x': x, 'y': y}
                                 for k, (x, y) in enumerate(corners)]},
        'echo.yaml': {'header': {'frame_id': 'map'}, 'model': 'gdop', 'sensors': [
            {'id': sensor_id(k), 'position': {'x': x, 'y': y, 'z': 0.0}, 'heading': 0.0}
            for k, (x, y) in enumerate(corners)]},
    }
    # What `ros2 topic echo` and `placement_operator echo` print: the message, then '---'.
    echoed = tmp_path / 'echoed.yaml'
    echoed.write_text(message_to_yaml(_sensor_array(corners)) + '---\n', encoding='utf-8')
    for name, content in [*files.items(), ('echoed.yaml', None)]:
        placement = echoed if content is None else _write(tmp_path / name, content)
        code, out, err = _run(capsys, 'evaluate', square, placement, '--json', '--quiet')
        verdict = json.loads(out)
        assert code == (cli.EXIT_OK if expected.valid else cli.EXIT_NOT_COVERED), err
        assert verdict['num_sensors'] == 4
        assert verdict['max_uncertainty'] == pytest.approx(expected.max_uncertainty)
        ids = [s['id'] for s in verdict['sensors']]
        assert ids == ([f'north_{k}' for k in range(4)] if name == 'ids.yaml'
                       else [sensor_id(k) for k in range(4)])


def _sensor_array(corners):
    from geometry_msgs.msg import Point
    from sensor_placement_interfaces.msg import Sensor, SensorArray
    message = SensorArray(model='gdop', max_uncertainty=200.0)
    message.header.frame_id = 'map'
    message.sensors = [Sensor(id=sensor_id(k), position=Point(x=x, y=y), heading=math.nan,
                              field_of_view=2.0 * math.pi, bearing_stddev=0.01)
                       for k, (x, y) in enumerate(corners)]
    return message


def test_evaluate_refuses_an_echo_of_two_messages(tmp_path, capsys):
    square = _write(tmp_path / 'square.yaml', _square())
    one = message_to_yaml(_sensor_array([[0.0, 0.0], [10.0, 0.0]])) + '---\n'
    placement = tmp_path / 'two.yaml'
    placement.write_text(one + one, encoding='utf-8')
    code, _, err = _run(capsys, 'evaluate', square, placement)
    assert code == cli.EXIT_INVALID
    _assert_one_error_line(err, 'holds 2 YAML documents (messages); keep one')


@pytest.mark.parametrize('content, fragment', [
    ([], 'non-empty list'),
    ([[1.0, float('nan')]], 'finite'),
    ([[1.0, 'two']], 'numbers'),
    ([[1.0, 2.0, 3.0, 4.0]], '[x, y]'),
    ({'cameras': []}, 'sensors list'),
    ([{'id': 'a', 'x': 1, 'y': 1}, {'id': 'a', 'x': 2, 'y': 2}], 'unique'),
])
def test_bad_placement_files_are_invalid_input(tmp_path, capsys, content, fragment):
    square = _write(tmp_path / 'square.yaml', _square())
    placement = tmp_path / 'placement.yaml'
    placement.write_text(yaml.safe_dump(content) if content != [[1.0, float('nan')]]
                         else '[[1.0, .nan]]', encoding='utf-8')
    code, out, err = _run(capsys, 'evaluate', square, placement)
    assert code == cli.EXIT_INVALID
    _assert_one_error_line(err, fragment)
    assert out == ''


def test_evaluate_plot_writes_a_png(tmp_path, capsys):
    square = _write(tmp_path / 'square.yaml', _square())
    placement = _write(tmp_path / 'p.yaml', [[0, 0], [10, 0], [10, 10], [0, 10]])
    picture = tmp_path / 'pictures' / 'check.png'
    code, _, err = _run(capsys, 'evaluate', square, placement, '--plot', picture)
    assert code in (cli.EXIT_OK, cli.EXIT_NOT_COVERED), err
    content = picture.read_bytes()
    assert content[:8] == PNG_SIGNATURE and len(content) > 20_000
    assert 'drawing' in err


def test_console_script_entry_point():
    scripts = importlib.metadata.entry_points(group='console_scripts')
    entry = [e for e in scripts if e.name == 'sensor-placement']
    assert len(entry) == 1 and entry[0].value == 'sensor_placement_ros.entry_points:cli'
    assert entry[0].load() is entry_points.cli


def test_constant_factor_is_checked_in_the_open_plane(tmp_path, capsys):
    # Section III places cameras anywhere in the plane (some outside the room) and walls do
    # not occlude; evaluate reads that from the placement file and checks it the same way.
    square = _write(tmp_path / 'square.yaml', _square(max_uncertainty=20.0))
    placement = tmp_path / 'cf.json'
    code, out, err = _run(capsys, 'solve', square, '--algorithm', 'constant_factor', '--json',
                          '--output', placement)
    assert code == cli.EXIT_OK, err
    solved = json.loads(out)
    assert solved['algorithm'] == 'constant_factor' and 'candidate_indices' not in solved
    assert solved['lower_bound'] >= 1 and solved['num_sensors'] <= 3 * 6 * solved['lower_bound']
    # It is checked against its guarantee alpha * U* (alpha = 6 for one disk per center).
    assert solved['guaranteed_uncertainty'] >= 6 * 20.0
    assert solved['valid'] and solved['max_uncertainty'] <= solved['guaranteed_uncertainty']
    code, out, err = _run(capsys, 'evaluate', square, placement, '--json')
    assert 'open plane' in err
    verdict = json.loads(out)
    assert code == cli.EXIT_OK and verdict['valid']
    assert verdict['uncovered_targets'] == solved['uncovered_targets']
    assert verdict['max_uncertainty'] == solved['max_uncertainty']
    assert verdict['guaranteed_uncertainty'] == solved['guaranteed_uncertainty']
    # The summaries name the threshold they judged by: '0 above U*' under a U of 2.5 U*
    # had read as a contradiction.
    bound = f'above the guaranteed {solved["guaranteed_uncertainty"]:.4g} m^2 (alpha * U*)'
    for command in (['solve', square, '--algorithm', 'constant_factor'],
                    ['evaluate', square, placement]):
        code, out, err = _run(capsys, *command)
        assert code == cli.EXIT_OK, err
        assert bound in out and 'above U*' not in out, out


def test_constant_factor_refuses_what_it_does_not_model(tmp_path, capsys):
    pillar = _write(tmp_path / 'pillar.yaml',
                    _square(obstacles=[[[4, 4], [6, 4], [6, 6], [4, 6]]]))
    for path, fragment in ((DEFAULT_WORKSPACE, 'gdop model only'), (pillar, 'obstacles')):
        code, _, err = _run(capsys, 'solve', path, '--algorithm', 'constant_factor', '--quiet')
        assert code == cli.EXIT_INVALID
        _assert_one_error_line(err, fragment)


def test_errors_at_the_start_of_a_solve_are_one_line_even_with_progress(tmp_path, capsys):
    """Without --quiet the header line waits for the solver, so a refusal stays one line."""
    square = _write(tmp_path / 'square.yaml', _square())
    code, _, err = _run(capsys, 'solve', square, '--algorithm', 'constant_factor',
                        '--time-limit', '5')
    assert code == cli.EXIT_OK, err           # gdop without obstacles: allowed
    assert 'solving with constant_factor' in err
    constrained = _write(tmp_path / 'constrained.yaml',
                         _square(model='constrained', max_uncertainty=0.0, min_angle=0.5))
    code, _, err = _run(capsys, 'solve', constrained, '--algorithm', 'constant_factor')
    assert code == cli.EXIT_INVALID
    _assert_one_error_line(err, 'defined for the gdop model only')
    hidden = _write(tmp_path / 'hidden.yaml', _square(max_distance=0.001))
    code, _, err = _run(capsys, 'solve', hidden, '--time-limit', '5')
    assert code == cli.EXIT_INFEASIBLE
    _assert_one_error_line(err, 'have no valid pair of candidates')
    code, _, err = _run(capsys, 'solve', square, '--output', tmp_path)
    assert code == cli.EXIT_INVALID
    _assert_one_error_line(err, 'it is a directory')


def test_placement_files_that_are_not_text_or_too_large_are_refused(tmp_path, capsys):
    square = _write(tmp_path / 'square.yaml', _square())
    latin = tmp_path / 'latin.yaml'
    latin.write_bytes('- [1.0, 1.0]\n- [9.0, 1.0]  # caméra\n'.encode('latin-1'))
    code, _, err = _run(capsys, 'evaluate', square, latin)
    assert code == cli.EXIT_INVALID
    _assert_one_error_line(err, 'not UTF-8 text')
    many = _write(tmp_path / 'many.json', [[1.0 + 1e-4 * k, 1.0] for k in range(10_001)])
    code, _, err = _run(capsys, 'evaluate', square, many)
    assert code == cli.EXIT_TOO_LARGE
    _assert_one_error_line(err, '10001 sensors are more than the 10000')
    repeated = tmp_path / 'repeated.yaml'
    repeated.write_text('sensors: [[1, 1], [9, 1]]\nsensors: [[1, 1]]\n', encoding='utf-8')
    code, _, err = _run(capsys, 'evaluate', square, repeated)
    assert code == cli.EXIT_INVALID
    _assert_one_error_line(err, "the key 'sensors' appears twice")
    huge = _write(tmp_path / 'huge.json', [[10**400, 1.0], [9.0, 1.0]])
    code, _, err = _run(capsys, 'evaluate', square, huge)
    assert code == cli.EXIT_INVALID
    _assert_one_error_line(err, 'sensor 0: coordinates must be numbers')


def test_a_constant_factor_placement_is_judged_in_the_gdop_model_only(tmp_path, capsys):
    constrained = _write(tmp_path / 'constrained.yaml',
                         _square(model='constrained', max_uncertainty=0.0, min_angle=0.5))
    placement = _write(tmp_path / 'placement.json',
                       {'algorithm': 'constant_factor', 'sensors': [[1, 1], [9, 1], [5, 9]]})
    code, _, err = _run(capsys, 'evaluate', constrained, placement)
    assert code == cli.EXIT_INVALID
    _assert_one_error_line(err, 'constant_factor placement', 'constrained.yaml uses constrained')


_LEAF = st.one_of(st.none(), st.booleans(), st.integers(), st.just(10**400),
                  st.floats(allow_nan=True), st.text(max_size=4))
_ENTRY = st.one_of(
    _LEAF, st.lists(_LEAF, max_size=4),
    st.fixed_dictionaries({'x': _LEAF, 'y': _LEAF}, optional={'id': _LEAF}),
    st.fixed_dictionaries({'position': st.fixed_dictionaries({'x': _LEAF, 'y': _LEAF})},
                          optional={'id': _LEAF}))
_PLACEMENT_JUNK = st.one_of(
    _LEAF, st.lists(_ENTRY, max_size=5),
    st.fixed_dictionaries({'sensors': st.one_of(_LEAF, st.lists(_ENTRY, max_size=5))},
                          optional={'algorithm': _LEAF}))


@settings(max_examples=300, deadline=None,
          suppress_health_check=[HealthCheck.too_slow, HealthCheck.function_scoped_fixture])
@given(_PLACEMENT_JUNK, st.sampled_from(['.yaml', '.json']))
def test_property_placement_files_give_positions_or_a_typed_error(tmp_path, data, suffix):
    """Whatever a placement file holds, read_placement returns positions or refuses it."""
    path = tmp_path / f'placement{suffix}'
    path.write_text(json.dumps(data) if suffix == '.json' else yaml.safe_dump(data),
                    encoding='utf-8')
    try:
        positions, ids, *_ = cli.read_placement(path)
    except SensorPlacementError:
        return
    assert positions.shape == (len(ids), 2) and len(ids) >= 1
    assert np.all(np.isfinite(positions)) and len(set(ids)) == len(ids)


_COORDINATE = st.one_of(st.floats(allow_nan=False, allow_infinity=False),
                        st.integers(-10**15, 10**15))
#: Ids without digits, so that none is one of the generated cam_00, cam_01, ...
_NAME = st.text(alphabet='abxyz_-. ', min_size=1, max_size=6)


@st.composite
def _well_formed_placement(draw):
    """Return (a placement file's data in one of the accepted forms, positions, ids)."""
    count = draw(st.integers(1, 6))
    points = draw(st.lists(st.tuples(_COORDINATE, _COORDINATE), min_size=count,
                           max_size=count))
    names = draw(st.lists(st.one_of(st.none(), _NAME), min_size=count, max_size=count,
                          unique_by=lambda name: name or object()))
    ids = [name if name is not None else sensor_id(k) for k, name in enumerate(names)]
    form = draw(st.sampled_from(['lists', 'xy', 'position']))
    if form == 'lists':
        entries, ids = [list(point) for point in points], [sensor_id(k) for k in range(count)]
    else:
        entries = []
        for (x, y), name in zip(points, names):
            entry = {'x': x, 'y': y} if form == 'xy' else {'position': {'x': x, 'y': y}}
            if name is not None:
                entry['id'] = name
            entries.append(entry)
    data = draw(st.sampled_from([entries, {'sensors': entries},
                                 {'header': {'frame_id': 'map'}, 'sensors': entries}]))
    return data, [[float(x), float(y)] for x, y in points], ids


@settings(max_examples=200, deadline=None,
          suppress_health_check=[HealthCheck.too_slow, HealthCheck.function_scoped_fixture])
@given(_well_formed_placement(), st.sampled_from(['.yaml', '.json']))
def test_property_well_formed_placement_files_are_read_exactly(tmp_path, placement, suffix):
    """Every accepted form gives back the file's positions and ids, in the file's order."""
    data, expected_positions, expected_ids = placement
    path = tmp_path / f'placement{suffix}'
    path.write_text(json.dumps(data) if suffix == '.json' else yaml.safe_dump(data),
                    encoding='utf-8')
    positions, ids, extra, headings, fields = cli.read_placement(path)
    assert positions.tolist() == expected_positions
    assert ids == expected_ids
    assert headings is None and np.isnan(fields).all() and len(fields) == len(ids)
    assert extra == ({key: value for key, value in data.items() if key != 'sensors'}
                     if isinstance(data, dict) else {})


SURVEY = [{'id': 'door_left', 'x': 0.0, 'y': 0.0}, {'id': 'door_right', 'x': 10.0, 'y': 0.0},
          {'id': 'window_right', 'x': 10.0, 'y': 10.0},
          {'id': 'window_left', 'x': 0.0, 'y': 10.0}]


def test_deploy_keeps_the_surveyed_ids_and_the_node_can_load_the_file(tmp_path, capsys):
    square = _write(tmp_path / 'square.yaml', _square())
    survey = _write(tmp_path / 'survey.yaml', {'sensors': SURVEY})
    output = tmp_path / 'site' / 'deployment.json'
    code, out, err = _run(capsys, 'deploy', square, survey, '--output', output,
                          '--frame-id', 'floor1', '--bearing-stddev', '0.02')
    assert code == cli.EXIT_OK, err
    deployment = load_deployment(output)
    assert deployment.ids == [row['id'] for row in SURVEY]
    assert deployment.positions.tolist() == [[row['x'], row['y']] for row in SURVEY]
    assert deployment.frame_id == 'floor1' and deployment.stddevs.tolist() == [0.02] * 4
    assert deployment.algorithm == deployment.status == 'surveyed'
    # The stored U is the one achieved on the targets, as the node stores for a placement.
    instance = load_instance(square)
    achieved = check_placement(instance, deployment.positions).max_uncertainty
    assert deployment.max_uncertainty == pytest.approx(achieved)
    assert f'network_id {deployment.network_id}' in out and 'VALID' in out
    assert 'door_left' in out and str(output) in out
    assert 'deployment written' in err
    # --json: one object naming the same network.
    code, out, err = _run(capsys, 'deploy', square, survey, '--output', output, '--json',
                          '--frame-id', 'floor1', '--bearing-stddev', '0.02', '--quiet')
    assert code == cli.EXIT_OK and err == ''
    data = json.loads(out)
    assert data['network_id'] == load_deployment(output).network_id == deployment.network_id
    assert [s['id'] for s in data['sensors']] == deployment.ids
    assert data['valid'] and data['num_uncovered_targets'] == 0
    assert data['output'] == str(output) and data['frame_id'] == 'floor1'
    assert data['max_uncertainty'] == pytest.approx(achieved)


def test_deploy_takes_the_frame_of_a_sensor_array_file_and_refuses_another(tmp_path, capsys):
    square = _write(tmp_path / 'square.yaml', _square())
    # What the operator's echo prints of a network deployed in floor2.
    echoed = _write(tmp_path / 'echo.yaml', {'header': {'frame_id': 'floor2'},
                                             'sensors': SURVEY})
    output = tmp_path / 'deployment.json'
    code, _, err = _run(capsys, 'deploy', square, echoed, '--output', output, '--quiet')
    assert code == cli.EXIT_OK, err
    assert load_deployment(output).frame_id == 'floor2'
    code, _, err = _run(capsys, 'deploy', square, echoed, '--output', output, '--quiet',
                        '--frame-id', 'floor2')
    assert code == cli.EXIT_OK, err
    output.unlink()
    code, out, err = _run(capsys, 'deploy', square, echoed, '--output', output,
                          '--frame-id', 'map')
    assert code == cli.EXIT_INVALID and out == '' and not output.exists()
    _assert_one_error_line(err, '--frame-id map differs from the frame of', '(floor2)')
    slashed = _write(tmp_path / 'slashed.yaml', {'header': {'frame_id': '/floor2'},
                                                 'sensors': SURVEY})
    code, _, err = _run(capsys, 'deploy', square, slashed, '--output', output)
    assert code == cli.EXIT_INVALID
    _assert_one_error_line(err, 'header.frame_id', 'starts with "/"')
    # A plain list has no frame: map, the node's default frame.
    plain = _write(tmp_path / 'plain.yaml', SURVEY)
    code, _, err = _run(capsys, 'deploy', square, plain, '--output', output, '--quiet')
    assert code == cli.EXIT_OK and load_deployment(output).frame_id == 'map'


def test_deploy_refuses_an_uncovered_placement_unless_allowed(tmp_path, capsys):
    square = _write(tmp_path / 'square.yaml', _square())
    pair = _write(tmp_path / 'pair.yaml', SURVEY[:2])    # the targets on their line: no pair
    instance = load_instance(square)
    uncovered = len(check_placement(instance, np.array([[0.0, 0.0], [10.0, 0.0]]))
                    .uncovered_targets)
    assert uncovered > 0
    output = tmp_path / 'deployment.json'
    code, out, err = _run(capsys, 'deploy', square, pair, '--output', output)
    assert code == cli.EXIT_NOT_COVERED == 5
    _assert_one_error_line(err, f'{uncovered} of {instance.num_targets} targets are uncovered',
                           '--allow-uncovered')
    assert out == '' and not output.exists() and list(tmp_path.glob('deployment*')) == []
    code, out, err = _run(capsys, 'deploy', square, pair, '--output', output,
                          '--allow-uncovered', '--json')
    assert code == cli.EXIT_OK, err
    assert 'warning' in err and 'uncovered' in err
    deployment = load_deployment(output)
    assert deployment.ids == ['door_left', 'door_right']
    assert json.loads(out)['num_uncovered_targets'] == uncovered
    # U on the targets is infinite, and so is the network's (U* was stored as if achieved).
    assert deployment.max_uncertainty == math.inf and instance.max_uncertainty == 200.0
    code, _, err = _run(capsys, 'deploy', square, pair, '--output', output,
                        '--allow-uncovered', '--quiet')
    assert code == cli.EXIT_OK and err == ''


def test_deploy_refuses_a_constant_factor_placement(tmp_path, capsys):
    square = _write(tmp_path / 'square.yaml', _square())
    placement = _write(tmp_path / 'cf.json',
                       {'algorithm': 'constant_factor', 'sensors': [[1, 1], [9, 1], [5, 9]]})
    output = tmp_path / 'deployment.json'
    code, out, err = _run(capsys, 'deploy', square, placement, '--output', output)
    assert code == cli.EXIT_INVALID
    _assert_one_error_line(err, 'constant_factor placement', 'open plane')
    assert out == '' and not output.exists()


@pytest.mark.parametrize('option, value, fragment', [
    ('--frame-id', '/map', "tf2 frame ids have none (use 'map')"),
    ('--frame-id', '', 'frame id is empty'),
    ('--bearing-stddev', '0', 'must be > 0 rad'),
    ('--bearing-stddev', 'nan', 'must be > 0 rad'),
    ('--bearing-stddev', 'inf', 'must be > 0 rad'),
    ('--bearing-stddev', 'small', 'not a number of radians'),
])
def test_deploy_bad_options_exit_2_with_one_line(tmp_path, capsys, option, value, fragment):
    output = tmp_path / 'deployment.json'
    with pytest.raises(SystemExit) as exit_info:
        cli.main(['deploy', 'square.yaml', 'survey.yaml', '--output', str(output), option,
                  value])
    assert exit_info.value.code == cli.EXIT_INVALID
    err = capsys.readouterr().err
    lines = err.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith('sensor-placement deploy: error: ')
    assert option in lines[0] and fragment in lines[0] and 'Traceback' not in err
    assert not output.exists()


@pytest.mark.parametrize('name, fragment', [
    ('door left', "'door left' holds white space"),
    ('x' * 65, 'longer than 64 characters'),
    # What YAML makes of unquoted 01 / 010 / yes / 1:30 / [door]: never a renamed camera.
    (1, 'id must be a string, got 1 (int)'),
    (8, 'id must be a string, got 8 (int)'),
    (True, 'id must be a string, got True (bool)'),
    (90, 'quote it in YAML'),
    (['door'], "id must be a string, got ['door'] (list)"),
])
def test_deploy_refuses_bad_sensor_ids_with_one_line(tmp_path, capsys, name, fragment):
    square = _write(tmp_path / 'square.yaml', _square())
    survey = _write(tmp_path / 'survey.yaml', {'sensors': [dict(SURVEY[0], id=name)]
                                               + SURVEY[1:]})
    output = tmp_path / 'deployment.json'
    code, out, err = _run(capsys, 'deploy', square, survey, '--output', output)
    assert code == cli.EXIT_INVALID
    _assert_one_error_line(err, fragment)
    assert out == '' and not output.exists()


def test_unquoted_numeric_ids_in_yaml_are_refused_by_evaluate_and_deploy(tmp_path, capsys):
    square = _write(tmp_path / 'square.yaml', _square())
    survey = tmp_path / 'ids.yaml'
    survey.write_text('sensors:\n- {id: 01, x: 0, y: 0}\n- {id: "02", x: 10, y: 0}\n'
                      '- {id: c3, x: 10, y: 10}\n- {id: c4, x: 0, y: 10}\n')
    for command in (['evaluate', square, survey], ['deploy', square, survey, '--output',
                                                   tmp_path / 'd.json']):
        code, out, err = _run(capsys, *command)
        assert code == cli.EXIT_INVALID
        _assert_one_error_line(err, 'sensor 0: id must be a string, got 1 (int)')


def test_deploy_keeps_the_bearing_noise_of_an_echoed_network(tmp_path, capsys):
    square = _write(tmp_path / 'square.yaml', _square())
    echoed = _write(tmp_path / 'echo.yaml', {
        'header': {'frame_id': 'world'},
        'sensors': [dict(row, bearing_stddev=0.02) for row in SURVEY]})
    output = tmp_path / 'deployment.json'
    code, _, err = _run(capsys, 'deploy', square, echoed, '--output', output, '--quiet')
    assert code == cli.EXIT_OK, err
    assert load_deployment(output).stddevs.tolist() == [0.02] * 4   # not the 0.01 default
    code, _, err = _run(capsys, 'deploy', square, echoed, '--output', output,
                        '--bearing-stddev', '0.02', '--quiet')
    assert code == cli.EXIT_OK, err
    code, _, err = _run(capsys, 'deploy', square, echoed, '--output', output,
                        '--bearing-stddev', '0.05')
    assert code == cli.EXIT_INVALID
    _assert_one_error_line(err, 'bearing_stddev 0.02 rad, --bearing-stddev is 0.05')
    mixed = _write(tmp_path / 'mixed.yaml', {'sensors': [dict(SURVEY[0], bearing_stddev=0.03)]
                                             + SURVEY[1:]})
    code, _, err = _run(capsys, 'deploy', square, mixed, '--output', output, '--quiet')
    assert code == cli.EXIT_OK, err          # one camera gives it: the value for all
    assert load_deployment(output).stddevs.tolist() == [0.03] * 4
    several = _write(tmp_path / 'several.yaml', {
        'sensors': [dict(row, bearing_stddev=0.01 * (k + 1)) for k, row in enumerate(SURVEY)]})
    code, _, err = _run(capsys, 'deploy', square, several, '--output', output)
    assert code == cli.EXIT_INVALID
    _assert_one_error_line(err, '4 different bearing_stddev values')


def test_thresholds_too_large_for_a_float_are_refused_not_read_as_unlimited(tmp_path, capsys):
    for text in ('max_distance: 1e400\n', 'max_uncertainty: 1e400\n'):
        room = tmp_path / 'room.yaml'
        room.write_text('boundary: [[0, 0], [10, 0], [10, 10], [0, 10]]\nmodel: constrained\n'
                        'min_angle: 0.5\n' + text)
        code, _, err = _run(capsys, 'solve', room, '--quiet')
        assert code == cli.EXIT_INVALID
        _assert_one_error_line(err, 'must be finite')
    room = tmp_path / 'room.json'
    room.write_text('{"boundary": [[0, 0], [10, 0], [10, 10], [0, 10]], "model": "gdop", '
                    '"max_uncertainty": 200, "max_distance": 1e400}')
    code, _, err = _run(capsys, 'solve', room, '--quiet')
    assert code == cli.EXIT_INVALID
    _assert_one_error_line(err, 'max_distance must be finite')


def test_auto_ending_on_the_fast_mode_names_the_bound_it_reports(tmp_path, capsys):
    code, out, err = _run(capsys, 'solve', str(REPO / 'config' / 'paper_env1.yaml'),
                          '--time-limit', '0.001', '--json', '--quiet')
    assert code == cli.EXIT_OK, err
    data = json.loads(out)
    assert data['lower_bound'] == 12
    assert data['message'].endswith('the LP relaxation of the exact model raises the lower '
                                    'bound to 12')


def test_deploy_refuses_outputs_it_cannot_write(tmp_path, capsys):
    square = _write(tmp_path / 'square.yaml', _square())
    survey = _write(tmp_path / 'survey.yaml', SURVEY)
    code, _, err = _run(capsys, 'deploy', square, survey, '--output', tmp_path)
    assert code == cli.EXIT_INVALID
    _assert_one_error_line(err, 'it is a directory')
    blocker = _write(tmp_path / 'blocker.yaml', [])
    code, _, err = _run(capsys, 'deploy', square, survey, '--output', blocker / 'd.json')
    assert code == cli.EXIT_INVALID
    _assert_one_error_line(err, 'cannot write', 'blocker.yaml is not a directory')


def test_evaluate_states_the_worst_u_between_samples_and_both_counts(tmp_path, capsys):
    # Cameras at (0, 5) and (10, 5), planning grid 2.5 m, U* the worst target's 50.78125
    # (at (3.75, 3.75): 15.625 · 40.625 / 12.5).  Between the samples, at (4.6875, 4.6875)
    # on the 0.625 m grid, U = 22.0703125 · 28.3203125 / 3.125 = 200.0122 m^2, about 4 U*.
    instance = _write(tmp_path / 'between.yaml', {
        'boundary': [[0, 0], [10, 0], [10, 10], [0, 10]], 'target_spacing': 2.5,
        'candidates': [[0, 5], [10, 5]], 'include_boundary_vertices': False,
        'model': 'gdop', 'max_uncertainty': 50.78125})
    placement = _write(tmp_path / 'placement.json', [[0, 5], [10, 5]])
    code, out, err = _run(capsys, 'evaluate', instance, placement, '--json', '--quiet')
    assert code == cli.EXIT_OK, err
    data = json.loads(out)
    assert data['verification_worst_uncertainty'] == pytest.approx(200.01220703125, rel=1e-12)
    assert data['verification_max_uncertainty'] <= 50.78125
    assert data['verification_points'] == 256 and data['verification_uncovered'] == 40
    assert data['verification_no_pair'] == 0 and data['verification_above_threshold'] == 40
    assert data['verification_spacing'] == pytest.approx(0.625)
    assert data['verification_planning_spacing'] == pytest.approx(2.5)
    assert data['verification_coarsened'] is False
    code, out, err = _run(capsys, 'evaluate', instance, placement, '--quiet')
    assert code == cli.EXIT_OK, err
    assert 'on the verification grid (0.625 m, 256 points) where a pair exists: 200 m^2' in out
    assert '40 grid points uncovered: 0 without a valid pair, 40 above U*' in out


def test_the_summary_says_when_the_verification_grid_was_coarsened(capsys):
    # The text of a grid the point limit made coarser than the requested factor.
    instance = load_instance(DEFAULT_WORKSPACE)
    data = {'max_uncertainty': 59.4, 'verification_worst_uncertainty': 70.0,
            'verification_points': 1000, 'verification_uncovered': 3,
            'verification_no_pair': 1, 'verification_above_threshold': 2,
            'verification_spacing': 0.4, 'verification_planning_spacing': 1.0,
            'verification_coarsened': True, 'num_uncovered_targets': 1}
    lines = cli._check_lines(data, instance)
    assert lines[1].endswith('(0.4 m, 1000 points) where a pair exists: 70 m^2')
    assert lines[2].strip() == '3 grid points uncovered: 1 without a valid pair, 2 above U*'
    assert 'only 2.5x finer than the planning grid of 1 m' in lines[3]


def test_an_output_that_names_an_input_file_is_refused_and_the_input_kept(tmp_path, capsys):
    room = _write(tmp_path / 'room.yaml', _square())
    linked = tmp_path / 'linked.yaml'
    linked.symlink_to(room)
    original = room.read_bytes()
    placement = tmp_path / 'placement.json'
    assert _run(capsys, 'solve', room, '--quiet', '--output', placement)[0] == cli.EXIT_OK
    placed = placement.read_bytes()
    (tmp_path / 'sub').mkdir()
    for args, fragments in [
            (['solve', room, '--output', room], ('--output', 'is the instance file')),
            (['solve', room, '--output', tmp_path / 'sub' / '..' / 'linked.yaml'],
             ('is the instance file',)),
            (['solve', room, '--plot', room], ('--plot', 'is the instance file')),
            (['solve', room, '--output', tmp_path / 'a.json', '--plot', tmp_path / 'a.json'],
             ('--output and --plot name one file',)),
            (['evaluate', room, placement, '--plot', placement],
             ('--plot', 'is the placement file')),
            (['evaluate', room, placement, '--plot', linked], ('is the instance file',)),
            (['deploy', room, placement, '--output', placement], ('is the placement file',)),
            (['deploy', room, placement, '--output', room], ('is the instance file',))]:
        code, out, err = _run(capsys, *args, '--quiet')
        assert code == cli.EXIT_INVALID, args
        _assert_one_error_line(err, *fragments)
        assert out == ''
    assert room.read_bytes() == original and placement.read_bytes() == placed
    assert not (tmp_path / 'a.json').exists()


@pytest.mark.parametrize('args', [
    ['solve', 'room.yaml', '--output', ''], ['solve', 'room.yaml', '--plot', ''],
    ['evaluate', 'room.yaml', 'p.json', '--plot', ''],
    ['deploy', 'room.yaml', 'p.json', '--output', '']])
def test_an_empty_output_path_is_a_usage_error(capsys, args):
    # (solve and evaluate wrote nothing and exited 0; deploy blamed '.' as 'busy')
    with pytest.raises(SystemExit) as exit_info:
        cli.main(args)
    assert exit_info.value.code == cli.EXIT_INVALID
    lines = capsys.readouterr().err.strip().splitlines()
    assert len(lines) == 1 and 'the path is empty' in lines[0]


def test_an_empty_placement_path_is_named_as_such(tmp_path, capsys):
    room = _write(tmp_path / 'room.yaml', _square())
    code, _, err = _run(capsys, 'evaluate', room, '', '--quiet')
    assert code == cli.EXIT_INVALID
    _assert_one_error_line(err, 'placement file: the path is empty')


def test_a_deployment_file_given_as_the_placement_is_named(tmp_path, capsys):
    room = _write(tmp_path / 'room.yaml', _square())
    placement, deployment = tmp_path / 'placement.json', tmp_path / 'floor.json'
    assert _run(capsys, 'solve', room, '--quiet', '--output', placement)[0] == cli.EXIT_OK
    assert _run(capsys, 'deploy', room, placement, '--quiet', '--output',
                deployment)[0] == cli.EXIT_OK
    for command in (['evaluate'], ['deploy', '--output', tmp_path / 'again.json']):
        code, _, err = _run(capsys, command[0], room, deployment, *command[1:], '--quiet')
        assert code == cli.EXIT_INVALID
        _assert_one_error_line(err, 'is a deployment file')   # (was: 'needs a sensors list')


def test_ctrl_c_that_a_solver_swallows_still_exits_130(tmp_path, capsys, monkeypatch):
    # HiGHS catches the KeyboardInterrupt raised in its log callback and returns its
    # incumbent: the command printed it and exited 0.
    room = _write(tmp_path / 'room.yaml', _square())
    real_solve = cli.solve

    def swallowing_solve(*args, **kwargs):
        try:
            signal.raise_signal(signal.SIGINT)
        except KeyboardInterrupt:
            pass
        return real_solve(*args, **kwargs)

    monkeypatch.setattr(cli, 'solve', swallowing_solve)
    code, out, err = _run(capsys, 'solve', room, '--quiet', '--output', tmp_path / 'p.json')
    assert code == cli.EXIT_INTERRUPTED == 130
    assert err.strip().splitlines() == ['sensor-placement: interrupted'] and out == ''
    assert not (tmp_path / 'p.json').exists()
    assert signal.getsignal(signal.SIGINT) is signal.default_int_handler
    monkeypatch.setattr(cli, 'solve', real_solve)
    assert _run(capsys, 'solve', room, '--quiet')[0] == cli.EXIT_OK    # (reset per run)


@pytest.mark.parametrize('field_of_view', [0.0, -1.0])
def test_a_field_of_view_of_zero_or_less_in_a_placement_is_refused_as_such(
        tmp_path, capsys, field_of_view):
    # (it was called 'a directional camera (-1 rad)' that should be given a field_of_view)
    room = _write(tmp_path / 'room.yaml', _square())
    placement = _write(tmp_path / 'p.yaml', [
        {'x': 0.0, 'y': 0.0, 'heading': 0.0, 'field_of_view': field_of_view},
        {'x': 10.0, 'y': 0.0}])
    code, _, err = _run(capsys, 'evaluate', room, placement, '--quiet')
    assert code == cli.EXIT_INVALID
    _assert_one_error_line(err, 'sensor 0: field_of_view must be > 0 rad', f'{field_of_view:g}')


@pytest.mark.parametrize('header, fragment', [
    ('frame', 'header must be a mapping'), ({'frame_id': 5}, 'header.frame_id must be a string')])
def test_a_malformed_placement_header_is_refused_not_replaced_by_map(
        tmp_path, capsys, header, fragment):
    room = _write(tmp_path / 'room.yaml', _square())
    placement = _write(tmp_path / 'p.yaml', {'header': header, 'sensors': [
        {'id': 'a', 'x': 0.0, 'y': 0.0}, {'id': 'b', 'x': 10.0, 'y': 0.0}]})
    output = tmp_path / 'floor.json'
    code, _, err = _run(capsys, 'deploy', room, placement, '--output', output, '--quiet',
                        '--allow-uncovered')
    assert code == cli.EXIT_INVALID
    _assert_one_error_line(err, fragment)
    assert not output.exists()


@pytest.mark.parametrize('value', ['wide', True, -1.0, 0.0])
def test_a_bad_top_level_field_of_view_in_a_placement_is_refused(tmp_path, capsys, value):
    # (one that is not a number was ignored: the cameras were checked as omnidirectional)
    room = _write(tmp_path / 'room.yaml', _square())
    placement = _write(tmp_path / 'p.yaml', {'field_of_view': value, 'sensors': [
        {'x': 0.0, 'y': 0.0, 'heading': 0.0}, {'x': 10.0, 'y': 0.0, 'heading': 3.0}]})
    code, _, err = _run(capsys, 'evaluate', room, placement, '--quiet')
    assert code == cli.EXIT_INVALID
    _assert_one_error_line(err, 'field_of_view must')


def test_python_m_cli_takes_a_ctrl_c_in_its_imports_as_the_installed_command_does():
    # Before: a KeyboardInterrupt traceback from numpy's import, exit -2 (the installed
    # sensor-placement goes through entry_points.cli and gave the line and 130).
    from test_entry_points import _interrupt_while_importing
    result = _interrupt_while_importing(
        [sys.executable, '-m', 'sensor_placement_ros.cli', 'solve', str(DEFAULT_WORKSPACE),
         '--quiet'], '_multiarray_umath')
    assert (result.returncode, result.stdout) == (130, ''), result.stderr
    assert result.stderr == 'sensor-placement: interrupted\n'


def test_python_m_cli_runs_main_once(tmp_path):
    # The module run as __main__ hands over to entry_points.cli, which imports it again: one
    # run of the command, its output once.
    result = subprocess.run([sys.executable, '-m', 'sensor_placement_ros.cli', 'evaluate',
                             str(DEFAULT_WORKSPACE), str(tmp_path / 'none.json')],
                            capture_output=True, text=True, timeout=120, cwd=REPO)
    assert (result.returncode, result.stdout) == (2, '')
    assert result.stderr.count('\n') == 1 and 'none.json' in result.stderr
