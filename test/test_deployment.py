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
Tests of the deployed network: ids, lookup, assign, localize, atomic save and load.

The workspace is a 10 m x 10 m room with a 2 m x 2 m pillar at (4..6, 4..6); the four
cameras sit near the corners, so every number below can be checked by hand.
"""

import json
import math
import os
import pickle
import re
import time

from hypothesis import given, settings
from hypothesis import strategies as st
import numpy as np
import pytest
from sensor_placement_ros.core.coverage import assign as core_assign, evaluate_placement
from sensor_placement_ros.core.deployment import Deployment, load_deployment
from sensor_placement_ros.core.errors import (
    DeploymentFileError, InconsistentBearingsError, InvalidRequestError, NotCoveredError,
    OutsideWorkspaceError, TriangulationError, UnknownSensorError)
from sensor_placement_ros.core.instance import make_instance
from sensor_placement_ros.core.triangulation import (
    bearing_rad, pair_covariance, triangulate, triangulate_pair)
import shapely

ROOM = [[0.0, 0.0], [10.0, 0.0], [10.0, 10.0], [0.0, 10.0]]
PILLAR = [[4.0, 4.0], [6.0, 4.0], [6.0, 6.0], [4.0, 6.0]]
CAMERAS = np.array([[1.0, 1.0], [9.0, 1.0], [9.0, 9.0], [1.0, 9.0]])


def make_deployment(stddev=0.01, model='gdop', max_uncertainty=200.0, **kwargs):
    """Return the four-camera deployment of the module docstring."""
    instance = make_instance(ROOM, [PILLAR], target_spacing_m=1.0, candidate_spacing_m=1.0,
                             model=model, max_uncertainty=max_uncertainty, **kwargs)
    return Deployment.from_placement(instance, CAMERAS, max_uncertainty=12.5,
                                     bearing_stddev_rad=stddev, frame_id='map', stamp_s=100.0,
                                     algorithm='greedy', status='feasible', lower_bound=3)


def bearings_to(position, indices):
    """Return the noiseless bearings [rad] from cameras ``indices`` to ``position``."""
    return bearing_rad(CAMERAS[list(indices)], np.asarray(position, float))


def test_from_placement_fields():
    deployment = make_deployment()
    assert deployment.ids == ['cam_00', 'cam_01', 'cam_02', 'cam_03']
    many = Deployment.from_placement(deployment.instance, np.tile(CAMERAS, (26, 1))[:101],
                                     1.0, 0.01)
    assert many.ids[9:11] == ['cam_09', 'cam_10'] and many.ids[-1] == 'cam_100'
    sensor = deployment.sensors[2]
    assert (sensor.x_m, sensor.y_m) == (9.0, 9.0)
    assert math.isnan(sensor.heading_rad)
    assert sensor.field_of_view_rad == pytest.approx(2.0 * math.pi)
    assert sensor.max_range_m == 0.0          # D* unlimited
    assert sensor.bearing_stddev_rad == 0.01
    assert deployment.model == 'gdop' and deployment.max_uncertainty == 12.5
    limited = make_deployment(model='constrained', max_uncertainty=0.0, min_angle_rad=0.3,
                              max_distance_m=7.0)
    assert limited.sensors[0].max_range_m == 7.0


@pytest.mark.parametrize('max_range, message', [
    (3.0, "cam_01 has max_range 3 m but the network's max_distance is 7 m"),
    (0.0, "cam_01 has max_range 0 m but the network's max_distance is 7 m"),
    (-1.0, 'the max_range of cam_01 must be a finite number >= 0 m'),
    (math.nan, 'the max_range of cam_01 must be a finite number >= 0 m'),
])
def test_a_camera_range_other_than_the_networks_is_refused(max_range, message):
    # assign limits pairs by the network's D* alone: a file edited to give a camera a
    # shorter max_range had that range published while assign handed the camera out for
    # points 7 m away.
    data = make_deployment(model='constrained', max_uncertainty=0.0,
                           max_distance_m=7.0).to_dict()
    assert [s['max_range'] for s in data['sensors']] == [7.0] * 4
    Deployment.from_dict(data)
    data['sensors'][1]['max_range'] = max_range
    with pytest.raises(InvalidRequestError, match=message):
        Deployment.from_dict(data)
    unlimited = make_deployment().to_dict()
    unlimited['sensors'][0]['max_range'] = 7.0
    with pytest.raises(InvalidRequestError,
                       match="cam_00 has max_range 7 m but the network's max_distance is 0 m"):
        Deployment.from_dict(unlimited)


def test_network_id_names_the_sensors_and_frame_not_the_stamp_or_the_plan():
    deployment = make_deployment()
    assert len(deployment.network_id) == 16 and int(deployment.network_id, 16) >= 0
    instance = make_instance(ROOM, [PILLAR], target_spacing_m=2.0, candidate_spacing_m=2.0,
                             model='gdop', max_uncertainty=300.0)
    # The same cameras deployed again later (or by another algorithm): the same network.
    again = Deployment.from_placement(instance, CAMERAS,
                                      max_uncertainty=99.0, bearing_stddev_rad=0.01,
                                      frame_id='map', stamp_s=5000.0, algorithm='exact')
    assert again.network_id == deployment.network_id
    # Reloaded from its file: the same.
    assert Deployment.from_dict(deployment.to_dict()).network_id == deployment.network_id
    # One camera 1 cm away, another frame, or other noise: another network.
    moved = CAMERAS.copy()
    moved[2, 0] += 0.01
    others = [Deployment.from_placement(instance, moved, 12.5, 0.01),
              Deployment.from_placement(instance, CAMERAS, 12.5, 0.01,
                                        frame_id='floor2'),
              Deployment.from_placement(instance, CAMERAS, 12.5, 0.02)]
    assert len({d.network_id for d in others} | {deployment.network_id}) == 4


def test_surveyed_ids_are_kept_and_checked():
    instance = make_deployment().instance
    names = ['north_east', 'door', 'cam_07', 'x' * 64]
    surveyed = Deployment.from_placement(instance, CAMERAS, 12.5, 0.01, ids=names)
    assert surveyed.ids == names
    assert surveyed.lookup(['door', 'cam_07']).tolist() == [1, 2]
    assert Deployment.from_dict(surveyed.to_dict()).ids == names
    # Another naming of the same cameras is another network (robots address them by id).
    assert surveyed.network_id != make_deployment().network_id
    for bad, reason in [(['a', 'b', 'c'], '3 ids for 4 sensors'),
                        (['a', 'b', 'c', ''], 'not a non-empty string'),
                        (['a', 'b', 'c', 'with space'], 'white space'),
                        (['a', 'b', 'c', 'x' * 65], 'longer than 64'),
                        (['a', 'b', 'c', 'a'], 'must be unique'),
                        # Its camera frame would have been a's ('/a' loses its '/'): two
                        # transforms for one child frame on /tf_static.
                        (['a', 'b', 'c', '/a'], 'starts with "/".*use \'a\'')]:
        with pytest.raises(InvalidRequestError, match=reason):
            Deployment.from_placement(instance, CAMERAS, 12.5, 0.01, ids=bad)


def test_a_file_with_a_bad_frame_or_id_is_refused_when_loaded(tmp_path):
    # Files written before the tf2 and id rules, or edited: refused with the reason, since
    # get_assignment would hand out an id that localize refuses.
    data = make_deployment().to_dict()
    for field, value, reason in [('frame_id', '/map', 'starts with "/"'),
                                 ('frame_id', 'my map', 'white space'),
                                 ('frame_id', 'ma\x01p', 'control character')]:
        with pytest.raises(InvalidRequestError, match=reason):
            Deployment.from_dict({**data, field: value})
    for bad_id, reason in [('', 'not a non-empty string'), ('a b', 'white space'),
                           ('cam\x7f1', 'control character'), ('/cam_00', 'starts with "/"')]:
        sensors = [dict(row) for row in data['sensors']]
        sensors[1]['id'] = bad_id
        with pytest.raises(InvalidRequestError, match=reason):
            Deployment.from_dict({**data, 'sensors': sensors})


def test_lookup_unknown_and_duplicate_ids():
    deployment = make_deployment()
    assert deployment.lookup(['cam_03', 'cam_00']).tolist() == [3, 0]
    with pytest.raises(UnknownSensorError, match="'cam_09'"):
        deployment.lookup(['cam_00', 'cam_09'])
    with pytest.raises(InvalidRequestError, match='twice'):
        deployment.lookup(['cam_01', 'cam_01'])
    with pytest.raises(InvalidRequestError):
        deployment.lookup([''])


def test_assign_matches_core_and_hand_values():
    deployment = make_deployment()
    # At (5, 3.5) (just below the pillar) cameras 0 and 1 see it: d^2 = 16 + 6.25 = 22.25
    # each and |cross((-4, -2.5), (4, -2.5))| = 20, so U = d_a^2 d_b^2 / |cross| = 24.753 m^2.
    # Cameras 2 and 3 are hidden by the pillar (their rays cross x = 4 at y = 4.875), so
    # (0, 1) is the only valid pair.
    ids, value = deployment.assign([5.0, 3.5])
    assert ids == ['cam_00', 'cam_01']
    assert value == pytest.approx(22.25 ** 2 / 20.0)
    rng = np.random.default_rng(3)
    points = rng.uniform(0.0, 10.0, size=(40, 2))
    points = points[deployment.workspace.contains(points)]
    for point in points:
        pair, u_core = core_assign(deployment.instance, CAMERAS, point)
        if pair is None:
            with pytest.raises(NotCoveredError):
                deployment.assign(point)
            continue
        ids, value = deployment.assign(point)
        assert ids == sorted(deployment.ids[k] for k in pair)
        assert value == pytest.approx(u_core)


def test_assign_errors():
    deployment = make_deployment(max_uncertainty=20.0)
    with pytest.raises(OutsideWorkspaceError):
        deployment.assign([5.0, 5.0])          # inside the pillar
    with pytest.raises(OutsideWorkspaceError):
        deployment.assign([11.0, 5.0])
    with pytest.raises(InvalidRequestError):
        deployment.assign([math.nan, 1.0])
    with pytest.raises(InvalidRequestError):
        deployment.assign([1.0, 2.0, 3.0])
    # (5, 3.5) has only the pair (0, 1) with U = 24.75 > U* = 20: not covered.
    with pytest.raises(NotCoveredError):
        deployment.assign([5.0, 3.5])


def test_localize_two_noiseless_bearings_recovers_the_position():
    deployment = make_deployment(stddev=0.02)
    target = np.array([2.0, 6.5])
    result = deployment.localize(['cam_00', 'cam_03'], bearings_to(target, [0, 3]))
    np.testing.assert_allclose(result.fix.position, target, atol=1e-12)
    expected = pair_covariance(CAMERAS[0], CAMERAS[3], target, 0.02, 0.02)
    np.testing.assert_allclose(result.fix.covariance, expected, rtol=1e-9)
    assert result.used_ids == ['cam_00', 'cam_03']
    # U = d_a d_b / |sin|: d_a = sqrt(1 + 5.5^2), d_b = sqrt(1 + 2.5^2), cross = 1*2.5 + 1*5.5.
    d_a, d_b = math.hypot(1.0, 5.5), math.hypot(1.0, 2.5)
    sin = 8.0 / (d_a * d_b)
    assert result.uncertainty == pytest.approx(d_a * d_b / sin)
    # sqrt(det Sigma) = sigma^2 U (the triangulation module's identity).
    assert math.sqrt(np.linalg.det(result.fix.covariance)) == pytest.approx(
        0.02 ** 2 * result.uncertainty)


def test_localize_request_stddevs_override_the_sensors():
    deployment = make_deployment(stddev=0.02)
    target = np.array([2.0, 6.5])
    result = deployment.localize(['cam_00', 'cam_03'], bearings_to(target, [0, 3]),
                                 [0.001, 0.004])
    expected = pair_covariance(CAMERAS[0], CAMERAS[3], target, 0.001, 0.004)
    np.testing.assert_allclose(result.fix.covariance, expected, rtol=1e-9)


def test_localize_noisy_bearings_match_the_core():
    deployment = make_deployment(stddev=0.01)
    target = np.array([7.5, 2.5])
    rng = np.random.default_rng(11)
    bearings = bearings_to(target, [0, 1, 2]) + rng.normal(0.0, 0.01, 3)
    result = deployment.localize(['cam_00', 'cam_01', 'cam_02'], bearings)
    reference = triangulate(CAMERAS[:3], bearings, np.full(3, 0.01))
    np.testing.assert_allclose(result.fix.position, reference.position, atol=1e-12)
    np.testing.assert_allclose(result.fix.covariance, reference.covariance, rtol=1e-9)
    assert result.mode == 'all' and result.used_ids == ['cam_00', 'cam_01', 'cam_02']
    assert result.all_fix is result.fix
    # The best pair at (7.5, 2.5): every pair of {0, 1, 2} is checked by hand through the model.
    position = reference.position
    values = {}
    for a, b in ((0, 1), (0, 2), (1, 2)):
        u = np.linalg.norm(CAMERAS[a] - position) * np.linalg.norm(CAMERAS[b] - position)
        to_a, to_b = CAMERAS[a] - position, CAMERAS[b] - position
        values[(a, b)] = u / (abs(to_a[0] * to_b[1] - to_a[1] * to_b[0]) / u)
    best = min(values, key=values.get)
    assert result.pair_ids == [f'cam_0{best[0]}', f'cam_0{best[1]}']
    assert result.uncertainty == pytest.approx(values[best])
    pair_reference = triangulate_pair(CAMERAS[best[0]], bearings[best[0]], CAMERAS[best[1]],
                                      bearings[best[1]], 0.01, 0.01)
    np.testing.assert_allclose(result.pair_fix.position, pair_reference.position)
    # The all-bearing covariance is never larger than the pair's (more information).
    assert np.linalg.det(result.fix.covariance) <= np.linalg.det(pair_reference.covariance)
    paired = deployment.localize(['cam_00', 'cam_01', 'cam_02'], bearings, mode='best_pair')
    assert paired.used_ids == result.pair_ids
    np.testing.assert_allclose(paired.fix.position, pair_reference.position)


def test_all_mode_reports_the_u_of_the_best_valid_pair_not_of_an_invalid_one():
    # At (2, 2) with the window [60 deg, 120 deg]: cam_00 and cam_01 meet at 126.9 deg
    # (cos = -0.6, U = 10 / 0.8 = 12.5), cam_00 and cam_03 likewise; only cam_01 and cam_03
    # (106.3 deg: cross 48, |a| |b| = 50) are valid, U = 50 / 0.96.
    deployment = make_deployment(model='constrained', max_uncertainty=None,
                                 min_angle_rad=math.pi / 3.0)
    ids = ['cam_00', 'cam_01', 'cam_03']
    result = deployment.localize(ids, bearings_to([2.0, 2.0], [0, 1, 3]))
    np.testing.assert_allclose(result.fix.position, [2.0, 2.0], atol=1e-9)
    assert result.pair_ids == ['cam_01', 'cam_03']
    assert result.uncertainty == pytest.approx(50.0 / 0.96)
    assert deployment.pair_uncertainty(np.array([0, 1]), result.fix.position) == \
        pytest.approx(12.5)       # what was reported before


def test_localize_rejects_bad_requests():
    deployment = make_deployment()
    good = bearings_to([2.0, 6.5], [0, 3])
    with pytest.raises(InvalidRequestError, match='bearings'):
        deployment.localize(['cam_00', 'cam_03'], good[:1])
    with pytest.raises(InvalidRequestError, match='at least 2'):
        deployment.localize(['cam_00'], good[:1])
    with pytest.raises(InvalidRequestError, match='stddevs'):
        deployment.localize(['cam_00', 'cam_03'], good, [0.01])
    with pytest.raises(InvalidRequestError):
        deployment.localize(['cam_00', 'cam_03'], [good[0], math.nan])
    with pytest.raises(InvalidRequestError):
        deployment.localize(['cam_00', 'cam_03'], good, [0.01, -1.0])
    with pytest.raises(InvalidRequestError, match='twice'):
        deployment.localize(['cam_00', 'cam_00'], good)
    with pytest.raises(UnknownSensorError):
        deployment.localize(['cam_00', 'cam_42'], good)
    with pytest.raises(InvalidRequestError, match='mode'):
        deployment.localize(['cam_00', 'cam_03'], good, mode='median')
    # Parallel rays: both cameras look along +x.
    with pytest.raises(TriangulationError):
        deployment.localize(['cam_00', 'cam_03'], [0.0, 0.0])


def test_localize_refuses_bearings_of_no_useful_precision_and_wraps_whole_turns():
    # As a double, 1e300 rad is exactly -2.18 rad modulo 2 pi: the two-bearing path took it
    # so and answered a fix, the N-ray path lost it in its residuals and refused the same
    # rays as "behind camera cam_02" (residual 2.418 rad).  No double that large is a
    # measured angle.
    deployment = make_deployment()
    direction = math.atan2(math.sin(1e300), math.cos(1e300))
    point = CAMERAS[2] + 3.0 * np.array([math.cos(direction), math.sin(direction)])
    for cameras in ([2, 1], [2, 1, 3]):
        ids = [f'cam_0{k}' for k in cameras]
        bearings = bearings_to(point, cameras)
        for bad in (1e300, -1e17, 1e6 + 1.0):
            bearings[0] = bad
            with pytest.raises(InvalidRequestError,
                               match=r'of cam_02 is beyond \+-1e\+06 rad.*modulo 2\*pi'):
                deployment.localize(ids, bearings)
        # Below the bound whole turns change nothing.
        turns = np.array([150_000, -3, 7][:len(ids)])
        bearings = bearings_to(point, cameras) + 2.0 * math.pi * turns
        np.testing.assert_allclose(deployment.localize(ids, bearings).fix.position, point,
                                   atol=1e-8)


@pytest.mark.parametrize('count', [2, 3])
def test_localize_refuses_non_numbers_with_a_request_error(count):
    # A string bearing or a scalar stddev had escaped as ValueError / TypeError.
    deployment = make_deployment()
    cameras = [0, 1, 3][:count]
    ids = [f'cam_0{k}' for k in cameras]
    good = list(bearings_to([2.0, 2.0], cameras))
    with pytest.raises(InvalidRequestError, match='bearings must be numbers'):
        deployment.localize(ids, ['north'] + good[1:])
    with pytest.raises(InvalidRequestError, match='bearings must be numbers'):
        deployment.localize(ids, ['north'] + good[1:], camera_frames=True)
    with pytest.raises(InvalidRequestError, match='bearing stddevs must be numbers'):
        deployment.localize(ids, good, ['wide'] * count)
    with pytest.raises(InvalidRequestError, match=f'1 bearing stddevs for {count} bearings'):
        deployment.localize(ids, good, 0.01)
    with pytest.raises(InvalidRequestError, match='sensor ids must be a list'):
        deployment.localize(7, good)


@pytest.mark.parametrize('stddev', [1e200, 1e-200, 4.0])
@pytest.mark.parametrize('count', [2, 3])
def test_localize_refuses_stddevs_outside_the_parameters_range_naming_the_camera(stddev, count):
    # 1e200 had overflowed (RESULT_INTERNAL_ERROR), 1e-200 had given a zero covariance.
    deployment = make_deployment()
    cameras = [0, 1, 3][:count]
    ids = [f'cam_0{k}' for k in cameras]
    stddevs = [0.01] * (count - 1) + [stddev]
    with pytest.raises(InvalidRequestError,
                       match=rf'bearing stddev of {ids[-1]} must be in \[1e-09, pi\] rad'):
        deployment.localize(ids, bearings_to([2.0, 2.0], cameras), stddevs)


def test_localize_refuses_bearings_that_disagree_beyond_their_noise():
    deployment = make_deployment(stddev=0.01)
    # (2, 5) is seen by all four cameras; cam_02's bearing is off by 10 sigma (the fix
    # without the test is 0.33 m off, 6 sigma (Mahalanobis), and is accepted).
    bearings = bearings_to([2.0, 5.0], [0, 1, 2, 3])
    bearings[2] += 0.1
    ids = ['cam_00', 'cam_01', 'cam_02', 'cam_03']
    for mode in ('all', 'best_pair'):
        with pytest.raises(InconsistentBearingsError,
                           match=r'2 degree\(s\) of freedom.*most suspect is cam_02'):
            deployment.localize(ids, bearings, mode=mode)
    # With three bearings (one degree of freedom) no one bearing can be blamed.
    with pytest.raises(InconsistentBearingsError,
                       match='cannot tell which one is wrong: .* of cam_00, cam_01, cam_02'):
        deployment.localize(ids[:3], bearings[:3])
    # The test is the node's consistency_p_value; 0 switches it off.
    assert deployment.localize(ids, bearings, consistency_p=0.0).mode == 'all'
    # Bearings that agree within their noise pass (chi2 of a few for 2 dof).
    noisy = bearings_to([2.0, 5.0], [0, 1, 2, 3]) + np.array([0.01, -0.01, 0.005, -0.01])
    result = deployment.localize(ids, noisy)
    assert 0.0 < result.fix.chi2 < 13.82         # the 0.001 quantile of chi2(2)


def open_room_network(cameras):
    """Return a gdop network of ``cameras`` in the room without its pillar (sigma 0.01 rad)."""
    instance = make_instance(ROOM, [], target_spacing_m=1.0, candidate_spacing_m=1.0,
                             model='gdop', max_uncertainty=200.0)
    return Deployment.from_placement(instance, cameras, max_uncertainty=200.0,
                                     bearing_stddev_rad=0.01)


def test_a_bearing_far_enough_off_to_spoil_the_best_pair_is_still_refused_as_inconsistent():
    # cam_03's bearing to (2, 7) is 0.3 rad off: the best pair meets behind cam_02, which had
    # been answered as a degenerate geometry (TriangulationError) instead of naming cam_03.
    cameras = np.array([[6.0, 4.0], [6.0, 1.0], [4.0, 6.0], [8.0, 4.0]])
    deployment = open_room_network(cameras)
    bearings = bearing_rad(cameras, np.array([2.0, 7.0]))
    bearings[3] += 0.3
    for mode in ('all', 'best_pair'):
        with pytest.raises(InconsistentBearingsError,
                           match=r'2 degree\(s\) of freedom.*most suspect is cam_03'):
            deployment.localize(deployment.ids, bearings, mode=mode)


def test_a_bearing_that_draws_the_fix_onto_a_camera_is_named_by_the_fix_of_the_others():
    # cam_03's bearing to (8, 2) is 0.3 rad off: the least-squares estimate of all four runs
    # onto cam_00 at (9, 0), from every start, which had been answered as a degenerate
    # geometry (the estimate, or with numpy 1.26's rounding an iterate, within 1e-6 m).  The
    # other three fix (8, 2) exactly, from where cam_03 is 17.7 sigma off.
    cameras = np.array([[9.0, 0.0], [7.0, 5.0], [1.0, 7.0], [9.0, 8.0]])
    deployment = open_room_network(cameras)
    bearings = bearing_rad(cameras, np.array([8.0, 2.0]))
    bearings[3] += 0.3
    with pytest.raises(TriangulationError, match=r'within min_range_m=1e-06 of camera\(s\) '
                                                 r'cam_00'):
        triangulate(cameras, bearings, 0.01, names=deployment.ids)
    for mode in ('all', 'best_pair'):
        with pytest.raises(InconsistentBearingsError,
                           match=r'least-squares fix failed \(the .* is within .* of '
                                 r'camera\(s\) cam_00\), and without cam_03 the '
                                 r'others fix \(8.000, 2.000\), from where its bearing is 0.3 '
                                 r'rad off \(17.7 sigma, p = .* < 0.001\): check its bearing'):
            deployment.localize(deployment.ids, bearings, mode=mode)
    # Three of them (cam_00, cam_01, cam_03): the test still refuses, and blames none.
    with pytest.raises(InconsistentBearingsError, match='three bearings cannot tell'):
        deployment.localize(['cam_00', 'cam_01', 'cam_03'], bearings[[0, 1, 3]])
    # With the test off the failed fix is answered as before.
    with pytest.raises(TriangulationError, match='cam_00'):
        deployment.localize(deployment.ids, bearings, consistency_p=0.0)


@pytest.mark.parametrize('keyword, value', [
    ('tolerance_sigma', math.nan), ('tolerance_sigma', -1.0), ('tolerance_sigma', math.inf),
    ('tolerance_sigma', True), ('tolerance_sigma', '3'), ('consistency_p', math.nan),
    ('consistency_p', -0.1), ('consistency_p', 1.0), ('consistency_p', None)])
def test_localize_refuses_a_tolerance_or_test_level_that_is_no_such_number(keyword, value):
    # A NaN tolerance had switched the field-of-view and free-space tolerances off (every
    # comparison with NaN is false) and a NaN level the consistency test (reported by the
    # deployment review); a negative tolerance counted as 0.
    deployment = make_deployment()
    with pytest.raises(InvalidRequestError, match=rf'^{keyword} must be '):
        deployment.localize(['cam_00', 'cam_01', 'cam_03'],
                            bearings_to([2.0, 2.0], [0, 1, 3]), **{keyword: value})
    assert deployment.localize(['cam_00', 'cam_01', 'cam_03'],
                               bearings_to([2.0, 2.0], [0, 1, 3]),
                               tolerance_sigma=0, consistency_p=0).mode == 'all'


def test_assign_ties_as_the_checker_where_the_gdop_of_a_pair_underflows():
    # cam_00 stands 2.2e-308 m above the corner (0, 0): every pair with it has a gdop U that
    # rounds to 0, a tie the checker (fa2e72b) and assign give to the smaller pair, (0, 1).
    # cam_01 is the farthest of 18 sensors; assign tried the 16 nearest, and their best, U 0,
    # lay below the bound d_min d_17 = 6e-308 on the pairs left out: it answered (0, 2).
    instance = make_instance([[0.0, 0.0], [4.0, 0.0], [4.0, 3.0], [0.0, 3.0]],
                             target_spacing_m=1.0, candidate_spacing_m=1.0, max_uncertainty=1.0)
    angles = np.linspace(0.05, 1.4, 16)
    sensors = np.vstack([[[0.0, 2.2250738585072014e-308], [2.0, 2.0]],
                         np.column_stack([np.cos(angles), np.sin(angles)])])
    deployment = Deployment.from_placement(instance, sensors, 1.0, 0.01)
    assert deployment.assign([0.0, 0.0]) == (['cam_00', 'cam_01'], 0.0)
    assert evaluate_placement(instance, sensors, [[0.0, 0.0]]).best_pair.tolist() == [[0, 1]]


def test_best_pair_mode_never_returns_the_all_bearing_fix():
    # Noiseless bearings to a point just inside the pillar: no pair sees the estimate itself,
    # but within 3 sigma of the fix (sigma of about 0.1 m) a pair does; that pair's fix is
    # the answer (it had been the all-bearing fix, reported as mode 'all').
    deployment = make_deployment(stddev=0.03)
    ids = ['cam_00', 'cam_01', 'cam_03']
    point = [4.01, 4.01]
    result = deployment.localize(ids, bearings_to(point, [0, 1, 3]), mode='best_pair')
    assert result.mode == 'best_pair' and len(result.used_ids) == 2
    assert result.fix is result.pair_fix
    # Deep inside the pillar no pair sees it even within the tolerance: refused.
    with pytest.raises(OutsideWorkspaceError, match='no pair of cam_00, cam_01, cam_03'):
        make_deployment(stddev=0.001).localize(ids, bearings_to([5.0, 5.0], [0, 1, 3]),
                                               mode='best_pair')


def test_localize_messages_name_the_cameras_not_their_positions_in_the_request():
    deployment = make_deployment()
    bearings = bearings_to([2.0, 2.0], [3, 0])
    bearings[0] += math.pi                              # cam_03 looks away from the robot
    with pytest.raises(TriangulationError, match='behind camera cam_03'):
        deployment.localize(['cam_03', 'cam_00'], bearings)
    three = bearings_to([2.0, 2.0], [0, 1, 3])
    three[2] += math.pi
    with pytest.raises(TriangulationError, match=r'behind camera\(s\) cam_03'):
        deployment.localize(['cam_00', 'cam_01', 'cam_03'], three, consistency_p=0.0)
    # With the consistency test on, the fix of the other two contradicts cam_03's bearing.
    with pytest.raises(InconsistentBearingsError,
                       match=r'failed \(the seed intersection lies behind camera\(s\) cam_03 .*'
                             r'without cam_03 the others fix \(2.000, 2.000\), from where its '
                             r'bearing is 3.142 rad off'):
        deployment.localize(['cam_00', 'cam_01', 'cam_03'], three)
    with pytest.raises(InvalidRequestError, match=r'got \(nan, 3.0\)'):
        deployment.assign([math.nan, 3.0])


def test_localize_outside_workspace_or_hidden():
    deployment = make_deployment(stddev=0.001)
    # Rays that meet at (12, 5), outside the room.
    outside = np.array([12.0, 5.0])
    with pytest.raises(OutsideWorkspaceError, match='outside'):
        deployment.localize(['cam_01', 'cam_02'], bearings_to(outside, [1, 2]))
    # Rays that meet inside the pillar.
    with pytest.raises(OutsideWorkspaceError):
        deployment.localize(['cam_00', 'cam_01'], bearings_to([5.0, 4.5], [0, 1]))
    # (5, 7) is in free space above the pillar but hidden from camera 0 at (1, 1)? The segment
    # (1,1)-(5,7) passes x = 4..5 at y = 5.5..7 — above the pillar's top only after y = 6,
    # at x = 4 it is at y = 5.5, inside the pillar: hidden.
    with pytest.raises(OutsideWorkspaceError, match='not visible from cam_00'):
        deployment.localize(['cam_00', 'cam_03'], bearings_to([5.0, 7.0], [0, 3]))


def test_localize_tolerates_noise_just_outside_a_wall():
    deployment = make_deployment(stddev=0.01)
    # A fix 1 cm outside the wall x = 0 is within 3 sigma of a fix with sigma ~ 0.1 m
    # (d ~ 4.1 m, |sin| = 8/17, 0.01 rad).
    point = np.array([-0.01, 5.0])
    result = deployment.localize(['cam_00', 'cam_03'], bearings_to(point, [0, 3]))
    np.testing.assert_allclose(result.fix.position, point, atol=1e-9)
    with pytest.raises(OutsideWorkspaceError, match='outside'):
        deployment.localize(['cam_00', 'cam_03'], bearings_to(point, [0, 3]),
                            tolerance_sigma=0.0)


@settings(max_examples=40, deadline=None)
@given(st.floats(0.2, 9.8), st.floats(0.2, 9.8))
def test_noiseless_localize_recovers_any_visible_point(x, y):
    deployment = make_deployment()
    point = np.array([x, y])
    if not deployment.workspace.contains(point)[0]:
        with pytest.raises((OutsideWorkspaceError, NotCoveredError)):
            deployment.assign(point)
        return
    try:
        ids, _ = deployment.assign(point)
    except NotCoveredError:
        return
    indices = deployment.lookup(ids)
    try:
        result = deployment.localize(ids, bearings_to(point, indices))
    except TriangulationError:
        # Only a pair seen at less than the triangulation's 0.57 degree may fail.
        to_a, to_b = CAMERAS[indices[0]] - point, CAMERAS[indices[1]] - point
        sine = abs(to_a[0] * to_b[1] - to_a[1] * to_b[0]) / (
            np.linalg.norm(to_a) * np.linalg.norm(to_b))
        assert sine < math.sin(1e-2)
        return
    np.testing.assert_allclose(result.fix.position, point, atol=1e-9)


def test_save_load_round_trip(tmp_path):
    deployment = make_deployment()
    path = tmp_path / 'sub' / 'deployment.json'
    deployment.save(path)
    loaded = load_deployment(path)
    assert loaded == deployment
    assert loaded.to_dict() == deployment.to_dict()
    assert math.isnan(loaded.sensors[0].heading_rad)
    assert loaded.source == str(path) and loaded.load_warning == ''
    assert (tmp_path / 'sub' / 'deployment.json.bak').read_bytes() == path.read_bytes()
    assert sorted(os.listdir(tmp_path / 'sub')) == ['deployment.json', 'deployment.json.bak']
    document = json.loads(path.read_text())
    assert document['format'] == 'sensor_placement_ros.deployment'
    assert document['version'] == 1
    assert len(document['sha256']) == 64
    assert loaded.assign([5.0, 3.5]) == deployment.assign([5.0, 3.5])


def test_pickle_round_trip_serves_the_same_answers():
    # The node's solver process builds deployments and sends them pickled.
    deployment = make_deployment()
    deployment.uncertainty_map(400)
    copy = pickle.loads(pickle.dumps(deployment))
    assert copy.to_dict() == deployment.to_dict()    # (== fails on the NaN headings)
    assert copy._geometry_lock is not deployment._geometry_lock
    assert shapely.is_prepared(copy.workspace.free_space)
    assert shapely.is_prepared(copy.instance.workspace.free_space)
    assert copy.assign([5.0, 3.5]) == deployment.assign([5.0, 3.5])
    bearings = bearings_to([2.5, 7.5], [0, 3])
    fix = copy.localize(['cam_00', 'cam_03'], bearings).fix
    np.testing.assert_allclose(fix.position, [2.5, 7.5], atol=1e-9)
    spacing, points, values = copy.uncertainty_map(400)     # the cached map came along
    assert spacing == deployment.uncertainty_map(400)[0]
    np.testing.assert_array_equal(points, deployment.uncertainty_map(400)[1])
    np.testing.assert_array_equal(values, deployment.uncertainty_map(400)[2])


def test_save_of_given_file_bytes_writes_exactly_them(tmp_path):
    deployment = make_deployment()
    data = deployment.file_bytes()
    path = tmp_path / 'deployment.json'
    assert deployment.save(path, data) is None
    assert path.read_bytes() == data == (tmp_path / 'deployment.json.bak').read_bytes()
    assert load_deployment(path) == deployment
    broken = make_deployment()
    broken.max_uncertainty = 1.0
    broken.stamp_s = math.nan             # not JSON: refused before anything is written
    with pytest.raises(DeploymentFileError, match='cannot be serialised'):
        broken.file_bytes()


def test_missing_file_is_no_deployment(tmp_path):
    assert load_deployment(tmp_path / 'none.json') is None


def test_truncated_file_falls_back_to_the_backup(tmp_path):
    path = tmp_path / 'deployment.json'
    make_deployment().save(path)
    data = path.read_bytes()
    path.write_bytes(data[: len(data) // 2])
    loaded = load_deployment(path)
    assert loaded == make_deployment()
    assert 'not valid JSON' in loaded.load_warning and '.bak' in loaded.load_warning
    with pytest.raises(DeploymentFileError, match='not valid JSON'):
        load_deployment(path, fallback=False)


@pytest.mark.parametrize('kind', ['fifo', 'device', 'loop', 'dangling', 'directory'])
def test_a_deployment_path_that_is_no_regular_file_falls_back_to_the_backup(tmp_path, kind):
    # A FIFO had blocked the node's start-up for ever, /dev/zero (size 0) had been read until
    # the memory ran out, and a symlink loop or a dangling link had counted as no file at
    # all, the good backup ignored and nothing logged.
    path = tmp_path / 'deployment.json'
    make_deployment().save(path)
    path.unlink()
    if kind == 'fifo':
        os.mkfifo(path)
    elif kind == 'device':
        os.symlink('/dev/zero', path)
    elif kind == 'loop':
        os.symlink(tmp_path / 'other.json', path)
        os.symlink(path, tmp_path / 'other.json')
    elif kind == 'dangling':
        os.symlink(tmp_path / 'nowhere.json', path)
    else:
        path.mkdir()
    loaded = load_deployment(path)
    assert loaded == make_deployment()
    assert str(path) in loaded.load_warning and 'using the last good copy' in loaded.load_warning
    with pytest.raises(DeploymentFileError, match=str(path)):
        load_deployment(path, fallback=False)


def test_a_file_that_grows_past_the_limit_while_read_is_refused(tmp_path, monkeypatch):
    from sensor_placement_ros.core import deployment as module
    path = tmp_path / 'deployment.json'
    make_deployment().save(path)
    monkeypatch.setattr(module, 'MAX_FILE_BYTES', 100)
    with pytest.raises(DeploymentFileError, match='more than the limit of 100'):
        load_deployment(path, fallback=False)


def test_a_frame_id_longer_than_256_characters_is_refused():
    # Every localize answer and camera transform carries the frame: a 1 MB frame had been
    # deployed and made every reply 1 MB long.
    full = make_deployment()
    with pytest.raises(InvalidRequestError, match='longer than 256 characters'):
        Deployment.from_placement(full.instance, CAMERAS, max_uncertainty=12.5,
                                  bearing_stddev_rad=0.01, frame_id='f' * 257)
    assert Deployment.from_placement(full.instance, CAMERAS, max_uncertainty=12.5,
                                     bearing_stddev_rad=0.01,
                                     frame_id='f' * 256).frame_id == 'f' * 256


def test_a_save_refused_just_before_its_commit_leaves_the_old_file(tmp_path):
    path = tmp_path / 'deployment.json'
    make_deployment().save(path)
    saved = path.read_bytes()
    other = make_deployment(stddev=0.02)

    def refuse():
        raise DeploymentFileError('not now')

    with pytest.raises(DeploymentFileError, match='not now'):
        other.save(path, before_commit=refuse)
    assert path.read_bytes() == saved
    assert sorted(p.name for p in tmp_path.iterdir()) == ['deployment.json',
                                                          'deployment.json.bak']


def test_stale_temporaries_of_a_cut_short_save_are_removed(tmp_path):
    from sensor_placement_ros.core.deployment import remove_stale_temporaries
    path = tmp_path / 'deployment.json'
    make_deployment().save(path)
    old = [tmp_path / '.deployment.json.a1a9md01.tmp', tmp_path / '.deployment.json.bak.x.tmp']
    young = tmp_path / '.deployment.json.now.tmp'
    other = tmp_path / '.other.json.a.tmp'
    for leftover in old + [young, other]:
        leftover.write_bytes(b'{')
    for leftover in old + [other]:
        os.utime(leftover, (time.time() - 3600, time.time() - 3600))
    assert remove_stale_temporaries(path) == sorted(old)
    assert young.exists() and other.exists() and load_deployment(path) == make_deployment()


def test_edited_file_fails_its_checksum(tmp_path):
    path = tmp_path / 'deployment.json'
    make_deployment().save(path)
    document = json.loads(path.read_text())
    document['deployment']['sensors'][0]['x'] = 1.5
    path.write_text(json.dumps(document))
    with pytest.raises(DeploymentFileError, match='checksum'):
        load_deployment(path, fallback=False)
    backup = tmp_path / 'deployment.json.bak'
    backup.write_text('{"format": "sensor_placement_ros.deployment", "version": 1}')
    with pytest.raises(DeploymentFileError, match='backup copy is unusable'):
        load_deployment(path)


def test_wrong_format_and_version(tmp_path):
    path = tmp_path / 'deployment.json'
    path.write_text('{"boundary": [[0, 0], [1, 0], [1, 1]]}')
    with pytest.raises(DeploymentFileError, match='not a sensor_placement_ros deployment'):
        load_deployment(path)
    make_deployment().save(path)
    document = json.loads(path.read_text())
    document['version'] = 99
    path.write_text(json.dumps(document))
    with pytest.raises(DeploymentFileError, match='version 99'):
        load_deployment(path, fallback=False)


def test_unwritable_path_raises_and_keeps_the_old_file(tmp_path):
    path = tmp_path / 'deployment.json'
    make_deployment().save(path)
    before = path.read_bytes()
    blocker = tmp_path / 'not_a_directory'
    blocker.write_text('x')
    with pytest.raises(DeploymentFileError, match='cannot write'):
        make_deployment(stddev=0.5).save(blocker / 'deployment.json')
    assert path.read_bytes() == before
    assert sorted(os.listdir(tmp_path)) == ['deployment.json', 'deployment.json.bak',
                                            'not_a_directory']


def test_constructor_validates():
    deployment = make_deployment()
    data = deployment.to_dict()
    data['sensors'] = data['sensors'][:1]
    with pytest.raises(InvalidRequestError, match='at least 2'):
        Deployment.from_dict(data)
    data = deployment.to_dict()
    data['sensors'][1]['id'] = 'cam_00'
    with pytest.raises(InvalidRequestError, match='unique'):
        Deployment.from_dict(data)
    data = deployment.to_dict()
    del data['model']
    with pytest.raises(InvalidRequestError, match='malformed'):
        Deployment.from_dict(data)


def test_open_plane_deployment_evaluates_sensors_outside_the_boundary():
    instance = make_instance(ROOM, (), target_spacing_m=2.0, candidate_spacing_m=2.0,
                             model='gdop', max_uncertainty=80.0)
    outside = np.array([[-2.0, -2.0], [12.0, -2.0], [5.0, 14.0]])
    deployment = Deployment.from_placement(instance, outside, 100.0, 0.01, open_plane=True)
    # Hand values of U = d_a d_b / |sin| at (5, 3): pair (0, 1) 78.23, (0, 2) = (1, 2) 116.3.
    ids, value = deployment.assign([5.0, 3.0])
    assert ids == ['cam_00', 'cam_01'] and value == pytest.approx(78.228571428571)
    # At (0.5, 9.5) the best pair (1, 2) has U = 103.5 m^2, above U* = 80 but below 6 U*,
    # so only a deployment served with the constant-factor guarantee covers it.
    with pytest.raises(NotCoveredError):
        deployment.assign([0.5, 9.5])
    relaxed = Deployment.from_placement(instance, outside, 100.0, 0.01, open_plane=True,
                                        uncertainty_factor=6.0)
    ids, value = relaxed.assign([0.5, 9.5])
    assert value == pytest.approx(103.5)
    assert load_round_trip(relaxed).instance.max_uncertainty == 480.0
    result = deployment.localize(['cam_00', 'cam_01'],
                                 bearing_rad(outside[:2], np.array([5.0, 3.0])))
    np.testing.assert_allclose(result.fix.position, [5.0, 3.0], atol=1e-9)


def load_round_trip(deployment):
    """Return the deployment rebuilt from its dict."""
    return Deployment.from_dict(deployment.to_dict())


def test_uncertainty_map_marks_hidden_points_uncovered():
    # Only the two bottom cameras (1, 1) and (9, 1): the band above the pillar is hidden
    # from both (the sight line from (1, 1) to (5, 7) crosses the pillar at x = 4, y = 5.5).
    full = make_deployment(max_uncertainty=1000.0)
    deployment = Deployment.from_placement(full.instance, CAMERAS[:2], max_uncertainty=1000.0,
                                           bearing_stddev_rad=0.01, frame_id='map')
    spacing, points, values = deployment.uncertainty_map(max_points=400)
    assert spacing == pytest.approx(math.sqrt(96.0 / 400.0))
    assert len(points) == len(values) > 300
    assert np.all(deployment.workspace.contains(points))
    shadow = np.hypot(points[:, 0] - 5.0, points[:, 1] - 7.0) < 0.5
    assert shadow.any() and np.all(np.isinf(values[shadow]))
    assert 0.3 < np.isfinite(values).mean() < 0.95
    # Every point, covered or not, agrees with assign.
    for point, value in zip(points, values):
        try:
            _, expected = deployment.assign(point)
        except NotCoveredError:
            expected = math.inf
        assert value == pytest.approx(expected)


def test_fast_assign_agrees_with_the_core_in_a_workspace_with_many_walls():
    # Three rooms separated by walls with doors (24 edges), 12 cameras on candidates.
    walls = [[[3.9, 0.0], [4.1, 0.0], [4.1, 4.0], [3.9, 4.0]],
             [[3.9, 5.0], [4.1, 5.0], [4.1, 10.0], [3.9, 10.0]],
             [[4.1, 5.9], [7.0, 5.9], [7.0, 6.1], [4.1, 6.1]],
             [[8.0, 5.9], [10.0, 5.9], [10.0, 6.1], [8.0, 6.1]],
             [[1.0, 7.0], [1.5, 7.0], [1.5, 7.5], [1.0, 7.5]]]
    instance = make_instance(ROOM, walls, target_spacing_m=1.0, candidate_spacing_m=1.0,
                             model='constrained', min_angle_rad=0.4, max_distance_m=6.0)
    rng = np.random.default_rng(21)
    cameras = instance.candidates[rng.choice(instance.num_candidates, 12, replace=False)]
    deployment = Deployment.from_placement(instance, cameras, 10.0, 0.01)
    points = rng.uniform(0.0, 10.0, size=(400, 2))
    points = np.vstack([points[deployment.workspace.contains(points)], cameras[:3],
                        [[4.0, 4.5], [7.5, 6.0], [0.0, 0.0]]])
    covered = 0
    for point in points:
        pair, value = core_assign(deployment.instance, cameras, point)
        if pair is None:
            with pytest.raises(NotCoveredError):
                deployment.assign(point)
            continue
        covered += 1
        ids, fast_value = deployment.assign(point)
        assert ids == sorted(deployment.ids[k] for k in pair), point
        assert fast_value == pytest.approx(value, rel=1e-12)
    assert covered > 100


def test_a_fix_grazing_a_wall_corner_is_accepted_within_tolerance():
    deployment = make_deployment(stddev=0.01)
    # The ray from cam_00 (1, 1) through the pillar's corner (6, 4) reaches (7.5, 4.9); 1 mm
    # to its left the segment from cam_00 clips the corner, so cam_00 does not see the point.
    normal = np.array([-3.0, 5.0]) / math.sqrt(34.0)
    point = np.array([7.5, 4.9]) + 0.001 * normal
    bearings = bearings_to(point, [0, 1])
    result = deployment.localize(['cam_00', 'cam_01'], bearings)
    np.testing.assert_allclose(result.fix.position, point, atol=1e-9)
    with pytest.raises(OutsideWorkspaceError, match='not visible from cam_00'):
        deployment.localize(['cam_00', 'cam_01'], bearings, tolerance_sigma=0.0)
    # 40 cm into the shadow is beyond 3 sigma (0.23 m here): refused.
    far = np.array([7.5, 4.9]) + 0.4 * normal
    with pytest.raises(OutsideWorkspaceError, match='not visible from cam_00'):
        deployment.localize(['cam_00', 'cam_01'], bearings_to(far, [0, 1]))


def test_request_sizes_and_long_ids_are_bounded():
    deployment = make_deployment()
    many = [f'cam_{k:02d}' for k in range(65)]
    with pytest.raises(InvalidRequestError, match='65 bearings are more than the 64'):
        deployment.localize(many, np.zeros(65))
    long_id = 'x' * 100_000
    with pytest.raises(UnknownSensorError) as raised:
        deployment.lookup(['cam_00', long_id])
    assert len(str(raised.value)) < 300 and "'xxx" in str(raised.value)


@pytest.mark.parametrize('model,threshold', [('gdop', 200.0), ('range', 3.0),
                                             ('constrained', 0.0)])
def test_two_ray_uncertainty_is_the_models_value_at_the_estimate(model, threshold):
    extra = {'min_angle_rad': 0.3} if model == 'constrained' else {}
    deployment = make_deployment(model=model, max_uncertainty=threshold, **extra)
    point = np.array([2.0, 6.5])
    result = deployment.localize(['cam_00', 'cam_03'], bearings_to(point, [0, 3]))
    d_a, d_b = math.hypot(1.0, 5.5), math.hypot(1.0, 2.5)
    sine = 8.0 / (d_a * d_b)
    expected = 1.0 / sine if model == 'range' else d_a * d_b / sine
    assert result.uncertainty == pytest.approx(expected, rel=1e-12)
    assert result.uncertainty == pytest.approx(
        deployment.pair_uncertainty(np.array([0, 3]), result.fix.position), rel=1e-12)


def test_the_uncertainty_map_follows_the_point_count_asked():
    # The cached map was returned whenever it had at most 4x the points asked: a later call
    # for a finer map (10,000 points after 400) got the 400-point one again.
    deployment = make_deployment()
    coarse_spacing, coarse_points, _ = deployment.uncertainty_map(400)
    fine_spacing, fine_points, fine_values = deployment.uncertainty_map(10_000)
    assert fine_spacing == pytest.approx(coarse_spacing / 5.0)
    assert len(fine_points) > 10 * len(coarse_points)
    assert len(fine_values) == len(fine_points)
    assert deployment.uncertainty_map(400)[0] == coarse_spacing     # and back


@pytest.mark.parametrize('field, value', [('id', None), ('id', 7), ('frame_id', None),
                                          ('frame_id', ['map'])])
def test_deployment_data_with_a_sensor_id_or_frame_that_is_no_string_is_refused(field, value):
    # "id": null became a sensor called 'None' (and 7 one called '7'), a null frame 'None'.
    data = make_deployment().to_dict()
    if field == 'id':
        data['sensors'][0]['id'] = value
    else:
        data['frame_id'] = value
    what = 'sensor id' if field == 'id' else 'frame_id'
    with pytest.raises(InvalidRequestError,
                       match=re.escape(f'{what} must be a string, got {value!r}')):
        Deployment.from_dict(data)
