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
The constant-factor placement (paper Section III) against the paper's lemmas.

Lemma 2 is checked on a fine polar grid, the covering configurations exactly and on a grid,
and the (α, β) guarantees on random point clouds and random polygons (hypothesis), including
a 4× finer verification grid.  |C| ≤ OPT against the exact solver is the lead's ILP test; here
the Lemma 1 argument itself is checked.
"""

import math
import sys

from hypothesis import assume, given, settings, strategies as st
import hypothesis.extra.numpy as hnp
import numpy as np
import pytest
from sensor_placement_ros.core.errors import InvalidRequestError, TooLargeError
from sensor_placement_ros.core.instance import make_instance
from sensor_placement_ros.core.models import gdop_uncertainty
from sensor_placement_ros.core.placement import solve
from sensor_placement_ros.core.placement.constant_factor import (
    _removal_limit, _select_centers, CAMERA_ANGLES_RAD, CAMERA_RADIUS_RATIO,
    CENTER_SEPARATION_SLACK, constant_factor_placement, COVERING_CENTERS, COVERING_RADII,
    factors, FLOOR_CAP_M, LEMMA2_BOUND, LEMMA2_NUMERICAL_MAX, place_sensors, select_centers,
    unit_disk_covering_radius)
import shapely

FAST = settings(max_examples=40, deadline=None)
SLOW = settings(max_examples=15, deadline=None)


def _triple_min(cameras: np.ndarray, points: np.ndarray) -> np.ndarray:
    """U of each point with the best of the three pairs of ``cameras`` (3, 2) or (N, 3, 2)."""
    cameras = np.broadcast_to(cameras, (len(points), 3, 2))
    return np.min([gdop_uncertainty(cameras[:, a], cameras[:, b], points)
                   for a, b in ((0, 1), (0, 2), (1, 2))], axis=0)


def _all_pairs_min(sensors: np.ndarray, points: np.ndarray) -> np.ndarray:
    """U(assign(w, S), w): the minimum over every pair of sensors, brute force."""
    first, second = np.triu_indices(len(sensors), 1)
    best = np.full(len(points), np.inf)
    for start in range(0, len(first), 2000):
        a = sensors[first[start:start + 2000]][None, :, :]
        b = sensors[second[start:start + 2000]][None, :, :]
        best = np.minimum(best, gdop_uncertainty(a, b, points[:, None, :]).min(axis=1))
    return best


def _pairwise_distances(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    return np.hypot(a[:, None, 0] - b[None, :, 0], a[:, None, 1] - b[None, :, 1])


def _polar_grid(radius: float, radial: int, angular: int) -> np.ndarray:
    """Points of the closed disk of ``radius`` around 0, rim and centre included."""
    rho = radius * np.sqrt(np.linspace(0.0, 1.0, radial))
    theta = 2.0 * math.pi * np.arange(angular) / angular
    x = rho[:, None] * np.cos(theta)[None, :]
    y = rho[:, None] * np.sin(theta)[None, :]
    return np.column_stack([x.ravel(), y.ravel()])


# ---------------------------------------------------------------------------------------------
# Lemma 2 and the camera triple

def test_camera_triple_matches_the_paper():
    center = np.array([3.0, -2.0])
    sensors, radii = place_sensors([center, center + [2.5, 0.0]], [center], 2.5)
    assert radii.tolist() == [2.5]
    expected = center + 0.25 ** (1.0 / 3.0) * 2.5 * np.array(
        [[0.0, 1.0], [-math.sqrt(3.0) / 2.0, -0.5], [math.sqrt(3.0) / 2.0, -0.5]])
    np.testing.assert_allclose(sensors, expected, atol=1e-12)
    assert CAMERA_RADIUS_RATIO == pytest.approx(0.6299605249474366, abs=1e-15)
    assert CAMERA_ANGLES_RAD == pytest.approx((math.pi / 2, 7 * math.pi / 6, 11 * math.pi / 6))


@pytest.mark.parametrize('center, radius', [((0.0, 0.0), 1.0), ((3.0, -2.0), 2.5),
                                            ((-40.0, 17.0), 0.3)])
def test_lemma2_on_a_fine_polar_grid(center, radius):
    """Max over circle(c, r) of min over the 3 pairs: < 1.5 r² (Lemma 2), ≈ 1.3747 r² (Fig. 6)."""
    center = np.asarray(center)
    sensors, _ = place_sensors([center, center + [radius, 0.0]], [center], radius)
    points = center + _polar_grid(radius, 801, 2400)
    ratio = _triple_min(sensors, points) / radius ** 2
    worst = int(np.argmax(ratio))
    assert ratio[worst] < LEMMA2_BOUND
    assert ratio[worst] < 1.38  # the paper's figure for cases A and C
    # The grid hits the maximiser exactly (rim, beyond a camera), so the values agree closely.
    assert ratio[worst] == pytest.approx(LEMMA2_NUMERICAL_MAX, rel=1e-9)
    assert np.hypot(*(points[worst] - center)) == pytest.approx(radius, rel=1e-12)


def test_lemma2_maximum_closed_form_and_local_refinement():
    """
    U at the rim beyond s1 is 2(1 - a³)/(√3 a)·r² = (√3/2)·∛4·r², a = ∛(1/4).

    No point near it is worse.

    """
    a = 0.25 ** (1.0 / 3.0)
    assert LEMMA2_NUMERICAL_MAX == pytest.approx(2.0 * (1.0 - a ** 3) / (math.sqrt(3.0) * a),
                                                 rel=1e-14)
    assert LEMMA2_NUMERICAL_MAX == pytest.approx(1.3747296369986, rel=1e-12)
    sensors, _ = place_sensors([[0.0, 0.0], [1.0, 0.0]], [[0.0, 0.0]], 1.0)
    assert _triple_min(sensors, np.array([[0.0, 1.0]]))[0] == pytest.approx(
        LEMMA2_NUMERICAL_MAX, rel=1e-12)
    rho = np.linspace(0.98, 1.0, 201)
    theta = math.pi / 2 + np.linspace(-0.02, 0.02, 401)
    local = np.column_stack([(rho[:, None] * np.cos(theta)).ravel(),
                             (rho[:, None] * np.sin(theta)).ravel()])
    assert _triple_min(sensors, local).max() <= LEMMA2_NUMERICAL_MAX * (1.0 + 1e-12)


# ---------------------------------------------------------------------------------------------
# Covering the unit disk with k disks

def test_covering_radius_hand_values():
    assert unit_disk_covering_radius([[0.3, 0.0]]) == pytest.approx(1.3)
    # Bisector x = 0 meets the rim at (0, ±1): distance sqrt(0.25 + 1).
    assert unit_disk_covering_radius([[-0.5, 0.0], [0.5, 0.0]]) == pytest.approx(
        math.sqrt(1.25))
    # Four sites at the quadrant midpoints of the rim chord: the quadrant disks of radius √2/2.
    assert unit_disk_covering_radius(COVERING_CENTERS[4]) == pytest.approx(math.sqrt(0.5))


@pytest.mark.parametrize('k', range(1, 8))
def test_covering_configurations_cover_the_unit_disk(k):
    centers = COVERING_CENTERS[k]
    radius = COVERING_RADII[k]
    assert len(centers) == (1 if k == 2 else k)
    exact = unit_disk_covering_radius(centers)
    assert exact <= radius * (1.0 + 1e-12)
    assert exact >= radius * (1.0 - 1e-9)  # the stored value is tight, not just an upper bound
    grid = _polar_grid(1.0, 401, 3600)
    nearest = _pairwise_distances(grid, centers).min(axis=1)
    assert nearest.max() <= radius * (1.0 + 1e-12)
    assert nearest.max() >= radius - 2e-3  # the grid comes within its resolution of it


def test_covering_radii_match_the_literature():
    """Neville/Bezdek r(5), Bezdek r(6), and the closed forms (Finch 2003, §2.2)."""
    assert COVERING_RADII[3] == pytest.approx(math.sqrt(3.0) / 2.0, abs=1e-15)
    assert COVERING_RADII[4] == pytest.approx(math.sqrt(2.0) / 2.0, abs=1e-15)
    assert COVERING_RADII[5] == pytest.approx(0.609382864, abs=1e-9)
    assert COVERING_RADII[6] == pytest.approx(0.555905, abs=1e-6)
    assert COVERING_RADII[7] == 0.5


@FAST
@given(hnp.arrays(float, st.tuples(st.integers(1, 7), st.just(2)),
                  elements=st.floats(-1.0, 1.0)))
def test_covering_radius_agrees_with_a_grid(sites):
    exact = unit_disk_covering_radius(sites)
    grid = _polar_grid(1.0, 121, 720)
    on_grid = _pairwise_distances(grid, sites).min(axis=1).max()
    assert on_grid <= exact + 1e-12
    # Grid spacing is at most ~0.0087 (rim) and 0.0042 (radial near the rim).
    assert exact <= on_grid + 0.02


def test_factor_table():
    expected = {1: (6.0, 3), 2: (6.0, 3), 3: (4.5, 9), 4: (3.0, 12), 5: (2.2280848502, 15),
                6: (1.8541836245, 18), 7: (1.5, 21)}
    for k, (alpha, beta) in expected.items():
        got_alpha, got_beta = factors(k)
        assert got_alpha == pytest.approx(alpha, rel=1e-9)
        assert got_beta == beta
    # A margin enlarges every disk radius: α = 6 (r(k) + m / 2R)², here R = 2, m = 0.4.
    assert factors(1, 0.4, 4.0)[0] == pytest.approx(6.0 * 1.1 ** 2)


# ---------------------------------------------------------------------------------------------
# selectCenters

def _squared(points: np.ndarray, centers: np.ndarray) -> np.ndarray:
    """(N, C) squared distances [m²] in the arithmetic of the algorithm: dx·dx + dy·dy."""
    dx = points[:, None, 0] - centers[None, :, 0]
    dy = points[:, None, 1] - centers[None, :, 1]
    return dx * dx + dy * dy


def _reference_greedy(points: np.ndarray, radius: float, order=None) -> list:
    """Run the paper's selectCenters one point at a time: the first remaining in ``order``."""
    limit = _removal_limit(radius)
    order = np.arange(len(points)) if order is None else np.asarray(order)
    remaining = np.ones(len(points), dtype=bool)
    chosen = []
    for index in order.tolist():
        if remaining[index]:
            chosen.append(index)
            remaining &= ~(_squared(points, points[index:index + 1])[:, 0] < limit)
    return chosen


