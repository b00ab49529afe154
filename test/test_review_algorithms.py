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
Review of the approximation algorithms (constant_factor.py, greedy.py) against the paper.

Each test here failed on the code before the commit that fixed what it checks, or checks a
guarantee against the exact solver on tiny instances.
"""

import sys
import tracemalloc

from hypothesis import assume, event, given, HealthCheck, settings
from hypothesis import strategies as st
import numpy as np
import pytest

from sensor_placement_ros.core.coverage import build_coverage
from sensor_placement_ros.core.errors import InfeasibleError, InvalidRequestError
from sensor_placement_ros.core.instance import make_instance
from sensor_placement_ros.core.models import gdop_uncertainty
from sensor_placement_ros.core.placement import greedy, solve
from sensor_placement_ros.core.placement.constant_factor import (
    _nearest_center, _removal_limit, constant_factor_placement, factors, place_sensors,
    select_centers)
from sensor_placement_ros.core.placement.exact import solve_exact
from sensor_placement_ros.core.placement.greedy import (
    build_pair_table, remove_redundant, solve_greedy, two_stage_set_cover)

SQUARE = [[0.0, 0.0], [10.0, 0.0], [10.0, 10.0], [0.0, 10.0]]

unit = st.floats(min_value=0.0, max_value=1.0, allow_nan=False)
point = st.tuples(unit, unit)


def _covered(table, indices):
    """Return the mask of targets with a valid pair inside ``indices``."""
    mask = np.zeros(table.num_candidates, dtype=bool)
    mask[np.asarray(indices, dtype=np.int64)] = True
    return table.covered_counts(mask) > 0


# ---------------------------------------------------------------------------------------------
# remove_redundant

def test_remove_redundant_prunes_a_partial_cover():
    # Target 0 at (2, 5) has the right-angle pairs (0, 1) and (1, 4) among the selection
    # (0, 4 are collinear with it); target 1 at (8, 5) is coverable by candidates 2, 3 only,
    # which are not selected.  One of 0 and 4 is redundant.  The pruning had counted the
    # uncovered target 1 as one every removal must keep covered, so it removed nothing.
    instance = make_instance(SQUARE, (), targets=[[2.0, 5.0], [8.0, 5.0]],
                             candidates=[[2.0, 3.0], [4.0, 5.0], [8.0, 3.0], [6.0, 5.0],
                                         [2.0, 7.0]],
                             model='constrained', min_angle_rad=0.5, max_distance_m=2.5)
    kept = remove_redundant(build_coverage(instance), [0, 1, 4])
    assert len(kept) == 2 and 1 in kept
    table = build_pair_table(build_coverage(instance))
    assert _covered(table, kept).tolist() == [True, False]


@settings(max_examples=40, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(st.lists(point, min_size=1, max_size=8, unique=True),
       st.lists(point, min_size=2, max_size=9, unique=True),
       st.floats(0.1, 1.2), st.floats(0.3, 1.5), st.integers(0, 2 ** 32 - 1))
def test_remove_redundant_keeps_what_a_selection_covers_and_nothing_more(
        targets, candidates, alpha, distance, seed):
    unit_square = [[0.0, 0.0], [1.0, 0.0], [1.0, 1.0], [0.0, 1.0]]
    instance = make_instance(unit_square, (), targets=targets, candidates=candidates,
                             model='constrained', min_angle_rad=alpha, max_distance_m=distance)
    coverage = build_coverage(instance)
    table = build_pair_table(coverage)
    rng = np.random.default_rng(seed)
    selection = np.flatnonzero(rng.random(instance.num_candidates) < 0.6)
    kept = remove_redundant(coverage, selection, table)
    assert set(kept) <= set(selection)
    covered = _covered(table, selection)
    assert np.array_equal(_covered(table, kept), covered)
    # Each kept sensor is the only way to cover some target the selection covers.
    for index in range(len(kept)):
        assert not _covered(table, np.delete(kept, index))[covered].all()


@pytest.mark.parametrize('indices', [[-1], [5], [0.0, 1.0], [True, False]])
def test_remove_redundant_refuses_what_are_not_candidate_indices(indices):
    # -1 had silently selected the last candidate, 5 raised IndexError.
    instance = make_instance(SQUARE, (), targets=[[5.0, 5.0]],
                             candidates=[[1.0, 1.0], [9.0, 1.0], [1.0, 9.0], [9.0, 9.0],
                                         [5.0, 1.0]],
                             model='constrained', min_angle_rad=0.5)
    with pytest.raises(InvalidRequestError, match='candidate indices 0..4'):
        remove_redundant(build_coverage(instance), indices)


# ---------------------------------------------------------------------------------------------
# constant_factor: the guarantee must be a number

@pytest.mark.parametrize('threshold, margin', [(1e308, 0.0), (1.7e308, 0.0), (1.0, 1e160),
                                               (1.0, 1e308), (4.0, 1e300)])
def test_a_guarantee_that_overflows_is_refused_by_name(threshold, margin):
    # alpha * U* = inf had been reported as the guarantee (U* = 1e308), and a huge margin had
    # raised OverflowError from alpha's ** (after an overflow warning in U).
    with pytest.raises(InvalidRequestError, match='overflows a double'):
        constant_factor_placement([[0.0, 0.0], [1.0, 0.0]], threshold, margin_m=margin)
    with pytest.raises(InvalidRequestError, match='overflows a double'):
        factors(1, margin, threshold)


def test_the_largest_representable_guarantee_is_kept():
    placement = constant_factor_placement([[0.0, 0.0], [1.0, 0.0]], 2.9e307)
    assert placement.guaranteed_uncertainty == pytest.approx(6.0 * 2.9e307)
    assert placement.achieved_uncertainty <= placement.guaranteed_uncertainty


def test_solve_names_the_overflowing_guarantee_not_a_missing_threshold():
    # solve had answered "model 'gdop' needs a positive finite max_uncertainty (U*)" for the
    # finite U* = 1e308, when the checker's instance got U* = inf.
    instance = make_instance(SQUARE, (), targets=[[5.0, 5.0], [6.0, 5.0]],
                             candidates=[[1.0, 1.0], [9.0, 1.0]], model='gdop',
                             max_uncertainty=1e308)
    with pytest.raises(InvalidRequestError, match='overflows a double'):
        solve(instance, algorithm='constant_factor')


@pytest.mark.parametrize('targets', [np.array([[1.0 + 2.0j, 0.0]]), [[1j, 0.0], [0.0, 0.0]],
                                     [[True, False]], np.ones((2, 2), dtype=bool)])
def test_complex_and_boolean_coordinates_are_refused(targets):
    # They had been read by np.asarray(dtype=float): the imaginary part dropped with only a
    # ComplexWarning, True taken as 1 m.  values.xy_rows is the package's one reading.
    with pytest.raises(InvalidRequestError, match='targets'):
        constant_factor_placement(targets, 1.0)
    with pytest.raises(InvalidRequestError, match='targets'):
        select_centers(targets, 1.0)
    with pytest.raises(InvalidRequestError, match='centers'):
        place_sensors([[0.0, 0.0]], np.asarray(targets), 1.0)


# ---------------------------------------------------------------------------------------------
# The proven factors against the exact solver on tiny instances

@st.composite
def open_gdop_rooms(draw):
    """Draw a small obstacle-free room: 1..6 targets, 9..12 candidates, a gdop U*."""
    width = draw(st.floats(2.0, 12.0))
    height = draw(st.floats(2.0, 12.0))
    inside_x = st.floats(0.0, width, allow_nan=False)
    inside_y = st.floats(0.0, height, allow_nan=False)
    targets = draw(st.lists(st.tuples(inside_x, inside_y), min_size=1, max_size=6,
                            unique=True))
    # The 3 x 3 lattice of the room (feasible for most U*) and up to 3 drawn points.
    lattice = [(width * (0.15 + 0.35 * i), height * (0.15 + 0.35 * j))
               for i in range(3) for j in range(3)]
    candidates = lattice + draw(st.lists(st.tuples(inside_x, inside_y), max_size=3)
                                .filter(lambda extra: not set(extra) & set(lattice)))
    assume(len(set(candidates)) == len(candidates))
    boundary = [[0.0, 0.0], [width, 0.0], [width, height], [0.0, height]]
    return make_instance(boundary, (), targets=targets, candidates=candidates, model='gdop',
                         max_uncertainty=draw(st.floats(0.5, 100.0)))


@settings(max_examples=40, deadline=None,
          suppress_health_check=[HealthCheck.too_slow, HealthCheck.filter_too_much])
@given(open_gdop_rooms(), st.integers(1, 7))
def test_constant_factor_is_within_its_factors_of_the_exact_optimum(instance, k):
    """|C| <= OPT <= ... and |S| <= beta*OPT, U(S, W) <= alpha*U* by the checker."""
    try:
        optimum = solve_exact(instance, time_limit_s=30.0)
    except InfeasibleError:
        optimum = None
    result = solve(instance, algorithm='constant_factor', cover_disks=k)
    assert result.check.valid
    assert result.check.max_uncertainty <= result.details['guaranteed_uncertainty']
    alpha, beta = factors(k, 0.0, instance.max_uncertainty)
    assert result.details['uncertainty_factor'] == alpha
    assert result.details['count_factor'] == beta
    event('infeasible for the candidates' if optimum is None else 'feasible')
    if optimum is None:
        return
    assert optimum.status == 'optimal'
    # Lemma 1 holds against any candidate set, so against this one's optimum too.
    assert result.lower_bound <= optimum.num_sensors
    assert result.num_sensors <= beta * result.lower_bound <= beta * optimum.num_sensors


@settings(max_examples=30, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(st.lists(point, min_size=1, max_size=8, unique=True),
       st.lists(point, min_size=4, max_size=10, unique=True),
       st.floats(0.1, 1.0), st.floats(0.6, 1.5), st.booleans())
def test_two_stage_and_fast_mode_against_the_exact_optimum(
        targets, candidates, alpha, distance, first_stage_free):
    """Two-stage: |S| <= (H(n1) + H(n2))*OPT; both: lower bound <= OPT <= |S|."""
    unit_square = [[0.0, 0.0], [1.0, 0.0], [1.0, 1.0], [0.0, 1.0]]
    instance = make_instance(unit_square, (), targets=targets, candidates=candidates,
                             model='constrained', min_angle_rad=alpha, max_distance_m=distance)
    try:
        optimum = solve_exact(instance, time_limit_s=30.0)
    except InfeasibleError:
        event('infeasible')
        with pytest.raises(InfeasibleError):
            two_stage_set_cover(instance)
        return
    event('feasible')
    assert optimum.status == 'optimal'
    two = two_stage_set_cover(instance, first_stage_free=first_stage_free)
    assert two.num_sensors <= two.details['count_factor'] * optimum.num_sensors
    assert two.lower_bound <= optimum.num_sensors
    if two.check.valid:
        assert two.num_sensors >= optimum.num_sensors
    fast = solve_greedy(instance, time_limit_s=0.05)
    assert fast.check.valid
    assert fast.lower_bound <= optimum.num_sensors <= fast.num_sensors


# ---------------------------------------------------------------------------------------------
# constant_factor: placeSensors takes selectCenters' centers

def test_place_sensors_takes_the_centers_of_select_centers_on_a_2r_lattice():
    # select_centers drops a target exactly 2R away (its slack, so no two centers are 2R
    # apart); place_sensors had then refused that target as 'not closer than 2R'.
    points = np.array([[0.0, 0.0], [2.0, 0.0]])
    centers = points[select_centers(points, 1.0)]
    assert len(centers) == 1
    sensors, radii = place_sensors(points, centers, 1.0)
    assert radii.tolist() == [2.0] and sensors.shape == (3, 2)


@settings(max_examples=60, deadline=None)
@given(st.integers(1, 6), st.integers(1, 12), st.integers(1, 12),
       st.floats(-1e3, 1e3), st.floats(-1e3, 1e3), st.sampled_from([0.1, 0.25, 0.3, 1.0, 7.0]))
def test_place_sensors_serves_every_target_from_select_centers(divisor, columns, rows, x0, y0,
                                                               radius):
    """On lattices whose spacing divides 2R, the paper's two phases chain without error."""
    spacing = 2.0 * radius / divisor
    xs, ys = np.meshgrid(x0 + spacing * np.arange(columns), y0 + spacing * np.arange(rows))
    points = np.column_stack([xs.ravel(), ys.ravel()])
    centers = points[select_centers(points, radius)]
    sensors, radii = place_sensors(points, centers, radius)
    assert len(sensors) == 3 * len(centers)
    assert np.all(radii <= 2.0 * radius * (1.0 + 1e-12))
    # Lemma 2: every target lies in some center's disk, whose cameras give U < 1.5 r².
    triples = sensors.reshape(-1, 3, 2)
    offset = points[:, None, :] - centers[None, :, :]
    inside = np.hypot(offset[..., 0], offset[..., 1]) <= radii * (1.0 + 1e-12)
    best = np.min([gdop_uncertainty(triples[None, :, a], triples[None, :, b],
                                    points[:, None, :]) for a, b in ((0, 1), (0, 2), (1, 2))],
                  axis=0)
    assert np.all(np.where(inside, best, np.inf).min(axis=1)
                  <= 6.0 * radius * radius * (1.0 + 1e-12))


