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
Tests of the greedy placements: the fast mode, the paper's two-stage set cover, pruning.

Every fast-mode placement is run through the independent checker; the two-stage result is
checked against the paper's half-window guarantee with an angle computation written here;
counts are compared with brute-force optima of tiny instances.
"""

import itertools
import math
from pathlib import Path

from hypothesis import assume, example, given, HealthCheck, settings
from hypothesis import strategies as st
import numpy as np
import pytest

from sensor_placement_ros.core.coverage import build_coverage, check_placement
from sensor_placement_ros.core.errors import InfeasibleError, InvalidRequestError, SolverError
from sensor_placement_ros.core.instance import load_instance, make_instance
from sensor_placement_ros.core.placement import greedy
from sensor_placement_ros.core.placement.greedy import (
    build_pair_table, packing_lower_bound, remove_redundant, solve_greedy, STATUS_HALF_WINDOW,
    two_stage_set_cover)
from sensor_placement_ros.core.placement.result import STATUS_FEASIBLE, STATUS_OPTIMAL
from sensor_placement_ros.core.visibility import visibility_matrix
import shapely

CONFIG = Path(__file__).resolve().parents[1] / 'config'
SQUARE = [[0.0, 0.0], [1.0, 0.0], [1.0, 1.0], [0.0, 1.0]]
OBSTACLE = [[0.4, 0.4], [0.6, 0.4], [0.6, 0.6], [0.4, 0.6]]

unit = st.floats(min_value=0.0, max_value=1.0, allow_nan=False)
point = st.tuples(unit, unit)


@st.composite
def small_instances(draw, max_candidates=10, model='constrained'):
    """Random instances in the unit square, with or without a central obstacle."""
    with_obstacle = draw(st.booleans())
    obstacles = [OBSTACLE] if with_obstacle else []

    def free(p):
        return not (with_obstacle and 0.4 < p[0] < 0.6 and 0.4 < p[1] < 0.6)

    targets = draw(st.lists(point.filter(free), min_size=1, max_size=12, unique=True))
    candidates = draw(st.lists(point.filter(free), min_size=2, max_size=max_candidates,
                               unique=True))
    alpha = draw(st.floats(min_value=0.1, max_value=1.2))
    distance = draw(st.floats(min_value=0.4, max_value=1.5))
    if model == 'gdop':
        return make_instance(SQUARE, obstacles, targets=targets, candidates=candidates,
                             model='gdop', max_uncertainty=draw(st.floats(0.1, 2.0)))
    return make_instance(SQUARE, obstacles, targets=targets, candidates=candidates,
                         model='constrained', min_angle_rad=alpha, max_distance_m=distance)


def uncoverable_by_hand(instance, slack=0.0):
    """
    Return the targets without any valid pair, computed here from the model's definition.

    A candidate serves a target it is not on, within D* (+ ``slack`` m), whose sight line
    shapely finds in the closed free space; a pair of them serves it at an angle in
    [low − ``slack``, π − low + ``slack``], low = max(α* − 1e-9, 1e-9) (:func:`ray_angle`), with
    d_a·d_b/sin∠ ≤ U*·(1 + ``slack``) where U* is set (paper Eq. 1).  Nothing of
    build_coverage is used, so a fault there cannot move the solver and this reference alike.

    """
    free_space = instance.workspace.free_space
    low = max(instance.min_angle_rad - 1e-9, 1e-9) - slack
    u_star = instance.max_uncertainty * (1.0 + slack)
    uncoverable = []
    for t, target in enumerate(instance.targets):
        rays = [candidate - target for candidate in instance.candidates
                if 0.0 < math.hypot(*(candidate - target)) <= instance.max_distance_m + slack
                and free_space.covers(shapely.LineString([target, candidate]))]
        angles = [(ray_angle(a, b), math.hypot(*a) * math.hypot(*b))
                  for a, b in itertools.combinations(rays, 2)]
        if not any(low <= angle <= math.pi - low and math.sin(angle) > 0.0
                   and product / math.sin(angle) <= u_star for angle, product in angles):
            uncoverable.append(t)
    return uncoverable


def clearly_uncoverable(instance):
    """Return :func:`uncoverable_by_hand`'s targets; reject the example if rounding decides."""
    uncoverable = uncoverable_by_hand(instance)
    assume(uncoverable_by_hand(instance, slack=-1e-7) == uncoverable
           == uncoverable_by_hand(instance, slack=1e-7))
    return uncoverable


