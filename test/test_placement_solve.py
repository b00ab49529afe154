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

"""How :func:`placement.solve` combines the fast mode and the exact solver (auto)."""

import pytest
from sensor_placement_ros.core.errors import InfeasibleError
from sensor_placement_ros.core.instance import make_instance
from sensor_placement_ros.core.placement import exact, greedy, solve, STATUS_FEASIBLE
from sensor_placement_ros.core.placement import STATUS_OPTIMAL


def _room():
    return make_instance([[0, 0], [4, 0], [4, 3], [0, 3]],
                         [[[1.8, 1.2], [2.2, 1.2], [2.2, 1.8], [1.8, 1.8]]],
                         target_spacing_m=0.5, candidate_spacing_m=1.0, model='constrained',
                         min_angle_rad=0.7854, max_distance_m=2.0)


@pytest.mark.parametrize('algorithm, limit_s, expected_s', [
    ('greedy', 60.0, greedy.DEFAULT_SEARCH_TIME_S), ('greedy', 0.05, 0.05),
    ('auto', 60.0, greedy.DEFAULT_SEARCH_TIME_S), ('auto', 0.4, 0.1)])
def test_the_time_limit_bounds_the_fast_modes_local_search(monkeypatch, algorithm,
                                                           limit_s, expected_s):
    # The fast mode had always searched for its 0.3 s default, whatever the limit.
    budgets = []
    real = greedy.solve_greedy

    def recording(*args, **kwargs):
        budgets.append(kwargs.get('time_limit_s'))
        return real(*args, **kwargs)

    monkeypatch.setattr(greedy, 'solve_greedy', recording)
    solve(_room(), algorithm=algorithm, time_limit_s=limit_s)
    assert len(budgets) == 1 and budgets[0] == pytest.approx(expected_s, abs=0.02)
    assert budgets[0] <= expected_s


def test_auto_leaves_a_fast_mode_infeasibility_verdict_to_the_exact_solver(monkeypatch):
    # A fast-mode InfeasibleError used to end auto at once, without the exact solver.
    def refusing(*args, **kwargs):
        raise InfeasibleError('1 of 1 targets have no valid pair (the fast mode)')

    monkeypatch.setattr(greedy, 'solve_greedy', refusing)
    result = solve(_room(), algorithm='auto', time_limit_s=30.0)
    assert result.algorithm == 'auto' and result.status == STATUS_OPTIMAL
    assert result.check.valid
    assert result.num_sensors == solve(_room(), algorithm='exact').num_sensors


def test_auto_keeps_the_better_of_the_two_lower_bounds(monkeypatch):
    # When the exact run (cut short here) proved less than the fast mode's own bound, auto
    # had reported the weaker one.
    fast = greedy.solve_greedy(_room())
    assert fast.lower_bound >= 2
    real = exact.solve_exact

    def weak(*args, **kwargs):
        result = real(*args, **kwargs)
        result.lower_bound, result.status = 1, STATUS_FEASIBLE
        return result

    monkeypatch.setattr(exact, 'solve_exact', weak)
    result = solve(_room(), algorithm='auto', time_limit_s=30.0)
    assert result.lower_bound == fast.lower_bound
    assert result.details['lower_bound_kind'] == fast.details['lower_bound_kind']
    assert f'raises the lower bound to {fast.lower_bound}' in result.message
    assert result.status == (STATUS_OPTIMAL if fast.lower_bound >= result.num_sensors
                             else STATUS_FEASIBLE)