def test_a_radius_whose_square_underflows_is_refused_by_place_sensors():
    with pytest.raises(InvalidRequestError, match='radius_m'):
        place_sensors([[0.0, 0.0]], [[0.0, 0.0]], 1e-200)


def test_place_sensors_with_centers_packed_closer_than_2r_stays_small():
    # Every target a center (allowed: centers need not be 2R apart): the nearest-center
    # search had built an (N, centers in the neighbourhood) table, 641 MB for 4,000 targets
    # in a 10 m square at R = 10 m (1.45 GB for 6,000); it now works in bounded chunks.
    points = np.random.default_rng(0).uniform(0.0, 10.0, (4000, 2))
    tracemalloc.start()
    try:
        sensors, radii = place_sensors(points, points, 10.0)
        peak = tracemalloc.get_traced_memory()[1]
    finally:
        tracemalloc.stop()
    assert peak < 150e6
    assert len(sensors) == 3 * len(points)
    # Each target is its own nearest center (distance 0): every disk has the floor radius.
    np.testing.assert_array_equal(radii, np.full(len(points), 10.0))


@settings(max_examples=60, deadline=None)
@given(st.integers(1, 60), st.integers(1, 40), st.floats(0.05, 5.0), st.integers(0, 2 ** 32 - 1),
       st.sampled_from([1, 3, 1_000_000]))
