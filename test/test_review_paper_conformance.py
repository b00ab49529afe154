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
Paper conformance review: the approximation algorithms against Tekdas & Isler's statements.

Section IV's second stage rests on Lemma 3 (after Efrat et al.): a full-window optimum
always leaves s1(w) a partner in the half window, so the second greedy cover never runs out
of sets.
"""

import math

import numpy as np
import pytest

from sensor_placement_ros.core.instance import make_instance
from sensor_placement_ros.core.models import COLLINEAR_RAD, pair_geometry, window_lower_edge
from sensor_placement_ros.core.placement import greedy
from sensor_placement_ros.core.placement.greedy import (solve_greedy, STATUS_HALF_WINDOW,
                                                        two_stage_set_cover)

ROOM = [[-1.0, -1.0], [3.0, -1.0], [3.0, 3.0], [-1.0, 3.0]]


def _near_collinear(min_angle_rad: float):
    """
    Return one target whose only valid pair is 1.5e-9 rad wide, C1's sensor between them.

    Candidate 0 halves the pair's angle (0.75e-9 rad to each), so it is collinear with both
    by the package's rule (COLLINEAR_RAD = 1e-9), and the first stage takes it (three equal
    sets, the lowest index).

    """
    return make_instance(ROOM, [], targets=[[0.0, 0.0]],
                         candidates=[[1.0, 0.75e-9], [1.0, 0.0], [1.0, 1.5e-9]],
                         model='constrained', min_angle_rad=min_angle_rad, max_distance_m=5.0)


@pytest.mark.parametrize('min_angle_rad', [0.0, 1e-9, 2e-9])
def test_the_second_stage_finds_the_partner_lemma_3_promises(min_angle_rad):
    # Below alpha* = 3e-9 the half window's edge had been COLLINEAR_RAD, more than half the
    # full window's (also COLLINEAR_RAD): s1(w) had no partner and the second stage raised
    # SolverError ('Lemma 3 rules this out') although the instance is feasible.
    instance = _near_collinear(min_angle_rad)
    fast = solve_greedy(instance)
    assert fast.check.valid and fast.num_sensors == 2       # the pair (1, 2) is valid
    result = two_stage_set_cover(instance)
    assert result.details['c1'].tolist() == [0]
    s1, s2 = result.details['s1'], result.details['s2']
    _, _, angle = pair_geometry(instance.candidates[s1], instance.candidates[s2],
                                instance.targets)
    edge = 0.5 * window_lower_edge(min_angle_rad)
    assert np.all(np.minimum(angle, math.pi - angle) >= edge)
    # Within its count factor of the optimum (2), and honest about the window it reached.
    assert result.num_sensors <= result.details['count_factor'] * fast.num_sensors
    assert result.status == STATUS_HALF_WINDOW and not result.check.valid
    assert result.details['min_angle_achieved_rad'] < COLLINEAR_RAD
    independent = two_stage_set_cover(instance, first_stage_free=False)
    assert independent.num_sensors == 2


@pytest.mark.parametrize('min_angle_rad', [0.0, 1e-9, 2.9e-9, 3e-9, 4e-9, 1e-6, 0.3,
                                           math.pi / 4.0, 1.2, math.pi / 2.0 - 1e-9])
def test_the_half_window_edge_is_at_most_half_the_full_one(min_angle_rad):
    edge = greedy._half_window_edge(min_angle_rad)
    assert edge <= 0.5 * window_lower_edge(min_angle_rad)
    assert edge >= 0.5 * COLLINEAR_RAD
    if min_angle_rad >= 4e-9:   # unchanged where COLLINEAR_RAD is below half the full edge
        assert edge == window_lower_edge(0.5 * min_angle_rad)


def test_auto_names_itself_when_neither_the_exact_search_nor_the_lp_answers(monkeypatch):
    # solve(algorithm='auto') falls back on the fast mode's placement when the exact solver
    # gives none, tightened by the LP bound; when the LP failed too, the result had said
    # algorithm 'greedy' (_with_lp_bound set 'auto' only after a solved LP).
    from sensor_placement_ros.core.errors import SolverError
    from sensor_placement_ros.core.placement import exact, solve

    def fails(*args, **kwargs):
        raise SolverError('no answer')

    monkeypatch.setattr(exact, 'solve_exact', fails)
    monkeypatch.setattr(exact, 'lp_lower_bound', fails)
    instance = make_instance([[0.0, 0.0], [4.0, 0.0], [4.0, 4.0], [0.0, 4.0]], [],
                             target_spacing_m=1.0, candidate_spacing_m=1.0,
                             model='constrained', min_angle_rad=0.5, max_distance_m=3.0)
    result = solve(instance, algorithm='auto', time_limit_s=5.0)
    assert result.algorithm == 'auto'
    assert result.check.valid
    assert result.lower_bound == solve(instance, algorithm='greedy').lower_bound
