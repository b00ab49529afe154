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

The unit of U each of them writes, and what the summaries and JSON say.
"""

import pytest
from sensor_placement_ros import cli, plotting
from sensor_placement_ros.core.instance import make_instance
from sensor_placement_ros.core.models import make_model, MODELS

SQUARE = [[0.0, 0.0], [10.0, 0.0], [10.0, 10.0], [0.0, 10.0]]


def _instance(model, u_star=1e4):
    return make_instance(SQUARE, target_spacing_m=2.0, candidate_spacing_m=5.0, model=model,
                         max_uncertainty=u_star)


def _custom():
    # U in metres (the README's range_weighted kind): no unit the package could know.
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