def test_nearest_center_agrees_with_brute_force(num_points, num_centers, radius, seed, chunk):
    """Any centers (duplicates too), in chunks of one comparison or of all."""
    rng = np.random.default_rng(seed)
    centers = np.round(rng.uniform(-10.0, 10.0, (num_centers, 2)), 1)
    points = np.vstack([centers, np.round(rng.uniform(-10.0, 10.0, (num_points, 2)), 1)])
    limit = _removal_limit(radius)
    offset = points[:, None, :] - centers[None, :, :]
    squared = offset[..., 0] ** 2 + offset[..., 1] ** 2
    reachable = squared.min(axis=1) < limit
    points = points[reachable]
    index, distance = _nearest_center(points, centers, limit, chunk_pairs=chunk)
    np.testing.assert_array_equal(distance ** 2 <= limit * (1 + 1e-15), True)
    np.testing.assert_allclose(distance, np.sqrt(squared[reachable].min(axis=1)), rtol=1e-15)
    np.testing.assert_allclose(np.hypot(*(points - centers[index]).T), distance, rtol=1e-15)
    with pytest.raises(InvalidRequestError, match='not closer than 2R'):
        _nearest_center(np.vstack([points, [[100.0, 100.0]]]), centers, limit)


@pytest.mark.parametrize('keyword, value', [('seed', -1), ('seed', 'a'), ('seed', 1.5),
                                            ('seed', True), ('patience', 'x'),
                                            ('patience', None), ('patience', -1),
                                            ('time_limit_s', 10 ** 400),
                                            ('time_limit_s', -0.5), ('time_limit_s', True)])