def test_select_centers_hand_cases():
    # Exactly 2R apart: removed.  The paper removes d < 2R, but feasibility here is
    # U <= U*·(1 + 1e-12), under which Lemma 1 needs centers farther apart than
    # 2R·√(1 + 1e-12): targets go when d² < (2R)²·(1 + 2e-12).
    assert CENTER_SEPARATION_SLACK == 2e-12
    assert select_centers([[0.0, 0.0], [4.0, 0.0]], 2.0).tolist() == [0]
    assert select_centers([[0.0, 0.0], [4.0 * (1.0 + 5e-13), 0.0]], 2.0).tolist() == [0]
    assert sorted(select_centers([[0.0, 0.0], [4.0 * (1.0 + 2e-12), 0.0]], 2.0).tolist()) == [0, 1]
    assert select_centers([[0.0, 0.0], [3.999, 0.0]], 2.0).tolist() == [0]
    # Duplicates and a single point.
    assert select_centers([[1.0, 1.0]] * 5, 0.5).tolist() == [0]
    assert select_centers([[7.0, -3.0]], 1.0).tolist() == [0]
    # A line of points 1 m apart with 2R = 2.5 m, cells of 2.5 m (plus the margins): cell
    # {6, 7} comes first (column ≡ 0 mod 3), then {0, 1, 2} and {8, 9} together, then
    # {3, 4, 5}; each takes its first remaining point.
    line = np.column_stack([np.arange(10.0), np.zeros(10)])
    assert select_centers(line, 1.25).tolist() == [6, 0, 9, 3]
    assert _reference_greedy(line, 1.25, [6, 0, 9, 3]) == [6, 0, 9, 3]


