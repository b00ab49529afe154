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
Tests from the review of the command-line tool, the demo and the pictures.

The unit of U each of them writes, what the summaries and JSON say, and what the demo's
picture shows.
"""

import json
import math
from pathlib import Path
import subprocess
import sys

import matplotlib.colors
import matplotlib.image
import numpy as np
import pytest
import ros_helpers
from sensor_placement_ros import cli, demo, plotting
from sensor_placement_ros.core.instance import make_instance
from sensor_placement_ros.core.models import make_model, MODELS

REPO = Path(__file__).resolve().parents[1]
SQUARE = [[0.0, 0.0], [10.0, 0.0], [10.0, 10.0], [0.0, 10.0]]


def _instance(model, u_star=1e4):
    return make_instance(SQUARE, target_spacing_m=2.0, candidate_spacing_m=5.0, model=model,
                         max_uncertainty=u_star)


def _custom():
    # A user's model: its U is whatever the function returns, a unit the package cannot know.
    return _instance(make_model('half_gdop', lambda a, b, w: 0.5 * MODELS['gdop'](a, b, w)))


# ----------------------------------------------------------------------------- units

def test_a_user_model_gets_no_unit_in_the_summary():
    # The summary wrote ' m^2' after every U of a user's model (every model but range),
    # where the picture of the same placement wrote none.
    instance = _custom()
    assert cli._format_u(12.5, instance) == '12.5'
    assert cli._thresholds(instance) == 'model half_gdop, U* = 10000'
    gdop = _instance('gdop')
    assert cli._format_u(12.5, gdop) == '12.5 m^2'
    assert cli._thresholds(gdop) == 'model gdop, U* = 10000 m^2'
    assert cli._format_u(1.5, _instance('range', 2.0)) == '1.5'


@pytest.mark.parametrize('model', ['gdop', 'constrained', 'range', 'custom'])
def test_the_text_and_the_pictures_follow_one_unit_rule(model):
    instance = _custom() if model == 'custom' else _instance(
        model, 2.0 if model == 'range' else 1e4)
    # The picture tells dimensionless (range, '–') from unknown (a user's model, ''); the text
    # writes no unit for either.
    text = {'m²': 'm^2', '–': '', '': ''}[plotting.uncertainty_unit(instance)]
    assert cli.uncertainty_unit_text(instance) == text
    assert text == ('m^2' if model in ('gdop', 'constrained') else '')
    # Both read the model's own unit: m^2, '' (dimensionless) or None (a user's: not known).
    assert instance.model.unit == {'gdop': 'm^2', 'constrained': 'm^2', 'range': '',
                                   'custom': None}[model]


# ----------------------------------------------------------------------------- JSON

def test_no_min_angle_is_reported_when_no_target_has_a_pair(tmp_path, capsys):
    # Two cameras 0.1 m apart in a corner of the office floor give no target a valid pair:
    # --json said "min_angle_achieved": 0.0, the angle of a collinear pair, which no pair has.
    placement = tmp_path / 'two.json'
    placement.write_text('[[0.0, 0.0], [0.1, 0.0]]', encoding='utf-8')
    workspace = str(REPO / 'config' / 'default_workspace.yaml')
    assert cli.main(['evaluate', workspace, str(placement), '--json', '--quiet']) == \
        cli.EXIT_NOT_COVERED
    data = json.loads(capsys.readouterr().out)
    assert data['num_uncovered_targets'] == data['num_targets'] == 244
    assert data['min_angle_achieved'] is None
    # Where some targets have a pair it is their best pairs' smallest angle, as before.
    placement.write_text('[[0.0, 0.0], [7.9, 0.0], [0.0, 5.9]]', encoding='utf-8')
    assert cli.main(['evaluate', workspace, str(placement), '--json', '--quiet']) == \
        cli.EXIT_NOT_COVERED
    data = json.loads(capsys.readouterr().out)
    assert 0 < data['num_uncovered_targets'] < 244
    assert math.radians(30.0) - 1e-9 <= data['min_angle_achieved'] <= math.pi / 2


def test_a_deployment_with_uncovered_targets_does_not_claim_u_star(tmp_path, capsys):
    # deploy --allow-uncovered stored U* (200 m^2) as the network's achieved worst-case U,
    # which the node then logged, published on deployed_sensors and reported in its
    # diagnostics, for cameras that leave targets without any valid pair: U(S, W) = inf.
    from sensor_placement_ros.core.deployment import load_deployment
    workspace = tmp_path / 'room.yaml'
    workspace.write_text('boundary: [[0, 0], [10, 0], [10, 8], [0, 8]]\ntarget_spacing: 1.0\n'
                         'candidate_spacing: 2.5\nmodel: gdop\nmax_uncertainty: 200\n',
                         encoding='utf-8')
    placement = tmp_path / 'two.json'
    placement.write_text('[[0.0, 0.0], [10.0, 0.0]]', encoding='utf-8')    # blind along y = 0
    output = tmp_path / 'network.json'
    assert cli.main(['deploy', str(workspace), str(placement), '--output', str(output),
                     '--allow-uncovered', '--json', '--quiet']) == cli.EXIT_OK
    data = json.loads(capsys.readouterr().out)
    assert data['num_uncovered_targets'] > 0 and data['max_uncertainty'] is None
    assert load_deployment(output).max_uncertainty == math.inf
    stored = json.loads(output.read_text(encoding='utf-8'))['deployment']
    assert stored['max_uncertainty'] is None


# ----------------------------------------------------------------------------- the demo

@pytest.mark.ros_graph
def test_the_demo_draws_a_constant_factor_network_as_the_node_serves_it(tmp_path):
    # The node plans and serves a constant_factor network in the open plane (walls do not
    # occlude, U* scaled by its guarantee), but the demo drew it in the walled room with U*:
    # cameras outside the walls saw nothing, and the picture said '46 of 84 targets
    # uncovered' and painted half the room red, where the node covered every target and
    # localized the robot at every step.
    workspace = tmp_path / 'square.yaml'
    workspace.write_text('name: square\nboundary: [[0, 0], [10, 0], [10, 8], [0, 8]]\n'
                         'target_spacing: 1.0\ncandidate_spacing: 2.5\nmodel: gdop\n'
                         'max_uncertainty: 30\n', encoding='utf-8')
    output = tmp_path / 'out'
    process = subprocess.run(
        [sys.executable, '-m', 'sensor_placement_ros.demo', '--workspace', str(workspace),
         '--algorithm', 'constant_factor', '--steps', '4', '--time-limit', '20', '--output',
         str(output), '--domain-id', str(ros_helpers.DOMAIN_ID)],
        capture_output=True, text=True, timeout=600, cwd=REPO, env=ros_helpers.isolated_env())
    assert process.returncode == 0, process.stdout + process.stderr
    assert '0 of 1284 points uncovered' in process.stdout        # the node's own verdict
    assert 'Localized 4 of 4 steps.' in process.stdout
    pixels = matplotlib.image.imread(output / 'demo_placement.png')[..., :3]
    red = np.all(np.abs(pixels - matplotlib.colors.to_rgb(plotting._UNCOVERED_COLOUR)) < 0.03,
                 axis=-1)
    assert red.sum() < 50       # no 'no valid pair' area, nor its legend entry's swatch


def test_an_output_that_is_no_directory_is_named_in_one_clear_line(tmp_path, capsys):
    # A file as --output gave 'demo: error: [Errno 17] File exists: ...', a path below a file
    # '[Errno 20] Not a directory: ...': neither says that --output is the problem.
    afile = tmp_path / 'results.txt'
    afile.write_text('kept\n', encoding='utf-8')
    assert demo.main(['--output', str(afile)]) == 1
    assert capsys.readouterr().err == f'demo: error: --output {afile} is not a directory\n'
    assert afile.read_text(encoding='utf-8') == 'kept\n'
    below = afile / 'out'
    assert demo.main(['--output', str(below)]) == 1
    assert capsys.readouterr().err == (f'demo: error: cannot create the --output directory '
                                       f'{below}: Not a directory\n')
