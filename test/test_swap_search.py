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
Tests of the swap search: it reaches brute-forced optima and reports only valid covers.

The optima come from enumerating candidate subsets by increasing size, each judged by
``evaluate_placement`` (the checker's core), which shares no code with the search or the cut
oracle.  The search's covered / lost bookkeeping is compared with the exact check of the
oracle on random placements.
"""

import functools
import math
import time

import numpy as np
import pytest

from sensor_placement_ros.core.coverage import build_coverage, evaluate_placement
from sensor_placement_ros.core.placement.cuts import CutOracle
from sensor_placement_ros.core.placement.swap_search import SwapSearch
from small_instances import brute_force, random_instance

# (model, U*, α*, D*): the window model (symmetric partners from orientations) and gdop
# with a threshold (partners from Coverage.pair_valid).
MODELS = {
    'constrained': ('constrained', None, math.pi / 4, 0.7),
    'gdop': ('gdop', 0.35, 0.0, None),
}
# Far more moves than these instances need; the deadline only guards a broken search.
MAX_STALL = 5000
DEADLINE_S = 120.0


@functools.lru_cache(maxsize=None)
def cases(model: str, wanted: int = 4):
    """Return [(instance, optimum, optimal subset)] with optimum ≥ 4 (the search has work)."""
    found = []
    for seed in range(300):
        rng = np.random.default_rng(7000 + seed)
        instance = random_instance(seed, MODELS[model], int(rng.integers(8, 16)),
                                   int(rng.integers(9, 12)))
        if instance is None:
            continue
        optimum, subset = brute_force(instance)
        if optimum >= 4:
            found.append((instance, optimum, subset))
        if len(found) == wanted:
            return found
    raise AssertionError(f'too few {model} instances with an optimum of 4 or more')


def valid(oracle: CutOracle, placement) -> bool:
    return len(oracle.uncovered(np.asarray(placement, dtype=np.int64))) == 0


@pytest.mark.parametrize('model', sorted(MODELS))
def test_search_reaches_the_brute_force_optimum(model):
    for instance, optimum, _ in cases(model):
        oracle = CutOracle(build_coverage(instance))
        for seed in range(3):
            search = SwapSearch(oracle, seed=seed)
            start = search.greedy()
            assert valid(oracle, start)
            assert len(start) >= optimum
            reported = []
            search.begin(start)
            best = search.run(optimum, time.monotonic() + DEADLINE_S, max_stall=MAX_STALL,
                              on_found=reported.append)
            assert len(best) == optimum, (model, seed, len(start))
            assert valid(oracle, best)
            assert evaluate_placement(instance, instance.candidates[best]).covered.all()
            # Every cover it reports is valid and smaller than the one before.
            sizes = [len(start)] + [len(placement) for placement in reported]
            assert all(a > b for a, b in zip(sizes, sizes[1:]))
            assert all(valid(oracle, placement) for placement in reported)
            if len(start) > optimum:
                assert len(reported) and np.array_equal(reported[-1], best)


@pytest.mark.parametrize('model', sorted(MODELS))
def test_search_never_reports_below_the_optimum(model):
    # Aiming below the optimum, the search must stop at the stall limit with a valid cover of
    # optimal size: it cannot report a smaller one, since none exists.
    instance, optimum, _ = cases(model)[0]
    oracle = CutOracle(build_coverage(instance))
    search = SwapSearch(oracle, seed=5)
    reported = []
    best = search.improve(search.greedy(), 2, time.monotonic() + DEADLINE_S, max_stall=300,
                          on_found=reported.append)
    assert len(best) == optimum
    assert search.stall >= 300
    assert all(len(placement) >= optimum and valid(oracle, placement) for placement in reported)


@pytest.mark.parametrize('model', sorted(MODELS))
def test_greedy_with_priority_is_a_valid_cover(model):
    for instance, optimum, subset in cases(model):
        oracle = CutOracle(build_coverage(instance))
        search = SwapSearch(oracle, seed=1)
        rng = np.random.default_rng(3)
        for priority in (rng.random(instance.num_candidates),
                         np.isin(np.arange(instance.num_candidates), subset).astype(float)):
            placement = search.greedy(priority)
            assert valid(oracle, placement)
            assert len(placement) >= optimum


@pytest.mark.parametrize('model', sorted(MODELS))
def test_prune_drops_low_priority_sensors_first(model):
    # From all candidates, pruning in priority order (the optimal subset highest) removes every
    # other candidate first; then no sensor of the optimum can go, so the optimum remains.
    for instance, optimum, subset in cases(model):
        oracle = CutOracle(build_coverage(instance))
        search = SwapSearch(oracle)
        priority = np.isin(np.arange(instance.num_candidates), subset).astype(float)
        pruned = search.prune(np.arange(instance.num_candidates), priority)
        assert np.array_equal(pruned, np.sort(subset))
        assert valid(oracle, pruned)


@pytest.mark.parametrize('model', sorted(MODELS))
def test_lost_targets_match_the_exact_check(model):
    # lost[i, t]: t is covered by the placement but not once sensor i is removed.
    instance, _, _ = cases(model)[0]
    oracle = CutOracle(build_coverage(instance))
    search = SwapSearch(oracle)
    assert search.symmetric == (model == 'constrained')
    rng = np.random.default_rng(11)
    count = instance.num_candidates
    checked = 0
    for _ in range(40):
        placement = np.sort(rng.choice(count, size=int(rng.integers(3, count)), replace=False))
        current = [int(p) for p in placement]
        search._stack = np.stack([search.partners(p) for p in current])
        total = search._stack.sum(axis=0, dtype=np.int16)
        lost, covered = search._lost(total, current)
        exact_covered = np.ones(instance.num_targets, dtype=bool)
        exact_covered[oracle.uncovered(placement)] = False
        assert np.array_equal(covered, exact_covered)
        for index in range(len(current)):
            without = np.ones(instance.num_targets, dtype=bool)
            without[oracle.uncovered(np.delete(placement, index))] = False
            assert np.array_equal(lost[index], exact_covered & ~without)
            checked += int(lost[index].sum())
    assert checked > 0


@pytest.mark.parametrize('model', sorted(MODELS))
def test_second_start_keeps_the_better_search_and_offers_valid_covers(model):
    from sensor_placement_ros.core.placement import exact
    for instance, optimum, subset in cases(model):
        oracle = CutOracle(build_coverage(instance))
        offered = []

        def offer(placement, source):
            offered.append(np.asarray(placement, dtype=np.int64))
            return True

        # A first search stuck at every candidate: the second start replaces it.
        stuck = SwapSearch(oracle)
        stuck.begin(np.arange(instance.num_candidates))
        details = {}
        chosen = exact._second_start(oracle, offer, stuck, optimum,
                                     time.monotonic() + DEADLINE_S, details)
        assert chosen is not stuck
        assert optimum <= len(chosen.best) < instance.num_candidates
        assert valid(oracle, chosen.best)
        assert offered and all(valid(oracle, placement) for placement in offered)
        assert details['second_start_time_s'] >= 0.0
        # A first search already at the optimum is kept: the second cannot beat it.
        at_optimum = SwapSearch(oracle)
        at_optimum.begin(subset)
        assert exact._second_start(oracle, offer, at_optimum, optimum,
                                   time.monotonic() + DEADLINE_S, {}) is at_optimum


def _paper_size_search(seed: int = 3):
    from benchmarks.instances import make_benchmark_instance
    oracle = CutOracle(build_coverage(make_benchmark_instance(65, 80, seed, sampling='grid')))
    search = SwapSearch(oracle)
    search.begin(search.greedy())
    return oracle, search


def test_run_stops_after_max_moves():
    _, search = _paper_size_search()
    search.run(1, time.monotonic() + 60.0, max_stall=10**9, max_moves=37)
    assert search.iterations == 37
    search.run(1, time.monotonic() + 60.0, max_stall=10**9, max_moves=5)
    assert search.iterations == 42


def test_first_burst_makes_its_moves_when_its_clock_runs_out(monkeypatch):
    """A burst whose 30 ms went by (a slow machine) still makes FIRST_SWAP_BURST_MIN_MOVES."""
    from sensor_placement_ros.core.placement import exact
    from sensor_placement_ros.core.placement.branch_and_cut import BranchAndCut
    oracle, search = _paper_size_search()
    tree = BranchAndCut(oracle, time.monotonic() + 60.0)
    monkeypatch.setattr(exact, 'FIRST_SWAP_BURST_MIN_MOVES', 50)
    monkeypatch.setattr(exact, 'FIRST_SWAP_BURST_MAX_S', 60.0)
    monkeypatch.setattr(exact, 'FIRST_SWAP_BURST_STALL', 10**9)
    monkeypatch.setattr(exact, 'FIRST_SWAP_BURST_GAP_STALL', 10**9)
    # Started "1 s ago": the 30 ms are over before the first move; the target is unreachable.
    exact._finish_burst(search, tree, 1, time.monotonic() - 1.0, time.monotonic() + 60.0)
    assert search.iterations == 50
    assert tree.incumbent is None or len(tree.incumbent) == len(search.best)
    # Past FIRST_SWAP_BURST_MAX_S nothing more runs.
    monkeypatch.setattr(exact, 'FIRST_SWAP_BURST_MIN_MOVES', 80)
    exact._finish_burst(search, tree, 1, time.monotonic() - 61.0, time.monotonic() + 60.0)
    assert search.iterations == 50


def test_run_returning_on_each_cover_continues_the_same_search():
    """Stopping after each smaller cover and calling again makes the same moves and covers."""
    found_once, found_in_steps = [], []
    _, once = _paper_size_search()
    once.run(1, time.monotonic() + 60.0, max_stall=10**9, max_moves=250,
             on_found=lambda cover: found_once.append((once.iterations, cover.tolist())))
    _, steps = _paper_size_search()
    calls = 0
    while steps.iterations < 250:
        before = len(found_in_steps)
        steps.run(1, time.monotonic() + 60.0, max_stall=10**9,
                  max_moves=250 - steps.iterations, return_on_found=True,
                  on_found=lambda cover: found_in_steps.append((steps.iterations,
                                                                cover.tolist())))
        calls += 1
        # A call ends at its move limit or right after the one cover it found.
        assert len(found_in_steps) - before <= 1
        if steps.iterations < 250:
            assert len(found_in_steps) == before + 1
            assert found_in_steps[-1][0] == steps.iterations
    assert len(found_once) >= 2
    assert calls == len(found_once) + 1 or (calls == len(found_once)
                                            and found_once[-1][0] == 250)
    assert found_in_steps == found_once
    assert steps.best.tolist() == once.best.tolist()


def test_first_burst_stalls_by_the_gap_of_its_latest_cover(monkeypatch):
    """
    A smaller cover found in the burst resets its stall limit to the one for the new gap.

    Grid seed 3 of the paper-size benchmark: the greedy gives 12 sensors, the root bound is
    9; the burst (at gap 2 or more: FIRST_SWAP_BURST_GAP_STALL) finds 10 and then stops
    after FIRST_SWAP_BURST_STALL moves without a smaller cover, not the gap limit.
    """
    from sensor_placement_ros.core.placement import exact
    from sensor_placement_ros.core.placement.branch_and_cut import BranchAndCut
    from benchmarks.instances import make_benchmark_instance
    oracle = CutOracle(build_coverage(make_benchmark_instance(65, 80, 3, sampling='grid')))
    tree = BranchAndCut(oracle, time.monotonic() + 60.0)
    target = int(math.ceil(tree.root_bound() - 1e-6))
    # The solver's start: the greedy guided by the root LP, no moves yet.
    search = exact._incumbent_search(oracle, tree.offer, None, target, time.monotonic(), {},
                                     priority=tree.root_values)
    assert target == 9 and len(search.best) >= target + 2
    # Only the stall limits end this burst.
    monkeypatch.setattr(exact, 'FIRST_SWAP_BURST_S', 0.0)
    monkeypatch.setattr(exact, 'FIRST_SWAP_BURST_MIN_MOVES', 10**6)
    monkeypatch.setattr(exact, 'FIRST_SWAP_BURST_MAX_S', 60.0)
    exact._finish_burst(search, tree, target, time.monotonic(), time.monotonic() + 60.0)
    assert len(search.best) == target + 1
    assert search.stall == exact.FIRST_SWAP_BURST_STALL
    assert search.iterations > exact.FIRST_SWAP_BURST_GAP_STALL


@pytest.mark.parametrize('seed', [2, 3])
def test_dense_and_sparse_costs_make_the_same_moves(monkeypatch, seed):
    """The two evaluations of a move's costs give the same moves, covers and weights."""
    from sensor_placement_ros.core.placement import swap_search
    runs = []
    for limit in (10**9, 0):
        monkeypatch.setattr(swap_search, 'DENSE_COST_MAX_ELEMENTS', limit)
        _, search = _paper_size_search(seed)
        found = []
        search.run(1, time.monotonic() + 60.0, max_stall=10**9, max_moves=300,
                   on_found=lambda cover: found.append(cover.tolist()))
        runs.append((found, search.best.tolist(), search._weight.tolist(), search.iterations))
    assert runs[0][3] == 300 and len(runs[0][0]) >= 1
    assert runs[0] == runs[1]


# Lattice rooms at 0.1 m: collinear triples whose cross products round to ~1e-17, and pairs at
# exactly 45 degrees, on both sides of the orientation test's thresholds.
DECIMAL_ROOM = [[-0.5, -0.5], [1.5, -0.5], [1.5, 1.5], [-0.5, 1.5]]
DECIMAL_LATTICE = np.array([[x / 10, y / 10] for x in range(11) for y in range(11)])


@pytest.mark.parametrize('model, u_star, alpha, d_star', [
    ('constrained', None, 0.0, 0.8), ('constrained', None, math.pi / 4, None),
    ('range', math.sqrt(2.0), 0.0, None), ('range', 2.0, 0.0, 0.9)])
def test_window_partners_are_exactly_the_valid_pairs(model, u_star, alpha, d_star):
    # The orientation test and pair_is_valid's cross products round apart at the window's
    # edges: partners there come from Coverage.pair_valid.  With alpha* = 0 about two thirds of
    # the candidates of such rooms had other partners (collinear pairs whose cross products
    # round to > 0); the 45 degree and U* edges are held to the same rule.
    from sensor_placement_ros.core.instance import make_instance
    differed = 0
    for seed in range(6):
        rng = np.random.default_rng(seed)
        instance = make_instance(
            DECIMAL_ROOM, targets=DECIMAL_LATTICE[rng.choice(121, 15, replace=False)],
            candidates=DECIMAL_LATTICE[rng.choice(121, 25, replace=False)], model=model,
            max_uncertainty=u_star, min_angle_rad=alpha, max_distance_m=d_star)
        coverage = build_coverage(instance)
        assert coverage.window_only
        search = SwapSearch(CutOracle(coverage))
        columns = np.arange(instance.num_candidates)
        for candidate in columns:
            expected = coverage.pair_valid(np.arange(instance.num_targets)[:, None],
                                           np.full((1, 1), candidate), columns[None, :])
            differed += not np.array_equal(search.partners(candidate).astype(bool), expected)
    assert differed == 0


def test_a_target_whose_only_pair_is_collinear_up_to_rounding_has_no_pair_anywhere():
    # (0.1, 0.3) and (0.3, 0.9) are collinear with the origin, but their cross product rounds
    # to 1.4e-17.  With alpha* = 0 pair_is_valid (and the checker) had taken the pair (U of
    # 1e16 m^2) while its orientation gap is 0, and the greedy looped for ever; such a pair
    # is now collinear for every test (models.COLLINEAR_RAD), so the target has no pair.
    from sensor_placement_ros.core.errors import InfeasibleError
    from sensor_placement_ros.core.instance import make_instance
    from sensor_placement_ros.core.placement.exact import solve_exact
    instance = make_instance([[-1.0, -1.0], [2.0, -1.0], [2.0, 2.0], [-1.0, 2.0]],
                             targets=[[0.0, 0.0], [1.5, 1.5]],
                             candidates=[[0.1, 0.3], [0.3, 0.9], [1.5, 0.8], [0.8, 1.5]],
                             model='constrained', max_distance_m=1.0)
    coverage = build_coverage(instance)
    assert not coverage.pair_valid(0, 0, 1)
    assert coverage.coverable_targets().tolist() == [False, True]
    search = SwapSearch(CutOracle(coverage))
    assert search.partners(0)[0, 1] == 0 and search.partners(1)[0, 0] == 0
    assert search.greedy().tolist() == [2, 3]
    with pytest.raises(InfeasibleError, match='index 0'):
        solve_exact(instance, time_limit_s=10.0)


def test_the_greedy_ends_when_every_candidate_is_placed(monkeypatch):
    # Should partners ever miss a target's pairs (a user model that answers differently in
    # two calls), the greedy stops once every candidate is placed instead of looping.
    import threading
    instance = next(found for found in (random_instance(seed, MODELS['constrained'], 6, 7)
                                        for seed in range(100)) if found is not None)
    search = SwapSearch(CutOracle(build_coverage(instance)))
    monkeypatch.setattr(search, 'partners',
                        lambda candidate: np.zeros(search.visible.shape, dtype=np.int8))
    found = []
    worker = threading.Thread(target=lambda: found.append(search.greedy()), daemon=True)
    worker.start()
    worker.join(60.0)       # a guard against the old endless loop, not a timing
    assert not worker.is_alive() and len(found) == 1
