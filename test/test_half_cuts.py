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
Tests of the {0, 1/2}-cut separator: hand-derived cuts, validity against enumeration.

Validity is checked against every 0/1 point of small covering systems (enumerated), at LP
points from HiGHS and at random points, so it rests on no part of the separator.
"""

import itertools
import time

from hypothesis import given, HealthCheck, settings
from hypothesis import strategies as st
import numpy as np
import pytest

from sensor_placement_ros.core.coverage import build_coverage, check_placement
from sensor_placement_ros.core.placement import branch_and_cut
from sensor_placement_ros.core.placement.cuts import CutOracle
from sensor_placement_ros.core.placement.half_cuts import combine, separate_half_cuts


def csr(rows, coefficients=None):
    """Return (starts, index, coefficients) of rows given as lists of columns."""
    starts = np.concatenate([[0], np.cumsum([len(row) for row in rows])]).astype(np.int64)
    index = np.array([column for row in rows for column in row], dtype=np.int64)
    if coefficients is None:
        values = np.ones(len(index), dtype=np.int64)
    else:
        values = np.array([c for row in coefficients for c in row], dtype=np.int64)
    return starts, index, values


def as_dense(cut, count):
    columns, coefficients, rhs = cut
    dense = np.zeros(count, dtype=np.int64)
    dense[columns] = coefficients
    return dense, rhs


def feasible_points(rows, rhs, count, coefficients=None):
    """Return every 0/1 point (as rows of a matrix) that satisfies all rows."""
    points = np.array(list(itertools.product([0, 1], repeat=count)), dtype=np.int64)
    matrix = np.zeros((len(rows), count), dtype=np.int64)
    for r, row in enumerate(rows):
        matrix[r, row] = 1 if coefficients is None else coefficients[r]
    return points[(points @ matrix.T >= np.asarray(rhs)).all(axis=1)]


def test_odd_triangle_gives_the_clique_cut():
    # {1,2}, {2,3}, {1,3} >= 1 at y = 1/2: the sum 2(y1 + y2 + y3) >= 3 gives y1+y2+y3 >= 2.
    starts, index, coefficients = csr([[0, 1], [1, 2], [0, 2]])
    cuts = separate_half_cuts(starts, index, coefficients, np.ones(3, dtype=np.int64),
                              np.full(3, 0.5))
    assert len(cuts) == 1
    dense, rhs = as_dense(cuts[0], 3)
    assert dense.tolist() == [1, 1, 1] and rhs == 2


def test_odd_five_cycle_and_a_column_at_zero():
    # A 5-cycle of edges >= 1 at y = 1/2 gives Σ y >= 3 (violated by 1/2).
    rows = [[i, (i + 1) % 5] for i in range(5)]
    starts, index, coefficients = csr(rows)
    cuts = separate_half_cuts(starts, index, coefficients, np.ones(5, dtype=np.int64),
                              np.full(5, 0.5))
    assert [as_dense(cut, 5)[0].tolist() for cut in cuts] == [[1] * 5]
    assert cuts[0][2] == 3
    # With a column at 0 in one row it is rounded up for free: y1 + y2 + y3 + y4 >= 2.
    starts, index, coefficients = csr([[0, 1], [1, 2], [0, 2, 3]])
    cuts = separate_half_cuts(starts, index, coefficients, np.ones(3, dtype=np.int64),
                              np.array([0.5, 0.5, 0.5, 0.0]))
    assert len(cuts) == 1
    dense, rhs = as_dense(cuts[0], 4)
    assert dense.tolist() == [1, 1, 1, 1] and rhs == 2


def test_column_at_one_is_complemented():
    # {1,2,4} >= 2, {2,3} >= 1, {1,3} >= 1 at y = (1/2, 1/2, 1/2, 1): the sum
    # 2y1 + 2y2 + 2y3 + y4 >= 4 plus -y4 >= -1 is 2(y1 + y2 + y3) >= 3, so y1 + y2 + y3 >= 2.
    starts, index, coefficients = csr([[0, 1, 3], [1, 2], [0, 2]])
    rhs = np.array([2, 1, 1], dtype=np.int64)
    values = np.array([0.5, 0.5, 0.5, 1.0])
    cuts = separate_half_cuts(starts, index, coefficients, rhs, values)
    assert len(cuts) == 1
    dense, cut_rhs = as_dense(cuts[0], 4)
    assert dense.tolist() == [1, 1, 1, 0] and cut_rhs == 2
    # The same rows combined by hand, and a set with an even rhs that no U can fix.
    cut, violation = combine(starts, index, coefficients, rhs, np.arange(3), values)
    assert as_dense(cut, 4)[0].tolist() == [1, 1, 1, 0] and violation == pytest.approx(0.5)
    even_starts, even_index, even_coefficients = csr([[0, 1]], [[2, 2]])
    assert combine(even_starts, even_index, even_coefficients, np.array([2]), np.arange(1),
                   np.array([1.0, 1.0])) is None


def test_no_cut_at_a_feasible_integral_point_or_with_slack_rows():
    starts, index, coefficients = csr([[0, 1], [1, 2], [0, 2]])
    rhs = np.ones(3, dtype=np.int64)
    assert separate_half_cuts(starts, index, coefficients, rhs, np.array([1.0, 1.0, 0.0])) == []
    # At y = 0.9 each row has slack 0.8: the triangle cut y1+y2+y3 >= 2 holds (2.7).
    assert separate_half_cuts(starts, index, coefficients, rhs, np.full(3, 0.9)) == []


def lp_point(rows, rhs, count, seed):
    """Return an optimal vertex of min Σ c y over the rows, 0 <= y <= 1 (random costs)."""
    highspy = pytest.importorskip('highspy')
    highs = highspy.Highs()
    highs.setOptionValue('output_flag', False)
    # One thread, as the branch-and-cut uses: HiGHS's scheduler is shared by the process.
    highs.setOptionValue('threads', 1)
    costs = np.random.default_rng(seed).uniform(0.5, 1.5, count)
    highs.addVars(count, np.zeros(count), np.ones(count))
    highs.changeColsCost(count, np.arange(count, dtype=np.int32), costs)
    starts, index, _ = csr(rows)
    highs.addRows(len(rows), np.asarray(rhs, dtype=float), np.full(len(rows), highspy.kHighsInf),
                  len(index), starts[:-1].astype(np.int32), index.astype(np.int32),
                  np.ones(len(index)))
    highs.run()
    return np.clip(np.asarray(highs.getSolution().col_value), 0.0, 1.0)


@st.composite
def covering_systems(draw):
    """Small covering systems like the placement's: rows ≥ 1 and ≥ 2 over 3..8 columns."""
    count = draw(st.integers(3, 8))
    num_rows = draw(st.integers(2, 9))
    rows, rhs = [], []
    for _ in range(num_rows):
        row = draw(st.lists(st.integers(0, count - 1), min_size=2, max_size=count, unique=True))
        rows.append(sorted(row))
        rhs.append(draw(st.sampled_from([1, 2])) if len(row) >= 2 else 1)
    seed = draw(st.integers(0, 2**16))
    return count, rows, rhs, seed