def _check_centers(points: np.ndarray, chosen: np.ndarray, radius: float) -> None:
    """Assert (a) every target closer than D to a center, (b) the centers D apart (D² limit)."""
    limit = _removal_limit(radius)
    assert limit == (2.0 * radius) ** 2 * (1.0 + 2e-12)
    assert len(np.unique(chosen)) == len(chosen)
    centers = points[chosen]
    between = _squared(centers, centers)
    np.fill_diagonal(between, np.inf)
    assert np.all(between >= limit)
    assert np.all(_squared(points, centers).min(axis=1) < limit)
    # The same in plain distances: (b) more than 2R·√(1 + 1e-12) apart, (a) within 2R·(1 + 1e-12)
    # (less 1e-15 for the rounding of d²).
    distance = _pairwise_distances(centers, centers)
    np.fill_diagonal(distance, np.inf)
    assert np.all(distance > 2.0 * radius * math.sqrt(1.0 + 1e-12))
    assert np.all(_pairwise_distances(points, centers).min(axis=1)
                  <= 2.0 * radius * (1.0 + 1e-12) * (1.0 + 1e-15))


cloud = hnp.arrays(float, st.tuples(st.integers(1, 80), st.just(2)),
                   elements=st.floats(-30.0, 30.0, allow_subnormal=False))
lattice = hnp.arrays(np.int64, st.tuples(st.integers(1, 80), st.just(2)),
                     elements=st.integers(-12, 12)).map(lambda a: a.astype(float))
