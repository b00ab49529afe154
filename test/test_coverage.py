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
Tests of the coverage structure, assign(w, S), U(S, W) and the placement checker.

The hand instance: target w = (0, 0); sensors A = (1, 0), B = (0, 2), C = (−2, 2).
GDOP = |a|²|b|²/|a × b| with a, b the vectors from w to the sensors:
  A,B: 1·4/2 = 2 (right angle);  A,C: 1·8/2 = 4 (135°);  B,C: 4·8/4 = 8 (45°).
Range model 1/|sin|: A,B: 1; A,C: √2; B,C: √2.
A box at [−0.2, 0.2] × [0.8, 1.2] blocks B (the ray x = 0) and nothing else.
"""

import itertools
import math
import warnings

import numpy as np
import pytest
from sensor_placement_ros.core.coverage import (
    assign, build_coverage, check_placement, evaluate_placement, verification_points)
from sensor_placement_ros.core.instance import make_instance
from sensor_placement_ros.core.models import pair_is_valid
from sensor_placement_ros.core.visibility import visibility_matrix
import shapely

ROOM = [[-5.0, -5.0], [5.0, -5.0], [5.0, 5.0], [-5.0, 5.0]]
SENSORS = np.array([[1.0, 0.0], [0.0, 2.0], [-2.0, 2.0]])
BLOCK_B = [[-0.2, 0.8], [0.2, 0.8], [0.2, 1.2], [-0.2, 1.2]]


def _hand(obstacles=(), **thresholds):
    thresholds.setdefault('max_uncertainty', 10.0)
    return make_instance(ROOM, list(obstacles), targets=[[0.0, 0.0]], candidates=SENSORS,
                         **thresholds)


@pytest.mark.parametrize('obstacles, thresholds, pair, value', [
    ((), {}, (0, 1), 2.0),
    ((), {'max_uncertainty': 2.0}, (0, 1), 2.0),
    ((), {'max_uncertainty': 1.9}, None, math.inf),
    ((BLOCK_B,), {}, (0, 2), 4.0),
    ((BLOCK_B,), {'max_uncertainty': 3.0}, None, math.inf),
    ((), {'min_angle_rad': math.pi / 3}, (0, 1), 2.0),
    ((BLOCK_B,), {'min_angle_rad': math.pi / 3}, None, math.inf),   # A,C is 135°
    ((), {'max_distance_m': 2.0}, (0, 1), 2.0),                      # d_B = 2, inclusive
    ((), {'max_distance_m': 1.99}, None, math.inf),
    ((BLOCK_B,), {'max_distance_m': 2.0}, None, math.inf),          # d_C = 2√2
    ((), {'model': 'range', 'max_uncertainty': 1.5}, (0, 1), 1.0),
    ((BLOCK_B,), {'model': 'range', 'max_uncertainty': 1.5}, (0, 2), math.sqrt(2)),
    ((BLOCK_B,), {'model': 'range', 'max_uncertainty': 1.4}, None, math.inf),
    ((BLOCK_B,), {'model': 'constrained', 'max_uncertainty': None,
                  'min_angle_rad': math.pi / 4}, (0, 2), 4.0),
])
def test_assign_hand_instance(obstacles, thresholds, pair, value):
    instance = _hand(obstacles, **thresholds)
    got_pair, got_value = assign(instance, SENSORS, np.zeros(2))
    assert got_pair == pair
    assert got_value == pytest.approx(value, rel=1e-12)
    evaluation = evaluate_placement(instance, SENSORS)
    assert evaluation.uncertainty[0] == pytest.approx(value, rel=1e-12)
    assert evaluation.covered[0] == (pair is not None)
    assert tuple(evaluation.best_pair[0]) == (pair if pair is not None else (-1, -1))


@pytest.mark.parametrize('sensors, thresholds, covered', [
    # A, B: U = 2 exactly, d_B = 2, a right angle.
    ([0, 1], {'max_uncertainty': 2.0}, True),
    ([0, 1], {'max_uncertainty': 2.0 * (1.0 - 1e-9)}, False),
    ([0, 1], {'max_uncertainty': 1.9999}, False),
    # Feasible is U <= U*·(1 + 1e-12), as in pair_is_valid, and d <= D*·(1 + 1e-12).
    ([0, 1], {'max_uncertainty': 2.0 / (1.0 + 0.5e-12)}, True),
    ([0, 1], {'max_uncertainty': 2.0 / (1.0 + 2e-12)}, False),
    ([0, 1], {'max_distance_m': 2.0}, True),
    ([0, 1], {'max_distance_m': 2.0 / (1.0 + 0.5e-12)}, True),
    ([0, 1], {'max_distance_m': 2.0 / (1.0 + 2e-12)}, False),
    ([0, 1], {'max_distance_m': 2.0 * (1.0 - 1e-9)}, False),
    # A, C: 135 degrees, inside [alpha*, pi - alpha*] up to alpha* = pi/4.
    ([0, 2], {'model': 'constrained', 'max_uncertainty': None, 'min_angle_rad': math.pi / 4},
     True),
    ([0, 2], {'model': 'constrained', 'max_uncertainty': None,
              'min_angle_rad': math.pi / 4 + 1e-6}, False),
])
def test_the_checkers_thresholds_are_sharp(sensors, thresholds, covered):
    # The checker judges every solver; a checker lenient by a few per cent (U* x 1.03 had
    # passed every test) would pass a solver's pairs over the threshold.
    instance = _hand(**thresholds)
    placed = SENSORS[sensors]
    assert bool(evaluate_placement(instance, placed).covered[0]) == covered
    assert check_placement(instance, placed).valid == covered


def test_assign_order_of_sensors_does_not_matter():
    instance = _hand()
    pair, value = assign(instance, SENSORS[::-1], np.zeros(2))
    # Reversed order: A is index 2, B index 1.
    assert pair == (1, 2) and value == pytest.approx(2.0)


def test_build_coverage_hand_instance():
    coverage = build_coverage(_hand())
    assert coverage.visible.tolist() == [[True, True, True]]
    assert coverage.directions_rad[0] == pytest.approx([0.0, math.pi / 2, 3 * math.pi / 4])
    assert not coverage.window_only            # GDOP with U*: distances matter
    assert coverage.min_angle_rad == 0.0
    blocked = build_coverage(_hand([BLOCK_B]))
    assert blocked.visible.tolist() == [[True, False, True]]
    # The target behind the obstacle for B has no valid pair that uses B.
    others = np.arange(3)
    assert not blocked.pair_valid(0, 1, others).any()
    assert not blocked.pair_valid(0, others, 1).any()
    assert blocked.pair_valid(0, 0, 2) and blocked.pair_valid(0, 2, 0)
    assert not blocked.pair_valid(0, 0, 0)      # a sensor does not pair with itself
    candidates, valid = blocked.target_pairs(0)
    assert candidates.tolist() == [0, 2]
    assert valid.tolist() == [[False, True], [True, False]]
    assert blocked.coverable_targets().tolist() == [True]
    assert build_coverage(_hand([BLOCK_B], max_uncertainty=3.0)).coverable_targets().tolist() \
        == [False]


def test_build_coverage_window_and_distance():
    ranged = build_coverage(_hand(model='range', max_uncertainty=2.0))
    assert ranged.window_only
    assert ranged.min_angle_rad == pytest.approx(math.pi / 6)
    constrained = build_coverage(_hand(model='constrained', max_uncertainty=None,
                                       max_distance_m=2.0))
    assert constrained.window_only
    # D* restricts visibility: C is 2√2 away.
    assert constrained.visible.tolist() == [[True, True, False]]


def test_candidate_on_a_target_is_not_visible_to_it():
    instance = make_instance(ROOM, targets=[[1.0, 0.0], [0.0, 0.0]], candidates=SENSORS,
                             max_uncertainty=10.0)
    coverage = build_coverage(instance)
    assert coverage.visible.tolist() == [[False, True, True], [True, True, True]]


def _random_instance(seed, model='gdop', **thresholds):
    rng = np.random.default_rng(seed)
    obstacles = [[[1.0, 1.0], [2.0, 1.2], [1.6, 2.2]],
                 [[2.5, 0.5], [3.2, 0.5], [3.2, 1.5], [2.5, 1.5]]]
    room = [[0.0, 0.0], [4.0, 0.0], [4.0, 3.0], [0.0, 3.0]]
    instance = make_instance(room, obstacles, target_spacing_m=0.6, candidate_spacing_m=0.9,
                             model=model, **thresholds)
    return instance, rng


def test_pair_valid_matches_models_and_visibility():
    instance, _ = _random_instance(0, max_uncertainty=6.0, min_angle_rad=0.5,
                                   max_distance_m=2.5)
    coverage = build_coverage(instance)
    targets, candidates = instance.targets, instance.candidates
    visible = visibility_matrix(instance.workspace, targets, candidates, max_range_m=2.5)
    t, i, j = np.meshgrid(np.arange(len(targets)), np.arange(len(candidates)),
                          np.arange(len(candidates)), indexing='ij')
    got = coverage.pair_valid(t, i, j)
    valid, _ = pair_is_valid(candidates[i], candidates[j], targets[t], instance.model,
                             6.0, 0.5, 2.5)
    expected = valid & visible[t, i] & visible[t, j] & (i != j)
    assert got.shape == expected.shape
    assert np.array_equal(got, expected)
    assert np.array_equal(got, got.transpose(0, 2, 1))
    assert 0 < got.sum() < got.size                # the thresholds bite, but not everywhere
    assert coverage.coverable_targets().tolist() == got.any(axis=(1, 2)).tolist()


def test_coverable_targets_tests_the_open_targets_all_at_once(monkeypatch):
    # A corridor lit from one wall: with an 80 degree window most targets see a row of
    # candidates but have no valid pair, so the probe pass leaves them open.  They were
    # tested one target_pairs call each (3.3 s for 11,412 of them in a 40 m corridor).
    rng = np.random.default_rng(3)
    room = [[0.0, 0.0], [12.0, 0.0], [12.0, 4.0], [0.0, 4.0]]
    candidates = np.vstack([np.column_stack([np.linspace(0.1, 11.9, 30), np.full(30, 0.05)]),
                            [[6.0, 3.9], [2.0, 3.9]]])
    targets = rng.uniform([0.2, 0.2], [11.8, 3.8], size=(400, 2))
    targets = targets[~((np.abs(targets[:, 0] - 6.0) <= 1.0)
                        & (np.abs(targets[:, 1] - 1.75) <= 0.25))][:300]
    instance = make_instance(room, [[[5.0, 1.5], [7.0, 1.5], [7.0, 2.0], [5.0, 2.0]]],
                             targets=targets, candidates=candidates, model='constrained',
                             min_angle_rad=math.radians(80.0), max_distance_m=3.0)
    coverage = build_coverage(instance)
    t, i, j = np.meshgrid(np.arange(instance.num_targets), np.arange(instance.num_candidates),
                          np.arange(instance.num_candidates), indexing='ij')
    expected = coverage.pair_valid(t, i, j).any(axis=(1, 2))
    assert 0 < expected.sum() < len(expected) - 100

    def one_target(*args):
        raise AssertionError('coverable_targets tested a target on its own')

    monkeypatch.setattr(type(coverage), 'target_pairs', one_target)
    for probes, chunk in [(8, 2_000_000), (8, 1), (1, 7), (2, 100)]:
        got = coverage.coverable_targets(probes=probes, chunk_elements=chunk)
        assert got.tolist() == expected.tolist(), (probes, chunk)


def _brute_force(instance, sensors, points):
    """Return (best U, best pair) per point from scalar formulas and shapely visibility."""
    free = instance.workspace.free_space
    results = []
    for point in points:
        best, best_pair = math.inf, None
        for i, j in itertools.combinations(range(len(sensors)), 2):
            a, b = sensors[i] - point, sensors[j] - point
            d_a, d_b = math.hypot(*a), math.hypot(*b)
            cross = abs(a[0] * b[1] - a[1] * b[0])
            if cross == 0.0 or max(d_a, d_b) > instance.max_distance_m:
                continue
            angle = math.atan2(cross, a @ b)
            if not (instance.min_angle_rad - 1e-9 <= angle
                    <= math.pi - instance.min_angle_rad + 1e-9):
                continue
            sees = [free.covers(shapely.LineString([point, s])) for s in (sensors[i],
                                                                          sensors[j])]
            if not all(sees):
                continue
            value = d_a * d_b / (cross / (d_a * d_b)) if instance.model.name != 'range' \
                else d_a * d_b / cross
            if value > instance.max_uncertainty * (1 + 1e-12):
                continue
            if value < best:
                best, best_pair = value, (i, j)
        results.append((best, best_pair))
    return results


@pytest.mark.parametrize('seed, model, thresholds', [
    (1, 'gdop', {'max_uncertainty': 4.0}),
    (2, 'gdop', {'max_uncertainty': 8.0, 'min_angle_rad': math.pi / 6, 'max_distance_m': 2.5}),
    (3, 'range', {'max_uncertainty': 1.3}),
    (4, 'constrained', {'min_angle_rad': math.pi / 4, 'max_distance_m': 2.0}),
])
def test_evaluate_placement_matches_brute_force(seed, model, thresholds):
    instance, rng = _random_instance(seed, model, **thresholds)
    # Sensors anywhere in the free space, not only on candidates.
    sensors = rng.uniform([0, 0], [4, 3], size=(40, 2))
    sensors = sensors[instance.workspace.contains(sensors)][:7]
    points = instance.targets
    evaluation = evaluate_placement(instance, sensors, chunk_elements=50)   # several chunks
    expected = _brute_force(instance, sensors, points)
    for k, (value, pair) in enumerate(expected):
        if pair is None:
            assert not evaluation.covered[k] and math.isinf(evaluation.uncertainty[k])
            assert tuple(evaluation.best_pair[k]) == (-1, -1)
        else:
            assert evaluation.covered[k]
            assert evaluation.uncertainty[k] == pytest.approx(value, rel=1e-9)
            i, j = evaluation.best_pair[k]
            assert i < j
            assert instance.model(sensors[i], sensors[j], points[k]) == pytest.approx(
                value, rel=1e-9)
    assert evaluation.covered.any() and not evaluation.covered.all()
    assert evaluation.max_uncertainty == math.inf


@pytest.mark.parametrize('first_width', [2, 3])
@pytest.mark.parametrize('seed, model, thresholds', [
    (1, 'gdop', {'max_uncertainty': 4.0}),
    (6, 'gdop', {'max_uncertainty': 50.0}),
    (3, 'range', {'max_uncertainty': 1.3}),
    (7, 'range', {'max_uncertainty': 3.0}),
    (4, 'constrained', {'min_angle_rad': math.pi / 4, 'max_distance_m': 2.0}),
])
def test_evaluate_placement_is_exact_beyond_the_first_sensors_tried(
        first_width, seed, model, thresholds):
    # Points see more than first_width of the 7 sensors: the pairs with farther sensors
    # must still be found (assign(w, S) is the minimum over all pairs, paper Section II-B).
    instance, rng = _random_instance(seed, model, **thresholds)
    sensors = rng.uniform([0, 0], [4, 3], size=(40, 2))
    sensors = sensors[instance.workspace.contains(sensors)][:7]
    points = instance.targets
    evaluation = evaluate_placement(instance, sensors, chunk_elements=50,
                                    max_sensors_per_point=first_width)
    expected = _brute_force(instance, sensors, points)
    assert [value for value, _ in expected] == pytest.approx(
        evaluation.uncertainty.tolist(), rel=1e-9)
    assert evaluation.covered.tolist() == [pair is not None for _, pair in expected]


def test_a_far_sensor_beyond_the_nearest_sixteen_still_covers():
    # Seventeen sensors on a ray from the target (collinear: no pair among them is valid)
    # and one 18 m away at 90 degrees: the only valid pairs hold the far sensor.
    room = [[-2.0, -2.0], [20.0, -2.0], [20.0, 20.0], [-2.0, 20.0]]
    sensors = np.array([[k, 0.0] for k in range(1, 18)] + [[0.0, 18.0]])
    instance = make_instance(room, targets=[[0.0, 0.0]], candidates=sensors,
                             model='constrained', min_angle_rad=math.pi / 4)
    evaluation = evaluate_placement(instance, sensors)
    assert tuple(evaluation.best_pair[0]) == (0, 17)
    assert evaluation.uncertainty[0] == pytest.approx(18.0)   # 1 m · 18 m / sin 90°
    assert check_placement(instance, sensors).valid
    # A point on a sensor (distance 0) that leaves no sensor out: no 0 * inf warning.
    near = make_instance(room, targets=[[0.0, 0.0]], candidates=sensors, model='constrained',
                         min_angle_rad=math.pi / 4, max_distance_m=5.0)
    with warnings.catch_warnings():
        warnings.simplefilter('error', RuntimeWarning)
        on_sensor = evaluate_placement(near, sensors[[0, 1, 2, 17]], sensors[:1],
                                       max_sensors_per_point=3)
    assert not on_sensor.covered[0]   # the other two it sees are collinear with it
    # gdop: the nearest sixteen hold valid pairs, but the best one has the far sensor.
    bent = np.array([[k, 0.01 * k * k] for k in range(1, 18)] + [[0.0, 18.0]])
    gdop = make_instance(room, targets=[[0.0, 0.0]], candidates=bent, max_uncertainty=1e6)
    pair, value = assign(gdop, bent, [0.0, 0.0])
    assert pair == (0, 17)
    assert value == pytest.approx(math.hypot(1.0, 0.01) * 18.0 / math.sin(
        math.pi / 2 - math.atan2(0.01, 1.0)), rel=1e-9)


def test_fewer_than_two_sensors_cover_nothing():
    instance, _ = _random_instance(5, max_uncertainty=4.0)
    for sensors in (np.zeros((0, 2)), np.array([[0.5, 0.5]])):
        evaluation = evaluate_placement(instance, sensors)
        assert not evaluation.covered.any()
        assert np.all(np.isposinf(evaluation.uncertainty))
        assert evaluation.max_uncertainty == math.inf
        check = check_placement(instance, sensors)
        assert not check.valid
        assert check.uncovered_targets.tolist() == list(range(instance.num_targets))
        assert check.verification_uncovered == check.verification_points
        assert check.verification_max_uncertainty == math.inf
    assert assign(instance, np.array([[0.5, 0.5]]), [1.0, 1.0]) == (None, math.inf)
    assert evaluate_placement(instance, SENSORS[:2], np.zeros((0, 2))).max_uncertainty == 0.0


def _corner_instance(u_star):
    # 4 m room, targets at the cell centres 0.5 … 3.5 plus the 4 corners (20 targets).
    room = [[0.0, 0.0], [4.0, 0.0], [4.0, 4.0], [0.0, 4.0]]
    return make_instance(room, target_spacing_m=1.0, candidate_spacing_m=1.0,
                         max_uncertainty=u_star)


CORNERS = np.array([[0.0, 0.0], [4.0, 0.0], [4.0, 4.0], [0.0, 4.0]])


def test_corner_placement_hand_values():
    instance = _corner_instance(1000.0)
    assert instance.num_targets == 20
    # At (0.5, 0.5): (0,0)&(4,0) and (0,0)&(0,4) both give 0.5·12.5/2 = 3.125; (4,0)&(0,4)
    # give 12.5²/12 ≈ 13.02; (0,0)&(4,4) are collinear with it.
    pair, value = assign(instance, CORNERS, [0.5, 0.5])
    assert pair in {(0, 1), (0, 3)} and value == pytest.approx(3.125)
    # At the corner (0, 0) the sensor there cannot pair; (4,0)&(0,4): 16·16/16 = 16.
    pair, value = assign(instance, CORNERS, [0.0, 0.0])
    assert pair == (1, 3) and value == pytest.approx(16.0)
    check = check_placement(instance, CORNERS)
    assert check.valid and check.num_sensors == 4
    assert check.uncovered_targets.tolist() == []
    # The narrowest best pair is at (0.5, 0.5): (-0.5, -0.5) and (3.5, -0.5) to (0,0) and
    # (4,0), cos = -1.5 / (√0.5·√12.5) = -0.6, 126.9°, which is 53.1° = acos(0.6) from
    # collinear (it had been checked only for being > 0).
    assert check.min_angle_achieved_rad == pytest.approx(math.acos(0.6), rel=1e-12)
    # Verification grid 4x finer: 0.25 m → 16 x 16 centres + 4 corners.
    assert check.verification_points == 260
    assert len(verification_points(instance)) == 260
    assert check.verification_uncovered == 0
    fine = evaluate_placement(instance, CORNERS, verification_points(instance))
    assert check.verification_max_uncertainty == pytest.approx(fine.max_uncertainty)
    assert check.max_uncertainty == pytest.approx(
        evaluate_placement(instance, CORNERS).max_uncertainty)
    assert '4 sensors cover every target' in check.message
    assert '0 of 260 points uncovered' in check.message


def test_check_placement_lists_exactly_the_uncovered_targets():
    instance = _corner_instance(10.0)
    check = check_placement(instance, CORNERS)
    expected = [k for k, (value, _) in enumerate(
        _brute_force(instance, CORNERS, instance.targets)) if math.isinf(value)]
    assert check.uncovered_targets.tolist() == expected
    assert not check.valid
    # Every corner's best U is 16 > 10 (see the hand values above), so all four are listed.
    corner_index = [k for k, t in enumerate(instance.targets.tolist())
                    if tuple(t) in {tuple(c) for c in CORNERS.tolist()}]
    assert len(corner_index) == 4 and set(corner_index) <= set(expected)
    assert 0 < check.verification_uncovered < check.verification_points
    assert f'{len(expected)} targets have no valid pair' in check.message


def test_verification_points_with_explicit_targets():
    room = [[0.0, 0.0], [4.0, 0.0], [4.0, 4.0], [0.0, 4.0]]
    instance = make_instance(room, targets=[[1, 1], [3, 1], [1, 3], [3, 3]],
                             candidates=CORNERS, max_uncertainty=100.0)
    # Estimated planning spacing sqrt(16 / 4) = 2 m, 4x finer: 0.5 m → 64 + 4 corners.
    assert len(verification_points(instance)) == 68
    assert len(verification_points(instance, factor=2)) == 16 + 4


def test_min_angle_achieved():
    check = check_placement(_hand(), SENSORS)
    assert check.min_angle_achieved_rad == pytest.approx(math.pi / 2)
    check = check_placement(_hand([BLOCK_B]), SENSORS)
    assert check.min_angle_achieved_rad == pytest.approx(math.pi / 4)   # A,C at 135°
    assert check.max_uncertainty == pytest.approx(4.0)


@pytest.mark.parametrize('sensors, pattern', [
    # (2, 3) and (2, 4) arrays were once reshaped into 3 and 4 other sensors.
    (np.zeros((2, 3)), r'sensors: expected .* shape \(K, 2\), got shape \(2, 3\)'),
    (np.zeros((2, 4)), r'sensors: expected .* shape \(K, 2\), got shape \(2, 4\)'),
    (np.zeros((3, 3)), r'sensors: expected .* shape \(K, 2\)'),
    ([[0.0, 0.0], [math.nan, 1.0]], r'sensors: coordinates must be finite'),
    ([['a', 'b']], r'sensors: expected a list of \[x, y\] points \('),
    (None, r'sensors: expected .* shape \(K, 2\), got shape \(\)'),
])
def test_check_placement_refuses_what_is_not_a_list_of_positions(sensors, pattern):
    from sensor_placement_ros.core.errors import InvalidRequestError
    with pytest.raises(InvalidRequestError, match=pattern):
        check_placement(_hand(), sensors)


def test_coverage_arguments_out_of_range_are_refused():
    from sensor_placement_ros.core.errors import InvalidRequestError
    instance = _hand()
    with pytest.raises(InvalidRequestError, match='verification factor must be an integer'):
        check_placement(instance, SENSORS, verification_factor=0)
    with pytest.raises(InvalidRequestError, match='verification factor must be an integer'):
        verification_points(instance, factor=-1)
    with pytest.raises(InvalidRequestError, match='max_sensors_per_point must be an integer'):
        evaluate_placement(instance, SENSORS, max_sensors_per_point=1)
    # (ZeroDivisionError, 'math domain error' and TypeError before.)
    for max_points in (0, -1, 'x', 2.5, True, None):
        with pytest.raises(InvalidRequestError, match='max_points must be an integer >= 1'):
            verification_points(instance, max_points=max_points)
    for chunk in (0, None, '4', 1e6):
        with pytest.raises(InvalidRequestError, match='chunk_elements must be an integer >= 1'):
            evaluate_placement(instance, SENSORS, chunk_elements=chunk)
    with pytest.raises(InvalidRequestError, match=r'point: expected \[x, y\], got shape'):
        assign(instance, SENSORS, np.zeros(3))
    # The documented forms still work: (2,) and (1, 2) points, an empty placement.
    assert assign(instance, SENSORS, [0.0, 0.0]) == assign(instance, SENSORS, [[0.0, 0.0]])
    assert not check_placement(instance, np.zeros((0, 2))).valid


# Two cameras at the middles of the left and right walls of a 10 m room, planning grid 2.5 m
# (targets 1.25 … 8.75), no corners.  With a = (−x, 5 − y), b = (10 − x, 5 − y) from
# w = (x, y): |a × b| = 10 |5 − y| and U = (x² + (5−y)²)((10−x)² + (5−y)²) / (10 |5 − y|).
# Worst target (3.75, 3.75): 15.625 · 40.625 / 12.5 = 50.78125 = U*.  The 4x finer grid
# (0.625 m, 16 x 16 points at 0.3125 + 0.625 k) comes within 0.3125 of the baseline y = 5:
# at (4.6875, 4.6875) U = 22.0703125 · 28.3203125 / 3.125 = 200.01220703125, about 4 U*.
BETWEEN_ROOM = [[0.0, 0.0], [10.0, 0.0], [10.0, 10.0], [0.0, 10.0]]
BETWEEN = np.array([[0.0, 5.0], [10.0, 5.0]])


def _between(**thresholds):
    thresholds.setdefault('max_uncertainty', 50.78125)
    return make_instance(BETWEEN_ROOM, target_spacing_m=2.5, candidates=BETWEEN,
                         include_boundary_vertices=False, **thresholds)


def _between_u(points):
    dy = np.abs(5.0 - points[:, 1])
    return (points[:, 0] ** 2 + dy ** 2) * ((10.0 - points[:, 0]) ** 2 + dy ** 2) / (10.0 * dy)


def test_the_verification_states_the_worst_u_between_samples_above_u_star():
    instance = _between()
    check = check_placement(instance, BETWEEN)
    assert check.valid and check.max_uncertainty == pytest.approx(50.78125, rel=1e-12)
    assert check.verification_points == 256
    fine = verification_points(instance)
    values = _between_u(fine)
    above = int(np.sum(values > 50.78125))
    assert above == 40          # (the reviewer's count)
    assert check.verification_worst_uncertainty == pytest.approx(200.01220703125, rel=1e-12)
    assert check.verification_uncovered == 40
    assert check.verification_above_threshold == 40 and check.verification_no_pair == 0
    # The capped figure stays what it was: the worst over the points covered under U*.
    assert check.verification_max_uncertainty == pytest.approx(
        values[values <= 50.78125].max(), rel=1e-12)
    assert check.verification_max_uncertainty <= 50.78125
    assert check.verification_spacing_m == pytest.approx(0.625)
    assert check.verification_planning_spacing_m == pytest.approx(2.5)
    assert not check.verification_coarsened
    assert '40 of 256 points uncovered (0 without a valid pair, 40 above U*)' in check.message
    assert 'worst U where a pair exists = 200' in check.message


def test_the_verification_counts_points_without_a_pair_apart_from_those_above_u_star():
    # D* = 8 m: a fine point farther than 8 m from either camera has no valid pair at all.
    instance = _between(max_distance_m=8.0)
    check = check_placement(instance, BETWEEN)
    fine = verification_points(instance)
    dy = 5.0 - fine[:, 1]
    near = (fine[:, 0] ** 2 + dy ** 2 <= 64.0) & ((10.0 - fine[:, 0]) ** 2 + dy ** 2 <= 64.0)
    values = _between_u(fine)
    assert check.verification_no_pair == int(np.sum(~near)) > 0
    assert check.verification_above_threshold == int(np.sum(near & (values > 50.78125))) > 0
    assert check.verification_uncovered == \
        check.verification_no_pair + check.verification_above_threshold
    # (4.6875, 4.6875) lies within 8 m of both cameras: the worst U is still there.
    assert check.verification_worst_uncertainty == pytest.approx(200.01220703125, rel=1e-12)
    # Nothing has a pair: the worst U where one exists is undefined (inf).
    blind = check_placement(instance, BETWEEN[:1])
    assert blind.verification_no_pair == blind.verification_points
    assert blind.verification_above_threshold == 0
    assert blind.verification_worst_uncertainty == math.inf


def test_the_one_pass_check_equals_separate_evaluations_with_and_without_u_star():
    # The fine grid is evaluated once with U* lifted; the capped coverage of that pass must
    # be exactly evaluate_placement's, the uncapped one that of the instance without U*.
    from dataclasses import replace
    from sensor_placement_ros.core.coverage import _evaluate
    for seed in range(6):
        for model, u_star in (('gdop', 5.0), ('range', math.sqrt(2.0)), ('range', 1.5)):
            instance, _ = _random_instance(seed, model=model, max_uncertainty=u_star,
                                           min_angle_rad=math.pi / 6)
            rng = np.random.default_rng(seed)
            sensors = np.unique(rng.integers(0, 9, size=(12, 2)) * 0.5, axis=0)
            points = np.unique(rng.integers(0, 9, size=(60, 2)) * 0.5, axis=0)
            points = points[instance.workspace.contains(points)]
            capped, loose = _evaluate(instance, sensors, points, 4_000_000, 3, None, True)
            alone = evaluate_placement(instance, sensors, points, max_sensors_per_point=3)
            assert capped.uncertainty.tolist() == alone.uncertainty.tolist()
            assert capped.best_pair.tolist() == alone.best_pair.tolist()
            lifted = evaluate_placement(replace(instance, max_uncertainty=math.inf),
                                        sensors, points)
            assert loose.uncertainty.tolist() == lifted.uncertainty.tolist()
            assert loose.best_pair.tolist() == lifted.best_pair.tolist()


def _index_order_best(instance, sensors, point, headings=None):
    """Brute force: the first pair (i < j) in index order with the least valid U."""
    kwargs = {}
    if headings is not None:
        kwargs = {'headings_rad': np.asarray(headings, dtype=float),
                  'field_of_view_rad': np.full(len(sensors), instance.field_of_view_rad)}
    seen = visibility_matrix(instance.workspace, point[None, :], sensors,
                             max_range_m=instance.max_distance_m, **kwargs)[0]
    best, best_pair = math.inf, None
    for i, j in itertools.combinations(range(len(sensors)), 2):
        if not (seen[i] and seen[j]):
            continue
        valid, value = pair_is_valid(sensors[i], sensors[j], point, instance.model,
                                     instance.max_uncertainty, instance.min_angle_rad,
                                     instance.max_distance_m)
        if bool(valid) and float(value) < best:
            best, best_pair = float(value), (i, j)
    return best_pair, best


FAR = [[x, y] for x in (-4.0, -3.0, 3.0, 4.0) for y in (-4.0, -3.0, 3.0, 4.0)]
CLOSE = [[0.0, -1.0], [-1.0, 0.0], [0.0, 1.0], [1.0, 0.0]]


def test_ties_resolve_to_the_first_pair_in_index_order():
    # Four unit-distance sensors round (0, 0), every two at a right angle tied at U = 1·1/1;
    # sixteen far ones (U ≥ 3 · 1).  The first tied pair in index order wins, whatever the
    # order of the sensors.
    for order, pair in ((FAR + CLOSE, (16, 17)), (CLOSE + FAR, (0, 1)),
                        (CLOSE[::-1] + FAR, (0, 1)),
                        (FAR[:8] + CLOSE[2:] + FAR[8:] + CLOSE[:2], (8, 9))):
        _check_tie(order, pair)


def _check_tie(order, pair):
    """Check every path picks ``pair`` with U = 1 for the sensors ``order``."""
    from sensor_placement_ros.core.deployment import Deployment
    sensors = np.array(order)
    instance = make_instance(ROOM, targets=[[0.0, 0.0]], candidates=sensors,
                             max_uncertainty=1e9)
    point = np.zeros(2)
    assert _index_order_best(instance, sensors, point) == (pair, 1.0)
    for width in (2, 3, 16, 20):
        evaluation = evaluate_placement(instance, sensors, point[None, :],
                                        max_sensors_per_point=width)
        assert tuple(evaluation.best_pair[0]) == pair and evaluation.uncertainty[0] == 1.0
    assert assign(instance, sensors, point) == (pair, 1.0)
    deployment = Deployment.from_placement(instance, sensors, 1e9, 0.01)
    assert deployment._assign_at(point) == (*pair, 1.0)


@pytest.mark.parametrize('model, thresholds', [
    ('gdop', {'max_uncertainty': 8.0}), ('gdop', {'max_uncertainty': 1e6}),
    ('range', {'max_uncertainty': math.sqrt(2.0)}),
    ('constrained', {'max_uncertainty': None, 'min_angle_rad': math.pi / 4}),
])
def test_best_pairs_match_an_index_order_brute_force_on_lattice_ties(model, thresholds):
    # Lattice sensors and points tie often (right angles, mirror images); every width of
    # the nearest-sensor passes must pick the pair Deployment.assign picks.
    rng = np.random.default_rng(7)
    room = [[0.0, 0.0], [6.0, 0.0], [6.0, 6.0], [0.0, 6.0]]
    for _ in range(3):
        sensors = np.unique(rng.integers(0, 13, size=(22, 2)) * 0.5, axis=0)
        rng.shuffle(sensors)
        points = np.unique(rng.integers(0, 13, size=(25, 2)) * 0.5, axis=0)
        instance = make_instance(room, targets=points, candidates=sensors, model=model,
                                 **thresholds)
        expected = [_index_order_best(instance, sensors, point) for point in points]
        for width in (2, 3, 16):
            evaluation = evaluate_placement(instance, sensors, points,
                                            max_sensors_per_point=width)
            got = [(None if i < 0 else (int(i), int(j)), float(u))
                   for (i, j), u in zip(evaluation.best_pair, evaluation.uncertainty)]
            assert got == expected


def test_explicit_targets_are_verified_near_them_on_a_finer_grid():
    # 25 targets on a 0.5 m lattice (0.5 … 2.5) in the corner of a 10 m room: the planning
    # spacing is 0.5 m (the median distance to the nearest other target), so the grid is
    # 0.125 m, and only its points within 2 x 0.5 m of a target are kept: the square
    # [0.5, 2.5]² and a margin of 1 m round it, none in the rest of the room.
    room = [[0.0, 0.0], [10.0, 0.0], [10.0, 10.0], [0.0, 10.0]]
    lattice = np.arange(0.5, 3.0, 0.5)
    targets = np.array([[x, y] for x in lattice for y in lattice])
    instance = make_instance(room, targets=targets, candidates=[[0, 0], [3, 0], [0, 3]],
                             max_uncertainty=1e6)
    fine = verification_points(instance)
    distance = np.hypot(*(fine[:, None, :] - targets[None, :, :]).transpose(2, 0, 1)).min(1)
    assert distance.max() <= 1.0 + 1e-9
    # The room's corner (0, 0) is within 1 m of (0.5, 0.5), so it is verified too.
    assert [0.0, 0.0] in fine.tolist()
    fine = fine[np.any(fine != 0.0, axis=1)]
    assert np.diff(np.unique(fine[:, 0])) == pytest.approx(0.125)
    assert fine.min() == pytest.approx(0.0625) and fine.max() == pytest.approx(3.4375)
    # Every point of [0.5, 2.5]² on the grid (16 x 16 cell centres) is among them.
    inner = np.all((fine >= 0.5) & (fine <= 2.5), axis=1)
    assert int(inner.sum()) == 16 * 16
    check = check_placement(instance, instance.candidates)
    assert check.verification_planning_spacing_m == pytest.approx(0.5)
    assert check.verification_spacing_m == pytest.approx(0.125)
    assert check.verification_points == len(verification_points(instance))


def test_the_grid_of_random_targets_covers_the_gaps_between_them():
    # Within one median nearest-neighbour distance of a target, the grid had left out half
    # of a room of uniformly random targets: the gaps between them, where the worst U lies.
    from sensor_placement_ros.core.coverage import verification_grid
    room = [[0.0, 0.0], [1.0, 0.0], [1.0, 1.0], [0.0, 1.0]]
    targets = np.random.default_rng(5).uniform(0.0, 1.0, size=(65, 2))
    grid = verification_grid(make_instance(room, targets=targets, candidates=[[0, 0], [1, 0]],
                                           max_uncertainty=1e6))
    full = (1.0 / grid.spacing_m) ** 2
    assert 0.85 * full <= len(grid.points) <= 1.1 * full + 4


def test_the_planning_spacing_of_explicit_targets_follows_their_density():
    from sensor_placement_ros.core.coverage import verification_grid
    room = [[0.0, 0.0], [10.0, 0.0], [10.0, 10.0], [0.0, 10.0]]
    # Nearest distances 1, 1, 2, 2 (lower median d = 1); their box grown by d / 2 is 4 m x 3 m,
    # sqrt(12 / 4) = 1.73 m (sqrt(room area / |W|) would say 5 m); 2d = 2 m does not bind.
    irregular = make_instance(room, targets=[[1, 1], [2, 1], [4, 1], [4, 3]],
                              candidates=CORNERS, max_uncertainty=1e6)
    assert verification_grid(irregular).planning_spacing_m == pytest.approx(math.sqrt(3.0))
    assert verification_grid(irregular).spacing_m == pytest.approx(math.sqrt(3.0) / 4)
    # Two tight clusters far apart: the box is mostly empty, 2d binds.
    clusters = make_instance(room, targets=[[1, 1], [1.1, 1], [1, 1.1], [9, 9], [9.1, 9],
                                            [9, 9.1]], candidates=CORNERS, max_uncertainty=1e6)
    assert verification_grid(clusters).planning_spacing_m == pytest.approx(0.2)
    # A line of targets 0.4 m apart: their spacing along it.
    line = make_instance(room, targets=[[1 + 0.4 * k, 5] for k in range(20)],
                         candidates=CORNERS, max_uncertainty=1e6)
    assert verification_grid(line).planning_spacing_m == pytest.approx(0.4)
    # Random targets: the same as a brute force over all pairs.
    targets = np.random.default_rng(3).uniform(0.0, 10.0, size=(400, 2))
    spread = make_instance(room, targets=targets, candidates=CORNERS, max_uncertainty=1e6)
    distance = np.hypot(*(targets[:, None, :] - targets[None, :, :]).transpose(2, 0, 1))
    np.fill_diagonal(distance, np.inf)
    nearest = np.sort(distance.min(axis=1))
    from sensor_placement_ros.core.coverage import _median_nearest_distance
    assert _median_nearest_distance(targets) == pytest.approx(nearest[199], rel=1e-12)
    low, high = targets.min(axis=0) - nearest[199] / 2, targets.max(axis=0) + nearest[199] / 2
    area = np.prod(np.minimum(high, 10.0) - np.maximum(low, 0.0))
    assert verification_grid(spread).planning_spacing_m == pytest.approx(
        min(2 * nearest[199], math.sqrt(area / 400)), rel=1e-9)


@pytest.mark.parametrize('targets, nearest', [
    ([[0.0, 0.0], [0.5, 3.27211593e-271]], 0.5),                 # hypothesis found it
    ([[0.0, 0.0], [0.5, 0.0], [0.25, 1e-200], [0.75, 1e-200]], 0.25),
    ([[0.0, 0.0], [1e-12, 0.0], [1.0, 1.0 - 1e-12], [1.0, 1.0]], 1e-12)])
def test_the_nearest_distance_search_holds_in_flat_or_tiny_geometry(targets, nearest):
    # A flat bounding box had made the search radius 1e-136 m, its cell keys wrapped round
    # in int64 ('invalid value encountered in cast') and it doubled 450 times.
    import warnings
    from sensor_placement_ros.core.coverage import verification_grid
    instance = make_instance([[0, 0], [1, 0], [1, 1], [0, 1]], targets=targets,
                             candidates=[[0, 1], [1, 0]],
                             model='constrained', min_angle_rad=1.0, max_distance_m=1.5)
    with warnings.catch_warnings():
        warnings.simplefilter('error')
        grid = verification_grid(instance)
        check_placement(instance, instance.candidates)
    from sensor_placement_ros.core.coverage import _median_nearest_distance
    assert _median_nearest_distance(np.array(targets, dtype=float)) == pytest.approx(
        nearest, rel=1e-9)
    assert 0.0 < grid.planning_spacing_m <= 2 * nearest * (1 + 1e-9)


def test_clusters_far_apart_are_verified_at_the_requested_spacing():
    # The grid had been laid over the box round both clusters: 600 points at 0.157 m where
    # 0.05 m was asked, 'capped by its point limit' with 600 of 200,000 points used.
    from sensor_placement_ros.core.coverage import verification_grid

    def patch(x0, y0):
        return [[x0 + 0.05 * i, y0 + 0.05 * j] for i in range(10) for j in range(10)]

    hall = [[0, 0], [1000, 0], [1000, 1000], [0, 1000]]
    grid = verification_grid(make_instance(hall, targets=patch(100, 100) + patch(900, 900),
                                           candidates=[[1, 1], [999, 1]],
                                           max_uncertainty=1e6))
    assert not grid.coarsened and grid.spacing_m == pytest.approx(grid.planning_spacing_m / 4)
    near_first = np.all(np.abs(grid.points - 100.25) < 1.0, axis=1)
    assert 1000 < near_first.sum() < len(grid.points) - 1000      # both clusters sampled


def test_a_sparse_target_among_dense_ones_keeps_its_neighbourhood():
    # 200 targets in a 0.2 m patch and 20 over a 10 m room: the median nearest distance is
    # the patch's, and within twice it of a target the grid had kept 62 points (0.026 m² of
    # the 100 m² room) while its message blamed the point limit.  Then the sparse targets'
    # neighbourhoods (the whole room) had made the limit coarsen the grid of the patch too:
    # 0.022 m where 0.0034 m was asked, 196 of 197,030 points in the patch.
    from sensor_placement_ros.core.coverage import _nearest_distances, verification_grid
    rng = np.random.default_rng(2)
    room = [[0, 0], [10, 0], [10, 10], [0, 10]]
    targets = np.vstack([rng.uniform(5, 5.2, (200, 2)), rng.uniform(0, 10, (20, 2))])
    grid = verification_grid(make_instance(room, [], targets=targets, candidates=CORNERS,
                                           max_uncertainty=1e9))
    assert not grid.coarsened
    assert grid.spacing_m == pytest.approx(grid.planning_spacing_m / 4)
    in_patch = np.all((grid.points > 5.0) & (grid.points < 5.2), axis=1)
    assert in_patch.sum() >= 0.9 * (0.2 / grid.spacing_m) ** 2
    # Every sparse target's neighbourhood is sampled at least 8 times finer than its own
    # spacing r: within r / 8 of every point of the disc round it of radius r there is a
    # verification point (tested at a lattice of probes in the room).
    nearest = _nearest_distances(targets)
    probes = np.stack(np.meshgrid(np.linspace(0.05, 9.95, 100),
                                  np.linspace(0.05, 9.95, 100)), -1).reshape(-1, 2)
    import shapely
    _, gap = shapely.STRtree(shapely.points(grid.points)).query_nearest(
        shapely.points(probes), return_distance=True, all_matches=False)
    for target, own in zip(targets[200:], nearest[200:]):
        inside = np.hypot(*(probes - target).T) <= own
        assert inside.any() and np.all(gap[inside] <= own / 8 * (1 + 1e-9))


def test_a_lone_far_target_does_not_coarsen_the_grid_of_a_cluster():
    # A 15 x 15 lattice of 0.01 m and one target 6.4 m away: the lone target's neighbourhood
    # (the whole room at the fine spacing) had made the grid 0.022 m (198,180 points, 182 in
    # the cluster) where 0.005 m was asked.
    from sensor_placement_ros.core.coverage import verification_grid
    room = [[0, 0], [10, 0], [10, 10], [0, 10]]
    cluster = [[5 + 0.01 * i, 5 + 0.01 * j] for i in range(15) for j in range(15)]
    grid = verification_grid(make_instance(room, [], targets=cluster + [[0.5, 9.5]],
                                           candidates=CORNERS, max_uncertainty=1e9))
    assert grid.planning_spacing_m == pytest.approx(0.02)    # 2d binds (the box is empty)
    assert not grid.coarsened and grid.spacing_m == pytest.approx(0.005)
    in_cluster = np.all((grid.points > 5.0) & (grid.points < 5.14), axis=1)
    assert in_cluster.sum() == 28 ** 2              # its 0.14 m square, every 0.005 m
    near_lone = np.hypot(*(grid.points - [0.5, 9.5]).T) <= 1.0
    assert near_lone.sum() >= 1
    assert len(grid.points) < 10_000


def test_a_grid_coarsened_by_its_point_limit_says_so():
    from sensor_placement_ros.core.coverage import verification_grid
    instance = _corner_instance(1000.0)
    # 4 m room, planning 1 m, 4x: 0.25 m, but 100 points allow sqrt(16 / 100) = 0.4 m.
    grid = verification_grid(instance, 4, max_points=100)
    assert grid.spacing_m == pytest.approx(0.4) and grid.planning_spacing_m == 1.0
    assert grid.coarsened and grid.effective_factor == pytest.approx(2.5)
    check = check_placement(instance, CORNERS, fine_points=grid)
    assert check.verification_coarsened
    assert check.verification_spacing_m == pytest.approx(0.4)
    assert 'only 2.5x finer than the planning grid' in check.message
    full = check_placement(instance, CORNERS)
    assert not full.verification_coarsened and 'only' not in full.message
    # Plain points carry no spacing.
    plain = check_placement(instance, CORNERS, fine_points=grid.points)
    assert plain.verification_spacing_m is None and not plain.verification_coarsened


def _directional():
    room = [[0.0, 0.0], [10.0, 0.0], [10.0, 10.0], [0.0, 10.0]]
    return make_instance(room, target_spacing_m=2.5, candidate_spacing_m=5.0,
                         field_of_view_rad=math.pi, max_uncertainty=1e6)


@pytest.mark.parametrize('headings', [
    [math.inf, 2.356], [0.785, -math.inf], [True, 2.0], [0.785, np.bool_(False)],
    ['0.5', '2.0'], [0.785, b'2'], np.array(['0.5', '2.0']), [1 + 0j, 2.0],
    np.array([0.785, 2.356], dtype=complex),
])
def test_bad_headings_are_refused(headings):
    from sensor_placement_ros.core.errors import InvalidRequestError
    instance = _directional()
    sensors = np.array([[0.0, 0.0], [10.0, 0.0]])
    with pytest.raises(InvalidRequestError, match='headings_rad'):
        assign(instance, sensors, [5.0, 5.0], headings_rad=headings)
    with pytest.raises(InvalidRequestError, match='headings_rad'):
        check_placement(instance, sensors, headings_rad=headings)


def test_headings_refuse_what_is_not_a_finite_angle_but_nan_stays_omnidirectional():
    from sensor_placement_ros.core.errors import InvalidRequestError
    instance = _directional()
    sensors = np.array([[0.0, 0.0], [10.0, 0.0]])
    with pytest.raises(InvalidRequestError, match='headings_rad: headings must be finite'):
        assign(instance, sensors, [5.0, 5.0], headings_rad=[math.inf, 2.356])
    instance = _directional()
    sensors = np.array([[0.0, 0.0], [10.0, 0.0]])
    # At (5, 5): a = (−5, −5), b = (5, −5): U = 50 · 50 / |25 + 25| = 50.
    for headings in ([math.nan, math.nan], [math.pi / 4, 3 * math.pi / 4],
                     np.array([math.pi / 4 + 2 * math.pi, 3 * math.pi / 4])):
        pair, value = assign(instance, sensors, [5.0, 5.0], headings_rad=headings)
        assert pair == (0, 1) and value == pytest.approx(50.0, rel=1e-12)
    # Looking away (heading −π/2 sees y ≤ 0 only): no pair.
    assert assign(instance, sensors, [5.0, 5.0],
                  headings_rad=[-math.pi / 2, 3 * math.pi / 4]) == (None, math.inf)


def test_an_instance_without_targets_has_an_empty_verification_grid():
    from sensor_placement_ros.core.coverage import verification_grid
    from sensor_placement_ros.core.instance import Instance
    planned = make_instance(ROOM, targets=[[0.0, 0.0]], candidates=SENSORS, max_uncertainty=5.0)
    empty = Instance(workspace=planned.workspace, targets=np.zeros((0, 2)),
                     candidates=SENSORS, model=planned.model, max_uncertainty=5.0)
    grid = verification_grid(empty)
    assert len(grid.points) == 0 and not grid.coarsened
    check = check_placement(empty, SENSORS)
    assert check.valid and check.verification_points == 0