def test_solve_greedy_refuses_a_bad_seed_or_patience(keyword, value):
    # They had raised numpy's ValueError / TypeError from default_rng, or a TypeError from
    # the search loop's comparison; True was taken as seed 1.  A time limit of 10**400 s
    # raised OverflowError from math.isfinite (found by the exactness review).
    instance = make_instance(SQUARE, (), targets=[[5.0, 5.0]],
                             candidates=[[1.0, 1.0], [9.0, 1.0], [1.0, 9.0], [9.0, 9.0]],
                             model='constrained', min_angle_rad=0.5)
    with pytest.raises(InvalidRequestError, match=keyword):
        solve_greedy(instance, **{keyword: value})
    assert solve_greedy(instance, **{keyword: np.int64(3)}).check.valid


def test_the_capped_floor_radius_can_reach_2_sqrt2_times_the_papers_radius():
    # The module docstring had said 'at most twice it': a center with targets 1 m away on
    # four sides has r_i = 1 m and extent 2*sqrt(2) m, the radius its disk gets.
    placement = constant_factor_placement(
        [[0.0, 0.0], [1.0, 0.0], [0.0, 1.0], [-1.0, 0.0], [0.0, -1.0]], 1e6)
    assert placement.center_radii_m.tolist() == [1.0]
    assert placement.disk_radii_m[0] == pytest.approx(2.0 * np.sqrt(2.0))