# Many points per cell (up to four centers in one), exact 2R ties on the lattice.
dense = st.tuples(st.integers(1, 400), st.integers(0, 2 ** 32 - 1),
                  st.sampled_from([0.25, 0.5, 1.0])).map(
    lambda a: np.round(np.random.default_rng(a[1]).uniform(0.0, 6.0, (a[0], 2)) / a[2]) * a[2])


@FAST
@given(st.one_of(cloud, lattice, dense), st.floats(0.1, 20.0),
       st.floats(-1e5, 1e5, allow_subnormal=False))
def test_select_centers_properties(points, radius, offset):
    points = points + offset
    _check_centers(points, select_centers(points, radius), radius)


#: 9 batches, each at most 4 rounds with centers (4 points pairwise D apart fill a cell of
#: side D·(1 + 1e-6)) and one that finds it empty.
MAX_PASSES = 45


@pytest.mark.parametrize('radius', [0.25, 0.5, 1.0, 1.25, 2.0])
def test_no_two_centers_exactly_2r_apart_on_a_lattice(radius):
    """A 0.25 m grid with 2R a multiple of its spacing: the ties are removed, not centers."""
    axis = np.arange(0.0, 12.0, 0.25)
    grid = np.column_stack([a.ravel() for a in np.meshgrid(axis, axis)])
    chosen = select_centers(grid, radius)
    _check_centers(grid, chosen, radius)
    exact = _pairwise_distances(grid[chosen], grid[chosen]) == 2.0 * radius
    assert not exact.any()


@FAST
@given(st.one_of(cloud, lattice, dense), st.sampled_from([0.1, 0.25, 0.5, 1.0, 1.5, 2.5, 7.0]))
def test_select_centers_is_a_sequential_greedy(points, radius):
    """
    The batched rounds are the one-point-at-a-time greedy in the order of the result.

    Against the reference (the paper's loop): run in the order of the returned centers (then
    the rest) it picks exactly them; run in input order it picks another maximal set with the
    same guarantees, and two maximal sets of points D apart are within a factor 5 in size
    (an open disk of radius D holds at most 5 points pairwise D apart).  The nearest center
    and its distance are the brute-force ones, ties to the center chosen first.

    """
    centers, nearest, distance, passes = _select_centers(points, radius)
    rest = np.setdiff1d(np.arange(len(points)), centers)
    assert _reference_greedy(points, radius, np.concatenate([centers, rest])) == centers.tolist()
    reference = np.array(_reference_greedy(points, radius))
    _check_centers(points, reference, radius)
    _check_centers(points, centers, radius)
    assert len(centers) <= 5 * len(reference) and len(reference) <= 5 * len(centers)
    squared = _squared(points, points[centers])
    np.testing.assert_array_equal(nearest, np.argmin(squared, axis=1))
    np.testing.assert_array_equal(distance, np.sqrt(squared.min(axis=1)))
    assert passes <= MAX_PASSES
    # Deterministic: the same again, and on a copy.
    again = _select_centers(points.copy(), radius)
    for first, second in zip((centers, nearest, distance), again[:3]):
        np.testing.assert_array_equal(first, second)


@pytest.mark.parametrize('radius', [0.1, 0.3, 0.5, 0.75, 1.0, 5.0])
def test_passes_do_not_grow_with_the_centers(radius):
    """The Python-level loop count is bounded by a constant, not by |C| (160,000 here)."""
    rng = np.random.default_rng(5)
    axis = np.arange(0.0, 100.0, 0.25)
    grid = np.column_stack([a.ravel() for a in np.meshgrid(axis, axis)])
    for points in (grid, rng.uniform(0.0, 100.0, (50_000, 2))):
        centers, _, _, passes = _select_centers(points, radius)
        assert passes <= MAX_PASSES
    assert len(_select_centers(grid, 0.1)[0]) == len(grid) == 160_000


def _python_calls(function) -> int:
    """Return the number of Python and C function calls made while running ``function``."""
    calls = 0

    def profile(frame, event, arg):
        nonlocal calls
        if event in ('call', 'c_call'):
            calls += 1

    sys.setprofile(profile)
    try:
        function()
    finally:
        sys.setprofile(None)
    return calls


def test_the_work_per_center_is_vectorised():
    """
    10,000 centers take no more function calls than 400: no per-center Python loop.

    (The former loop, one iteration per center, made 3,741 and 90,141 calls; the batched
    rounds make 860 for both.)  A count, not a timing, so the machine's load does not matter.

    """
    def grid(side):
        axis = np.arange(float(side))
        return np.column_stack([a.ravel() for a in np.meshgrid(axis, axis)])

    small, large = grid(20), grid(100)
    assert len(select_centers(small, 0.1)) == 400 and len(select_centers(large, 0.1)) == 10_000
    calls_small = _python_calls(lambda: select_centers(small, 0.1))
    calls_large = _python_calls(lambda: select_centers(large, 0.1))
    assert calls_large <= 1.1 * calls_small
    assert calls_large < 5_000


