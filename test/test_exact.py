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
Tests of the exact placement: optimum = brute force, every placement checked, typed errors.

The brute force enumerates candidate subsets by increasing size and judges each with
``evaluate_placement`` (the checker's core, which recomputes visibility on its own), so it
shares no code with the cut oracle, the branch-and-cut or the MIP models.
"""

import functools
import math
import subprocess
import sys
import time
import warnings

from hypothesis import assume, given, HealthCheck, settings
from hypothesis import strategies as st
import numpy as np
import pytest

from sensor_placement_ros.core.coverage import build_coverage, check_placement
from sensor_placement_ros.core.errors import InfeasibleError, InvalidRequestError, SolverError
from sensor_placement_ros.core.instance import make_instance
from sensor_placement_ros.core.placement import exact
from sensor_placement_ros.core.placement.branch_and_cut import BranchAndCut
from sensor_placement_ros.core.placement.cuts import CutOracle, window_exact
from sensor_placement_ros.core.placement.exact import available_solvers, lp_lower_bound, \
    solve_exact
from sensor_placement_ros.core.placement.result import STATUS_FEASIBLE, STATUS_OPTIMAL
from small_instances import brute_force, random_instance, SQUARE, WALL

SOLVERS = available_solvers()
MIP_SOLVERS = [name for name in SOLVERS if name != 'bc']

# (model, U*, α*, D*) of the brute-force cases.
MODELS = {
    'constrained': ('constrained', None, math.pi / 4, 0.7),
    'range': ('range', 1.6, 0.0, 0.8),
    'gdop': ('gdop', 0.35, 0.0, None),
}


def brute_force_optimum(instance) -> int:
    """Return the smallest number of candidates that gives every target a valid pair."""
    return brute_force(instance)[0]


def feasible_instances(model: str, wanted: int, num_targets=(5, 15), num_candidates=(6, 10)):
    found = []
    for seed in range(200):
        rng = np.random.default_rng(1000 + seed)
        instance = random_instance(seed, MODELS[model], int(rng.integers(*num_targets)),
                                   int(rng.integers(*num_candidates)))
        if instance is not None:
            found.append(instance)
        if len(found) == wanted:
            return found
    raise AssertionError(f'too few feasible {model} instances')


@functools.lru_cache(maxsize=None)
def brute_cases(model: str):
    """Return [(instance, brute-force optimum)] for a model (computed once per session)."""
    return [(instance, brute_force_optimum(instance))
            for instance in feasible_instances(model, 3)]


def formulations_for(instance):
    names = ['lazy', 'paper']
    if window_exact(build_coverage(instance)):
        names.append('windows')
    return names


@pytest.mark.parametrize('model', sorted(MODELS))
@pytest.mark.parametrize('solver', SOLVERS)
def test_optimum_equals_brute_force(model, solver):
    for instance, optimum in brute_cases(model):
        for formulation in formulations_for(instance):
            if solver == 'bc' and formulation == 'paper':
                continue
            result = solve_exact(instance, solver=solver, formulation=formulation,
                                 time_limit_s=60.0)
            assert result.status == STATUS_OPTIMAL, (formulation, result.message)
            assert result.num_sensors == optimum, (formulation, solver)
            assert result.lower_bound == optimum
            assert result.gap == 0.0
            assert result.check.valid
            assert check_placement(instance, result.sensors).valid
            assert result.solver == solver and result.formulation == formulation


def test_grid_with_exact_window_angles_matches_brute_force():
    # On a grid, many angles are exactly pi/4: the windows must not count them as invalid.
    targets = [[x, y] for x in (0.1, 0.5, 0.9) for y in (0.1, 0.9)]
    candidates = [[x, y] for x in (0.0, 0.5, 1.0) for y in (0.0, 0.5, 1.0)]
    instance = make_instance(SQUARE, [], targets=targets, candidates=candidates,
                             model='constrained', min_angle_rad=math.pi / 4,
                             max_distance_m=0.75)
    optimum = brute_force_optimum(instance)
    for formulation in ('windows', 'lazy'):
        result = solve_exact(instance, formulation=formulation)
        assert result.num_sensors == optimum
        assert result.status == STATUS_OPTIMAL


def test_wide_window_needs_lazy_rows():
    # alpha = 70 deg > pi/3: windows are not every maximal invalid set, lazy rows are needed.
    instance = random_instance(3, MODELS['constrained'], 8, 9)
    instance = make_instance(SQUARE, [WALL], targets=instance.targets,
                             candidates=np.vstack([instance.candidates, [[0.05, 0.95],
                                                                         [0.95, 0.05]]]),
                             model='constrained', min_angle_rad=math.radians(70.0))
    coverage = build_coverage(instance)
    # (a seeded room: were it uncoverable, a skip would hide a coverage regression)
    assert coverage.coverable_targets().all()
    assert not window_exact(coverage)
    with pytest.raises(InvalidRequestError, match='windows formulation'):
        solve_exact(instance, formulation='windows')
    result = solve_exact(instance, formulation='auto')
    assert result.formulation == 'lazy'
    assert result.num_sensors == brute_force_optimum(instance)


@pytest.mark.parametrize('seed', [5, 11, 14])
def test_the_windows_formulation_holds_at_alpha_pi_over_3_inclusive(seed):
    # The window rows are the exact model for α* <= π/3 (window_exact), bound included: a
    # window_exact that refused π/3 itself sent these rooms to the lazy rows and refused
    # formulation='windows', and passed every other test.
    instance = random_instance(seed, ('constrained', None, math.pi / 3, 0.8), 10, 10)
    assert window_exact(build_coverage(instance))
    optimum = brute_force_optimum(instance)
    assert optimum >= 4
    for formulation in ('windows', 'auto'):
        result = solve_exact(instance, formulation=formulation)
        assert (result.formulation, result.status, result.num_sensors) == \
            ('windows', STATUS_OPTIMAL, optimum)


def test_auto_picks_windows_for_angle_models_and_lazy_for_gdop():
    constrained, _ = brute_cases('constrained')[0]
    gdop, _ = brute_cases('gdop')[0]
    assert solve_exact(constrained).formulation == 'windows'
    assert solve_exact(gdop).formulation == 'lazy'
    with pytest.raises(InvalidRequestError, match='windows formulation'):
        solve_exact(gdop, formulation='windows')


def test_infeasible_names_targets_before_any_solver(monkeypatch):
    # A wall rises from the floor at x = 0.5.  Target 1 at (0.9, 0.1) sits in the pocket on
    # its right and sees only (0.9, 0.9) and (0.7, 0.95), at directions 90 and 103.2 degrees:
    # 13 degrees apart, below the 45 degree window, so no pair can ever cover it.
    wall = [[0.45, 0.0], [0.55, 0.0], [0.55, 0.7], [0.45, 0.7]]
    instance = make_instance(SQUARE, [wall],
                             targets=[[0.2, 0.5], [0.9, 0.1], [0.3, 0.3]],
                             candidates=[[0.1, 0.9], [0.3, 0.95], [0.9, 0.9], [0.7, 0.95],
                                         [0.1, 0.1]],
                             model='constrained', min_angle_rad=math.pi / 4)
    assert build_coverage(instance).visible[1].tolist() == [False, False, True, True, False]

    def forbidden(*args, **kwargs):
        raise AssertionError('a solver was called for an infeasible instance')

    monkeypatch.setattr(exact, 'BranchAndCut', forbidden)
    monkeypatch.setattr(exact, 'SwapSearch', forbidden)
    monkeypatch.setattr(exact, '_solve_y_mip', forbidden)
    monkeypatch.setattr(exact, '_paper_pulp', forbidden)
    monkeypatch.setattr(exact, '_paper_cpsat', forbidden)
    for solver, formulation in [('auto', 'auto'), ('auto', 'lazy'), (MIP_SOLVERS[0], 'paper')]:
        with pytest.raises(InfeasibleError) as caught:
            solve_exact(instance, solver=solver, formulation=formulation)
        assert caught.value.uncovered_targets.tolist() == [1]
        np.testing.assert_allclose(caught.value.uncovered_points, [[0.9, 0.1]])
        assert '1 of 3 targets have no valid pair of candidates (first: index 1 at (0.9, 0.1))' \
            in str(caught.value)


def _hard_instance():
    from benchmarks.instances import make_benchmark_instance
    return make_benchmark_instance(250, 150, seed=1, sampling='grid')


@pytest.mark.parametrize('solver', SOLVERS)
def test_time_limit_returns_best_placement_with_bound(solver):
    # This instance takes about a minute to prove; 1 s always ends at the limit with the
    # swap search's incumbent (so never SolverError), a valid placement and a lower bound.
    instance = _hard_instance()
    coverage = build_coverage(instance)
    started = time.monotonic()
    result = solve_exact(instance, coverage, solver=solver, time_limit_s=1.0)
    elapsed = time.monotonic() - started
    assert result.status == STATUS_FEASIBLE
    assert 2 <= result.lower_bound < result.num_sensors
    assert result.gap == pytest.approx((result.num_sensors - result.lower_bound)
                                       / result.num_sensors)
    assert result.check.valid and check_placement(instance, result.sensors).valid
    assert result.details['timed_out'] is True
    # The limit bounds the search; the final check of the placement comes on top.  (A
    # margin for a loaded 2-core machine: this catches a limit not kept, not a slow solve.)
    assert result.solve_time_s <= 1.0 + 3.0
    assert elapsed - result.details['check_time_s'] <= 1.0 + 3.0


def test_mip_gap_stops_early_with_the_promised_gap():
    instance = _hard_instance()
    result = solve_exact(instance, mip_gap=0.25, time_limit_s=30.0)
    assert result.gap <= 0.25 + 1e-12
    assert result.check.valid


def test_lp_lower_bound_is_a_bound_and_tight_for_one_target():
    for model in MODELS:
        for instance, optimum in brute_cases(model):
            bound = lp_lower_bound(instance)
            assert 2.0 - 1e-9 <= bound <= optimum + 1e-9
    # One target, three candidates at pairwise 60 degrees: every pair is valid, the LP is
    # y1 + y2 + y3 >= 2 with window rows y_i + y_j >= 1, optimum 2 at y = (2/3, 2/3, 2/3).
    angles = np.radians([0.0, 60.0, 120.0])
    candidates = 0.5 + 0.3 * np.column_stack([np.cos(angles), np.sin(angles)])
    instance = make_instance(SQUARE, [], targets=[[0.5, 0.5]], candidates=candidates,
                             model='constrained', min_angle_rad=math.pi / 4)
    assert lp_lower_bound(instance) == pytest.approx(2.0)
    assert solve_exact(instance).num_sensors == 2


# Unit square, alpha* = 0 and D* = 0.8: the swap search's greedy had paired a duplicate
# candidate (first case) or candidates collinear with a target (second) as if they were valid,
# and the paper formulation took that cover, smaller than its solver's optimum, unchecked.
ZERO_ANGLE_CASES = [
    ([(0.6, 0.8), (0.6, 0.2), (0.1, 0.5)], [(0.4, 0.2), (0.9, 0.9), (0.0, 0.2), (0.4, 0.2)]),
    ([(0.1, 0.9), (0.8, 0.2), (0.3, 0.6)], [(0.3, 0.2), (1.0, 0.9), (0.3, 0.8)]),
]


@pytest.mark.parametrize('targets, candidates', ZERO_ANGLE_CASES)
def test_collinear_pairs_never_enter_an_incumbent_and_the_paper_formulation_is_exact(
        targets, candidates):
    from sensor_placement_ros.core.placement.swap_search import SwapSearch
    instance = make_instance(SQUARE, targets=targets, candidates=candidates,
                             model='constrained', max_distance_m=0.8)
    oracle = CutOracle(build_coverage(instance))
    assert len(oracle.uncovered(SwapSearch(oracle).greedy())) == 0
    optimum = brute_force_optimum(instance)
    assert optimum == 3
    for solver in [name for name in SOLVERS if name != 'bc']:
        result = solve_exact(instance, formulation='paper', solver=solver, time_limit_s=20.0)
        assert (result.status, result.num_sensors) == (STATUS_OPTIMAL, optimum), solver


def test_the_paper_formulation_ignores_an_invalid_warm_start():
    instance, optimum = brute_cases('gdop')[0]
    oracle = CutOracle(build_coverage(instance))
    invalid = np.arange(2)
    assert len(oracle.uncovered(invalid)) > 0 and optimum > 2
    for solver in [name for name in SOLVERS if name != 'bc']:
        result = solve_exact(instance, formulation='paper', solver=solver, time_limit_s=20.0,
                             warm_start=invalid)
        assert (result.status, result.num_sensors) == (STATUS_OPTIMAL, optimum), solver


def test_warm_start_and_request_errors():
    instance, optimum = brute_cases('constrained')[0]
    everything = np.arange(instance.num_candidates)
    result = solve_exact(instance, warm_start=everything)
    assert result.num_sensors == optimum
    with pytest.raises(InvalidRequestError, match='warm_start'):
        solve_exact(instance, warm_start=[instance.num_candidates])
    # Not indices: refused, not read as int('a') (ValueError) or truncated (0.5 -> 0).
    for warm in (['a', 'b'], [0.5, 1.7], [True, False]):
        with pytest.raises(InvalidRequestError, match='warm_start must hold candidate indices'):
            solve_exact(instance, warm_start=warm)
    with pytest.raises(InvalidRequestError, match='unknown formulation'):
        solve_exact(instance, formulation='clever')
    with pytest.raises(InvalidRequestError, match='unknown solver'):
        solve_exact(instance, solver='gurobi')
    with pytest.raises(InvalidRequestError, match='time_limit_s'):
        solve_exact(instance, time_limit_s=float('nan'))
    with pytest.raises(InvalidRequestError, match='mip_gap'):
        solve_exact(instance, mip_gap=1.5)
    for threads in (0, 65, 1.5, True, '2'):
        with pytest.raises(InvalidRequestError, match='threads'):
            solve_exact(instance, threads=threads)
    # numpy's numbers are numbers; a boolean is not a time limit.
    assert solve_exact(instance, time_limit_s=np.float32(30.0)).num_sensors == optimum
    assert solve_exact(instance, time_limit_s=np.int64(30)).num_sensors == optimum
    with pytest.raises(InvalidRequestError, match='time_limit_s'):
        solve_exact(instance, time_limit_s=True)
    from sensor_placement_ros.core.placement import solve
    assert solve(instance, 'exact', time_limit_s=np.int64(30)).num_sensors == optimum
    with pytest.raises(InvalidRequestError, match='solve needs an Instance, got NoneType'):
        solve(None)
    with pytest.raises(InvalidRequestError, match='progress must be a callable'):
        solve(instance, progress=5)
    if 'bc' in SOLVERS:
        with pytest.raises(InvalidRequestError, match='paper'):
            solve_exact(instance, solver='bc', formulation='paper')


@pytest.mark.parametrize('solver', available_solvers())
def test_warm_up_solves_its_model_with_every_installed_back_end(solver):
    # It returns the seconds it took (it had been checked only for being >= 0).
    started = time.monotonic()
    seconds = exact.warm_up_solver(solver)
    assert 0.0 <= seconds <= time.monotonic() - started


@pytest.mark.parametrize('solver', MIP_SOLVERS)
def test_a_warm_up_answered_wrongly_is_a_solver_error(monkeypatch, solver):
    # min y0 + y1 + y2 with y0 + y1 >= 1 and y1 + y2 >= 1 has the one optimum y1 = 1: the
    # warm-up checks the answer, so a broken back end fails before it serves a request.
    monkeypatch.setattr(exact, '_solve_y_mip',
                        lambda *args: (np.array([1.0, 0.0, 1.0]), None, None))
    with pytest.raises(SolverError, match=rf'{solver} answered the warm-up model wrongly: '
                                          r'\[1\. 0\. 1\.\]'):
        exact.warm_up_solver(solver)
    monkeypatch.setattr(exact, '_solve_y_mip', lambda *args: (None, None, None))
    with pytest.raises(SolverError, match='answered the warm-up model wrongly: None'):
        exact.warm_up_solver(solver)


# Run in a fresh interpreter: HiGHS's thread scheduler is global to a process and made by
# its first run, so which back end runs first there is what this checks.
_FIRST_CALL_THEN_DEFAULT = """
import sys
from sensor_placement_ros.core.instance import make_instance
from sensor_placement_ros.core.placement import exact
instance = make_instance([[0, 0], [1, 0], [1, 1], [0, 1]],
                         [[[0.45, 0.3], [0.55, 0.3], [0.55, 0.7], [0.45, 0.7]]],
                         target_spacing_m=0.25, candidate_spacing_m=0.25,
                         model='constrained', min_angle_rad=0.7854, max_distance_m=0.6)
first = sys.argv[1]
if first == 'paper':
    exact.solve_exact(instance, solver='highs', formulation='paper')
else:
    exact.warm_up_solver(first)
for solver in ['auto'] + exact.available_solvers():
    result = exact.solve_exact(instance, solver=solver)
    print(solver, result.status, result.num_sensors)
from sensor_placement_ros.core.placement.branch_and_cut import lp_threads
print('lp_threads', lp_threads())
"""


@pytest.mark.parametrize('first', [name for name in ('bc', 'highs', 'cpsat', 'cbc')
                                   if name in available_solvers()] + ['paper'])
def test_any_back_end_may_run_first_in_a_process(first):
    """
    Whatever HiGHS (or other back end) ran first, every solver still solves afterwards.

    HiGHS makes one thread scheduler per process at its first run; a later model that asks
    for another thread count fails every run ('Not Set').  The branch-and-cut LPs ask for
    one thread; before they fell back to 0 ("the scheduler's count"), a process whose first
    HiGHS run was a PuLP MIP or warm_up_solver could no longer solve with the default.

    """
    if first == 'paper' and 'highs' not in available_solvers():
        pytest.skip('needs highspy')
    done = subprocess.run([sys.executable, '-c', _FIRST_CALL_THEN_DEFAULT, first],
                          capture_output=True, text=True, timeout=300)
    assert done.returncode == 0, done.stderr[-2000:]
    # (HiGHS prints its banner on stdout too.)
    lines = [line.split() for line in done.stdout.splitlines()
             if line.split()[:1] and line.split()[0] in ['auto'] + list(SOLVERS)]
    assert [line[0] for line in lines] == ['auto'] + available_solvers()
    assert {line[1] for line in lines} == {STATUS_OPTIMAL}
    assert len({line[2] for line in lines}) == 1
    # The tree's LPs ask HiGHS for one thread unless another model made the scheduler first.
    threads = [line.split()[1] for line in done.stdout.splitlines()
               if line.startswith('lp_threads')]
    if first in ('bc', 'cpsat', 'cbc'):
        assert threads == ['1']
    else:
        assert threads in (['0'], ['1'])


def test_warm_up_rejects_unknown_back_ends_and_wrong_answers(monkeypatch):
    with pytest.raises(InvalidRequestError, match='unknown solver'):
        exact.warm_up_solver('gurobi')
    solver = next(name for name in available_solvers() if name != 'bc')
    monkeypatch.setattr(exact, '_solve_y_mip',
                        lambda *args: (np.array([1.0, 0.0, 1.0]), 2.0, True))
    with pytest.raises(SolverError, match='warm-up model wrongly'):
        exact.warm_up_solver(solver)


def test_details_describe_the_model_and_the_search():
    instance, _ = brute_cases('constrained')[0]
    result = solve_exact(instance)
    details = result.details
    assert details['solver'] == exact.default_solver() == SOLVERS[0]
    for key in ('variables', 'full_model_rows', 'full_model_nonzeros', 'build_time_s',
                'search_time_s', 'nodes', 'lp_solves', 'lazy_cuts', 'root_lp_bound'):
        assert key in details, key
    paper = solve_exact(instance, formulation='paper', solver=MIP_SOLVERS[0])
    x_count = sum(int(np.triu(build_coverage(instance).target_pairs(t)[1], 1).sum()) * 2
                  for t in range(instance.num_targets))
    assert paper.details['x_variables'] == x_count
    assert paper.details['variables'] == x_count + paper.details['z_variables'] + \
        instance.num_candidates


@pytest.mark.parametrize('solver, seed', [('cpsat', 3), ('highs', 2)])
def test_rounds_back_ends_take_the_whole_windows_model_after_one_round(solver, seed):
    """
    Paper-size grid seeds 2 and 3 need many rounds of added rows (8 and 13-15 before).

    After the first round leaves targets uncovered, cpsat and highs get every maximal window
    row: the second round is the last and proves the optimum the tree proves.
    """
    if solver not in available_solvers():
        pytest.skip(f'{solver} is not installed')
    from benchmarks.instances import make_benchmark_instance
    instance = make_benchmark_instance(65, 80, seed, sampling='grid')
    coverage = build_coverage(instance)
    oracle = CutOracle(coverage)
    assert oracle.full_model_nonzeros() <= exact.ROUNDS_FULL_MODEL_NONZEROS
    result = solve_exact(instance, coverage, solver=solver, time_limit_s=120.0)
    assert result.status == STATUS_OPTIMAL
    assert result.details['rounds'] == 2
    # The rows of the model include every maximal window's row (deduplicated).
    starts, support = oracle.window_rows(np.flatnonzero(oracle.maximal))
    windows = {support[low:high].tobytes() for low, high in zip(starts[:-1], starts[1:])}
    assert result.details['rows'] >= len(windows)
    assert result.num_sensors == solve_exact(instance, coverage).num_sensors


def test_tree_restores_every_stored_basis_and_proves_the_optimum():
    """
    Backtracking to an open node installs its parent's basis; rows that basis needs stay.

    On this grid instance the tree alone (no incumbent search) needs tens of nodes, many of
    them entered by backtracking after rows were purged; before rows nonbasic in a stored
    basis were kept, about a third of those restores failed.
    """
    from benchmarks.instances import make_benchmark_instance
    instance = make_benchmark_instance(65, 80, 2, sampling='grid')
    tree = BranchAndCut(CutOracle(build_coverage(instance)), time.monotonic() + 60.0)
    outcome = tree.run()
    assert outcome.proven and len(outcome.placement) == 12
    assert check_placement(instance, instance.candidates[outcome.placement]).valid
    assert outcome.stats['nodes'] >= 20
    assert outcome.stats['basis_restores'] >= 10
    assert outcome.stats['basis_restore_failures'] == 0
    # Every open node's basis was released when the node was solved or discarded.
    assert not tree.lp._pins.any()


def _grid_tree(threads: int, seed: int = 2):
    from benchmarks.instances import make_benchmark_instance
    instance = make_benchmark_instance(65, 80, seed, sampling='grid')
    tree = BranchAndCut(CutOracle(build_coverage(instance)), time.monotonic() + 60.0,
                        threads=threads)
    return instance, tree


def test_two_threads_prove_the_optimum_and_release_every_pin():
    """
    Two workers (each its own LP, the second a copy of the first's root LP) search one tree.

    Same instance as above (optimum 12, tens of nodes): the workers take nodes from each
    other, every stored basis either restores or is released by its owner, and the proof
    matches the single-threaded one.
    """
    instance, tree = _grid_tree(threads=2)
    tree.root_bound()
    outcome = tree.run()
    assert outcome.proven and len(outcome.placement) == 12 and outcome.lower_bound == 12
    assert check_placement(instance, instance.candidates[outcome.placement]).valid
    stats = outcome.stats
    assert stats['threads'] == 2 and stats['steals'] >= 1
    assert stats['basis_restore_failures'] == 0
    assert all(worker.lp.solves > 0 and not worker.lp._pins.any() for worker in tree._workers)
    assert not any(worker.open or worker.released or worker.current for worker in tree._workers)


def test_two_threads_in_slices_keep_a_valid_bound():
    """Stopped every few milliseconds, the threaded tree's bound never passes the optimum."""
    _, tree = _grid_tree(threads=2)
    tree.root_bound()
    bounds = []
    slices = 0
    while not tree.finished:
        slices += 1
        tree.run(until=time.monotonic() + 0.003)
        bounds.append(tree.lower_bound())
        assert all(worker.current is None for worker in tree._workers)
    assert slices >= 3
    assert all(bound <= 12 + 1e-9 for bound in bounds)
    assert all(later >= earlier - 1e-9 for earlier, later in zip(bounds, bounds[1:]))
    assert math.ceil(bounds[-1] - 1e-6) == 12
    assert tree.outcome().proven and len(tree.incumbent) == 12


@pytest.mark.parametrize('model', sorted(MODELS))
def test_two_threads_match_brute_force(model):
    for instance, optimum in brute_cases(model):
        tree = BranchAndCut(CutOracle(build_coverage(instance)), time.monotonic() + 60.0,
                            threads=2)
        tree.root_bound()
        outcome = tree.run()
        assert outcome.proven and len(outcome.placement) == optimum


def test_requested_threads_reach_the_tree():
    instance, optimum = brute_cases('constrained')[0]
    assert solve_exact(instance).details['threads'] == 1      # small: one thread by default
    result = solve_exact(instance, threads=2)
    assert result.details['threads'] == 2 and result.num_sensors == optimum


def test_threads_by_instance_size(monkeypatch):
    from sensor_placement_ros.core.placement import branch_and_cut
    small = branch_and_cut.PARALLEL_MIN_CANDIDATES - 1
    monkeypatch.setattr(branch_and_cut, 'TREE_THREADS', 3)
    assert branch_and_cut.default_threads(small) == 1
    assert branch_and_cut.default_threads(small + 1) == 3
    monkeypatch.setattr(branch_and_cut, 'TREE_THREADS', None)
    monkeypatch.setattr(branch_and_cut.os, 'sched_getaffinity', lambda pid: {0, 1, 2, 3, 4},
                        raising=False)
    assert branch_and_cut.default_threads(small + 1) == branch_and_cut.MAX_TREE_THREADS
    monkeypatch.setattr(branch_and_cut.os, 'sched_getaffinity', lambda pid: {0})
    assert branch_and_cut.default_threads(small + 1) == 1


def test_the_tree_takes_the_same_path_whatever_its_slices():
    """
    Slices end between nodes, never inside one: the same nodes in one run or in 0.5 ms slices.

    Before, a slice that ended in a node's separation left rows behind and re-solved the node
    from its stored basis later, so the path (and the node count) depended on the clock.
    """
    counts = []
    for slice_s in (None, 0.0005):
        _, tree = _grid_tree(threads=1)
        tree.root_bound()
        if slice_s is None:
            tree.run()
        else:
            while not tree.finished:
                tree.run(until=time.monotonic() + slice_s)
        assert tree.outcome().proven and len(tree.incumbent) == 12
        counts.append((tree.nodes, tree.lp.solves, tree.lp.iterations))
    assert counts[0] == counts[1]


def test_a_pooled_lazy_cut_that_left_the_lp_comes_back():
    """A lazy cut purged from the LP (slack for two nodes) re-enters it when offered again."""
    instance, _ = brute_cases('constrained')[0]
    tree = BranchAndCut(CutOracle(build_coverage(instance)), time.monotonic() + 10.0)
    lp = tree.lp
    assert lp.add_lazy(0, np.array([2, 1]))
    assert not lp.add_lazy(0, np.array([1, 2]))
    lower = np.zeros(tree.oracle.num_candidates)
    lower[[1, 2]] = 1.0
    lp.set_bounds(lower, tree.useful.astype(float))
    for _ in range(2):   # activity 2 > 1: slack at the end of two nodes, then purged
        assert lp.solve(10.0) is not None
        lp.purge()
    assert lp.num_rows == 0 and not lp.in_pool[0]
    assert lp.add_lazy(0, np.array([1, 2]))
    assert lp.num_rows == 1 and lp.in_pool[0] and len(lp.pool) == 1
    assert not lp.add_lazy(0, np.array([1, 2]))


def test_branching_prefers_the_variable_whose_children_gained_most():
    """
    Pseudo-cost scores, derived by hand: per side, gain per unit change times the change.

    y = (0.5, 0.2, 0.4, 1, 0, ...) at an LP bound of 10.  Without history every unit gain is
    1: scores 0.5·0.5, 0.2·0.8, 0.4·0.6, so y_0, the most fractional, wins.  After y_0's
    children gained 1 per unit and y_1's 10 (the average, for y_2, is 5.5 per side), with
    incumbent 20: y_0 0.25, y_1 (10·0.2)·(10·0.8) = 16, y_2 (5.5·0.4)·(5.5·0.6) = 7.26, so
    y_1.  With incumbent 12 every estimate is capped at the gap 1 to the cut-off: y_1 and
    y_2 both score 1 and the more fractional y_2 wins.
    """
    instance, _ = brute_cases('constrained')[0]
    tree = BranchAndCut(CutOracle(build_coverage(instance)), time.monotonic() + 10.0)
    values = np.zeros(tree.oracle.num_candidates)
    values[:4] = [0.5, 0.2, 0.4, 1.0]
    fractional = np.minimum(values, 1.0 - values)
    tree.upper = 20.0
    assert tree._choose(fractional, values, 10.0) == 0
    tree._gain_sum[:, :2] = [[1.0, 10.0], [1.0, 10.0]]
    tree._gain_count[:, :2] = 1
    assert tree._choose(fractional, values, 10.0) == 1
    tree.upper = 12.0
    assert tree._choose(fractional, values, 10.0) == 2


def test_cut_oracle_windows_are_invalid_sets_and_lazy_cuts_maximal():
    from benchmarks.instances import make_benchmark_instance
    instance = make_benchmark_instance(65, 80, seed=2, sampling='grid')
    coverage = build_coverage(instance)
    oracle = CutOracle(coverage)
    for entry in np.flatnonzero(oracle.maximal)[::7]:
        target = int(oracle.entry_target[entry])
        candidates, valid = coverage.target_pairs(target)
        starts, support = oracle.window_rows(np.array([entry]))
        window = np.setdiff1d(candidates, support)
        inside = np.isin(candidates, window)
        assert inside.sum() >= 1
        assert not valid[np.ix_(inside, inside)].any()
    placed = np.array([0, 1])
    for target in oracle.uncovered(placed)[:20]:
        support = oracle.lazy_cut(int(target), placed)
        candidates, valid = coverage.target_pairs(int(target))
        inside = ~np.isin(candidates, support)
        assert not valid[np.ix_(inside, inside)].any()
        # Maximal: every candidate outside B has a valid partner inside B.
        assert valid[np.ix_(~inside, inside)].any(axis=1).all()


def test_binary_variables_with_and_without_add_variable():
    """With PuLP >= 3.3 the problem makes them; older PuLP (Ubuntu's) has LpVariable only."""
    import pulp
    problem = pulp.LpProblem('p', pulp.LpMinimize)
    with warnings.catch_warnings():
        # Through the problem: no deprecation notice (the pinned PuLP has add_variable).
        warnings.simplefilter('error', DeprecationWarning)
        through_problem = exact._binary_variable(problem, 'y7')
    with warnings.catch_warnings():
        # The fallback builds an LpVariable directly, which PuLP 3.3 calls deprecated.
        warnings.simplefilter('ignore', DeprecationWarning)
        fallback = exact._binary_variable(object(), 'y7')
    for variable in (through_problem, fallback):
        assert isinstance(variable, pulp.LpVariable)
        # PuLP keeps a binary as an integer in [0, 1].
        assert (variable.name, variable.cat, variable.lowBound, variable.upBound) == \
            ('y7', pulp.LpInteger, 0, 1)


@pytest.mark.parametrize('model', sorted(MODELS))
def test_cut_oracle_uncovered_agrees_with_the_checker(model):
    """uncovered() tests only the pairs that see a target; the checker all pairs, on its own."""
    from sensor_placement_ros.core.coverage import evaluate_placement
    rng = np.random.default_rng(5)
    checked = 0
    for seed in range(40):
        instance = random_instance(seed, MODELS[model], 12, 9)
        if instance is None:
            continue
        oracle = CutOracle(build_coverage(instance))
        for size in (0, 1, 2, 4, 9):
            placed = rng.choice(instance.num_candidates, size=size, replace=False)
            expected = np.flatnonzero(~evaluate_placement(
                instance, instance.candidates[np.sort(placed)]).covered)
            assert oracle.uncovered(placed).tolist() == expected.tolist()
            # Chunks of three (target, pair) triples give the same answer.
            assert oracle.uncovered(placed, chunk_elements=3).tolist() == expected.tolist()
            checked += len(expected) < instance.num_targets
    assert checked > 20


@st.composite
def tiny_instances(draw):
    model = draw(st.sampled_from(sorted(MODELS)))
    seed = draw(st.integers(0, 10_000))
    num_targets = draw(st.integers(3, 10))
    num_candidates = draw(st.integers(5, 9))
    return model, seed, num_targets, num_candidates


@settings(max_examples=25, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(tiny_instances())
def test_formulations_agree_on_random_instances(case):
    model, seed, num_targets, num_candidates = case
    instance = random_instance(seed, MODELS[model], num_targets, num_candidates)
    assume(instance is not None)
    optimum = brute_force_optimum(instance)
    for formulation in formulations_for(instance):
        solver = MIP_SOLVERS[0] if formulation == 'paper' else 'auto'
        result = solve_exact(instance, solver=solver, formulation=formulation)
        assert result.status == STATUS_OPTIMAL
        assert result.check.valid
        assert result.num_sensors == optimum, formulation


# Brute-forceable rooms whose root LP bound is below the optimum, so that the tree must
# branch (on the brute-force cases above the root LP alone is tight and the tree explores one
# node: a tree that pruned too much or searched one child only passed them).
NOT_TIGHT = [('constrained', 10), ('constrained', 34), ('constrained', 83),
             ('constrained', 111), ('constrained', 192), ('range', 42)]


@pytest.mark.skipif('bc' not in SOLVERS, reason='the tree needs highspy')
@pytest.mark.parametrize('model, seed', NOT_TIGHT)
def test_the_tree_alone_proves_the_optimum_where_the_lp_bound_is_not_tight(model, seed):
    instance = random_instance(seed, MODELS[model], 16, 11)
    optimum = brute_force_optimum(instance)
    assert math.ceil(lp_lower_bound(instance) - 1e-6) < optimum
    # The tree with no incumbent from the swap search or the greedy.
    outcome = BranchAndCut(CutOracle(build_coverage(instance)), time.monotonic() + 60.0).run()
    assert outcome.stats['nodes'] > 1
    assert outcome.proven
    assert len(outcome.placement) == outcome.lower_bound == optimum
    for solver in SOLVERS:
        assert solve_exact(instance, solver=solver).num_sensors == optimum, solver


def test_a_placement_the_checker_rejects_is_a_solver_error_not_a_result(monkeypatch):
    # Every exact result passes the independent checker before it is returned.
    instance, _ = brute_cases('constrained')[0]
    monkeypatch.setattr(exact, '_solve_branch_and_cut',
                        lambda *args, **kwargs: (np.array([0, 1]), 2, True))
    monkeypatch.setattr(exact, '_solve_rounds',
                        lambda *args, **kwargs: (np.array([0, 1]), 2, True))
    with pytest.raises(SolverError, match='returned a placement the checker rejects'):
        solve_exact(instance)


def test_brute_force_cases_are_not_trivial():
    optima = [optimum for model in MODELS for _, optimum in brute_cases(model)]
    assert max(optima) >= 4, optima


@pytest.mark.parametrize('algorithm', ['exact', 'greedy', 'auto'])
def test_a_target_whose_only_pairs_hold_its_eighteenth_nearest_sensor(algorithm):
    # Target 0 sees 17 sensors on a ray (collinear, no valid pair) and one at 90 degrees
    # 18 m away; each target below the ray needs its own sensor on it.  The checker tried
    # only the nearest 16 sensors of a point and rejected the optimum (SolverError).
    from sensor_placement_ros.core.placement import solve
    room = [[-2.0, -2.0], [20.0, -2.0], [20.0, 20.0], [-2.0, 20.0]]
    candidates = [[k, 0.0] for k in range(1, 18)] + [[0.0, 18.0]]
    targets = [[0.0, 0.0]] + [[k, -0.3] for k in range(1, 18)]
    instance = make_instance(room, targets=targets, candidates=candidates,
                             model='constrained', min_angle_rad=math.pi / 4,
                             max_distance_m=18.0)
    result = solve(instance, algorithm, time_limit_s=30.0)
    assert result.num_sensors == 18 and result.check.valid
    if algorithm != 'greedy':
        assert result.status == STATUS_OPTIMAL


@pytest.mark.parametrize('algorithm', ['exact', 'greedy'])
def test_range_model_at_u_star_one_takes_an_exact_right_angle(algorithm):
    # U* = 1 allows only right angles: (1, 2) and (-2, 1) meet at exactly 90 degrees at the
    # origin.  The checker's angle tolerance (1e-9 rad) vanished in the rounding of sin near
    # 90 degrees and rejected the pair the solvers chose (SolverError).
    from sensor_placement_ros.core.placement import solve
    room = [[-3.0, -3.0], [3.0, -3.0], [3.0, 3.0], [-3.0, 3.0]]
    instance = make_instance(room, targets=[[0.0, 0.0]], candidates=[[1.0, 2.0], [-2.0, 1.0]],
                             model='range', max_uncertainty=1.0)
    assert check_placement(instance, instance.candidates).valid
    result = solve(instance, algorithm, time_limit_s=10.0)
    assert result.num_sensors == 2 and result.check.valid


@pytest.mark.skipif('cpsat' not in available_solvers(), reason='OR-Tools is not installed')
def test_a_ctrl_c_stops_a_cpsat_search_and_is_raised():
    # CP-SAT caught SIGINT itself and ended its search as at a time limit: the caller never
    # saw the Ctrl-C (the CLI printed the round's result and exited 0, after every round).
    import os
    import signal
    import threading
    from ortools.sat.python import cp_model
    rng = np.random.default_rng(0)
    model = cp_model.CpModel()
    y = [model.new_bool_var(f'y{j}') for j in range(120)]
    for _ in range(2000):       # a cover CP-SAT does not close in 20 s on 2 cores
        model.add(sum(y[j] for j in rng.choice(120, 6, replace=False)) >= 2)
    model.minimize(sum(y))
    interrupt = threading.Timer(0.5, lambda: os.kill(os.getpid(), signal.SIGINT))
    started = time.monotonic()
    interrupt.start()
    with pytest.raises(KeyboardInterrupt):
        exact._run_cpsat(model, y, 30.0, None, 0.0)
    assert time.monotonic() - started < 10.0
    interrupt.join()
    # The search has ended (a CP-SAT thread alive at exit aborts the interpreter).
    assert not any(thread.name == 'cpsat_solve' for thread in threading.enumerate())
