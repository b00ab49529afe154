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
Tests of the uncertainty models: hand-computed geometries, thresholds and properties.

Hand values: GDOP = d1·d2/|sin∠s1 w s2| (paper Eq. 1), range U = 1/|sin∠| (Eq. 2).
"""

import math
import warnings

from hypothesis import assume, given, settings
from hypothesis import strategies as st
import numpy as np
import pytest

from sensor_placement_ros.core.errors import InvalidRequestError, SensorPlacementError
from sensor_placement_ros.core.models import (
    angle_window_mask, COLLINEAR_RAD, effective_min_angle, gdop_uncertainty, get_model,
    make_model, MODELS, pair_geometry, pair_is_valid, range_uncertainty, window_lower_edge)

GDOP = get_model('gdop')
RANGE = get_model('range')
CONSTRAINED = get_model('constrained')

coord = st.floats(min_value=-20.0, max_value=20.0, allow_nan=False, allow_infinity=False)
point = st.tuples(coord, coord).map(np.array)


def _evaluate(function, a, b, w):
    """Call a model with warnings turned into errors (no silent divide-by-zero)."""
    with warnings.catch_warnings():
        warnings.simplefilter('error')
        return np.asarray(function(np.asarray(a, float), np.asarray(b, float),
                                   np.asarray(w, float)))


# (sensor_a, sensor_b, target, d_a, d_b, angle, gdop, range)
HAND_CASES = [
    ((1, 0), (0, 1), (0, 0), 1.0, 1.0, math.pi / 2, 1.0, 1.0),
    ((2, 0), (0, 3), (0, 0), 2.0, 3.0, math.pi / 2, 6.0, 1.0),
    ((1, 0), (1, 1), (0, 0), 1.0, math.sqrt(2), math.pi / 4, 2.0, math.sqrt(2)),
    # 135 degrees: sin = sqrt(2)/2, d = 1 and sqrt(2).
    ((1, 0), (-1, 1), (0, 0), 1.0, math.sqrt(2), 3 * math.pi / 4, 2.0, math.sqrt(2)),
    # Translated right angle: target (5, 5), sensors 2 m east and 4 m north.
    ((7, 5), (5, 9), (5, 5), 2.0, 4.0, math.pi / 2, 8.0, 1.0),
]


@pytest.mark.parametrize('a, b, w, d_a, d_b, angle, gdop, rng', HAND_CASES)
def test_hand_geometries(a, b, w, d_a, d_b, angle, gdop, rng):
    got_a, got_b, got_angle = pair_geometry(np.array(a, float), np.array(b, float),
                                            np.array(w, float))
    assert got_a == pytest.approx(d_a, rel=1e-12)
    assert got_b == pytest.approx(d_b, rel=1e-12)
    assert got_angle == pytest.approx(angle, rel=1e-12)
    assert _evaluate(gdop_uncertainty, a, b, w) == pytest.approx(gdop, rel=1e-12)
    assert _evaluate(range_uncertainty, a, b, w) == pytest.approx(rng, rel=1e-12)
    assert _evaluate(GDOP, a, b, w) == pytest.approx(gdop, rel=1e-12)
    assert _evaluate(RANGE, a, b, w) == pytest.approx(rng, rel=1e-12)
    # The constrained model reports the camera GDOP.
    assert _evaluate(CONSTRAINED, a, b, w) == pytest.approx(gdop, rel=1e-12)
    # Swapping the sensors changes nothing.
    assert _evaluate(GDOP, b, a, w) == pytest.approx(gdop, rel=1e-12)


@pytest.mark.parametrize('a, b, w, angle', [
    ((1, 0), (2, 0), (0, 0), 0.0),          # collinear, same side
    ((1, 0), (-1, 0), (0, 0), math.pi),     # collinear, opposite sides
    ((0, 3), (0, -0.5), (0, 1), math.pi),   # opposite sides on a vertical line
    ((0, 0), (1, 0), (0, 0), 0.0),          # sensor a on the target
    ((1, 1), (1, 1), (1, 1), 0.0),          # both sensors on the target
    ((2, 2), (2, 2), (0, 0), 0.0),          # the two sensors coincide
])
def test_degenerate_pairs_are_inf_never_nan(a, b, w, angle):
    for model in (gdop_uncertainty, range_uncertainty, GDOP, RANGE, CONSTRAINED):
        value = _evaluate(model, a, b, w)
        assert np.isinf(value) and value > 0
    _, _, got_angle = pair_geometry(np.array(a, float), np.array(b, float), np.array(w, float))
    assert got_angle == pytest.approx(angle, abs=1e-12)
    valid, value = pair_is_valid(np.array(a, float), np.array(b, float), np.array(w, float),
                                 GDOP)
    assert not valid and np.isinf(value)


def test_nearly_collinear_pairs_overflow_to_inf_quietly():
    """|sin∠| so small that U overflows: inf (an unusable pair), without a floating-point error."""
    a, b, w = np.array([1.0, 0.0]), np.array([1.0, 1e-320]), np.zeros(2)
    with np.errstate(over='raise', divide='raise', invalid='raise'):
        for model in (gdop_uncertainty, range_uncertainty, GDOP, RANGE, CONSTRAINED):
            assert np.isposinf(model(a, b, w))
        valid, value = pair_is_valid(a, b, w, GDOP, max_uncertainty=10.0)
    assert not valid and np.isposinf(value)


def test_sensors_so_far_that_the_products_overflow_give_inf_quietly():
    # |a|^2 |b|^2 and a x b past 1e308: an unusable pair, without an overflow warning.
    a, b, w = np.array([1e200, 0.0]), np.array([0.0, 1e200]), np.zeros(2)
    with np.errstate(all='raise'):
        for model in (GDOP, RANGE, CONSTRAINED):
            assert np.isposinf(model(a, b, w)) and np.isposinf(model.function(a, b, w))
        valid, value = pair_is_valid(a, b, w, GDOP, max_uncertainty=10.0)
        d_a, d_b, angle = pair_geometry(a, b, w)
    assert not valid and np.isposinf(value)
    assert d_a == d_b == 1e200


def test_broadcasting_shapes_and_values():
    rng = np.random.default_rng(3)
    sensors_a = rng.uniform(-5, 5, (3, 1, 2))
    sensors_b = rng.uniform(-5, 5, (1, 4, 2))
    target = np.array([0.3, -0.2])
    for model in (GDOP, RANGE):
        values = model(sensors_a, sensors_b, target)
        assert values.shape == (3, 4)
        for i in range(3):
            for j in range(4):
                single = model(sensors_a[i, 0], sensors_b[0, j], target)
                assert values[i, j] == pytest.approx(float(single), rel=1e-12)
    targets = rng.uniform(-5, 5, (7, 1, 1, 2))
    assert GDOP(sensors_a, sensors_b, targets).shape == (7, 3, 4)
    valid, value = pair_is_valid(sensors_a, sensors_b, targets, GDOP, max_uncertainty=20.0)
    assert valid.shape == value.shape == (7, 3, 4)
    assert np.array_equal(valid, value <= 20.0)


@settings(max_examples=200, deadline=None)
@given(point, point, point)
def test_property_formulas_agree_with_geometry(a, b, w):
    d_a, d_b, angle = pair_geometry(a, b, w)
    assume(min(d_a, d_b) > 1e-3 and 1e-3 < angle < math.pi - 1e-3)
    sine = math.sin(angle)
    assert GDOP(a, b, w) == pytest.approx(d_a * d_b / sine, rel=1e-9)
    assert RANGE(a, b, w) == pytest.approx(1.0 / sine, rel=1e-9)
    assert RANGE(a, b, w) >= 1.0 - 1e-12
    assert GDOP(a, b, w) == pytest.approx(float(GDOP(b, a, w)), rel=1e-12)
    if min(d_a, d_b) < 0.1 or sine < 0.1:
        return  # the invariances below would be checked against rounding noise
    # GDOP grows with the square of the scale, the range model is scale-free.
    assert GDOP(3 * a, 3 * b, 3 * w) == pytest.approx(9 * float(GDOP(a, b, w)), rel=1e-7)
    assert RANGE(3 * a, 3 * b, 3 * w) == pytest.approx(float(RANGE(a, b, w)), rel=1e-7)
    # Rotation and translation do not change either value.
    c, s = math.cos(0.7), math.sin(0.7)
    rotation = np.array([[c, -s], [s, c]])
    shift = np.array([4.0, -2.5])
    moved = [rotation @ p + shift for p in (a, b, w)]
    assert GDOP(*moved) == pytest.approx(float(GDOP(a, b, w)), rel=1e-7)


@settings(max_examples=200, deadline=None)
@given(point, point, point)
def test_property_never_nan(a, b, w):
    for model in (GDOP, RANGE, CONSTRAINED):
        value = model(a, b, w)
        # GDOP → 0 as a sensor approaches the target (d·d'/sin with d → 0; it may underflow).
        assert not np.isnan(value) and value >= 0
    # Also with a sensor placed exactly on the target.
    assert np.isinf(GDOP(w, b, w)) and np.isinf(RANGE(a, w, w))


def _right_angle_2_3():
    """Sensors (2, 0), (0, 3), target 0: d = 2 and 3, angle π/2, GDOP 6."""
    return np.array([2.0, 0.0]), np.array([0.0, 3.0]), np.zeros(2)


def test_pair_is_valid_max_uncertainty_boundary():
    a, b, w = _right_angle_2_3()
    assert pair_is_valid(a, b, w, GDOP, max_uncertainty=6.0)[0]
    assert pair_is_valid(a, b, w, GDOP, max_uncertainty=7.0)[0]
    assert not pair_is_valid(a, b, w, GDOP, max_uncertainty=6.0 * (1 - 1e-9))[0]
    assert not pair_is_valid(a, b, w, GDOP, max_uncertainty=5.9)[0]
    # Feasible is U <= U*·(1 + 1e-12), no more: the constant-factor bound |C| <= OPT rests
    # on it (CENTER_SEPARATION_SLACK = 2e-12).  U = 6 exactly here.
    assert pair_is_valid(a, b, w, GDOP, max_uncertainty=6.0 / (1.0 + 0.5e-12))[0]
    assert not pair_is_valid(a, b, w, GDOP, max_uncertainty=6.0 / (1.0 + 2e-12))[0]
    valid, value = pair_is_valid(a, b, w, GDOP, max_uncertainty=5.9)
    assert value == pytest.approx(6.0)
    # No threshold: every finite U is valid.
    assert pair_is_valid(a, b, w, GDOP)[0]
    # Range model at 45 degrees: U = sqrt(2).
    a, b, w = np.array([1.0, 0.0]), np.array([1.0, 1.0]), np.zeros(2)
    assert pair_is_valid(a, b, w, RANGE, max_uncertainty=math.sqrt(2))[0]
    assert not pair_is_valid(a, b, w, RANGE, max_uncertainty=math.sqrt(2) * (1 - 1e-9))[0]


@pytest.mark.parametrize('b, angle', [((1.0, 1.0), math.pi / 4), ((-1.0, 1.0), 3 * math.pi / 4)])
def test_pair_is_valid_min_angle_boundary(b, angle):
    a, b, w = np.array([1.0, 0.0]), np.array(b), np.zeros(2)
    # Both ends of the window [α*, π − α*] are inclusive.
    assert pair_is_valid(a, b, w, GDOP, min_angle_rad=math.pi / 4)[0]
    assert not pair_is_valid(a, b, w, GDOP, min_angle_rad=math.pi / 4 + 1e-6)[0]
    assert pair_is_valid(a, b, w, GDOP, min_angle_rad=math.pi / 4 - 1e-6)[0]
    # The window is symmetric: π/4 and 3π/4 are equally valid.
    assert pair_is_valid(a, b, w, CONSTRAINED, min_angle_rad=math.pi / 4)[0]
    assert pair_geometry(a, b, w)[2] == pytest.approx(angle)


def test_pair_is_valid_max_distance_boundary():
    # d_a = 1, d_b = sqrt(2): D* must cover the farther sensor.
    a, b, w = np.array([1.0, 0.0]), np.array([1.0, 1.0]), np.zeros(2)
    assert pair_is_valid(a, b, w, GDOP, max_distance_m=math.sqrt(2))[0]
    assert not pair_is_valid(a, b, w, GDOP, max_distance_m=math.sqrt(2) * (1 - 1e-9))[0]
    assert not pair_is_valid(a, b, w, GDOP, max_distance_m=1.0)[0]
    assert pair_is_valid(b, b + [0.0, 1.0], b + [1.0, 0.0], GDOP, max_distance_m=math.sqrt(2))[0]
    # Within D*·(1 + 1e-12), as U* (d_b = 2 exactly here).
    a, b = np.array([1.0, 0.0]), np.array([0.0, 2.0])
    assert pair_is_valid(a, b, w, GDOP, max_distance_m=2.0 / (1.0 + 0.5e-12))[0]
    assert not pair_is_valid(a, b, w, GDOP, max_distance_m=2.0 / (1.0 + 2e-12))[0]


def test_pair_is_valid_combined_thresholds_vectorised():
    # Target 0; sensor a fixed at (1, 0); sensor b on the unit circle at several angles.
    angles = np.array([0.1, math.pi / 6, math.pi / 3, math.pi / 2, 2.0, 3.0])
    b = np.column_stack([np.cos(angles), np.sin(angles)])
    a = np.array([1.0, 0.0])
    valid, value = pair_is_valid(a, b, np.zeros(2), CONSTRAINED, min_angle_rad=math.pi / 6,
                                 max_distance_m=1.0)
    # GDOP = 1·1/sin(angle).
    assert value == pytest.approx(1.0 / np.sin(angles))
    expected = (angles >= math.pi / 6 - 1e-12) & (angles <= 5 * math.pi / 6)
    assert valid.tolist() == expected.tolist()
    # Adding U* = 1.5 removes the pairs with 1/sin > 1.5 (sin < 2/3).
    valid, _ = pair_is_valid(a, b, np.zeros(2), CONSTRAINED, max_uncertainty=1.5,
                             min_angle_rad=math.pi / 6, max_distance_m=1.0)
    assert valid.tolist() == (expected & (np.sin(angles) >= 2 / 3)).tolist()


def test_effective_min_angle():
    # Range model: 1/sin ≤ 2 ⇔ angle in [π/6, 5π/6].
    assert effective_min_angle(RANGE, 2.0, 0.0) == pytest.approx(math.pi / 6, rel=1e-12)
    assert effective_min_angle(RANGE, math.sqrt(2), 0.0) == pytest.approx(math.pi / 4)
    # The larger of α* and the U*-implied bound wins.
    assert effective_min_angle(RANGE, 2.0, math.pi / 4) == pytest.approx(math.pi / 4)
    assert effective_min_angle(RANGE, 2.0, 0.1) == pytest.approx(math.pi / 6)
    # U* = 1 allows only the right angle; U* < 1 cannot be met but stays finite.
    assert effective_min_angle(RANGE, 1.0, 0.0) == pytest.approx(math.pi / 2)
    assert effective_min_angle(RANGE, 0.5, 0.0) == pytest.approx(math.pi / 2)
    # No U*: α* alone.
    assert effective_min_angle(RANGE, math.inf, 0.3) == 0.3
    # GDOP depends on distances, so U* implies no angle bound.
    assert effective_min_angle(GDOP, 2.0, 0.2) == 0.2
    assert effective_min_angle(CONSTRAINED, 2.0, 0.0) == 0.0


@settings(max_examples=200, deadline=None)
@given(point, point, point, st.floats(min_value=1.01, max_value=10.0))
def test_property_range_threshold_is_an_angle_window(a, b, w, u_star):
    d_a, d_b, angle = pair_geometry(a, b, w)
    assume(min(d_a, d_b) > 1e-3)
    bound = effective_min_angle(RANGE, u_star, 0.0)
    assume(abs(angle - bound) > 1e-6 and abs(angle - (math.pi - bound)) > 1e-6)
    by_threshold, _ = pair_is_valid(a, b, w, RANGE, max_uncertainty=u_star)
    by_window, _ = pair_is_valid(a, b, w, RANGE, min_angle_rad=bound)
    assert bool(by_threshold) == bool(by_window)


def test_builtin_models():
    assert set(MODELS) == {'gdop', 'range', 'constrained'}
    assert RANGE.angle_only and not GDOP.angle_only and not CONSTRAINED.angle_only
    assert GDOP.uses_threshold and RANGE.uses_threshold and not CONSTRAINED.uses_threshold
    assert GDOP.name == 'gdop'


@pytest.mark.parametrize('name', ['nope', 'GDOP', '', None, 5, ['gdop']])
def test_unknown_model_name(name):
    with pytest.raises(InvalidRequestError, match='unknown model') as caught:
        get_model(name)
    assert isinstance(caught.value, SensorPlacementError)
    assert 'constrained, gdop, range' in str(caught.value)


def test_custom_model():
    def sum_of_distances(sensor_a, sensor_b, targets):
        d_a, d_b, _ = pair_geometry(sensor_a, sensor_b, targets)
        return d_a + d_b

    model = make_model('sum', sum_of_distances)
    assert model.name == 'sum' and model.uses_threshold and not model.angle_only
    a = np.array([[3.0, 4.0], [0.0, 1.0]])
    b = np.array([[0.0, 2.0], [0.0, 2.0]])
    assert model(a, b, np.zeros(2)).tolist() == pytest.approx([7.0, 3.0])
    valid, value = pair_is_valid(a, b, np.zeros(2), model, max_uncertainty=5.0)
    assert valid.tolist() == [False, False]           # 7 > U*; the second pair is collinear
    assert pair_is_valid(a, np.array([[1.0, 0.0], [2.0, 0.0]]), np.zeros(2), model,
                         max_uncertainty=5.0)[0].tolist() == [False, True]
    # A collinear pair is never valid, even where the user's model gives it a finite U (3):
    # bearings cannot triangulate there, and the checker had refused what the planners took.
    assert model(a[1], b[1], np.zeros(2)) == pytest.approx(3.0)
    assert not pair_is_valid(a[1], b[1], np.zeros(2), model)[0]


def test_a_user_model_that_rates_collinear_pairs_gives_one_answer_everywhere():
    # The only pair of candidates is collinear with the only target.  Before, the exact
    # solver ended in SolverError ("a placement the checker rejects") and greedy reported
    # the target uncoverable while coverable_targets said it was coverable.
    from sensor_placement_ros.core.coverage import build_coverage
    from sensor_placement_ros.core.errors import InfeasibleError
    from sensor_placement_ros.core.instance import make_instance
    from sensor_placement_ros.core.placement import solve

    def sum_of_distances(sensor_a, sensor_b, targets):
        d_a, d_b, _ = pair_geometry(sensor_a, sensor_b, targets)
        return d_a + d_b

    instance = make_instance([[0, 0], [4, 0], [4, 4], [0, 4]], targets=[[2, 2]],
                             candidates=[[1, 2], [3, 2]],
                             model=make_model('sum', sum_of_distances), max_uncertainty=10.0)
    assert not build_coverage(instance).coverable_targets().any()
    for algorithm in ('exact', 'greedy'):
        with pytest.raises(InfeasibleError, match='index 0'):
            solve(instance, algorithm=algorithm)


def test_custom_model_nan_becomes_inf():
    model = make_model('nan', lambda a, b, w: np.full(np.broadcast_shapes(
        np.shape(a), np.shape(b), np.shape(w))[:-1], np.nan))
    value = model(np.zeros((3, 2)), np.ones((3, 2)), np.zeros(2))
    assert value.shape == (3,) and np.all(np.isposinf(value))
    valid, _ = pair_is_valid(np.zeros((3, 2)), np.ones((3, 2)), np.zeros(2), model)
    assert not valid.any()


def test_custom_model_must_be_callable():
    with pytest.raises(InvalidRequestError, match='callable'):
        make_model('broken', 3.0)


def _gdop_shape(sensor_a, sensor_b, targets):
    return np.broadcast_shapes(np.shape(sensor_a)[:-1], np.shape(sensor_b)[:-1],
                               np.shape(targets)[:-1])


@pytest.mark.parametrize('answer, message', [
    (lambda a, b, w: -gdop_uncertainty(a, b, w), r'negative U \(-9\)'),
    (lambda a, b, w: None, 'got None'),
    (lambda a, b, w: 3.0, r'shape \(\), expected \(3,\)'),
    (lambda a, b, w: gdop_uncertainty(a, b, w)[:, None], r'shape \(3, 1\)'),
    (lambda a, b, w: np.ones(_gdop_shape(a, b, w), dtype=complex), 'complex128 values'),
    (lambda a, b, w: np.ones(_gdop_shape(a, b, w), dtype=bool), 'bool values'),
    (lambda a, b, w: ['1.0'] * 3, '<U3 values'),
    (lambda a, b, w: [[1.0], [1.0, 2.0], 3.0], 'must return an array of real numbers'),
    (lambda a, b, w: 1.0 / 0, 'raised ZeroDivisionError: .*division by zero'),
])
def test_a_user_model_breaking_its_contract_gets_a_typed_error_naming_it(answer, message):
    # Before, a negative U was taken (a solve reported 'worst U = -7.8' and assign chose the
    # most negative pair), None silently made every target uncovered, a scalar was spread
    # over every pair, bool and complex were cast, and the rest escaped as raw numpy errors.
    model = make_model('mine', answer)
    sensors_a = np.array([[1.0, 0.0], [2.0, 0.0], [0.0, 3.0]])
    sensors_b = np.array([[0.0, 1.0], [0.0, 2.0], [3.0, 0.0]])
    with pytest.raises(InvalidRequestError, match=message) as caught:
        model(sensors_a, sensors_b, np.zeros(2))
    assert "uncertainty model 'mine'" in str(caught.value)
    with pytest.raises(InvalidRequestError, match="'mine'"):
        pair_is_valid(sensors_a, sensors_b, np.zeros(2), model, max_uncertainty=10.0)


def test_a_user_model_may_answer_in_ints_and_mark_pairs_with_nan_or_inf():
    model = make_model('ints', lambda a, b, w: np.array([2, 0, 7]))
    assert model(np.zeros((3, 2)), np.ones((3, 2)), np.array([0.0, 1.0])).tolist() == [2, 0, 7]
    marks = make_model('marks', lambda a, b, w: np.array([np.nan, np.inf, 1.5]))
    assert marks(np.zeros((3, 2)), np.ones((3, 2)), np.zeros(2)).tolist() == \
        [math.inf, math.inf, 1.5]


def test_a_user_model_in_a_solve_that_raises_is_reported_as_the_models_error():
    from sensor_placement_ros.core.instance import make_instance
    from sensor_placement_ros.core.placement import solve

    def broken(sensor_a, sensor_b, targets):
        raise RuntimeError('lookup table not loaded')

    instance = make_instance([[0, 0], [4, 0], [4, 4], [0, 4]], target_spacing_m=1.0,
                             candidate_spacing_m=2.0, model=make_model('table', broken),
                             max_uncertainty=10.0)
    for algorithm in ('exact', 'greedy'):
        with pytest.raises(InvalidRequestError,
                           match="'table' raised RuntimeError: lookup table not loaded"):
            solve(instance, algorithm=algorithm)


@pytest.mark.parametrize('name', ['gdop', 'range', 'constrained', '', None])
def test_a_custom_model_cannot_take_a_built_in_name(name):
    # A custom model named gdop was stored by its name and came back as the built-in GDOP
    # from a file or a deployment (assign answered 34.8 where the model gave 2.15).
    with pytest.raises(InvalidRequestError, match='built-in model|needs a name'):
        make_model(name, gdop_uncertainty)


@pytest.mark.parametrize('model', ['constrained', 'gdop', 'range'])
def test_a_pair_collinear_up_to_rounding_is_never_valid(model):
    # (1.4, 1.6), (0.8, 0.9) and (-0.4, -0.5) lie on one line, but the cross product of the
    # rounded offsets is 1.1e-16 m^2: with alpha* = 0 and no U* the pair was valid at a
    # U of 8.7e15 m^2.  Within COLLINEAR_RAD of collinear a pair is collinear; 1e-8 rad is not.
    a, b, w = np.array([1.4, 1.6]), np.array([-0.4, -0.5]), np.array([0.8, 0.9])
    valid, value = pair_is_valid(a, b, w, MODELS[model], max_uncertainty=np.inf)
    assert not valid and (math.isinf(value) or value > 1e15)
    assert window_lower_edge(0.0) == COLLINEAR_RAD == 1e-9
    assert window_lower_edge(math.pi / 4) == math.pi / 4 - 1e-9
    for theta, inside in ((1e-8, True), (2e-9, True), (0.5e-9, False)):
        for angle in (theta, math.pi - theta):
            b = np.array([math.cos(angle), math.sin(angle)])
            assert bool(pair_is_valid(np.array([1.0, 0.0]), b, np.zeros(2), MODELS[model],
                                      max_uncertainty=np.inf)[0]) is inside, (theta, angle)


@pytest.mark.parametrize('alpha', [math.pi / 4, 1.2, 1.5707, math.pi / 2 - 1e-7])
def test_the_angle_window_resolves_its_1e_9_rad_tolerance_at_every_alpha(alpha):
    # sin(α* - 1e-9) rounds to sin α* near π/2: the checker's relative slack there had let
    # through angles 1.4e-6 rad below α*, which pair_is_valid refused (exact then claimed
    # 'optimal' for 4 sensors where 2 passed the checker).
    for offset, inside in ((0.0, True), (-0.5e-9, True), (-5e-9, False), (-1e-6, False)):
        theta = alpha + offset
        a, b = np.array([1.0, 0.0]), np.array([math.cos(theta), math.sin(theta)])
        cross, dot = abs(a[0] * b[1] - a[1] * b[0]), a @ b
        assert bool(angle_window_mask(np.array(cross), np.array(dot), np.array(1.0),
                                      alpha)) is inside, (alpha, offset)
        valid, _ = pair_is_valid(a, b, np.zeros(2), MODELS['constrained'],
                                 min_angle_rad=alpha)
        assert bool(valid) is inside, (alpha, offset)
        mirrored = np.array([math.cos(math.pi - theta), math.sin(math.pi - theta)])
        assert bool(pair_is_valid(a, mirrored, np.zeros(2), MODELS['constrained'],
                                  min_angle_rad=alpha)[0]) is inside
    assert not angle_window_mask(np.array(0.0), np.array(-1.0), np.array(1.0), 0.0)