@settings(max_examples=150, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(covering_systems())
def test_every_cut_holds_at_every_feasible_point(system):
    count, rows, rhs, seed = system
    feasible = feasible_points(rows, rhs, count)
    starts, index, coefficients = csr(rows)
    rhs = np.asarray(rhs, dtype=np.int64)
    rng = np.random.default_rng(seed)
    points = [lp_point(rows, rhs, count, seed),
              rng.choice([0.0, 0.25, 0.5, 0.75, 1.0], size=count),
              rng.uniform(0.0, 1.0, size=count)]
    for values in points:
        cuts = separate_half_cuts(starts, index, coefficients, rhs, values)
        for cut in cuts:
            dense, cut_rhs = as_dense(cut, count)
            assert cut_rhs - dense @ values > 1e-3, 'a cut that is not violated'
            assert (feasible @ dense >= cut_rhs).all(), (rows, rhs.tolist(), cut)
    # Any row set, combined by hand, gives a valid cut too.
    for size in (1, 2, 3):
        for subset in itertools.combinations(range(len(rows)), size):
            result = combine(starts, index, coefficients, rhs, np.array(subset), points[1])
            if result is not None:
                dense, cut_rhs = as_dense(result[0], count)
                assert (feasible @ dense >= cut_rhs).all(), (rows, subset, result)


def test_cuts_of_integral_coefficient_rows_are_valid():
    # Rows with coefficients 2 (as half cuts fed back would have): 2y1 + y2 + y3 >= 2, ...
    rows = [[0, 1, 2], [1, 2, 3], [0, 3]]
    weights = [[2, 1, 1], [1, 1, 2], [1, 1]]
    rhs = np.array([2, 2, 1], dtype=np.int64)
    feasible = feasible_points(rows, rhs, 4, weights)
    starts, index, coefficients = csr(rows, weights)
    for values in itertools.product([0.0, 0.5, 1.0, 1 / 3], repeat=4):
        values = np.array(values)
        for cut in separate_half_cuts(starts, index, coefficients, rhs, values):
            dense, cut_rhs = as_dense(cut, 4)
            assert (feasible @ dense >= cut_rhs).all()
            assert cut_rhs - dense @ values > 1e-3


def test_branch_and_cut_with_cuts_everywhere_keeps_the_optimum(monkeypatch):
    """Half cuts at the root and at every node: the tree proves the brute-force optimum."""
    pytest.importorskip('highspy')
    from test_exact import brute_cases
    monkeypatch.setattr(branch_and_cut, 'HALF_CUTS', True)
    monkeypatch.setattr(branch_and_cut, 'HALF_CUT_ROOT_ROUNDS', 50)
    monkeypatch.setattr(branch_and_cut, 'HALF_CUT_MAX_DEPTH', 1000)
    monkeypatch.setattr(branch_and_cut, 'HALF_CUT_NODE_ROUNDS', 5)
    monkeypatch.setattr(branch_and_cut, 'HALF_CUT_STALL_GAIN', 0.0)
    generated = 0
    for model in ('constrained', 'range', 'gdop'):
        for instance, optimum in brute_cases(model):
            # No incumbent from outside, so the root's cuts run to their fixpoint.
            tree = branch_and_cut.BranchAndCut(CutOracle(build_coverage(instance)),
                                               time.monotonic() + 60.0)
            outcome = tree.run()
            assert outcome.proven and outcome.lower_bound == optimum
            assert len(outcome.placement) == optimum
            assert check_placement(instance, instance.candidates[outcome.placement]).valid
            generated += outcome.stats['half_cuts']
    assert generated > 0
