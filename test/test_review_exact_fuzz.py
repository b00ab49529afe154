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
Exactness review: the exact placement against brute force on tiny random instances.

Every installed back end and formulation, one and two tree threads, solve(algorithm='exact'
and 'auto'), on instances of 4-12 candidates with an obstacle or none, targets on edges,
vertices and on each other, every built-in model and a user model, D*, α* from 0 to past π/3,
directional cameras at a few headings or one fixed heading each.  The brute force judges each
pair of candidates with ``evaluate_placement`` (the checker's core, which shares no code with
the solvers) and enumerates subsets by increasing size; the best subset and every returned
placement go through ``check_placement``.
"""

import itertools
import math

from hypothesis import assume, given, HealthCheck, settings, strategies as st
import numpy as np
import pytest

from sensor_placement_ros.core.coverage import build_coverage, check_placement, \
    evaluate_placement
from sensor_placement_ros.core.errors import InfeasibleError, InvalidRequestError, SolverError
from sensor_placement_ros.core.instance import make_instance
from sensor_placement_ros.core.models import make_model, pair_geometry
from sensor_placement_ros.core.placement import branch_and_cut, exact, solve
from sensor_placement_ros.core.placement.cuts import window_exact
from sensor_placement_ros.core.placement.exact import available_solvers, lp_lower_bound, \
    solve_exact
from sensor_placement_ros.core.placement.result import STATUS_FEASIBLE, STATUS_OPTIMAL
from small_instances import random_instance

SOLVERS = available_solvers()
ROOM = [[0.0, 0.0], [2.0, 0.0], [2.0, 2.0], [0.0, 2.0]]
BOX = [[0.9, 0.6], [1.1, 0.6], [1.1, 1.4], [0.9, 1.4]]
SETTINGS = {'deadline': None, 'derandomize': True,
            'suppress_health_check': [HealthCheck.too_slow, HealthCheck.filter_too_much]}


def _distance_weighted(sensor_a, sensor_b, targets):
    """Return (d_a + 2 d_b) / |sin| (a user model, not symmetric in the two sensors)."""
    distance_a, distance_b, angle = pair_geometry(sensor_a, sensor_b, targets)
    with np.errstate(divide='ignore', invalid='ignore'):
        return (distance_a + 2.0 * distance_b) / np.abs(np.sin(angle))


USER_MODEL = make_model('weighted', _distance_weighted)

# Millimetres, or a quarter-metre lattice whose pairs meet at exactly 45 and 90 degrees and
# at U exactly on U* (the thresholds below include those values).
coordinate = st.one_of(st.floats(0.0, 2.0, allow_nan=False).map(lambda v: round(v, 3)),
                       st.integers(0, 8).map(lambda v: 0.25 * v))
free_point = st.tuples(coordinate, coordinate)
edge_point = st.one_of(
    st.sampled_from([(0.0, 0.0), (2.0, 2.0), (0.0, 2.0), (0.9, 0.6), (1.1, 1.4)]),
    coordinate.map(lambda v: (v, 0.0)), coordinate.map(lambda v: (2.0, v)),
    st.floats(0.6, 1.4).map(lambda v: (0.9, round(v, 3))))


@st.composite
def tiny_instances(draw, feasible=False):
    """
    Draw a small instance (4-12 candidates, 1-7 targets); None if make_instance refuses.

    ``feasible``: the targets no pair covers are left out (None if that leaves none).

    """
    obstacles = [BOX] if draw(st.booleans()) else []

    def free(points):
        if not obstacles:
            return points
        return [p for p in points if not (0.9 < p[0] < 1.1 and 0.6 < p[1] < 1.4)]

    targets = free(draw(st.lists(st.one_of(free_point, edge_point), min_size=1, max_size=6)))
    assume(targets)
    if draw(st.booleans()):
        targets.append(targets[0])          # coincident targets
    kind = draw(st.sampled_from(['gdop', 'range', 'constrained', 'user']))
    alpha = draw(st.sampled_from([0.0, 0.3, math.pi / 4.0, 0.7853981637, math.atan(0.5),
                                  math.pi / 3.0, 1.2, math.pi / 2.0 - 1e-9]))
    d_star = draw(st.sampled_from([None, None, 1.0, 0.25 * math.hypot(3.0, 4.0), 2.5, 4.0]))
    if kind == 'gdop':
        u_star = draw(st.sampled_from([0.5, 0.25 * math.sqrt(2.0), 1.5, 3.0, 6.0, 20.0]))
    elif kind == 'range':
        u_star = draw(st.sampled_from([1.0, math.sqrt(2.0), 1.414213562, 2.0 / math.sqrt(3.0),
                                       2.0, 10.0]))
    elif kind == 'user':
        u_star = draw(st.sampled_from([3.0, 6.0, 20.0]))
    else:
        u_star = draw(st.sampled_from([None, None, 1.5, 3.0]))
        if u_star is None and alpha == 0.0 and d_star is None:
            alpha = 0.3
    directional = draw(st.integers(0, 2)) == 0
    view = None
    headings = None
    fixed = None
    if directional:
        view = draw(st.sampled_from([math.pi / 2.0, 2.5, 4.0]))
        if draw(st.booleans()):
            headings = draw(st.integers(2, 3))
            locations = draw(st.integers(2, 12 // headings))
        else:
            locations = draw(st.integers(4, 10))
    else:
        locations = draw(st.integers(6, 12))
    candidates = free(draw(st.lists(free_point, min_size=locations, max_size=locations,
                                    unique=True)))
    assume(len(candidates) * (headings or 1) >= 4)
    if directional and headings is None:
        fixed = draw(st.lists(st.floats(0.0, 6.28).map(lambda v: round(v, 2)),
                              min_size=len(candidates), max_size=len(candidates)))
    try:
        instance = make_instance(
            ROOM, obstacles, targets=targets, candidates=candidates,
            model=USER_MODEL if kind == 'user' else kind, max_uncertainty=u_star,
            min_angle_rad=alpha, max_distance_m=d_star, field_of_view_rad=view,
            num_headings=headings, candidate_headings_rad=fixed)
    except InvalidRequestError:
        return None
    if feasible:
        missing = _uncoverable(instance)
        keep = np.setdiff1d(np.arange(instance.num_targets), missing)
        if len(keep) == 0:
            return None
        instance = instance.with_points(targets=instance.targets[keep])
    return instance


def _pair_masks(instance):
    """Return {(i, j): bitmask of the targets the pair (i < j) covers}, by the checker."""
    masks = {}
    for i, j in itertools.combinations(range(instance.num_candidates), 2):
        covered = evaluate_placement(instance, instance.candidates[[i, j]],
                                     headings_rad=instance.headings_of([i, j])).covered
        masks[(i, j)] = int(sum(1 << t for t in np.flatnonzero(covered)))
    return masks


def brute_force(instance):
    """Return the optimum (None when no subset covers every target) and one optimal subset."""
    masks = _pair_masks(instance)
    everything = (1 << instance.num_targets) - 1
    union = 0
    for mask in masks.values():
        union |= mask
    if union != everything:
        return None, None
    for size in range(2, instance.num_candidates + 1):
        for subset in itertools.combinations(range(instance.num_candidates), size):
            covered = 0
            for pair in itertools.combinations(subset, 2):
                covered |= masks[pair]
            if covered == everything:
                subset = np.array(subset)
                assert _checked(instance, subset)
                return size, subset
    raise AssertionError('unreachable: the union of all pairs covers every target')


def _checked(instance, indices) -> bool:
    check = check_placement(instance, instance.candidates[indices],
                            headings_rad=instance.headings_of(indices))
    return check.valid


def _uncoverable(instance):
    masks = _pair_masks(instance)
    union = 0
    for mask in masks.values():
        union |= mask
    return [t for t in range(instance.num_targets) if not union >> t & 1]


def _formulations(instance, solver):
    names = ['auto', 'lazy']
    if window_exact(build_coverage(instance)):
        names.append('windows')
    if solver != 'bc':
        names.append('paper')
    return names


def _assert_honest(instance, result, optimum):
    """Assert the result's claims: a valid placement, LB <= OPT <= |S|, optimal means OPT."""
    assert result.status in (STATUS_OPTIMAL, STATUS_FEASIBLE)
    assert result.check is not None and result.check.valid
    assert len(np.unique(result.candidate_indices)) == result.num_sensors
    assert _checked(instance, result.candidate_indices)
    assert np.array_equal(result.sensors, instance.candidates[result.candidate_indices])
    assert result.lower_bound <= optimum <= result.num_sensors
    if result.status == STATUS_OPTIMAL:
        assert result.num_sensors == optimum
        assert result.gap == 0.0
    else:
        assert result.lower_bound < result.num_sensors
        assert result.gap == pytest.approx(
            (result.num_sensors - result.lower_bound) / result.num_sensors)


