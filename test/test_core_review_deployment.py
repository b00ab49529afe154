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
Tests from the core review of deployment files.

A deployment file rebuilds its model settings from the instance it holds; they are held to
the rules :func:`make_instance` applies, whatever wrote the file, and a file whose content
cannot be read as numbers is a DeploymentFileError like any other unusable file.
"""

import copy
import hashlib
import json
import math
import os
import time

from hypothesis import assume, given, settings
from hypothesis import strategies as st
import numpy as np
import pytest
from sensor_placement_ros.core.coverage import evaluate_placement
from sensor_placement_ros.core.deployment import (_canonical, Deployment, load_deployment,
                                                  remove_stale_temporaries)
from sensor_placement_ros.core.errors import DeploymentFileError, InvalidRequestError
from sensor_placement_ros.core.instance import make_instance

ROOM = [[0.0, 0.0], [10.0, 0.0], [10.0, 10.0], [0.0, 10.0]]
CAMERAS = np.array([[1.0, 1.0], [9.0, 1.0], [9.0, 9.0], [1.0, 9.0]])


def payload(model='gdop', max_uncertainty=200.0, **kwargs):
    """Return the to_dict payload of four corner cameras in the empty room."""
    instance = make_instance(ROOM, [], target_spacing_m=2.0, candidate_spacing_m=2.0,
                             model=model, max_uncertainty=max_uncertainty, **kwargs)
    return Deployment.from_placement(instance, CAMERAS, max_uncertainty=12.5,
                                     bearing_stddev_rad=0.01, stamp_s=1.0).to_dict()


def write_with_checksum(path, deployment_payload):
    """Write a deployment file around ``deployment_payload`` with its correct checksum."""
    body = _canonical(deployment_payload)
    document = {'format': 'sensor_placement_ros.deployment', 'version': 1,
                'sha256': hashlib.sha256(body).hexdigest(), 'deployment': deployment_payload}
    path.write_text(json.dumps(document))


@pytest.mark.parametrize('key, value, message', [
    ('min_angle', 2.0, 'min_angle'),                 # > pi/2: no pair is ever valid
    ('min_angle', -1.0, 'min_angle'),
    ('min_angle', True, 'min_angle'),                # a boolean is not 1 rad
    ('max_uncertainty', -5.0, 'max_uncertainty'),    # had been read as "no U*"
    ('max_uncertainty', 0.0, 'needs a positive finite max_uncertainty'),   # gdop needs U*
    ('max_uncertainty', 'x', 'max_uncertainty'),
    ('max_distance', -5.0, 'max_distance'),          # had been read as unlimited
    ('max_distance', [7.0], 'max_distance'),
])
def test_a_deployments_model_settings_are_held_to_the_instance_rules(key, value, message):
    data = payload()
    data['instance'][key] = value
    with pytest.raises(InvalidRequestError, match=message):
        Deployment.from_dict(data)


def test_a_range_deployment_below_u_1_is_refused():
    data = payload('range', 2.0)
    data['instance']['max_uncertainty'] = 0.5
    with pytest.raises(InvalidRequestError, match='at least 1'):
        Deployment.from_dict(data)


def test_valid_settings_still_load_and_serve():
    constrained = Deployment.from_dict(payload('constrained', 0.0, min_angle_rad=math.pi / 4,
                                               max_distance_m=12.0))
    assert constrained.instance.max_uncertainty == math.inf
    assert constrained.instance.min_angle_rad == pytest.approx(math.pi / 4)
    assert constrained.instance.max_distance_m == 12.0
    # At the centre every camera is 4 sqrt(2) m away; neighbours see it at a right angle
    # (U = 32 * 32 / 32 = 32 m^2), opposite corners are collinear: the first of the tied
    # right-angle pairs.
    assert constrained.assign([5.0, 5.0]) == (['cam_00', 'cam_01'], pytest.approx(32.0))
    gdop = Deployment.from_dict(payload())
    assert gdop.instance.max_uncertainty == 200.0


@pytest.mark.parametrize('stamp', [1.7e12, 1.7e18, 2.0 ** 31, -1.0, math.nan, math.inf])
def test_a_stamp_that_is_no_ros_time_in_seconds_is_refused(tmp_path, stamp):
    # A file stamped in ms (1.7e12) loaded, published the last Time a message holds (2038)
    # and /diagnostics gave a computed_at in the year 55,000.
    data = payload()
    data['stamp'] = stamp
    with pytest.raises(InvalidRequestError, match='not a time in seconds from 0 to 2'):
        Deployment.from_dict(data)
    if math.isfinite(stamp):
        path = tmp_path / 'deployment.json'
        write_with_checksum(path, data)
        with pytest.raises(DeploymentFileError, match='milliseconds or nanoseconds'):
            load_deployment(path, fallback=False)


def test_stamps_of_a_ros_time_load():
    for stamp in (0.0, 1.7e9, 2.0 ** 31 - 1e-3):
        data = payload()
        data['stamp'] = stamp
        assert Deployment.from_dict(data).stamp_s == stamp


@pytest.mark.parametrize('where', ['sensor', 'instance'])
def test_numbers_a_double_cannot_hold_are_a_deployment_file_error(tmp_path, where):
    data = payload()
    if where == 'sensor':
        data['sensors'][0]['x'] = 10 ** 400          # valid JSON, OverflowError in float()
    else:
        data['instance']['max_uncertainty'] = 10 ** 400
    with pytest.raises(InvalidRequestError):
        Deployment.from_dict(copy.deepcopy(data))
    path = tmp_path / 'deployment.json'
    write_with_checksum(path, data)
    with pytest.raises(DeploymentFileError):
        load_deployment(path, fallback=False)


def test_stale_temporaries_of_a_name_with_glob_characters_are_its_own(tmp_path):
    # 'dep[1].json' as a glob pattern matches 'dep1.json': the clean-up of one deployment
    # had removed another's temporaries and left its own.
    path = tmp_path / 'dep[1].json'
    own = tmp_path / '.dep[1].json.a1a9md01.tmp'
    other = tmp_path / '.dep1.json.a1a9md01.tmp'
    for leftover in (own, other):
        leftover.write_bytes(b'{')
        os.utime(leftover, (time.time() - 3600, time.time() - 3600))
    assert remove_stale_temporaries(path) == [own]
    assert other.exists() and not own.exists()


def many_camera_deployment(model, obstacles=(), count=300, seed=3, **kwargs):
    """Return ``count`` random cameras in a 60 m room (all see each point: no D*)."""
    room = [[0.0, 0.0], [60.0, 0.0], [60.0, 60.0], [0.0, 60.0]]
    instance = make_instance(room, list(obstacles), targets=[[1.0, 1.0]],
                             candidates=[[2.0, 2.0], [3.0, 2.5]], model=model, **kwargs)
    rng = np.random.default_rng(seed)
    cameras = rng.uniform(0.0, 60.0, (count, 2))
    cameras = cameras[instance.workspace.contains(cameras)]
    return Deployment.from_placement(instance, cameras, 1.0, 0.01), rng


BLOCK = [[20.0, 20.0], [40.0, 20.0], [40.0, 40.0], [20.0, 40.0]]


@pytest.mark.parametrize('model, obstacles, kwargs', [
    ('gdop', (), {'max_uncertainty': 1e4}),
    ('gdop', (BLOCK,), {'max_uncertainty': 30.0}),         # many points uncovered
    ('constrained', (BLOCK,), {'max_uncertainty': 0.0, 'min_angle_rad': 1.2}),
    ('range', (BLOCK,), {'max_uncertainty': 1.5}),
])
def test_assign_with_hundreds_of_cameras_is_the_checkers_best_pair(model, obstacles, kwargs):
    deployment, rng = many_camera_deployment(model, obstacles, **kwargs)
    points = rng.uniform(0.0, 60.0, (150, 2))
    points = np.vstack([points[deployment.workspace.contains(points)],
                        deployment.positions[:5]])              # on a camera, too
    expected = evaluate_placement(deployment.instance, deployment.positions, points)
    for point, value, pair in zip(points, expected.uncertainty, expected.best_pair):
        i, j, got = deployment._assign_at(point)
        assert (i, j) == tuple(pair) and got == value


def count_pair_evaluations(monkeypatch) -> list:
    """Make deployment's pair_is_valid append the number of pairs of each call to the list."""
    from sensor_placement_ros.core import deployment as module
    evaluated = []
    original = module.pair_is_valid

    def counting(sensor_a, *args, **kwargs):
        evaluated.append(len(sensor_a))
        return original(sensor_a, *args, **kwargs)

    monkeypatch.setattr(module, 'pair_is_valid', counting)
    return evaluated