# ---------------------------------------------------------------------------------------------
# The whole algorithm

def test_single_target_uses_the_floor_radius():
    placement = constant_factor_placement([[1.0, 2.0]], 0.64)  # R = 0.8 < FLOOR_CAP_M
    assert placement.lower_bound == 1 and len(placement.sensors) == 3
    assert placement.center_radii_m.tolist() == [0.0]
    assert placement.disk_radii_m.tolist() == [0.8]  # floor r(1)·R
    r_cam = 0.25 ** (1.0 / 3.0) * 0.8
    # Three cameras 120° apart at distance r': U = r'² / sin(2π/3).
    assert placement.target_uncertainty[0] == pytest.approx(r_cam ** 2 / (math.sqrt(3) / 2))
    # r'² = 0.64·4^(-2/3), so U = 0.64·2/(∛16·√3) ≈ 0.2932756.
    assert placement.target_uncertainty[0] == pytest.approx(0.2932756, rel=1e-6)
    assert placement.achieved_uncertainty <= placement.guaranteed_uncertainty
    assert placement.guaranteed_uncertainty == pytest.approx(3.84)
    # With R = 2 > 1 m the floor is capped at max(extent, FLOOR_CAP_M) = 1 m: r' = ∛(1/4) m,
    # U = ∛(1/16)/(√3/2) ≈ 0.4582432.
    capped = constant_factor_placement([[1.0, 2.0]], 4.0)
    assert capped.disk_radii_m.tolist() == [FLOOR_CAP_M] == [1.0]
    assert capped.target_uncertainty[0] == pytest.approx(0.4582432, rel=1e-6)


@pytest.mark.parametrize('threshold', [1e-300, 1e-200, 1e-100, 1e-40])
def test_a_tiny_threshold_reports_the_true_u(threshold):
    """A lone target: r = R, U = r'²/sin(2π/3) = ∛(1/16)·2/√3·U* ≈ 0.4582432·U*, not 0."""
    placement = constant_factor_placement([[0.0, 0.0]], threshold)
    assert placement.disk_radii_m[0] == pytest.approx(math.sqrt(threshold), rel=1e-15)
    assert placement.achieved_uncertainty == pytest.approx(0.4582432123 * threshold,
                                                           rel=1e-9, abs=0.0)
    # Away from the origin the cameras 6e-21 m (and less) from the target round onto it (U
    # inf, or 0 where d_a²·d_b² underflowed): refused, not a placement that cannot localize.
    with pytest.raises(InvalidRequestError, match='too small for targets at these'):
        constant_factor_placement([[0.5, -0.25]], threshold)


def test_cameras_that_rounding_moves_off_their_circle_are_refused():
    # R = 1e-8 m at x = 1e6 m, where a double's step is 1.2e-10 m: the cameras 6.3e-9 m from
    # the center would sit up to 1 % of that off their places.
    targets = [[1e6, 0.0], [1e6, 1e-9]]
    with pytest.raises(InvalidRequestError, match='double precision'):
        constant_factor_placement(targets, 1e-16)
    # At R = 1e-3 m the rounding is 1e-7 of the offset, well inside Lemma 2's slack: placed.
    placement = constant_factor_placement(targets, 1e-6)
    assert placement.achieved_uncertainty <= placement.guaranteed_uncertainty


def test_one_center_gets_the_papers_radius_not_r():
    """All targets within r(k)·R of each other: r_1 is the farthest target, not R = √U*."""
    xs, ys = np.meshgrid(np.arange(11.0), np.arange(9.0))
    room = np.column_stack([xs.ravel(), ys.ravel()])       # 10 m x 8 m, (0, 0) first
    placement = constant_factor_placement(room, 1e6)       # R = 1000 m
    assert placement.center_indices.tolist() == [0]
    r_1 = math.hypot(10.0, 8.0)
    assert placement.disk_radii_m.tolist() == [pytest.approx(r_1, rel=1e-15)]
    # The cameras 8.07 m from the corner (∛(1/4)·12.81 m), not 630 m (∛(1/4)·R).
    np.testing.assert_allclose(np.hypot(*placement.sensors.T), 0.25 ** (1 / 3) * r_1,
                               rtol=1e-12)
    assert placement.achieved_uncertainty < LEMMA2_BOUND * r_1 ** 2     # < 246 m^2
    # k = 3: the three sub-disks of radius r(3)·2R; targets lie near one of them.
    three = constant_factor_placement(room, 1e6, 3)
    assert three.disk_radii_m.max() <= r_1 and np.all(np.isfinite(three.target_uncertainty))


