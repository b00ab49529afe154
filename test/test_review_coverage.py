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
The checker against a plain reference (review of the coverage and model code).

``_reference`` decides every point x pair on its own with scalar Python and shapely: the
segment point-sensor covered by the free space, the distance to D*, the field of view, the
angle window (models.angle_window_mask, the package's one angle test, on scalars), the
model's U and U*; the best pair is the first of the smallest U in (i, j), i < j, order.
evaluate_placement, its uncapped twin and check_placement must give the same values and
pairs to the last bit, whatever the blocking, the first width tried or the points beside.
"""

import itertools
import math
import tracemalloc

from hypothesis import given, HealthCheck, settings
from hypothesis import strategies as st
import numpy as np
import pytest
from sensor_placement_ros.core.coverage import (
    _evaluate, _lattice_near, _PairRule, build_coverage, check_placement, evaluate_placement,
    Evaluation, verification_grid)
from sensor_placement_ros.core.errors import InvalidRequestError
from sensor_placement_ros.core.instance import make_instance
from sensor_placement_ros.core.models import (
    angle_window_mask, effective_min_angle, make_model)
from sensor_placement_ros.core.visibility import angle_off_heading
import shapely

ROOM = [[0.0, 0.0], [4.0, 0.0], [4.0, 3.0], [0.0, 3.0]]
OBSTACLES = [[[1.0, 1.0], [2.0, 1.2], [1.6, 2.2]],
             [[2.5, 0.5], [3.2, 0.5], [3.2, 1.5], [2.5, 1.5]]]


def _asymmetric(sensor_a, sensor_b, targets):
    """Return a user U that is not symmetric in its sensors: d_a + 2 d_b [m]."""
    to_a = np.asarray(sensor_a, dtype=float) - targets
    to_b = np.asarray(sensor_b, dtype=float) - targets
    return np.hypot(to_a[..., 0], to_a[..., 1]) + 2.0 * np.hypot(to_b[..., 0], to_b[..., 1])


USER = make_model('asymmetric', _asymmetric)


def _sees(instance, sensor, point, heading):
    """Return whether ``sensor`` (heading [rad] or None/NaN: omni) sees ``point``."""
    distance = math.hypot(sensor[0] - point[0], sensor[1] - point[1])
    if distance > instance.max_distance_m * (1.0 + 1e-12):
        return False
    if heading is not None and not math.isnan(heading) and distance > 0.0:
        bearing = math.atan2(point[1] - sensor[1], point[0] - sensor[0])
        if angle_off_heading(bearing, heading) > 0.5 * instance.field_of_view_rad + 1e-12:
            return False
    free = instance.workspace.free_space
    if distance == 0.0:
        return bool(free.covers(shapely.Point(point)))
    return bool(free.covers(shapely.LineString([point, sensor])))


def _pair_value(instance, sensor_a, sensor_b, point, uncapped=False):
    """Return U of a pair both of whose sensors see ``point``, or None if it is not valid."""
    model = instance.model
    alpha = instance.min_angle_rad if uncapped else effective_min_angle(
        model, instance.max_uncertainty, instance.min_angle_rad)
    a, b = sensor_a - point, sensor_b - point
    length_a, length_b = math.hypot(*a), math.hypot(*b)
    if length_a == 0.0 or length_b == 0.0:
        return None
    cross = abs(a[0] * b[1] - a[1] * b[0])
    dot = a[0] * b[0] + a[1] * b[1]
    if not angle_window_mask(np.array(cross), np.array(dot), np.array(length_a * length_b),
                             alpha):
        return None
    value = float(model(sensor_a, sensor_b, point))
    if not math.isfinite(value):
        return None
    if not uncapped and math.isfinite(instance.max_uncertainty) and \
            value > instance.max_uncertainty * (1.0 + 1e-12):
        return None
    return value


def _reference(instance, sensors, points, headings=None, uncapped=False):
    """Return (best U, best pair) per point, every pair tested on its own."""
    values, pairs = [], []
    for point in points:
        seen = [_sees(instance, sensor, point, None if headings is None else headings[k])
                for k, sensor in enumerate(sensors)]
        best, best_pair = math.inf, (-1, -1)
        for i, j in itertools.combinations(range(len(sensors)), 2):
            if seen[i] and seen[j]:
                value = _pair_value(instance, sensors[i], sensors[j], point, uncapped)
                if value is not None and value < best:
                    best, best_pair = value, (i, j)
        values.append(best)
        pairs.append(best_pair)
    return np.array(values), np.array(pairs, dtype=np.int64).reshape(-1, 2)


def _assert_same(evaluation, expected):
    values, pairs = expected
    assert evaluation.uncertainty.tolist() == values.tolist()
    assert evaluation.best_pair.tolist() == pairs.tolist()


@st.composite
def _cases(draw):
    """Draw (instance, sensors, headings, points): obstacles, every model, every limit."""
    model = draw(st.sampled_from(['gdop', 'range', 'constrained', USER]))
    settings_ = {}
    if model == 'range':
        settings_['max_uncertainty'] = draw(st.floats(1.0, 3.0))
    elif model != 'constrained' or draw(st.booleans()):
        settings_['max_uncertainty'] = draw(st.floats(0.5, 20.0))
    if draw(st.booleans()):
        settings_['min_angle_rad'] = draw(st.sampled_from(
            [0.0, math.pi / 4, math.pi / 2 - 1e-9, 1.2]) | st.floats(0.0, 1.5))
    if model == 'constrained' or draw(st.booleans()):
        settings_['max_distance_m'] = draw(st.floats(0.3, 5.0))
    directional = draw(st.booleans())
    if directional:
        settings_['field_of_view_rad'] = draw(st.floats(0.5, 6.0))
        settings_['num_headings'] = draw(st.integers(1, 4))     # (few candidates)
    instance = make_instance(ROOM, OBSTACLES, target_spacing_m=0.7, candidate_spacing_m=1.0,
                             model=model, **settings_)
    count = draw(st.integers(0, 9))
    coordinate = st.floats(-0.3, 4.3) | st.sampled_from([0.0, 1.0, 2.5, 3.2, 4.0])
    sensors = np.array(draw(st.lists(st.tuples(coordinate, coordinate), min_size=count,
                                     max_size=count)), dtype=float).reshape(-1, 2)
    if count >= 4 and draw(st.booleans()):
        sensors[1] = sensors[0]                     # a duplicate
        sensors[2] = instance.targets[0]            # on a target
        sensors[3] = OBSTACLES[1][0]                # on an obstacle's vertex
    headings = None
    if directional:
        headings = np.array(draw(st.lists(st.floats(-4.0, 4.0) | st.just(math.nan),
                                          min_size=count, max_size=count)))
    # Targets, wall and obstacle vertices and points on their edges, points inside obstacles.
    edges = instance.workspace.edges()
    points = np.vstack([instance.targets, edges[:, 0], 0.5 * (edges[:, 0] + edges[:, 1]),
                        [[1.5, 1.4], [2.8, 1.0], [-1.0, 1.0]]])
    return instance, sensors, headings, points


@settings(max_examples=150, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(_cases(), st.sampled_from([2, 3, 16]), st.sampled_from([1, 37, 4_000_000]))
def test_evaluate_placement_equals_the_reference_to_the_last_bit(case, width, chunk):
    instance, sensors, headings, points = case
    capped, loose = _evaluate(instance, sensors, points, chunk, width, headings, True)
    _assert_same(capped, _reference(instance, sensors, points, headings))
    _assert_same(loose, _reference(instance, sensors, points, headings, uncapped=True))
    alone = evaluate_placement(instance, sensors, points, max_sensors_per_point=width,
                               headings_rad=headings)
    _assert_same(alone, _reference(instance, sensors, points, headings))


@settings(max_examples=60, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(_cases(), st.booleans())
def test_check_placement_equals_the_reference(case, explicit):
    instance, sensors, headings, points = case
    if explicit:    # explicit targets: the verification grid round them
        instance = instance.with_points(targets=points[instance.workspace.contains(points)])
    grid = verification_grid(instance, 2)
    check = check_placement(instance, sensors, 2, headings_rad=headings)
    values, pairs = _reference(instance, sensors, instance.targets, headings)
    fine, fine_pairs = _reference(instance, sensors, grid.points, headings)
    loose, loose_pairs = _reference(instance, sensors, grid.points, headings, uncapped=True)
    covered, fine_covered, with_pair = pairs[:, 0] >= 0, fine_pairs[:, 0] >= 0, \
        loose_pairs[:, 0] >= 0
    assert check.valid == bool(covered.all())
    assert check.uncovered_targets.tolist() == np.flatnonzero(~covered).tolist()
    assert check.max_uncertainty == float(values.max())
    assert check.verification_points == len(grid.points)
    assert check.verification_uncovered == int((~fine_covered).sum())
    assert check.verification_no_pair == int((~with_pair).sum())
    assert check.verification_above_threshold == int((~fine_covered).sum() - (~with_pair).sum())
    assert check.verification_max_uncertainty == (
        float(fine[fine_covered].max()) if fine_covered.any() else math.inf)
    assert check.verification_worst_uncertainty == (
        float(loose[with_pair].max()) if with_pair.any() else math.inf)
    assert check.verification_spacing_m == grid.spacing_m
    if covered.any():
        a = sensors[pairs[covered, 0]] - instance.targets[covered]
        b = sensors[pairs[covered, 1]] - instance.targets[covered]
        angle = np.arctan2(np.abs(a[:, 0] * b[:, 1] - a[:, 1] * b[:, 0]),
                           np.einsum('ij,ij->i', a, b))
        assert check.min_angle_achieved_rad == float(np.min(np.minimum(angle, np.pi - angle)))


@settings(max_examples=80, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(_cases(), st.integers(1, 9), st.integers(1, 300))
def test_the_coverage_structure_equals_the_reference(case, probes, chunk):
    # build_coverage + Coverage.pair_valid on every (target, i, j), and coverable_targets
    # (its probe passes and the chunked rest) against the pairs tested one at a time.
    instance = case[0]
    structure = build_coverage(instance)
    headings = instance.candidate_headings_rad
    candidates, targets = instance.candidates, instance.targets
    seen = np.array([[_sees(instance, candidate, target, None if headings is None
                            else headings[c]) and np.any(candidate != target)
                      for c, candidate in enumerate(candidates)] for target in targets])
    assert structure.visible.tolist() == seen.tolist()
    count = len(candidates)
    expected = np.zeros((len(targets), count, count), dtype=bool)
    for t, target in enumerate(targets):
        for i, j in itertools.combinations(np.flatnonzero(seen[t]).tolist(), 2):
            expected[t, i, j] = expected[t, j, i] = _pair_value(
                instance, candidates[i], candidates[j], target) is not None
    t, i, j = np.meshgrid(np.arange(len(targets)), np.arange(count), np.arange(count),
                          indexing='ij')
    assert structure.pair_valid(t, i, j).tolist() == expected.tolist()
    assert structure.coverable_targets(probes, chunk).tolist() == \
        expected.any(axis=(1, 2)).tolist()


def _cells_near(targets, reach, spacing, origin):
    """Return the lattice cell centres within reach of some target, target by target."""
    cells = set()
    for (x, y), radius in zip(targets.tolist(), reach.tolist()):
        for ix in range(math.floor((x - radius - origin[0]) / spacing),
                        math.floor((x + radius - origin[0]) / spacing) + 1):
            for iy in range(math.floor((y - radius - origin[1]) / spacing),
                            math.floor((y + radius - origin[1]) / spacing) + 1):
                centre = origin + (np.array([ix, iy]) + 0.5) * spacing
                if np.hypot(*(centre - (x, y))) <= radius * (1.0 + 1e-9):
                    cells.add((ix, iy))
    cells = np.array(sorted(cells), dtype=np.int64).reshape(-1, 2)
    return origin + (cells + 0.5) * spacing


@settings(max_examples=150, deadline=None)
@given(st.integers(0, 2 ** 32 - 1), st.floats(-6.0, 6.0), st.integers(1, 400))
def test_the_verification_lattice_equals_a_cell_by_cell_reference(seed, exponent, chunk):
    # The per-row and per-column sums of _lattice_near against hypot cell by cell, at any
    # scale (the squared bounds switch off below 1e-140 and above 1e140 m).
    rng = np.random.default_rng(seed)
    scale = 10.0 ** exponent
    targets = rng.uniform(-1.0, 1.0, (int(rng.integers(1, 10)), 2)) * scale
    if rng.random() < 0.5:      # on a lattice: cells exactly at the reach
        targets = np.round(targets * 4.0 / scale) * scale / 4.0
    reach = rng.choice([0.25, 0.5, 1.0], len(targets)) * scale if rng.random() < 0.5 \
        else rng.uniform(0.05, 1.0, len(targets)) * scale
    spacing = scale * float(rng.choice([0.125, 0.25, 0.1, 0.3]))
    origin = (targets - reach[:, None]).min(axis=0)
    got = _lattice_near(targets, reach, spacing, origin, chunk_rows=chunk)
    expected = _cells_near(targets, reach, spacing, origin)
    assert got.tolist() == expected.tolist()


def test_a_large_check_holds_the_visibility_of_a_block_of_points_at_a_time():
    # 20,000 points x 200 sensors in a room with an obstacle: visibility_matrix of all the
    # points at once held their (points, sensors) distances, the pair indices and the
    # segment arrays of 4,000,000 pairs: 660 MB traced (1.5 GB for a verification grid of
    # 36,000 points and 800 sensors), now at most 1,000,000 points x sensors at a time.
    rng = np.random.default_rng(1)
    room = [[0.0, 0.0], [20.0, 0.0], [20.0, 10.0], [0.0, 10.0]]
    instance = make_instance(room, [[[9.0, 4.0], [11.0, 4.0], [11.0, 6.0], [9.0, 6.0]]],
                             target_spacing_m=1.0, candidate_spacing_m=2.0,
                             max_uncertainty=50.0)
    points = rng.uniform([0.0, 0.0], [20.0, 10.0], (20_000, 2))
    sensors = rng.uniform([0.0, 0.0], [20.0, 10.0], (200, 2))
    tracemalloc.start()
    try:
        evaluation = evaluate_placement(instance, sensors, points)
        peak = tracemalloc.get_traced_memory()[1]
    finally:
        tracemalloc.stop()
    assert peak < 300e6, f'{peak / 1e6:.0f} MB'
    assert 0.9 * len(points) < evaluation.covered.sum() < len(points)
    # The same as in blocks of a few points (visibility of a point is its own business).
    some = rng.choice(len(points), 300, replace=False)
    small = evaluate_placement(instance, sensors, points[some])
    assert small.uncertainty.tolist() == evaluation.uncertainty[some].tolist()
    assert small.best_pair.tolist() == evaluation.best_pair[some].tolist()


def test_products_that_overflow_make_an_unusable_pair_quietly():
    # A room 4e100 m wide (its extent squared is finite, so it is a valid workspace): the
    # camera GDOP d_a^2 d_b^2 / |cross| overflows to the intended inf, which printed
    # 'RuntimeWarning: overflow encountered in multiply' (the CLI's evaluate too).
    room = [[0.0, 0.0], [4e100, 0.0], [4e100, 3e100], [0.0, 3e100]]
    instance = make_instance(room, targets=[[1e100, 1e100]],
                             candidates=[[1e99, 1e99], [4e100, 1e99]], max_uncertainty=5.0)
    with np.errstate(all='raise'):
        check = check_placement(instance, instance.candidates)
        far = evaluate_placement(make_instance(ROOM, target_spacing_m=1.0,
                                               candidate_spacing_m=1.0, max_uncertainty=9.0),
                                 [[0.5, 0.5], [3.5, 0.5], [1e200, 0.0]], [[2.0, 2.5]],
                                 max_sensors_per_point=3)
    assert not check.valid and check.verification_worst_uncertainty == math.inf
    assert far.best_pair.tolist() == [[0, 1]]       # the sensor 1e200 m away sees nothing
    assert far.uncertainty.tolist() == [6.25 * 6.25 / 6.0]


def test_a_sensor_at_an_underflowing_distance_ties_as_every_pair_is_tried():
    # Found by hypothesis (the last-bit test above): sensor 0 stands 2.2e-308 m above the
    # point (0, 0), so d_0^2 underflows and the gdop U of both (0, 1) and (0, 2) rounds to 0.
    # The two nearest sensors, 0 and 2, had settled the point, since the bound
    # d_min d_left_out = 3.1e-308 on the pairs left out exceeds 0, and (0, 2) was returned
    # where the tie rule (and Deployment.assign) gives the smaller pair, (0, 1).
    instance = make_instance(ROOM, target_spacing_m=1.0, candidate_spacing_m=1.0,
                             max_uncertainty=1.0)
    sensors = np.array([[0.0, 2.2250738585072014e-308], [1.0, 1.0], [1.0, 0.0]])
    found = evaluate_placement(instance, sensors, [[0.0, 0.0]], max_sensors_per_point=2)
    assert found.uncertainty.tolist() == [0.0]
    assert found.best_pair.tolist() == [[0, 1]]
    values, pairs = _reference(instance, sensors, np.array([[0.0, 0.0]]))
    assert values.tolist() == [0.0] and pairs.tolist() == [[0, 1]]


@pytest.mark.parametrize('probes, chunk', [(-1, 100), (0, 100), ('8', 100), (2.5, 100),
                                           (None, 100), (True, 100), (8, 0), (8, None)])
def test_coverable_targets_refuses_what_is_not_a_positive_integer(probes, chunk):
    # probes=-1 sliced all but the last candidate off as 'nearest' and tried all their
    # pairs at once: 4.3 GB for 144 targets x 544 candidates; strings, floats and None
    # raised TypeError or IndexError.
    structure = build_coverage(make_instance(ROOM, target_spacing_m=1.0,
                                             candidate_spacing_m=1.0, max_uncertainty=5.0))
    with pytest.raises(InvalidRequestError, match='must be an integer >= 1'):
        structure.coverable_targets(probes, chunk)


@settings(max_examples=25, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(st.integers(0, 2 ** 32 - 1), st.integers(10, 40), st.sampled_from([2, 5, 16]),
       st.sampled_from([1.0, 1.0001, 1.01, 1.2, 3.0]), st.booleans())
def test_the_range_model_with_many_sensors_equals_the_reference(
        seed, count, width, u_star, lattice):
    # The range model's columns are chosen by direction, with a bound from the best partner
    # of each sensor left out; on a half-metre lattice many pairs are exact right angles
    # and tie, which the bound must not close early.
    rng = np.random.default_rng(seed)
    settings_ = {'max_uncertainty': u_star}
    if rng.random() < 0.5:
        settings_['min_angle_rad'] = float(rng.uniform(0.0, 1.5))
    if rng.random() < 0.5:
        settings_['max_distance_m'] = float(rng.uniform(0.5, 4.0))
    instance = make_instance(ROOM, OBSTACLES, target_spacing_m=0.8, candidate_spacing_m=1.0,
                             model='range', **settings_)
    sensors = rng.uniform([-0.2, -0.2], [4.2, 3.2], size=(count, 2))
    if lattice:
        sensors = np.round(sensors * 2.0) / 2.0
    points = np.vstack([instance.targets,
                        np.round(rng.uniform([0.0, 0.0], [4.0, 3.0], (8, 2)) * 4.0) / 4.0])
    capped, loose = _evaluate(instance, sensors, points, 50, width, None, True)
    _assert_same(capped, _reference(instance, sensors, points))
    _assert_same(loose, _reference(instance, sensors, points, uncapped=True))


def test_the_range_model_tries_the_pairs_near_perpendicular_not_all_of_them(monkeypatch):
    # U = 1/|sin| >= 1 was the range model's only bound, which closes no point: every point
    # went on to all pairs of the sensors it sees (2,000 points x 800 sensors: 25 s, a
    # 23,444-point verification grid with 200 sensors: 43 s; now 0.9 s and 2.5 s).
    rng = np.random.default_rng(4)
    instance = make_instance(ROOM, target_spacing_m=0.5, candidate_spacing_m=1.0,
                             model='range', max_uncertainty=2.0)
    sensors = rng.uniform([0.0, 0.0], [4.0, 3.0], size=(150, 2))
    tried = []
    best = _PairRule.best

    def counted(self, sensors, chunk, seen, width, uncapped=False):
        tried.append(len(chunk) * width * (width - 1) // 2)
        return best(self, sensors, chunk, seen, width, uncapped)

    monkeypatch.setattr(_PairRule, 'best', counted)
    evaluation = evaluate_placement(instance, sensors)
    monkeypatch.undo()
    assert evaluation.covered.all()
    every = instance.num_targets * 150 * 149 // 2
    assert sum(tried) < every / 10, (sum(tried), every)
    some = rng.choice(instance.num_targets, 10, replace=False)
    _assert_same(Evaluation(instance.targets[some], evaluation.uncertainty[some],
                            evaluation.best_pair[some]),
                 _reference(instance, sensors, instance.targets[some]))


@pytest.mark.parametrize('offset', [2.22507386e-311, 1e-170, 3e-160])
def test_targets_closer_than_geos_can_square_get_a_grid_at_their_scale(offset):
    # GEOS's distance of two targets 2.2e-311 m apart is 0 (its squares underflow): the
    # planning spacing was 0 and verification_grid raised ZeroDivisionError (found by
    # test_greedy's hypothesis search, which then failed on every run), with 'invalid value'
    # RuntimeWarnings on the way.  Squared spacings that underflow count the discs' cells.
    targets = [[0.0, 0.0], [0.0, offset]]
    instance = make_instance([[0, 0], [1, 0], [1, 1], [0, 1]], targets=targets,
                             candidates=[[0, 1], [1, 0]], max_uncertainty=1.0)
    with np.errstate(divide='raise', over='raise', invalid='raise'):
        grid = verification_grid(instance)
        check = check_placement(instance, instance.candidates)
    assert grid.planning_spacing_m == 2.0 * offset      # twice their median nearest distance
    assert grid.spacing_m == grid.planning_spacing_m / 4 and not grid.coarsened
    assert 2 < len(grid.points) < 1000
    assert check.verification_points == len(grid.points)


@pytest.mark.parametrize('targets, side', [
    ([[0.0, 0.0], [0.0, 1e-12], [1e7, 1e7]], 1e7),
    ([[0.0, 0.0], [0.0, 1e-311], [0.5, 0.5]], 1.0)])
def test_a_lattice_too_fine_for_its_extent_is_coarsened_and_says_so(targets, side):
    # Cells numbered from one origin 2.8e7 m away at 5e-13 m: 5.6e19 > 2^63, the casts to
    # int64 wrapped ('invalid value encountered in cast') and the grid claimed 5e-13 m round
    # the pair it had no point of; a spacing ratio past 1e308 overflowed in the levels.
    instance = make_instance([[0, 0], [side, 0], [side, side], [0, side]], targets=targets,
                             candidates=[[0, side], [side, 0]], max_uncertainty=1e20)
    with np.errstate(divide='raise', over='raise', invalid='raise'):
        grid = verification_grid(instance)
        check_placement(instance, instance.candidates)
    assert grid.coarsened and grid.spacing_m > grid.planning_spacing_m / 4
    assert grid.spacing_m >= 2.0 * side * 2.0 ** -50
    assert 0 < len(grid.points) <= 200_000