def test_assign_among_hundreds_of_cameras_tries_the_nearest_pairs_not_all(monkeypatch):
    # 300 cameras in sight of every point: all pairs were 44,850 evaluations per call (24 ms
    # at 400 cameras, 0.34 s at 2,000, for every get_assignment).  A pair whose farther
    # camera lies beyond the nearest k has U >= d_1 d_(k+1), which the nearest pairs beat.
    deployment, rng = many_camera_deployment('gdop', max_uncertainty=1e4)
    evaluated = count_pair_evaluations(monkeypatch)
    for point in rng.uniform(5.0, 55.0, (20, 2)):
        deployment.assign(point)
    assert max(evaluated) < 2000 and sum(evaluated) < 20 * 2000


def test_assign_of_the_range_model_tries_the_most_perpendicular_pairs_not_all(monkeypatch):
    # The range model's U (1/|sin|) does not grow with distance, so the nearest-pairs rule
    # of the GDOP does not apply: all pairs were tried, 3.2 s and 880 MB per get_assignment
    # at 3,000 cameras (10,000 are allowed).  Now those of the checker's rule: the sensors
    # whose best partner is most nearly perpendicular, then more while one left out could
    # do as well.
    deployment, rng = many_camera_deployment('range', count=2000, max_uncertainty=1.5)
    evaluated = count_pair_evaluations(monkeypatch)
    points = rng.uniform(5.0, 55.0, (20, 2))
    found = [deployment._assign_at(point) for point in points]
    assert evaluated == [16 * 15 // 2] * 20      # one pass of the first 16 sensors each
    monkeypatch.undo()
    expected = evaluate_placement(deployment.instance, deployment.positions, points)
    assert found == [(pair[0], pair[1], value)
                     for pair, value in zip(expected.best_pair, expected.uncertainty)]


@settings(max_examples=60, deadline=None)
@given(cameras=st.lists(st.tuples(st.integers(0, 12), st.integers(0, 12)), min_size=17,
                        max_size=80),
       point=st.tuples(st.floats(0.0, 12.0), st.floats(0.0, 12.0)),
       max_uncertainty=st.sampled_from([1.0, 1.2, 3.0, 1e6]),
       min_angle_rad=st.sampled_from([0.0, 0.5, math.pi / 4, 1.5]),
       max_distance_m=st.sampled_from([None, 4.0]))
def test_the_range_models_assign_is_the_checkers_on_lattices(
        cameras, point, max_uncertainty, min_angle_rad, max_distance_m):
    # Cameras on a 1 m lattice (many exact ties, collinear rows) and points on it or
    # between: the widest sensors' pairs and the bound give the checker's best pair.
    cameras = np.array(sorted(set(cameras)), dtype=float)
    assume(len(cameras) > 16)
    room = [[0.0, 0.0], [12.0, 0.0], [12.0, 12.0], [0.0, 12.0]]
    instance = make_instance(room, [], targets=[[1.0, 1.0]], candidates=[[2.0, 2.0], [3.0, 2.5]],
                             model='range', max_uncertainty=max_uncertainty,
                             min_angle_rad=min_angle_rad, max_distance_m=max_distance_m)
    deployment = Deployment.from_placement(instance, cameras, 1.0, 0.01)
    for where in (np.array(point), np.round(np.array(point))):
        expected = evaluate_placement(deployment.instance, cameras, where[None, :])
        pair, value = expected.best_pair[0], expected.uncertainty[0]
        assert deployment._assign_at(where) == (pair[0], pair[1], value)


@pytest.mark.parametrize('position', [
    [5.0, 10 ** 400],                   # OverflowError had escaped
    [True, 5.0],                        # had been assigned at (1, 5)
    np.array([5.0 + 2.0j, 5.0]),        # the imaginary part had been dropped
])
def test_assign_refuses_positions_that_are_not_two_real_numbers(position):
    deployment = Deployment.from_dict(payload())
    with pytest.raises(InvalidRequestError, match='position'):
        deployment.assign(position)


@pytest.mark.parametrize('sensors', [
    [[0.0, 0.0, 10.0], [0.0, 10.0, 10.0]],     # (2, 3): had become 3 sensors
    [[1.0, 1.0], [True, 9.0], [9.0, 9.0]],     # a boolean coordinate had been 1 m
])
def test_from_placement_refuses_sensors_that_are_not_xy_rows(sensors):
    instance = make_instance(ROOM, [], target_spacing_m=2.0, candidate_spacing_m=2.0,
                             model='gdop', max_uncertainty=200.0)
    with pytest.raises(InvalidRequestError, match='sensors'):
        Deployment.from_placement(instance, sensors, 12.5, 0.01)


@pytest.mark.parametrize('model, kwargs', [
    ('gdop', {'max_uncertainty': 1e4}),
    ('gdop', {'max_uncertainty': 1.0}),            # only the 1 m right angles are valid
    ('constrained', {'max_uncertainty': 0.0, 'min_angle_rad': 1.0}),
    ('range', {'max_uncertainty': 1.5}),
    ('range', {'max_uncertainty': 1.0}),           # only the right angles are valid
    ('range', {'max_uncertainty': 4.0, 'max_distance_m': 3.0, 'min_angle_rad': 0.9}),
])
def test_assign_breaks_ties_among_hundreds_of_cameras_as_the_checker(model, kwargs):
    # 400 cameras on a 1 m lattice: at lattice points and cell centres many pairs tie, and
    # the one assign(w, S) names is the first in sensor index order, as in the checker.
    room = [[0.0, 0.0], [21.0, 0.0], [21.0, 21.0], [0.0, 21.0]]
    instance = make_instance(room, [], targets=[[1.0, 1.0]],
                             candidates=[[2.0, 2.0], [3.0, 2.5]], model=model, **kwargs)
    lattice = np.arange(1.0, 21.0)
    cameras = np.array([[x, y] for x in lattice for y in lattice])
    deployment = Deployment.from_placement(instance, cameras, 1.0, 0.01)
    steps = np.arange(0.5, 21.0, 1.5)
    points = np.vstack([[[x, y] for x in steps for y in steps], cameras[::7]])
    expected = evaluate_placement(deployment.instance, cameras, points)
    for point, value, pair in zip(points, expected.uncertainty, expected.best_pair):
        assert deployment._assign_at(point) == (pair[0], pair[1], value)