def _run_every_backend(instance, solvers):
    optimum, _ = brute_force(instance)
    if optimum is None:
        return
    for solver in solvers:
        for formulation in _formulations(instance, solver):
            for threads in ((1, 2) if solver == 'bc' else (None,)):
                result = solve_exact(instance, solver=solver, formulation=formulation,
                                     time_limit_s=30.0, threads=threads)
                _assert_honest(instance, result, optimum)
                assert result.status == STATUS_OPTIMAL, (solver, formulation, threads)


@pytest.mark.parametrize('solver', [s for s in SOLVERS if s != 'cbc'])
@settings(max_examples=120, **SETTINGS)
@given(tiny_instances(feasible=True))
def test_every_formulation_matches_brute_force(solver, instance):
    assume(instance is not None)
    _run_every_backend(instance, [solver])


@pytest.mark.skipif('cbc' not in SOLVERS, reason='CBC is not installed')
@settings(max_examples=40, **SETTINGS)
@given(tiny_instances(feasible=True))
def test_cbc_matches_brute_force(instance):
    assume(instance is not None)
    _run_every_backend(instance, ['cbc'])


@settings(max_examples=150, **SETTINGS)
@given(tiny_instances())
def test_solve_exact_and_auto_match_brute_force_and_repeat(instance):
    assume(instance is not None)
    optimum, _ = brute_force(instance)
    if optimum is None:
        for algorithm in ('exact', 'auto'):
            with pytest.raises(InfeasibleError) as raised:
                solve(instance, algorithm=algorithm, time_limit_s=10.0)
            assert sorted(raised.value.uncovered_targets.tolist()) == _uncoverable(instance)
        return
    sizes = set()
    for algorithm in ('exact', 'auto', 'exact', 'auto'):
        result = solve(instance, algorithm=algorithm, time_limit_s=20.0)
        _assert_honest(instance, result, optimum)
        assert result.status == STATUS_OPTIMAL
        sizes.add(result.num_sensors)
    assert sizes == {optimum}