@pytest.mark.parametrize('k', [1, 3, 7])
@pytest.mark.parametrize('threshold', [1e160, 1e300, 1e307])
@pytest.mark.parametrize('targets', [[[0.0, 0.0], [10.0, 0.0], [10.0, 8.0], [0.0, 8.0]],
                                     [[3.0, 4.0]]])
def test_a_huge_threshold_keeps_u_finite(threshold, targets, k):
    # The floor R = √U* (and for k > 1 sub-disks scaled to 2R) had put the cameras 1e80 m
    # away and more: U overflowed to inf, above the guarantee it was meant to meet.
    placement = constant_factor_placement(targets, threshold, k)
    assert np.all(np.isfinite(placement.target_uncertainty))
    assert placement.achieved_uncertainty <= placement.guaranteed_uncertainty
    assert placement.achieved_uncertainty < LEMMA2_BOUND * max(
        1.0, math.hypot(10.0, 8.0)) ** 2


def test_a_huge_threshold_passes_the_checker_through_solve():
    instance = make_instance([[0, 0], [10, 0], [10, 8], [0, 8]], [], target_spacing_m=1.0,
                             candidate_spacing_m=2.0, model='gdop', max_uncertainty=1e160)
    result = solve(instance, algorithm='constant_factor')
    assert result.check.valid, result.check.message
    assert result.num_sensors == 3 and result.lower_bound == 1
    assert result.max_uncertainty < 1e3


def test_two_targets_one_center_hand_values():
    placement = constant_factor_placement([[0.0, 0.0], [3.0, 0.0]], 4.0)  # 2R = 4 > 3
    assert placement.center_indices.tolist() == [0]
    assert placement.center_radii_m.tolist() == [3.0]
    assert placement.disk_radii_m.tolist() == [3.0]
    np.testing.assert_allclose(np.hypot(*placement.sensors.T), 0.25 ** (1 / 3) * 3.0)


def test_two_disks_is_the_same_as_one():
    rng = np.random.default_rng(3)
    points = rng.uniform(0.0, 20.0, (200, 2))
    one = constant_factor_placement(points, 2.0, 1)
    two = constant_factor_placement(points, 2.0, 2)
    np.testing.assert_array_equal(one.sensors, two.sensors)
    assert two.count_factor == 3 and two.uncertainty_factor == 6.0


def _check_placement(points: np.ndarray, threshold: float, k: int, placement,
                     margin: float = 0.0) -> None:
    radius = math.sqrt(threshold)
    alpha, beta = factors(k, margin, threshold)
    assert placement.uncertainty_factor == alpha and placement.count_factor == beta
    # Centers: targets, pairwise >= 2R, every target closer than 2R to one (Lemma 1 set-up).
    np.testing.assert_array_equal(placement.centers, points[placement.center_indices])
    _check_centers(points, placement.center_indices, radius)
    assert placement.lower_bound == len(placement.centers)
    # Counts: three cameras per used disk, at most k' disks per center.
    used = placement.disk_centers
    assert len(placement.sensors) == 3 * len(used)
    assert len(used) <= len(COVERING_CENTERS[k]) * placement.lower_bound
    assert len(placement.sensors) <= beta * placement.lower_bound
    # Every target sits in its disk, whose radius respects the covering bound.
    disk = placement.target_disk
    to_disk = np.hypot(*(points - used[disk]).T)
    assert np.all(to_disk <= placement.disk_radii_m[disk] - margin + 1e-9)
    # A target may be 2R·(1 + 1e-12) from its center (CENTER_SEPARATION_SLACK): 2e-12 more
    # for the sub-disks of r(k) >= 1/2.
    assert np.all(placement.disk_radii_m <= 2.0 * radius * COVERING_RADII[k] * (1 + 4e-12)
                  + margin)
    # Lemma 2 per disk and the α guarantee on the targets.
    cameras = placement.sensors.reshape(-1, 3, 2)
    own = _triple_min(cameras[disk], points)
    np.testing.assert_allclose(placement.target_uncertainty, own, rtol=1e-12)
    assert np.all(own < LEMMA2_BOUND * placement.disk_radii_m[disk] ** 2)
    assert np.all(own <= alpha * threshold * (1.0 + 1e-12))


