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
Review of the search internals: the cut oracle's exact check and the branch-and-cut tree.

The tree runs on small rooms with a wall against a brute force over pair masks (judged by
``evaluate_placement``, which shares no code with the solvers): the threaded path chosen by
size (PARALLEL_MIN_CANDIDATES lowered), half cuts everywhere, 0.5 ms slices and short
deadlines, with and without a poor incumbent and a requested gap; at every stop the bound
must stay at or below the optimum.
"""

import itertools
import math
import time
import tracemalloc

from hypothesis import given, HealthCheck, settings, strategies as st
import numpy as np
import pytest

from sensor_placement_ros.core.coverage import build_coverage, check_placement, \
    evaluate_placement
from sensor_placement_ros.core.placement import branch_and_cut
from sensor_placement_ros.core.placement.branch_and_cut import BranchAndCut
from sensor_placement_ros.core.placement.cuts import CutOracle
from small_instances import random_instance
from test_review_exact_fuzz import tiny_instances

pytest.importorskip('highspy')

MODELS = [('gdop', 0.3, 0.5, 0.9), ('range', 1.5, 0.0, None), ('constrained', None, 0.6, None),
          ('range', 2.0, 0.2, 0.8)]


def _covered_by_checker(instance, placed):
    if len(placed) < 2:
        return np.zeros(instance.num_targets, dtype=bool)
    return evaluate_placement(instance, instance.candidates[placed],
                              headings_rad=instance.headings_of(placed)).covered


@settings(max_examples=150, deadline=None, derandomize=True,
          suppress_health_check=[HealthCheck.too_slow, HealthCheck.filter_too_much])
@given(tiny_instances(), st.integers(0, 2**32 - 1), st.sampled_from([1, 2, 7, 2_000_000]))
def test_uncovered_agrees_with_the_checker_at_any_chunk_size(instance, seed, chunk):
    if instance is None:
        return
    oracle = CutOracle(build_coverage(instance))
    rng = np.random.default_rng(seed)
    for size in (0, 1, 2, 3, instance.num_candidates // 2, instance.num_candidates):
        placed = np.sort(rng.choice(instance.num_candidates, size=size, replace=False))
        expected = np.flatnonzero(~_covered_by_checker(instance, placed))
        assert np.array_equal(oracle.uncovered(placed, chunk_elements=chunk), expected)


def test_uncovered_of_a_large_placement_needs_memory_for_its_triples_only():
    """
    Checking every candidate of a 300 x 200 room takes a few MB, not targets x pairs.

    The check built (targets x all pairs of placed sensors) boolean arrays first: 94 MB here,
    0.6 GB and 6.5 s for the 500 candidates of a 1000 x 500 grid room (a warm start of every
    candidate was checked twice so, outside the time limit), and a few GB at 2000 x 800.
    """
    from benchmarks.instances import make_benchmark_instance
    instance = make_benchmark_instance(300, 200, 0, sampling='grid')
    oracle = CutOracle(build_coverage(instance))
    everything = np.arange(instance.num_candidates)
    tracemalloc.start()
    try:
        uncovered = oracle.uncovered(everything)
        peak = tracemalloc.get_traced_memory()[1]
    finally:
        tracemalloc.stop()
    assert len(uncovered) == 0
    assert peak < 20 * 2**20, peak
    assert check_placement(instance, instance.candidates).valid


def _brute_force(instance):
    """Return the optimum by pair masks and subsets of increasing size."""
    count = instance.num_candidates
    masks = {}
    for pair in itertools.combinations(range(count), 2):
        covered = _covered_by_checker(instance, np.array(pair))
        masks[pair] = int(sum(1 << int(t) for t in np.flatnonzero(covered)))
    everything = (1 << instance.num_targets) - 1
    for size in range(2, count + 1):
        for subset in itertools.combinations(range(count), size):
            covered = 0
            for pair in itertools.combinations(subset, 2):
                covered |= masks[pair]
            if covered == everything:
                return size
    raise AssertionError('even all candidates leave a target uncovered')


def _cases():
    cases = []
    for seed in range(100, 124):
        instance = random_instance(seed, MODELS[seed % len(MODELS)], 40, 18)
        if instance is not None:
            cases.append((seed, instance))
    return cases[:8]


CASES = _cases()


def _aggressive_half_cuts(monkeypatch):
    monkeypatch.setattr(branch_and_cut, 'HALF_CUTS', True)
    monkeypatch.setattr(branch_and_cut, 'HALF_CUT_ROOT_ROUNDS', 50)
    monkeypatch.setattr(branch_and_cut, 'HALF_CUT_MAX_DEPTH', 1000)
    monkeypatch.setattr(branch_and_cut, 'HALF_CUT_NODE_ROUNDS', 5)
    monkeypatch.setattr(branch_and_cut, 'HALF_CUT_STALL_GAIN', 0.0)


@pytest.mark.parametrize('half_cuts', [False, True])
@pytest.mark.parametrize('seed, instance', CASES, ids=[str(seed) for seed, _ in CASES])
def test_threaded_tree_by_size_in_slices_never_bounds_past_the_optimum(seed, instance,
                                                                       half_cuts,
                                                                       monkeypatch):
    monkeypatch.setattr(branch_and_cut, 'PARALLEL_MIN_CANDIDATES', 2)
    monkeypatch.setattr(branch_and_cut, 'TREE_THREADS', 2)
    if half_cuts:
        _aggressive_half_cuts(monkeypatch)
    optimum = _brute_force(instance)
    for mip_gap in (0.0, 0.3):
        for poor_incumbent in (False, True):
            tree = BranchAndCut(CutOracle(build_coverage(instance)), time.monotonic() + 60.0,
                                mip_gap=mip_gap)
            assert tree.threads == 2
            assert tree.root_bound() <= optimum + 1e-6
            if poor_incumbent:
                assert tree.offer(np.arange(instance.num_candidates), 'every candidate')
            while not tree.finished:
                tree.run(until=time.monotonic() + 0.0005)
                assert math.ceil(tree.lower_bound() - 1e-6) <= optimum
                assert all(worker.current is None for worker in tree._workers)
            outcome = tree.outcome()
            size = len(outcome.placement)
            assert check_placement(instance, instance.candidates[outcome.placement]).valid
            assert outcome.lower_bound <= optimum <= size
            assert (size - outcome.lower_bound) / size <= mip_gap + 1e-9
            if mip_gap == 0.0:
                assert outcome.proven and size == optimum
            assert len(tree._workers) == 2
            assert not any(worker.lp._pins.any() for worker in tree._workers)


@pytest.mark.parametrize('threads', [1, 2])
def test_a_deadline_anywhere_in_the_tree_leaves_an_honest_bound(threads, monkeypatch):
    """Deadlines from inside the root LP to past the proof: the bound never passes 12."""
    from benchmarks.instances import make_benchmark_instance
    _aggressive_half_cuts(monkeypatch)
    instance = make_benchmark_instance(65, 80, 2, sampling='grid')
    oracle = CutOracle(build_coverage(instance))
    proven = 0
    for limit in (0.002, 0.01, 0.03, 0.06, 0.1, 0.2, 0.4, 30.0):
        started = time.monotonic()
        tree = BranchAndCut(oracle, started + limit, threads=threads)
        tree.root_bound()
        outcome = tree.run()
        assert outcome.lower_bound <= 12
        assert outcome.proven == (not outcome.timed_out)
        if outcome.placement is not None:
            assert check_placement(instance, instance.candidates[outcome.placement]).valid
        if outcome.proven:
            proven += 1
            assert len(outcome.placement) == 12 and outcome.lower_bound == 12
        else:
            # Stopped at the deadline, give or take one LP run.
            assert time.monotonic() - started < limit + 1.0
    assert proven >= 1