@settings(max_examples=80, **SETTINGS)
@given(tiny_instances(feasible=True), st.sampled_from(SOLVERS), st.sampled_from([1e-3, 1e-2]))
def test_a_tiny_time_limit_gives_an_honest_result_or_a_typed_error(instance, solver, limit):
    assume(instance is not None)
    optimum, _ = brute_force(instance)
    assume(optimum is not None)
    for formulation in _formulations(instance, solver):
        try:
            result = solve_exact(instance, solver=solver, formulation=formulation,
                                 time_limit_s=limit)
        except SolverError:
            continue
        _assert_honest(instance, result, optimum)
    for algorithm in ('exact', 'auto'):
        try:
            result = solve(instance, algorithm=algorithm, solver=solver, time_limit_s=limit)
        except SolverError:
            continue
        _assert_honest(instance, result, optimum)


@settings(max_examples=100, **SETTINGS)
@given(tiny_instances())
def test_infeasible_instances_name_their_targets_before_any_solver(instance):
    assume(instance is not None)
    missing = _uncoverable(instance)
    assume(missing)

    def no_solver(*args, **kwargs):
        raise AssertionError('a solver ran on an infeasible instance')

    patch = pytest.MonkeyPatch()
    for name in ('_solve_branch_and_cut', '_solve_rounds', '_solve_paper'):
        patch.setattr(exact, name, no_solver)
    try:
        for solver in SOLVERS:
            with pytest.raises(InfeasibleError) as raised:
                solve_exact(instance, solver=solver)
            assert sorted(raised.value.uncovered_targets.tolist()) == missing
            assert np.array_equal(raised.value.uncovered_points, instance.targets[missing])
    finally:
        patch.undo()