@FAST
@given(st.one_of(cloud, lattice), st.floats(0.05, 400.0), st.integers(1, 7))
def test_guarantees_on_random_point_clouds(points, threshold, k):
    placement = constant_factor_placement(points, threshold, k)
    _check_placement(points, threshold, k, placement)
    # The real U(S, W), over every pair of cameras, is no worse than the own-disk value.
    true = _all_pairs_min(placement.sensors, points)
    assert np.all(true <= placement.target_uncertainty * (1.0 + 1e-12))
    assert true.max() <= placement.guaranteed_uncertainty * (1.0 + 1e-12)


@FAST
@given(st.one_of(cloud, lattice), st.floats(0.05, 400.0))
def test_targets_are_served_by_their_nearest_center(points, threshold):
    placement = constant_factor_placement(points, threshold, 1)
    distance = _pairwise_distances(points, placement.centers)
    np.testing.assert_allclose(distance[np.arange(len(points)), placement.target_disk],
                               distance.min(axis=1), rtol=0, atol=1e-9)
    np.testing.assert_allclose(placement.center_radii_m,
                               [distance[placement.target_disk == i, i].max()
                                for i in range(len(placement.centers))], atol=1e-9)


@FAST
@given(st.one_of(cloud, lattice), st.floats(0.2, 10.0), st.integers(0, 2 ** 32 - 1))
def test_place_sensors_with_any_centers(points, radius, seed):
    """Centers need not be targets nor 2R apart; radii follow the nearest-center rule."""
    rng = np.random.default_rng(seed)
    chosen = points[select_centers(points, radius)]
    extra = rng.uniform(-30.0, 30.0, (int(rng.integers(0, 6)), 2))
    centers = np.vstack([chosen + rng.uniform(-0.1, 0.1, chosen.shape) * radius, extra])
    distance = _pairwise_distances(points, centers)
    assume(np.all(distance.min(axis=1) < 2.0 * radius * (1 - 1e-9)))
    sensors, radii = place_sensors(points, centers, radius)
    nearest = distance.argmin(axis=1)
    served = np.zeros(len(centers))
    np.maximum.at(served, nearest, distance.min(axis=1))
    extent = np.hypot(*(points.max(axis=0) - points.min(axis=0)))
    floor = min(radius, max(extent, FLOOR_CAP_M))
    np.testing.assert_allclose(radii, np.maximum(served, floor), rtol=1e-12)
    np.testing.assert_allclose(
        np.hypot(*(sensors.reshape(-1, 3, 2) - centers[:, None, :]).transpose(2, 0, 1)),
        np.repeat(CAMERA_RADIUS_RATIO * radii[:, None], 3, axis=1), rtol=1e-9)
    own = _triple_min(sensors.reshape(-1, 3, 2)[nearest], points)
    assert np.all(own < LEMMA2_BOUND * radii[nearest] ** 2)


@st.composite
def polygon_workspaces(draw):
    """Draw a random star-shaped polygon's grid targets and its 4× finer verification grid."""
    count = draw(st.integers(3, 9))
    angles = np.sort(draw(hnp.arrays(float, count, elements=st.floats(0.0, 2 * math.pi),
                                     unique=True)))
    radii = draw(hnp.arrays(float, count, elements=st.floats(2.0, 25.0)))
    polygon = shapely.Polygon(np.column_stack([radii * np.cos(angles), radii * np.sin(angles)]))
    assume(polygon.is_valid and polygon.area > 1.0)
    spacing = max(draw(st.floats(0.3, 3.0)), math.sqrt(polygon.area / 500.0))

    def sample(step):
        low_x, low_y, high_x, high_y = polygon.bounds
        xs = np.arange(low_x + step / 2, high_x, step)
        ys = np.arange(low_y + step / 2, high_y, step)
        grid = np.column_stack([a.ravel() for a in np.meshgrid(xs, ys)])
        return grid[shapely.contains_xy(polygon, grid[:, 0], grid[:, 1])]

    targets = sample(spacing)
    assume(len(targets) > 0)
    return targets, sample(spacing / 4.0)


@SLOW
@given(polygon_workspaces(), st.floats(0.5, 150.0), st.integers(1, 7))
def test_guarantees_on_random_polygons_and_a_finer_grid(workspace, threshold, k):
    targets, fine = workspace
    plain = constant_factor_placement(targets, threshold, k)
    _check_placement(targets, threshold, k, plain)
    # Each target stands for the part of the region within `margin` of it; with that margin
    # the guarantee covers the finer grid too (every fine point is within margin of a target).
    distance = _pairwise_distances(fine, targets)
    nearest = distance.argmin(axis=1)
    margin = float(distance[np.arange(len(fine)), nearest].max()) if len(fine) else 0.0
    placement = constant_factor_placement(targets, threshold, k, margin_m=margin)
    _check_placement(targets, threshold, k, placement, margin)
    if len(fine):
        cameras = placement.sensors.reshape(-1, 3, 2)
        disk = placement.target_disk[nearest]
        inside = np.hypot(*(fine - placement.disk_centers[disk]).T)
        assert np.all(inside <= placement.disk_radii_m[disk] * (1.0 + 1e-12))
        on_fine = _triple_min(cameras[disk], fine)
        assert np.all(on_fine <= placement.guaranteed_uncertainty * (1.0 + 1e-12))