def brute_force_optimum(instance):
    """Return the smallest number of candidates that cover every target (None: infeasible)."""
    coverage = build_coverage(instance)
    table = build_pair_table(coverage, exact_test=True)
    if not table.coverable().all():
        return None
    for size in range(2, instance.num_candidates + 1):
        for subset in itertools.combinations(range(instance.num_candidates), size):
            mask = np.zeros(instance.num_candidates, dtype=bool)
            mask[list(subset)] = True
            if (table.covered_counts(mask) > 0).all():
                return size
    return None


def ray_angle(ray_a, ray_b):
    """Return the angle between two rays [rad]; unit vectors first, so tiny rays are fine."""
    unit_a = ray_a / math.hypot(*ray_a)
    unit_b = ray_b / math.hypot(*ray_b)
    return math.acos(max(-1.0, min(1.0, float(np.dot(unit_a, unit_b)))))


def half_window_holds(instance, sensors, half_angle):
    """
    Check by hand the paper's two-stage guarantee.

    Each target needs two placed sensors that both see it within D* at an angle in
    [half_angle, pi - half_angle].

    """
    seen = visibility_matrix(instance.workspace, instance.targets, sensors,
                             max_range_m=instance.max_distance_m)
    for t, target in enumerate(instance.targets):
        rays = sensors[seen[t]] - target
        rays = rays[np.hypot(rays[:, 0], rays[:, 1]) > 0.0]
        ok = False
        for a, b in itertools.combinations(range(len(rays)), 2):
            angle = ray_angle(rays[a], rays[b])
            if half_angle - 1e-9 <= angle <= math.pi - half_angle + 1e-9:
                ok = True
                break
        if not ok:
            return False
    return True


def test_pair_table_has_every_valid_pair_once():
    instance = make_instance(SQUARE, [OBSTACLE], target_spacing_m=0.25,
                             candidate_spacing_m=0.3, model='constrained',
                             min_angle_rad=math.pi / 4, max_distance_m=0.6)
    coverage = build_coverage(instance)
    table = build_pair_table(coverage)
    assert np.all(table.first < table.second)
    assert np.all(np.diff(table.target) >= 0)
    for t in range(instance.num_targets):
        candidates, valid = coverage.target_pairs(t)
        i, j = np.nonzero(np.triu(valid, k=1))
        expected = set(zip(candidates[i].tolist(), candidates[j].tolist()))
        rows = slice(table.target_start[t], table.target_start[t + 1])
        got = list(zip(table.first[rows].tolist(), table.second[rows].tolist()))
        assert len(got) == len(set(got))
        assert set(got) == expected