@settings(max_examples=60, **SETTINGS)
@given(tiny_instances(feasible=True), st.sampled_from(SOLVERS),
       st.sampled_from([0.1, 0.2, 0.34, 0.5, 0.9]))
def test_a_requested_gap_is_met_honestly(instance, solver, mip_gap):
    assume(instance is not None)
    optimum, _ = brute_force(instance)
    for formulation in _formulations(instance, solver):
        if formulation == 'paper':
            continue
        result = solve_exact(instance, solver=solver, formulation=formulation, mip_gap=mip_gap,
                             time_limit_s=20.0)
        _assert_honest(instance, result, optimum)
        assert result.gap <= mip_gap


# Rooms with a wall whose trees branch (13-21 nodes at one thread, no half cuts).
BRANCHING = [(1, ('gdop', 0.3, 0.5, 0.9)), (2, ('range', 1.5, 0.0, None)),
             (31, ('gdop', 0.3, 0.5, 0.9))]


@pytest.mark.parametrize('seed, model', BRANCHING)
def test_trees_that_branch_match_brute_force_with_and_without_half_cuts(seed, model,
                                                                        monkeypatch):
    instance = random_instance(seed, model, 25, 16)
    optimum, _ = brute_force(instance)
    for half_cuts in (False, True):
        monkeypatch.setattr(branch_and_cut, 'HALF_CUTS', half_cuts)
        for threads in (1, 2):
            for formulation in _formulations(instance, 'bc'):
                result = solve_exact(instance, solver='bc', formulation=formulation,
                                     threads=threads, time_limit_s=30.0)
                _assert_honest(instance, result, optimum)
                assert result.status == STATUS_OPTIMAL
                assert half_cuts or result.details['nodes'] > 1


def _small():
    return make_instance(ROOM, [BOX], targets=[[0.5, 0.5], [1.5, 1.5], [0.5, 1.5]],
                         candidates=[[0.1, 0.1], [1.9, 0.1], [1.9, 1.9], [0.1, 1.9],
                                     [1.0, 0.1], [1.0, 1.9]],
                         model='constrained', min_angle_rad=0.4)


BAD_TIME_LIMITS = [math.nan, -1.0, 0.0, -0.0, math.inf, -math.inf, '1', None, True, 1j,
                   10 ** 400, -10 ** 400]
BAD_THREADS = [0, -1, True, False, 10 ** 6, 1.5, '2', math.nan]


@pytest.mark.parametrize('limit', BAD_TIME_LIMITS, ids=lambda value: repr(value)[:12])
def test_a_bad_time_limit_is_an_invalid_request(limit):
    # 10 ** 400 (an int beyond float's range) raised OverflowError from math.isfinite.
    instance = _small()
    with pytest.raises(InvalidRequestError, match='must be a positive number of seconds'):
        solve_exact(instance, time_limit_s=limit)
    for algorithm in ('exact', 'auto', 'greedy', 'constant_factor'):
        with pytest.raises(InvalidRequestError, match='must be a positive number of seconds'):
            solve(instance, algorithm=algorithm, time_limit_s=limit)


@pytest.mark.parametrize('threads', BAD_THREADS, ids=repr)
def test_bad_threads_are_an_invalid_request(threads):
    instance = _small()
    with pytest.raises(InvalidRequestError):
        solve_exact(instance, threads=threads)
    for algorithm in ('exact', 'auto', 'greedy', 'constant_factor'):
        # greedy and constant_factor, which run no tree, took any threads before.
        with pytest.raises(InvalidRequestError, match='threads must be'):
            solve(instance, algorithm=algorithm, threads=threads)