def test_lemma1_argument():
    """Two cameras farther than R from a center give U(center) > R²; so OPT has one inside."""
    rng = np.random.default_rng(11)
    points = rng.uniform(-20.0, 20.0, (300, 2))
    threshold = 9.0
    radius = 3.0
    placement = constant_factor_placement(points, threshold)
    centers = placement.centers
    for center in centers:
        distances = rng.uniform(radius * (1 + 1e-9), 6.0 * radius, (2, 400))
        angles = rng.uniform(0.0, 2.0 * math.pi, (2, 400))
        a = center + distances[0, :, None] * np.column_stack([np.cos(angles[0]),
                                                              np.sin(angles[0])])
        b = center + distances[1, :, None] * np.column_stack([np.cos(angles[1]),
                                                              np.sin(angles[1])])
        assert np.all(gdop_uncertainty(a, b, center) > threshold)
    # The boundary case: both exactly at R and perpendicular gives exactly U*.
    assert gdop_uncertainty([radius, 0.0], [0.0, radius], [0.0, 0.0]) == pytest.approx(threshold)
    # Feasible in this package is U <= U*·(1 + 1e-12): then a camera of OPT lies within
    # R·√(1 + 1e-12) of each center, and those closed disks are pairwise disjoint, so
    # OPT >= |C|.
    far = radius * math.sqrt(1.0 + 1e-12) * (1.0 + 1e-15)
    assert gdop_uncertainty([far, 0.0], [0.0, far], [0.0, 0.0]) > threshold * (1.0 + 1e-12)
    between = _pairwise_distances(centers, centers)
    np.fill_diagonal(between, np.inf)
    assert between.min() > 2.0 * radius * math.sqrt(1.0 + 1e-12)


# ---------------------------------------------------------------------------------------------
# Bad input

# A numpy complex number had been taken (float() dropped its imaginary part, with a warning).
@pytest.mark.parametrize('threshold', [0.0, -1.0, math.nan, math.inf, True, '4', None,
                                       np.complex128(4.0), np.bool_(True)])
def test_bad_threshold(threshold):
    with pytest.raises(InvalidRequestError, match='max_uncertainty'):
        constant_factor_placement([[0.0, 0.0]], threshold)


@pytest.mark.parametrize('targets', [[], np.zeros((0, 2)), [[0.0, 0.0, 1.0]], [1.0, 2.0],
                                     [[0.0, math.nan]], [[math.inf, 0.0]], [['a', 'b']],
                                     np.zeros((2, 2, 2))])
def test_bad_targets(targets):
    with pytest.raises(InvalidRequestError, match='targets'):
        constant_factor_placement(targets, 1.0)
    with pytest.raises(InvalidRequestError, match='targets'):
        select_centers(targets, 1.0)


@pytest.mark.parametrize('k', [0, 8, -1, 1.5, True, '3'])
def test_bad_cover_disks(k):
    with pytest.raises(InvalidRequestError, match='cover_disks'):
        constant_factor_placement([[0.0, 0.0]], 1.0, k)


@pytest.mark.parametrize('margin', [-0.1, math.nan, math.inf])
def test_bad_margin(margin):
    with pytest.raises(InvalidRequestError, match='margin_m'):
        constant_factor_placement([[0.0, 0.0]], 1.0, margin_m=margin)


def test_bad_radius_and_centers():
    with pytest.raises(InvalidRequestError, match='radius_m'):
        select_centers([[0.0, 0.0]], 0.0)
    with pytest.raises(InvalidRequestError, match='radius_m'):
        select_centers([[0.0, 0.0]], 1e-200)
    with pytest.raises(InvalidRequestError, match='not closer than 2R'):
        place_sensors([[0.0, 0.0], [10.0, 0.0]], [[0.0, 0.0]], 2.0)
    with pytest.raises(InvalidRequestError, match='centers'):
        place_sensors([[0.0, 0.0]], np.zeros((0, 2)), 2.0)
    assert issubclass(InvalidRequestError, ValueError)


def test_threshold_too_small_for_the_extent():
    with pytest.raises(TooLargeError, match='too small'):
        constant_factor_placement([[0.0, 0.0], [1e6, 0.0]], 1e-300)
