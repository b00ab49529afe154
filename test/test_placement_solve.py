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

import itertools
import math
from typing import Optional

import numpy as np
import pytest
from sensor_placement_ros.core.coverage import check_placement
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


def _alpha_near_right_angle_room(num_targets: int):
    """Two targets that see the pair (a, b) at α* - 5e-9 rad, each with its own right pair."""
    alpha = 1.5707
    theta = alpha - 5e-9
    a, b = np.array([-1.0, 0.0]), np.array([1.0, 0.0])
    radius, height = 1.0 / math.sin(theta), math.cos(theta) / math.sin(theta)
    targets = [np.array([radius * math.cos(t), height + radius * math.sin(t)])
               for t in (1.2, 1.9)][:num_targets]
    candidates = [a, b]
    for target, side in zip(targets, (5.0, -5.0)):
        candidates += [target + [0.0, 5.0], target + [side, 0.0]]
    return make_instance([[-10, -10], [10, -10], [10, 10], [-10, 10]], (), targets=targets,
                         candidates=candidates, model='constrained', min_angle_rad=alpha)


def _rounded_quarter_pi_rooms():
    """π/4 typed as 0.7853981637 (3e-10 rad above it) with exact 45-degree pairs."""
    one = make_instance([[-5, -5], [5, -5], [5, 5], [-5, 5]], (), targets=[[0, 0]],
                        candidates=[[2, 0], [1, 1], [3, 0]], model='constrained',
                        min_angle_rad=0.7853981637)
    two = make_instance([[0, 0], [6, 0], [6, 6], [0, 6]], (),
                        targets=[[1.0, 0.0], [3.0, 4.0]],
                        candidates=[[5.0, 2.0], [2.0, 6.0], [4.0, 5.0], [2.0, 1.0], [0.0, 1.0],
                                    [0.0, 6.0], [0.0, 4.0], [4.0, 2.0], [1.0, 2.0]],
                        model='constrained', min_angle_rad=0.7853981637, max_distance_m=3.0)
    return [one, two]


def _smallest_checked_cover(instance) -> Optional[int]:
    """Return the size of the smallest candidate subset the checker accepts (brute force)."""
    for size in range(2, instance.num_candidates + 1):
        for subset in itertools.combinations(range(instance.num_candidates), size):
            if check_placement(instance, instance.candidates[list(subset)],
                               fine_points=instance.targets).valid:
                return size
    return None


@pytest.mark.parametrize('instance', [_alpha_near_right_angle_room(1),
                                      _alpha_near_right_angle_room(2),
                                      *_rounded_quarter_pi_rooms()])
def test_every_algorithm_and_the_checker_share_one_angle_test(instance):
    # The fast mode's table (sin ≥ sin α*·(1 - 1e-12)), the checker (with a relative slack
    # that reached 1.4e-6 rad near π/2) and pair_is_valid (the exact model: ∠ ≥ α* - 1e-9)
    # had each tested the angle window their own way: greedy claimed 'optimal' with a
    # bound above the optimum, greedy and auto called a feasible room infeasible, exact
    # claimed 'optimal' for 4 where 2 passed the checker.
    optimum = _smallest_checked_cover(instance)
    for algorithm in ('exact', 'greedy', 'auto'):
        if optimum is None:
            with pytest.raises(InfeasibleError):
                solve(instance, algorithm=algorithm, time_limit_s=10.0)
            continue
        result = solve(instance, algorithm=algorithm, time_limit_s=10.0)
        assert result.check.valid and result.lower_bound <= optimum <= result.num_sensors
        if algorithm != 'greedy' or result.status == STATUS_OPTIMAL:
            assert (result.status, result.num_sensors) == (STATUS_OPTIMAL, optimum), algorithm


def test_the_range_models_threshold_is_tested_alike_everywhere():
    # U* = sqrt(2) to 10 digits: the 45-degree pairs have U = sqrt(2) > U*.  The fast mode's
    # table had tested the implied angle window alone (1e-9 rad tolerance) and took them:
    # greedy and auto ended in 'SolverError: internal error ... please report'.
    instance = make_instance([[0, 0], [8, 0], [8, 4], [0, 4]],
                             [[[3, 1], [5, 1], [5, 3], [3, 3]]], target_spacing_m=1.0,
                             candidate_spacing_m=1.0, model='range',
                             max_uncertainty=1.414213562, max_distance_m=3.0)
    messages = set()
    for algorithm in ('exact', 'greedy', 'auto'):
        with pytest.raises(InfeasibleError) as caught:
            solve(instance, algorithm=algorithm, time_limit_s=10.0)
        messages.add(str(caught.value))
    assert len(messages) == 1 and messages.pop().startswith('4 of 32 targets have no valid')


@pytest.mark.parametrize('scale, feasible', [(1.0 + 0.5e-12, True), (1.0 + 2e-12, False)])
def test_every_algorithm_takes_u_star_within_the_same_1e_12(scale, feasible):
    # The range model's U of (3, 4) and (4, 3) at the origin is |a||b| / |a x b| = 25 / 7.
    # Feasible is U <= U*·(1 + 1e-12) for the checker; the fast mode's pair table had been
    # free to use another slack (none, or 1e-10, passed every test): it then called the
    # first room infeasible, or took a pair the checker refuses in the second.
    instance = make_instance([[-6, -6], [6, -6], [6, 6], [-6, 6]], (), targets=[[0, 0]],
                             candidates=[[3, 4], [4, 3]], model='range',
                             max_uncertainty=25.0 / 7.0 / scale)
    for algorithm in ('exact', 'greedy', 'auto'):
        if feasible:
            result = solve(instance, algorithm=algorithm, time_limit_s=10.0)
            assert (result.num_sensors, result.status) == (2, STATUS_OPTIMAL), algorithm
            assert result.check.valid and result.max_uncertainty == pytest.approx(25.0 / 7.0)
        else:
            with pytest.raises(InfeasibleError, match='^1 of 1 targets have no valid pair'):
                solve(instance, algorithm=algorithm, time_limit_s=10.0)