@pytest.mark.parametrize('keyword, value', [
    ('solver', 'gurobi'), ('solver', ''), ('solver', None), ('solver', 3), ('solver', 'BC'),
    ('solver', ['bc']), ('formulation', 'window'), ('formulation', None),
    ('formulation', ['auto']), ('mip_gap', math.nan), ('mip_gap', -0.1), ('mip_gap', 1.0),
    ('mip_gap', True), ('mip_gap', '0.1')], ids=repr)
def test_bad_names_and_gaps_are_invalid_requests(keyword, value):
    with pytest.raises(InvalidRequestError):
        solve_exact(_small(), **{keyword: value})


@pytest.mark.parametrize('solver', [None, 3, ['bc'], 'gurobi', 'BC'], ids=repr)
def test_solve_refuses_a_bad_solver_name(solver):
    for algorithm in ('exact', 'auto'):
        with pytest.raises(InvalidRequestError):
            solve(_small(), algorithm=algorithm, solver=solver)


def test_a_formulation_the_instance_does_not_support_is_an_invalid_request():
    gdop = make_instance(ROOM, [], targets=[[1.0, 1.0]],
                         candidates=[[0.1, 0.1], [1.9, 0.1], [1.9, 1.9], [0.1, 1.9]],
                         model='gdop', max_uncertainty=5.0)
    wide = make_instance(ROOM, [], targets=[[1.0, 1.0]],
                         candidates=[[0.1, 0.1], [1.9, 0.1], [1.9, 1.9], [0.1, 1.9]],
                         model='constrained', min_angle_rad=1.2)
    for instance in (gdop, wide):
        with pytest.raises(InvalidRequestError):
            solve_exact(instance, formulation='windows')
    with pytest.raises(InvalidRequestError):
        solve_exact(_small(), solver='bc', formulation='paper')


def test_solve_exact_and_the_lp_bound_refuse_what_is_not_an_instance_or_its_coverage():
    # An AttributeError or TypeError escaped for these, and the coverage of another
    # instance gave that instance's LP bound (lp_lower_bound) or a SolverError saying the
    # solver's placement was rejected (solve_exact).
    instance = _small()
    other = make_instance(ROOM, [BOX], targets=[[0.5, 0.5]],
                          candidates=[[0.1, 0.1], [1.9, 0.1], [1.9, 1.9]],
                          model='constrained', min_angle_rad=0.4)
    for function in (solve_exact, lp_lower_bound):
        for bad in (None, 'room', build_coverage(instance)):
            with pytest.raises(InvalidRequestError, match='needs an Instance'):
                function(bad)
        for coverage in (build_coverage(other), 'coverage', instance):
            with pytest.raises(InvalidRequestError, match='coverage must be'):
                function(instance, coverage)
    with pytest.raises(InvalidRequestError, match='progress must be a callable'):
        solve_exact(instance, progress=3)
    assert solve_exact(instance, build_coverage(instance)).status == STATUS_OPTIMAL


def test_no_second_swap_search_start_once_the_time_limit_is_over(monkeypatch):
    # From 150 candidates, a first burst that ended above the root bound was followed by a
    # second greedy cover and swap search start even when the deadline had passed (the root
    # LP cut short, bound 2): at 2,000 x 800 a limit of 0.01 s took 0.9-1.25 s, 0.3-0.5 s
    # of it that second start, whose search then made no move.
    from benchmarks.instances import make_benchmark_instance
    room = make_benchmark_instance(250, 150, seed=0)
    starts = []
    real = exact._second_start
    monkeypatch.setattr(exact, '_second_start',
                        lambda *args: starts.append(args) or real(*args))
    result = solve_exact(room, solver='bc', time_limit_s=1e-3)
    assert result.check.valid and result.status == STATUS_FEASIBLE
    assert result.details['timed_out'] and not starts