@settings(max_examples=40, deadline=None)
@given(st.sampled_from([np.int16, np.int32, np.int64]), st.integers(1, 40),
       st.integers(0, 300), st.integers(0, 2 ** 32 - 1))
def test_csr_starts_of_sorted_targets(dtype, num_targets, size, seed):
    targets = np.sort(np.random.default_rng(seed).integers(0, num_targets, size)).astype(dtype)
    expected = np.concatenate([[0], np.cumsum(np.bincount(targets, minlength=num_targets))])
    starts = greedy._starts(targets, num_targets)
    assert starts.dtype == np.int64
    np.testing.assert_array_equal(starts, expected)


def test_csr_starts_at_the_int16_limit():
    targets = np.array([0, 0, 32766, 32766], dtype=np.int16)
    starts = greedy._starts(targets, 32767)
    assert starts[0] == 0 and starts[1] == 2 and starts[32766] == 2 and starts[32767] == 4


def test_the_greedy_step_looks_at_the_pairs_that_cover_targets_not_at_all_c_squared(
        monkeypatch):
    # Each greedy step had built, partitioned and updated a C x C bound: at 4,000 x 5,000
    # (D* 0.1 m) 44 of the greedy's 48 s.  A pair covering no pending target alone can never
    # beat two single moves, so only the pairs of the table are ranked now.
    rng = np.random.default_rng(7)
    candidates = rng.uniform(0.5, 9.5, (600, 2))
    targets = rng.uniform(1.0, 9.0, (60, 2))
    instance = make_instance(SQUARE, (), targets=targets, candidates=candidates,
                             model='constrained', min_angle_rad=0.6, max_distance_m=1.5)
    table = build_pair_table(build_coverage(instance))
    assert table.num_pairs < 600 * 600 / 4
    sizes = []
    partition = np.argpartition

    def recording(array, *args, **kwargs):
        if sys._getframe(1).f_code.co_name == '_best_move':
            sizes.append(np.size(array))
        return partition(array, *args, **kwargs)

    monkeypatch.setattr(np, 'argpartition', recording)
    result = solve_greedy(instance, local_search=False)
    assert result.check.valid
    assert sizes and max(sizes) <= table.num_pairs