@settings(max_examples=40, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(small_instances())
def test_direction_window_test_agrees_with_the_checker_test(instance):
    coverage = build_coverage(instance)
    by_direction = build_pair_table(coverage)
    exact = build_pair_table(coverage, exact_test=True)
    assert np.array_equal(by_direction.target, exact.target)
    assert np.array_equal(by_direction.first, exact.first)
    assert np.array_equal(by_direction.second, exact.second)


@settings(max_examples=30, deadline=None, suppress_health_check=[HealthCheck.too_slow,
                                                                 HealthCheck.filter_too_much])
@given(small_instances())
def test_fast_mode_names_the_uncoverable_targets(instance):
    expected_uncoverable = clearly_uncoverable(instance)
    assume(expected_uncoverable)
    with pytest.raises(InfeasibleError) as raised:
        solve_greedy(instance, time_limit_s=0.05)
    assert raised.value.uncovered_targets.tolist() == expected_uncoverable
    assert np.allclose(raised.value.uncovered_points, instance.targets[expected_uncoverable])


@settings(max_examples=40, deadline=None, suppress_health_check=[HealthCheck.too_slow,
                                                                 HealthCheck.filter_too_much])
@given(small_instances())
def test_fast_mode_gives_valid_placements(instance):
    # Split from the infeasible case: as one test, 29 of 40 examples had taken that branch.
    assume(not clearly_uncoverable(instance))
    result = solve_greedy(instance, time_limit_s=0.05)
    check = check_placement(instance, result.sensors)
    assert check.valid and result.check.valid
    assert np.allclose(result.sensors, instance.candidates[result.candidate_indices])
    assert 2 <= result.lower_bound <= result.num_sensors
    assert result.status == (STATUS_OPTIMAL if result.lower_bound == result.num_sensors
                             else STATUS_FEASIBLE)
    assert result.details['min_angle_achieved_rad'] >= instance.min_angle_rad - 1e-9


@settings(max_examples=15, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(small_instances(model='gdop'))
def test_fast_mode_respects_u_star_of_the_gdop_model(instance):
    assume(not clearly_uncoverable(instance))
    result = solve_greedy(instance, time_limit_s=0.05)
    assert result.check.valid
    assert result.check.max_uncertainty <= instance.max_uncertainty * (1 + 1e-9)


@settings(max_examples=30, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(small_instances())
def test_sparse_engine_gives_valid_placements_too(instance):
    assume(not clearly_uncoverable(instance))
    with pytest.MonkeyPatch.context() as patch:
        patch.setattr(greedy, 'DENSE_LIMIT_BYTES', 0)
        engine = greedy._Engine(build_pair_table(build_coverage(instance)),
                                np.random.default_rng(0))
        assert isinstance(engine.validity, greedy._SparseValidity)
        result = solve_greedy(instance, time_limit_s=0.05)
    assert result.check.valid


def _checker_that_rejects(target, times):
    """Return a check_placement that reports ``target`` uncovered its first ``times`` calls."""
    import dataclasses
    calls = []

    def check(instance, sensors, **kwargs):
        real = check_placement(instance, sensors, **kwargs)
        calls.append(len(sensors))
        if len(calls) > times:
            return real
        return dataclasses.replace(real, valid=False,
                                   uncovered_targets=np.array([target], dtype=np.int64))
    return check, calls


def test_the_greedy_repairs_a_target_the_checker_rejects(monkeypatch):
    # The table and the checker may disagree within ~1e-9 rad of the window's edge; the
    # greedy then adds the nearest valid pair of that target and checks again.
    instance = load_instance(CONFIG / 'paper_env1.yaml')
    unpatched = solve_greedy(instance, time_limit_s=0.2)
    check, calls = _checker_that_rejects(0, times=1)
    monkeypatch.setattr(greedy, 'check_placement', check)
    result = solve_greedy(instance, time_limit_s=0.2)
    assert result.details['checker_repairs'] == 1 and len(calls) == 2
    assert result.check.valid and check_placement(instance, result.sensors).valid
    assert result.num_sensors >= unpatched.num_sensors
    # A checker that never agrees ends in SolverError, never in an unchecked placement.
    check, _ = _checker_that_rejects(0, times=1000)
    monkeypatch.setattr(greedy, 'check_placement', check)
    with pytest.raises(SolverError, match='fails the checker'):
        solve_greedy(instance, time_limit_s=0.2)


@settings(max_examples=40, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(small_instances(), st.integers(0, 2 ** 32 - 1))
def test_sparse_validity_answers_as_the_dense_one(instance, seed):
    table = build_pair_table(build_coverage(instance))
    engine = greedy._Engine(table, np.random.default_rng(0))
    dense = greedy._DenseValidity(table, engine.reach_start, engine.reach, engine.count_type)
    sparse = greedy._SparseValidity(table)
    rng = np.random.default_rng(seed)
    num_t, num_c = table.num_targets, table.num_candidates
    first, second = rng.integers(0, num_c, 12), rng.integers(0, num_c, 12)
    assert np.array_equal(sparse.pair_targets(first, second), dense.pair_targets(first, second))
    for candidate in range(num_c):
        rows = engine.reach[engine.reach_start[candidate]:engine.reach_start[candidate + 1]]
        by_dense = np.zeros((num_t, num_c), engine.count_type)
        by_sparse = np.zeros((num_t, num_c), engine.count_type)
        dense.bump(by_dense, candidate, rows, 1)
        sparse.bump(by_sparse, candidate, rows, 1)
        assert np.array_equal(by_sparse, by_dense)


def test_pair_table_holds_narrow_indices():
    # Two bytes an index below 32,768 targets and candidates, not eight: the table of a
    # 2,000 x 800 instance holds about 30 M pairs.
    instance = make_instance(SQUARE, [OBSTACLE], target_spacing_m=0.25,
                             candidate_spacing_m=0.3, model='constrained',
                             min_angle_rad=math.pi / 4, max_distance_m=0.6)
    table = build_pair_table(build_coverage(instance))
    assert table.num_pairs > 0
    assert table.target.dtype == table.first.dtype == table.second.dtype == np.int16
    sparse = greedy._SparseValidity(table)
    assert sparse.target.dtype == sparse.partner.dtype == np.int16
    for count in (1, 2 ** 15 - 1, 2 ** 15, 2 ** 31 - 1, 2 ** 31):
        index_type = greedy._index_type(count)
        assert np.iinfo(index_type).max >= count - 1
        assert np.dtype(index_type).itemsize <= (2 if count < 2 ** 15 else 4 if count < 2 ** 31
                                                 else 8)


def test_flat_keys_of_narrow_indices_do_not_wrap_around():
    # Each index fits its narrow type, but row * num_cols + col does not: 16 bits wrap at
    # 32,767, 32 bits at 2**31 - 1 (here 70,000 targets x 40,000 candidates).
    cases = [(np.int16, 32_766, 32_766, 32_767), (np.int16, 200, 150, 300),
             (np.int32, 69_999, 39_999, 40_000), (np.int32, 2 ** 31 - 2, 2 ** 31 - 2, 2 ** 31 - 1)]
    types = set()
    for index_type, row, col, num_cols in cases:
        rows = np.array([0, row // 2, row], dtype=index_type)
        cols = np.array([col, 0, col], dtype=index_type)
        flat = greedy._flat_index(rows, cols, num_cols)
        expected = [int(r) * num_cols + int(c) for r, c in zip(rows, cols)]
        assert flat.tolist() == expected
        types.add(flat.dtype)
    assert max(expected) > 2 ** 32 and types == {np.dtype(np.int64)}


def _random_pair_table(num_targets, num_candidates, pairs_per_target, seed, index_type):
    """Return a PairTable of random distinct valid pairs, with indices of ``index_type``."""
    rng = np.random.default_rng(seed)
    size = num_targets * pairs_per_target
    target = rng.integers(0, num_targets, size)
    ends = np.sort(rng.choice(num_candidates, (size, 2), replace=True), axis=1)
    keep = ends[:, 0] < ends[:, 1]
    key = np.unique((target[keep] * num_candidates + ends[keep, 0]) * num_candidates
                    + ends[keep, 1])
    target, rest = np.divmod(key, num_candidates ** 2)
    first, second = np.divmod(rest, num_candidates)
    return greedy.PairTable(num_targets, num_candidates, target.astype(index_type),
                            first.astype(index_type), second.astype(index_type),
                            greedy._starts(target, num_targets))


def test_a_narrow_table_answers_as_an_int64_one(monkeypatch):
    # 300 candidates and 150 targets: target * 300 and first * 300 wrap around in int16, so
    # every expression that combines indices must widen them first.
    num_t, num_c = 150, 300
    narrow = _random_pair_table(num_t, num_c, 6, seed=3, index_type=np.int16)
    wide = _random_pair_table(num_t, num_c, 6, seed=3, index_type=np.int64)
    assert int(narrow.target.max()) * num_c > 2 ** 15 < int(narrow.first.max()) * num_c
    assert packing_lower_bound(narrow) == packing_lower_bound(wide) > 2
    mask = np.random.default_rng(4).random(num_t) < 0.5
    expected = np.zeros((num_c, num_c), dtype=np.int64)
    in_mask = mask[wide.target]
    np.add.at(expected, (wide.first[in_mask], wide.second[in_mask]), 1)
    counts = np.bincount(narrow.pair_keys(mask), minlength=num_c * num_c)
    assert np.array_equal(counts.reshape(num_c, num_c), expected)
    monkeypatch.setattr(greedy, 'DENSE_LIMIT_BYTES', 0)
    solutions = []
    for table in (narrow, wide):
        engine = greedy._Engine(table, np.random.default_rng(0))
        assert isinstance(engine.validity, greedy._SparseValidity)
        solution = engine.greedy(engine.start(np.zeros(num_c, dtype=bool)), np.arange(num_t))
        solutions.append(engine.prune(solution))
    assert np.array_equal(solutions[0].selected, solutions[1].selected)
    assert np.array_equal(solutions[0].partners, solutions[1].partners)


@settings(max_examples=30, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(small_instances(max_candidates=8))
def test_counts_between_brute_force_optimum_and_a_sane_factor(instance):
    optimum = brute_force_optimum(instance)
    assume(optimum is not None)
    result = solve_greedy(instance, time_limit_s=0.05)
    table = build_pair_table(build_coverage(instance))
    assert packing_lower_bound(table) <= optimum <= result.num_sensors <= 2 * optimum
    raw = solve_greedy(instance, local_search=False)
    assert optimum <= raw.num_sensors
    assert result.num_sensors <= raw.num_sensors


@settings(max_examples=40, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(small_instances())
@example(make_instance(SQUARE, [], targets=[[0.0, 0.0], [0.0, 0.5], [1.0, 0.0]],
                       candidates=[[0.0, 1e-300], [0.75, 0.5], [0.875, 0.0]],
                       model='constrained', min_angle_rad=1.0, max_distance_m=0.9375))
def test_two_stage_guarantees_the_half_window(instance):
    assume(not clearly_uncoverable(instance))
    result = two_stage_set_cover(instance)
    half = 0.5 * instance.min_angle_rad
    assert half_window_holds(instance, result.sensors, half)
    assert result.details['min_angle_achieved_rad'] >= half - 1e-9
    assert result.details['full_window_holds'] == result.check.valid
    assert set(result.details['c1']) | set(result.details['c2']) \
        == set(result.candidate_indices)
    if result.check.valid:
        assert result.status in (STATUS_FEASIBLE, STATUS_OPTIMAL)
    else:
        assert result.status == STATUS_HALF_WINDOW
        assert 'half window' in result.message
    # s1(w) sees w and is in C1; s2(w) is placed and makes the half window with it.
    s1, s2 = result.details['s1'], result.details['s2']
    assert set(s1) <= set(result.details['c1'])
    rays_1 = instance.candidates[s1] - instance.targets
    rays_2 = instance.candidates[s2] - instance.targets
    angle = np.array([ray_angle(a, b) for a, b in zip(rays_1, rays_2)])
    assert np.all(angle >= half - 1e-9) and np.all(angle <= math.pi - half + 1e-9)
    # The paper's wording, C2 an independent cover: the same guarantee.
    independent = two_stage_set_cover(instance, first_stage_free=False)
    assert half_window_holds(instance, independent.sensors, half)
    assert set(independent.details['c1']) == set(result.details['c1'])


@settings(max_examples=30, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(small_instances(max_candidates=8))
def test_two_stage_count_is_within_its_log_factor_of_the_optimum(instance):
    optimum = brute_force_optimum(instance)
    assume(optimum is not None)
    for first_stage_free in (True, False):
        result = two_stage_set_cover(instance, first_stage_free=first_stage_free)
        factor = result.details['count_factor']
        assert result.num_sensors <= factor * optimum
        assert result.lower_bound <= optimum
        assert f'at most {factor:.4g} times the optimum' in result.message


def test_two_stage_count_factor_by_hand():
    # One target at the centre, candidates east, north and west within D*: stage 1 takes
    # east (the lowest index of the three equal sets, n1 = 1); east's half-window partners
    # (alpha*/2 = 30 deg) are north only (west is collinear), n2 = 1: H(1) + H(1) = 2.
    instance = make_instance(SQUARE, [], targets=[[0.5, 0.5]],
                             candidates=[[0.8, 0.5], [0.5, 0.8], [0.2, 0.5]],
                             model='constrained', min_angle_rad=math.radians(60),
                             max_distance_m=0.4)
    result = two_stage_set_cover(instance)
    assert result.details['c1'].tolist() == [0] and result.details['c2'].tolist() == [1]
    assert result.details['count_factor'] == 2.0
    # A second target 0.05 m below: every candidate sees both (n1 = 2), east covers both in
    # stage 1, and north makes 90 and 80.5 deg with east at them, west 180 and 161 deg
    # (outside [30, 150] deg): n2 = 2, H(2) + H(2) = 3.
    two = make_instance(SQUARE, [], targets=[[0.5, 0.5], [0.5, 0.45]],
                        candidates=[[0.8, 0.5], [0.5, 0.8], [0.2, 0.5]],
                        model='constrained', min_angle_rad=math.radians(60),
                        max_distance_m=0.4)
    result = two_stage_set_cover(two)
    assert result.details['c1'].tolist() == [0] and result.details['c2'].tolist() == [1]
    assert result.details['count_factor'] == 3.0


@settings(max_examples=30, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(small_instances())
def test_remove_redundant_leaves_no_removable_sensor(instance):
    assume(not clearly_uncoverable(instance))
    coverage = build_coverage(instance)
    everything = np.arange(instance.num_candidates)
    kept = remove_redundant(coverage, everything)
    assert check_placement(instance, instance.candidates[kept]).valid
    for index in range(len(kept)):
        fewer = np.delete(kept, index)
        assert not check_placement(instance, instance.candidates[fewer]).valid


def test_hand_case_one_target_needs_a_right_angle_pair():
    # One target at the centre; candidates east, north-east (30 deg) and north.  With
    # alpha* = 50 deg, east+north-east (30 deg) fails, north-east+north (60 deg) and
    # east+north (90 deg) work: two sensors, and the packing bound proves it.
    target = [[0.5, 0.5]]
    east, north_east = [0.8, 0.5], [0.5 + 0.3 * math.cos(math.pi / 6),
                                    0.5 + 0.3 * math.sin(math.pi / 6)]
    north = [0.5, 0.8]
    instance = make_instance(SQUARE, [], targets=target, candidates=[east, north_east, north],
                             model='constrained', min_angle_rad=math.radians(50),
                             max_distance_m=0.4)
    result = solve_greedy(instance)
    assert result.num_sensors == 2 and result.lower_bound == 2
    assert result.status == STATUS_OPTIMAL
    assert 2 in result.candidate_indices
    table = build_pair_table(build_coverage(instance))
    assert sorted(zip(table.first.tolist(), table.second.tolist())) == [(0, 2), (1, 2)]


def test_packing_bound_counts_disjoint_targets():
    # Two far-apart targets, each with its own three candidates within D* = 0.2: every
    # valid placement needs 2 + 2 sensors, and the packing bound says 4.
    targets = [[0.2, 0.2], [0.8, 0.8]]
    candidates = []
    for x, y in targets:
        candidates += [[x + 0.1, y], [x, y + 0.1], [x - 0.1, y]]
    instance = make_instance(SQUARE, [], targets=targets, candidates=candidates,
                             model='constrained', min_angle_rad=math.pi / 4,
                             max_distance_m=0.2)
    result = solve_greedy(instance)
    assert result.lower_bound == 4 and result.num_sensors == 4
    assert result.status == STATUS_OPTIMAL


def test_infeasible_instance_names_the_targets():
    # Target 1 in the corner sees candidates only beyond D*; target 2 sees one candidate.
    targets = [[0.5, 0.5], [0.05, 0.05], [0.95, 0.95]]
    candidates = [[0.5, 0.8], [0.8, 0.5], [0.2, 0.5], [0.95, 0.75]]
    instance = make_instance(SQUARE, [], targets=targets, candidates=candidates,
                             model='constrained', min_angle_rad=math.pi / 4,
                             max_distance_m=0.35)
    for solver in (solve_greedy, two_stage_set_cover):
        with pytest.raises(InfeasibleError) as raised:
            solver(instance)
        assert raised.value.uncovered_targets.tolist() == [1, 2]
        assert np.allclose(raised.value.uncovered_points, [[0.05, 0.05], [0.95, 0.95]])
        assert 'index 1' in str(raised.value)


def test_bad_arguments_are_refused():
    instance = make_instance(SQUARE, [], target_spacing_m=0.3, candidate_spacing_m=0.3,
                             model='constrained', min_angle_rad=0.5, max_distance_m=0.8)
    with pytest.raises(InvalidRequestError, match='variant'):
        solve_greedy(instance, variant='nonsense')
    with pytest.raises(InvalidRequestError, match='time_limit'):
        solve_greedy(instance, time_limit_s=-1.0)
    with pytest.raises(InvalidRequestError, match='time_limit'):
        solve_greedy(instance, time_limit_s=float('nan'))
    gdop = make_instance(SQUARE, [], target_spacing_m=0.3, candidate_spacing_m=0.3,
                         model='gdop', max_uncertainty=1.0)
    with pytest.raises(InvalidRequestError, match='angle-window'):
        two_stage_set_cover(gdop)


def test_two_stage_full_variant_is_valid():
    instance = make_instance(SQUARE, [OBSTACLE], target_spacing_m=0.15,
                             candidate_spacing_m=0.15, model='constrained',
                             min_angle_rad=math.pi / 4, max_distance_m=0.5)
    for local_search in (False, True):
        result = solve_greedy(instance, variant='two_stage_full', local_search=local_search,
                              time_limit_s=0.1)
        assert result.check.valid
        assert result.details['variant'] == 'two_stage_full'


@pytest.mark.parametrize('name, targets, candidates', [
    ('paper_env1.yaml', 68, 84), ('paper_env2.yaml', 64, 73)])
def test_section_vi_instances_load_and_are_feasible(name, targets, candidates):
    instance = load_instance(CONFIG / name)
    assert (instance.num_targets, instance.num_candidates) == (targets, candidates)
    assert instance.model.name == 'constrained'
    assert instance.max_distance_m == pytest.approx(0.4)
    assert instance.min_angle_rad == pytest.approx(math.pi / 4)
    assert instance.workspace.bounds == (0.0, 0.0, 1.0, 1.0)
    assert len(instance.workspace.obstacles) >= 2
    assert not uncoverable_by_hand(instance)
    result = solve_greedy(instance, time_limit_s=0.2)
    assert result.check.valid
    two_stage = two_stage_set_cover(instance)
    assert two_stage.details['min_angle_achieved_rad'] >= math.pi / 8 - 1e-9


def test_a_pair_table_beyond_its_limit_is_refused_and_auto_runs_the_exact_solver(monkeypatch):
    # The table grows with the square of the candidates each target sees: a room inside the
    # request limits could need gigabytes (and minutes) before the first greedy move.
    from sensor_placement_ros.core.errors import TooLargeError
    from sensor_placement_ros.core.placement import solve
    instance = load_instance(str(CONFIG / 'paper_env1.yaml'))
    table = build_pair_table(build_coverage(instance))
    with pytest.raises(TooLargeError, match=f'more than {table.num_pairs - 1:,} pairs'):
        build_pair_table(build_coverage(instance), max_pairs=table.num_pairs - 1)
    assert build_pair_table(build_coverage(instance),
                            max_pairs=table.num_pairs).num_pairs == table.num_pairs
    monkeypatch.setattr(greedy, 'MAX_TABLE_PAIRS', table.num_pairs // 2)
    with pytest.raises(TooLargeError, match='or algorithm exact'):
        solve(instance, 'greedy')
    lines = []
    result = solve(instance, 'auto', time_limit_s=60.0, progress=lines.append)
    assert result.status == STATUS_OPTIMAL and result.algorithm == 'auto'
    assert result.num_sensors == 12 and result.check.valid   # README: env 1 ILP 12
    assert any(line.startswith('no fast-mode start (the fast mode') for line in lines)


def test_the_fast_mode_reports_its_long_steps(monkeypatch):
    monkeypatch.setattr(greedy, 'PROGRESS_PERIOD_S', 0.0)
    instance = load_instance(str(CONFIG / 'paper_env1.yaml'))
    lines = []
    result = solve_greedy(instance, progress=lines.append)
    assert any(line.startswith('fast mode: valid pairs of 68 of 68 targets') for line in lines)
    assert any(line.startswith('fast mode: greedy cover of ') for line in lines)
    assert lines[-1] == f'fast mode: {result.num_sensors} sensors; checking them'
