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
Directional cameras: a field of view below 2π, candidate headings, placements that choose them.

Hand-derived visibility, the expansion of candidate locations into headings, the ILP optimum
against brute force, the deployment's assign and localize, the instance and placement files.
"""

import itertools
import json
import math
import re

from hypothesis import given, settings
from hypothesis import strategies as st
import numpy as np
import pytest
from sensor_placement_ros import cli
from sensor_placement_ros.conversions import (deployment_to_markers, deployment_to_sensor_array,
                                              deployment_to_tf)
from sensor_placement_ros.core.coverage import (assign, build_coverage, check_placement,
                                                evaluate_placement)
from sensor_placement_ros.core.deployment import Deployment, load_deployment
from sensor_placement_ros.core.errors import (InfeasibleError, InvalidRequestError,
                                              TooLargeError, UnknownSensorError)
from sensor_placement_ros.core.instance import (check_instance_format, default_num_headings,
                                                instance_from_dict, instance_to_dict,
                                                make_instance, SizeLimits)
from sensor_placement_ros.core.models import make_model
from sensor_placement_ros.core.placement import solve, STATUS_OPTIMAL
from sensor_placement_ros.core.placement.exact import solve_exact
import yaml

ROOM = [[0.0, 0.0], [10.0, 0.0], [10.0, 10.0], [0.0, 10.0]]
PILLAR = [[4.0, 4.0], [6.0, 4.0], [6.0, 6.0], [4.0, 6.0]]
QUARTER = math.pi / 2.0


def room(**fields):
    """Return the 10 m room with a pillar: constrained, alpha* 30 deg, D* 8 m, 90 deg cameras."""
    settings = {'target_spacing_m': 1.0, 'candidate_spacing_m': 2.0, 'model': 'constrained',
                'min_angle_rad': math.pi / 6.0, 'max_distance_m': 8.0,
                'field_of_view_rad': QUARTER}
    settings.update(fields)
    return make_instance(ROOM, [PILLAR], **settings)


def test_each_location_becomes_one_candidate_per_heading():
    instance = make_instance(ROOM, (), targets=[[5.0, 5.0]],
                             candidates=[[1.0, 1.0], [9.0, 1.0]], model='constrained',
                             min_angle_rad=0.5, field_of_view_rad=QUARTER)
    # 4 pi / (pi / 2) = 8 headings, 45 deg apart, each location 8 times in a row.
    assert instance.directional and instance.num_headings == 8 == default_num_headings(QUARTER)
    assert instance.num_candidates == 16
    assert instance.candidates[:8].tolist() == [[1.0, 1.0]] * 8
    assert np.allclose(instance.candidate_headings_rad[:8], np.arange(8) * math.pi / 4.0)
    assert instance.candidate_locations.tolist() == [[1.0, 1.0], [9.0, 1.0]]
    assert instance.headings_of([9]).tolist() == [math.pi / 4.0]
    three = make_instance(ROOM, (), targets=[[5.0, 5.0]], candidates=[[1.0, 1.0], [9.0, 1.0]],
                          model='constrained', min_angle_rad=0.5, field_of_view_rad=2.0,
                          num_headings=3)
    assert three.num_candidates == 6
    assert np.allclose(three.candidate_headings_rad[:3], [0.0, 2 * math.pi / 3, 4 * math.pi / 3])
    assert default_num_headings(math.pi) == 4 and default_num_headings(1.0) == 13
    # A value typed short of pi / 2 still gives 8; 2 deg is the narrowest view.
    assert default_num_headings(1.5707963) == 8 and default_num_headings(4 * math.pi / 360) == 360
    for omni in (None, 0.0, 2.0 * math.pi):
        plain = make_instance(ROOM, (), targets=[[5.0, 5.0]],
                              candidates=[[1.0, 1.0], [9.0, 1.0]], model='constrained',
                              min_angle_rad=0.5, field_of_view_rad=omni, num_headings=0)
        assert not plain.directional and plain.num_candidates == 2
        assert plain.headings_of([0]) is None
    # Other locations keep the instance's headings.
    moved = instance.with_points(candidates=[[2.0, 2.0], [3.0, 3.0], [4.0, 4.0]])
    assert moved.num_candidates == 24 and moved.candidate_locations.tolist() == \
        [[2.0, 2.0], [3.0, 3.0], [4.0, 4.0]]
    assert np.array_equal(moved.candidate_headings_rad[8:16], instance.candidate_headings_rad[:8])


@pytest.mark.parametrize('fields,text', [
    ({'field_of_view_rad': -0.1}, 'field_of_view must be in (0, 2*pi]'),
    ({'field_of_view_rad': 7.0}, 'field_of_view must be in (0, 2*pi]'),
    ({'field_of_view_rad': math.nan}, 'field_of_view must be in (0, 2*pi]'),
    ({'field_of_view_rad': True}, 'field_of_view must be a number'),
    ({'num_headings': 2.5}, 'num_headings must be a whole number'),
    ({'num_headings': True}, 'num_headings must be a whole number'),
    ({'num_headings': 361}, 'num_headings must be in 0..360'),
    ({'num_headings': -1}, 'num_headings must be in 0..360'),
    ({'field_of_view_rad': 5e-324}, 'field_of_view must be at least 0.03491 rad'),
    ({'field_of_view_rad': 0.0, 'num_headings': 4}, 'num_headings 4 needs a field_of_view'),
])
def test_bad_fields_of_view_and_heading_counts_are_typed_errors(fields, text):
    with pytest.raises(InvalidRequestError, match=re.escape(text)):
        room(**fields)
    # The file format check names the same fault (it had been allowed any refusal at all).
    data = instance_to_dict(room())
    data.update({'field_of_view' if 'field' in key else 'num_headings': value
                 for key, value in fields.items()})
    data.setdefault('num_headings', 0)
    with pytest.raises(InvalidRequestError, match=re.escape(text)):
        check_instance_format(data)


def test_the_size_limit_counts_every_heading():
    # 81 locations x 8 headings: 648 candidates, where 81 alone pass the limit of 500.
    with pytest.raises(TooLargeError, match=r'648 candidates \(81 locations x 8 headings\) '
                                            r'exceed the limit of 500'):
        make_instance(ROOM, (), targets=[[5.0, 5.0]],
                      candidates=[[x, y] for x in range(1, 10) for y in range(1, 10)],
                      model='constrained', min_angle_rad=0.5, field_of_view_rad=QUARTER,
                      limits=SizeLimits(max_candidates=500))


def test_instance_files_keep_the_field_of_view_and_the_locations():
    instance = room(num_headings=6)
    data = instance_to_dict(instance, with_points=True)
    assert data['field_of_view'] == QUARTER and data['num_headings'] == 6
    assert len(data['candidates']) == instance.num_candidates // 6      # locations, once each
    again = instance_from_dict(json.loads(json.dumps(data)))
    assert again.num_candidates == instance.num_candidates
    assert np.array_equal(again.candidate_headings_rad, instance.candidate_headings_rad)
    assert 'field_of_view' not in instance_to_dict(room(field_of_view_rad=0.0))


def test_a_camera_sees_only_within_its_field_of_view():
    # Cameras at (1, 1): the target (5, 3) is 26.6 deg above the x axis, (1, 9) at 90 deg.
    instance = make_instance(ROOM, (), targets=[[5.0, 3.0], [1.0, 9.0]],
                             candidates=[[1.0, 1.0], [9.0, 9.0]], model='constrained',
                             min_angle_rad=0.1, field_of_view_rad=QUARTER, num_headings=4)
    visible = build_coverage(instance).visible
    # Headings 0, 90, 180, 270 deg with +-45 deg: (5, 3) by heading 0 only, (1, 9) by 90 only.
    assert visible[0, :4].tolist() == [True, False, False, False]
    assert visible[1, :4].tolist() == [False, True, False, False]
    # From (9, 9): (5, 3) lies at 236.3 deg (heading 270, 33.7 deg off), (1, 9) at 180 deg.
    assert visible[0, 4:].tolist() == [False, False, False, True]
    assert visible[1, 4:].tolist() == [False, False, True, False]


@settings(max_examples=40, deadline=None)
@given(field_of_view=st.floats(0.2, 2.0 * math.pi - 0.01), extra_headings=st.integers(0, 3),
       seed=st.integers(0, 2**16))
def test_headings_see_a_part_of_what_the_location_sees_and_together_all_of_it(
        field_of_view, extra_headings, seed):
    rng = np.random.default_rng(seed)
    points = rng.uniform(0.5, 9.5, size=(60, 2))
    points = points[~((np.abs(points - 5.0) <= 1.0).all(axis=1))]     # not in the pillar
    locations, targets = points[:5], points[5:17]
    count = int(math.ceil(2.0 * math.pi / field_of_view)) + extra_headings
    common = {'targets': targets, 'candidates': locations, 'model': 'constrained',
              'min_angle_rad': 0.3}
    omni = build_coverage(make_instance(ROOM, [PILLAR], **common)).visible
    directional = build_coverage(make_instance(ROOM, [PILLAR], field_of_view_rad=field_of_view,
                                               num_headings=count, **common)).visible
    by_location = directional.reshape(len(targets), len(locations), count)
    # No heading sees what its location does not, and headings whose fields of view overlap
    # around the whole turn (count * field_of_view >= 2 pi) see together all of it.
    assert not (by_location & ~omni[:, :, None]).any()
    assert np.array_equal(by_location.any(axis=2), omni)


def test_two_headings_at_one_location_are_never_a_pair():
    # A model that rates every pair 1, even one without a baseline: only the location test
    # keeps two headings of one camera position from being a pair.
    flat = make_model('flat', lambda a, b, targets: np.ones(np.broadcast_shapes(
        np.shape(a)[:-1], np.shape(b)[:-1], np.shape(targets)[:-1])))
    instance = make_instance(ROOM, (), targets=[[5.0, 5.0]],
                             candidates=[[2.0, 5.0], [5.0, 2.0]], model=flat,
                             max_uncertainty=2.0, field_of_view_rad=math.pi, num_headings=4)
    coverage = build_coverage(instance)
    candidates, valid = coverage.target_pairs(0)
    # Heading 0 sees (5, 5) from (2, 5) (at 0 deg) and heading 90 deg as its edge (+-90 deg);
    # pairs of two headings of one location are invalid, the cross pairs valid.
    same_location = instance.candidates[candidates][:, None, :] == \
        instance.candidates[candidates][None, :, :]
    assert not valid[same_location.all(axis=2)].any()
    assert valid[~same_location.all(axis=2)].any()
    sensors = np.array([[2.0, 5.0], [2.0, 5.0]])
    evaluation = evaluate_placement(instance, sensors, headings_rad=[0.0, QUARTER])
    assert not evaluation.covered[0]
    result = solve_exact(instance, time_limit_s=10.0)
    assert result.num_sensors == 2 and len({tuple(p) for p in result.sensors.tolist()}) == 2
    assert result.headings_rad is not None          # set by the algorithm itself


def test_evaluation_follows_the_headings_and_needs_them():
    instance = room()
    sensors = np.array([[0.0, 0.0], [10.0, 0.0]])
    # Facing the room (45 and 135 deg) both see (5, 2); facing away, neither does.
    facing = evaluate_placement(instance, sensors, np.array([[5.0, 2.0]]),
                                headings_rad=[math.pi / 4.0, 3.0 * math.pi / 4.0])
    away = evaluate_placement(instance, sensors, np.array([[5.0, 2.0]]),
                              headings_rad=[math.pi, 0.0])
    assert facing.covered[0] and not away.covered[0]
    # d1 = d2 = sqrt(29), sin of the angle at (5, 2) = 20/29: U = 29 / (20/29) = 42.05 m^2.
    assert facing.uncertainty[0] == pytest.approx(29.0 * 29.0 / 20.0)
    pair, value = assign(instance, sensors, [5.0, 2.0],
                         headings_rad=[math.pi / 4.0, 3.0 * math.pi / 4.0])
    assert pair == (0, 1) and value == pytest.approx(42.05)
    with pytest.raises(InvalidRequestError, match='needs their headings'):
        check_placement(instance, sensors)
    with pytest.raises(InvalidRequestError, match='needs their headings'):
        evaluate_placement(instance, sensors)


def _directional_brute_force(instance):
    for size in range(2, instance.num_candidates + 1):
        for subset in itertools.combinations(range(instance.num_candidates), size):
            subset = list(subset)
            if evaluate_placement(instance, instance.candidates[subset],
                                  headings_rad=instance.headings_of(subset)).covered.all():
                return size
    raise AssertionError('uncoverable')


@pytest.mark.parametrize('seed', range(3))
def test_the_exact_optimum_of_directional_cameras_equals_brute_force(seed):
    rng = np.random.default_rng(seed)
    instance = make_instance([[0.0, 0.0], [1.0, 0.0], [1.0, 1.0], [0.0, 1.0]], (),
                             targets=rng.uniform(0.1, 0.9, size=(6, 2)),
                             candidates=rng.uniform(0.0, 1.0, size=(4, 2)),
                             model='constrained', min_angle_rad=math.pi / 6.0,
                             max_distance_m=1.0, field_of_view_rad=2.0 * math.pi / 3.0,
                             num_headings=4)
    # Seeds 0-2 leave every target coverable; a coverage that says otherwise is a failure
    # (it had been a skip, which would have hidden it).
    assert build_coverage(instance).coverable_targets().all()
    optimum = _directional_brute_force(instance)
    for formulation in ('windows', 'lazy'):
        result = solve_exact(instance, formulation=formulation, time_limit_s=30.0)
        assert result.status == STATUS_OPTIMAL and result.num_sensors == optimum
    for algorithm in ('exact', 'greedy', 'auto'):
        result = solve(instance, algorithm=algorithm, time_limit_s=30.0)
        assert result.num_sensors >= optimum and result.check.valid
        assert np.array_equal(result.headings_rad,
                              instance.candidate_headings_rad[result.candidate_indices])
        assert check_placement(instance, result.sensors, headings_rad=result.headings_rad).valid


def test_narrower_cameras_need_more_of_them():
    omni = solve(room(field_of_view_rad=0.0), algorithm='exact', time_limit_s=60.0)
    quarter = solve(room(), algorithm='exact', time_limit_s=60.0)
    assert omni.status == quarter.status == STATUS_OPTIMAL
    assert omni.headings_rad is None
    assert quarter.num_sensors > omni.num_sensors
    with pytest.raises(InvalidRequestError, match='constant_factor placement places '
                                                  'omnidirectional cameras'):
        solve(make_instance(ROOM, (), target_spacing_m=2.0, candidate_spacing_m=2.0,
                            model='gdop', max_uncertainty=60.0, field_of_view_rad=QUARTER),
              algorithm='constant_factor')


@pytest.fixture(scope='module')
def deployed(tmp_path_factory):
    """Return (instance, result, deployment, file) of the room with 90 deg cameras."""
    instance = room()
    result = solve(instance, algorithm='exact', time_limit_s=60.0)
    deployment = Deployment.from_placement(instance, result.sensors, result.max_uncertainty,
                                           0.01, headings_rad=result.headings_rad,
                                           stamp_s=5.0)
    path = str(tmp_path_factory.mktemp('directional') / 'deployment.json')
    deployment.save(path)
    return instance, result, deployment, path


def test_a_deployment_keeps_headings_and_serves_only_what_cameras_face(deployed):
    instance, result, deployment, path = deployed
    assert deployment.directional
    assert [s.heading_rad for s in deployment.sensors] == result.headings_rad.tolist()
    assert {s.field_of_view_rad for s in deployment.sensors} == {QUARTER}
    loaded = load_deployment(path)
    assert loaded.directional and loaded.network_id == deployment.network_id
    # assign(w, S) is the checker's rule, field of view included, at every target.
    evaluation = evaluate_placement(instance, result.sensors, headings_rad=result.headings_rad)
    for k in range(0, instance.num_targets, 7):
        ids, value = deployment.assign(instance.targets[k])
        i, j = evaluation.best_pair[k]
        assert ids == sorted([deployment.ids[i], deployment.ids[j]])
        assert value == pytest.approx(evaluation.uncertainty[k])
    with pytest.raises(InvalidRequestError, match='a placement of directional cameras needs'):
        Deployment.from_placement(instance, result.sensors, 1.0, 0.01)


def test_localize_refuses_a_bearing_outside_the_cameras_field_of_view(deployed):
    _, _, deployment, _ = deployed
    point = np.array([2.5, 2.5])
    ids, _ = deployment.assign(point)
    indices = deployment.lookup(ids)
    bearings = [math.atan2(point[1] - deployment.positions[k][1],
                           point[0] - deployment.positions[k][0]) for k in indices]
    fix = deployment.localize(ids, bearings).fix
    assert fix.position == pytest.approx(point, abs=1e-9)
    with pytest.raises(InvalidRequestError, match=f'of {ids[0]} lies outside its field of '
                                                  f'view'):
        deployment.localize(ids, [bearings[0] + math.pi, bearings[1]])
    # The same rays measured from each camera's heading (its tf2 frame's x axis).
    headings = [deployment.sensors[k].heading_rad for k in indices]
    relative = [bearing - heading for bearing, heading in zip(bearings, headings)]
    assert all(abs(math.remainder(angle, 2 * math.pi)) <= QUARTER / 2 + 1e-9
               for angle in relative)                   # inside the view: within 45 deg
    fix = deployment.localize(ids, relative, camera_frames=True).fix
    assert fix.position == pytest.approx(point, abs=1e-9)
    with pytest.raises(InvalidRequestError, match=f'of {ids[0]} \\(in its camera frame\\) '
                                                  f'lies outside its field of view'):
        deployment.localize(ids, [relative[0] + math.pi, relative[1]], camera_frames=True)
    # Unknown ids are refused as in the network frame.
    with pytest.raises(UnknownSensorError, match='cam_99'):
        deployment.localize(['cam_99', ids[1]], relative, camera_frames=True)


def test_the_cli_plans_checks_and_deploys_directional_cameras(tmp_path, capsys):
    instance_file = tmp_path / 'room.yaml'
    instance_file.write_text(yaml.safe_dump(instance_to_dict(room())))
    placement = tmp_path / 'placement.json'
    code = cli.main(['solve', str(instance_file), '--algorithm', 'exact', '--output',
                     str(placement), '--json', '--quiet'])
    data = json.loads(capsys.readouterr().out)
    assert code == cli.EXIT_OK and data['field_of_view'] == QUARTER
    assert all(isinstance(row['heading'], float) for row in data['sensors'])
    assert cli.main(['evaluate', str(instance_file), str(placement), '--quiet']) == cli.EXIT_OK
    capsys.readouterr()
    output = tmp_path / 'deployment.json'
    assert cli.main(['deploy', str(instance_file), str(placement), '--output', str(output),
                     '--quiet']) == cli.EXIT_OK
    capsys.readouterr()
    assert [s.heading_rad for s in load_deployment(str(output)).sensors] == \
        [row['heading'] for row in data['sensors']]
    # Positions without headings cannot be checked against directional cameras.
    bare = tmp_path / 'bare.yaml'
    bare.write_text(yaml.safe_dump([[row['x'], row['y']] for row in data['sensors']]))
    assert cli.main(['evaluate', str(instance_file), str(bare), '--quiet']) == cli.EXIT_INVALID
    error = capsys.readouterr().err.strip().splitlines()
    assert len(error) == 1 and 'needs a heading' in error[0]
    # A placement of other cameras (another field of view) is refused, and so are headings
    # for an instance of omnidirectional cameras (they would be dropped).
    wider = tmp_path / 'wider.json'
    wider.write_text(json.dumps(dict(data, field_of_view=2.0)))
    omni_file = tmp_path / 'omni.yaml'
    omni_file.write_text(yaml.safe_dump(instance_to_dict(room(field_of_view_rad=0.0))))
    for instance_path, placement_path, text in (
            (instance_file, wider, 'has a field_of_view of 2 rad'),
            (omni_file, placement, 'is a directional camera')):
        assert cli.main(['evaluate', str(instance_path), str(placement_path),
                         '--quiet']) == cli.EXIT_INVALID
        error = capsys.readouterr().err.strip().splitlines()
        assert len(error) == 1 and text in error[0], error


def test_messages_show_each_cameras_heading_and_view(deployed):
    _, _, deployment, _ = deployed
    sensors = deployment_to_sensor_array(deployment).sensors
    assert [s.heading for s in sensors] == [s.heading_rad for s in deployment.sensors]
    assert {s.field_of_view for s in sensors} == {QUARTER}
    first = deployment.sensors[0]
    rotation = deployment_to_tf(deployment).transforms[0].transform.rotation
    assert (rotation.z, rotation.w) == pytest.approx((math.sin(first.heading_rad / 2.0),
                                                      math.cos(first.heading_rad / 2.0)))
    (lines,) = [m for m in deployment_to_markers(deployment, max_points=200).markers
                if m.ns == 'fields_of_view']
    # Three segments per camera: the edges at heading -+ 45 deg (D* = 8 m long), the heading.
    assert len(lines.points) == 6 * deployment.num_sensors
    start, left = lines.points[0], lines.points[1]
    assert (start.x, start.y) == (first.x_m, first.y_m)
    assert math.hypot(left.x - start.x, left.y - start.y) == pytest.approx(8.0)
    assert math.atan2(left.y - start.y, left.x - start.x) == pytest.approx(
        math.remainder(first.heading_rad - QUARTER / 2.0, 2.0 * math.pi))


def test_plots_evaluate_and_draw_each_cameras_view(deployed, tmp_path):
    from sensor_placement_ros.plotting import plot_overview, rasterize_placement
    instance, result, _, _ = deployed
    raster = rasterize_placement(instance, result.sensors, 40, headings_rad=result.headings_rad)
    assert np.array_equal(raster.headings_rad, result.headings_rad)
    assert raster.field_of_view_rad == QUARTER
    # The raster's coverage is the checker's, field of view included, at the targets.
    assert raster.target_uncovered == 0
    with pytest.raises(InvalidRequestError, match='needs their headings'):
        rasterize_placement(instance, result.sensors, 40)
    path = plot_overview(instance, result.sensors, tmp_path / 'views.png', resolution=40,
                         headings_rad=result.headings_rad)
    assert path.stat().st_size > 10_000


# Fixed candidate headings: each explicit candidate at its own heading.
CORNERS = [[0.0, 0.0], [10.0, 0.0], [10.0, 10.0], [0.0, 10.0]]
INWARD = [math.pi / 4.0, 3.0 * math.pi / 4.0, -3.0 * math.pi / 4.0, -math.pi / 4.0]


def fixed_room(**fields):
    """
    Return the empty 10 m room, constrained (alpha* 30 deg, D* 15 m), 90 deg cameras.

    Candidates: the four corners facing the room, then the same corners facing away.
    """
    settings = {'targets': [[x, y] for x in (2.0, 5.0, 8.0) for y in (2.0, 5.0, 8.0)],
                'candidates': CORNERS + CORNERS, 'model': 'constrained',
                'min_angle_rad': math.pi / 6.0, 'max_distance_m': 15.0,
                'field_of_view_rad': QUARTER,
                'candidate_headings_rad': INWARD + [h + math.pi for h in INWARD]}
    settings.update(fields)
    return make_instance(ROOM, (), **settings)


def test_fixed_candidate_headings_keep_each_camera_at_its_own_heading():
    instance = fixed_room()
    assert instance.fixed_headings and instance.directional and instance.num_headings == 1
    assert instance.num_candidates == 8 and instance.candidate_locations.tolist() == \
        CORNERS + CORNERS
    # Kept in [0, 2 pi): -3 pi / 4 is 5 pi / 4, and pi / 4 + pi is 5 pi / 4 as well.
    assert np.allclose(instance.candidate_headings_rad,
                       [0.25 * math.pi, 0.75 * math.pi, 1.25 * math.pi, 1.75 * math.pi,
                        1.25 * math.pi, 1.75 * math.pi, 0.25 * math.pi, 0.75 * math.pi])
    # A corner facing the room sees all of it; one facing away sees nothing.
    coverage = build_coverage(instance)
    assert coverage.visible[:, :4].all() and not coverage.visible[:, 4:].any()
    # Two corners along a side cover all nine targets: from (0, 0) and (10, 0) the angle
    # at a target runs from 2 atan(5/8) = 64 deg at (5, 8) (59 deg at (2, 8)) to
    # 2 atan(5/2) = 136 deg at (5, 2), inside [30, 150] deg; one camera cannot triangulate.
    optimum = _directional_brute_force(instance)
    assert optimum == 2
    for algorithm in ('exact', 'greedy', 'auto'):
        result = solve(instance, algorithm=algorithm, time_limit_s=30.0)
        assert result.check.valid and set(result.candidate_indices) <= {0, 1, 2, 3}
        assert np.array_equal(result.headings_rad,
                              instance.candidate_headings_rad[result.candidate_indices])
        if algorithm == 'exact':
            assert result.status == STATUS_OPTIMAL and result.num_sensors == optimum
    # Only the cameras facing away: no target is coverable, said before any solve.
    with pytest.raises(InfeasibleError, match='9 of 9 targets have no valid pair'):
        solve(fixed_room(candidates=CORNERS,
                         candidate_headings_rad=[h + math.pi for h in INWARD]),
              algorithm='exact')


@pytest.mark.parametrize('fields,text', [
    ({'candidate_headings_rad': INWARD}, 'has 4 headings for 8 candidates'),
    ({'field_of_view_rad': 0.0}, 'candidate_headings need a field_of_view below 2'),
    ({'num_headings': 4}, 'num_headings must then be 0 or 1, got 4'),
    ({'candidate_headings_rad': [math.nan] + INWARD + INWARD[:3]},
     r'candidate_headings\[0\] must be a finite number'),
    ({'candidate_headings_rad': INWARD * 2 + [0.0]}, 'has 9 headings for 8 candidates'),
    ({'candidate_headings_rad': [0.0] * 7 + [-math.inf]}, r'candidate_headings\[7\] must be '
                                                          'a finite'),
    ({'candidate_headings_rad': [True] * 8}, r'candidate_headings\[0\] must be a number'),
    ({'candidate_headings_rad': ['north'] * 8}, r'candidate_headings\[0\] must be a number'),
    ({'candidate_headings_rad': 'north'}, 'must be a list of numbers'),
    ({'candidate_headings_rad': 1.0}, 'must be a list of numbers'),
    ({'candidate_headings_rad': set(INWARD * 2)}, 'must be a list of numbers'),
    ({'candidate_headings_rad': np.array(1.0)}, 'must be a list of numbers'),
    ({'candidate_headings_rad': np.array([[0.0] * 8])}, 'must be a list of numbers'),
    ({'candidate_headings_rad': np.array([1.0 + 2.0j] * 8)}, r'candidate_headings\[0\] must '
                                                             'be a number'),
    ({'candidate_headings_rad': [np.complex128(1.0)] * 8}, r'candidate_headings\[0\] must be '
                                                           'a number'),
    ({'candidate_headings_rad': [0.0] * 2_000_000}, 'has 2000000 headings for 8'),
    ({'candidates': None, 'candidate_spacing_m': 2.0}, 'need explicit candidates'),
])
def test_bad_fixed_candidate_headings_are_typed_errors(fields, text):
    with pytest.raises(InvalidRequestError, match=text):
        fixed_room(**fields)
    # The same refusal for an instance file, checked before anything is built.
    data = instance_to_dict(fixed_room())
    names = {'candidate_headings_rad': 'candidate_headings', 'field_of_view_rad':
             'field_of_view', 'candidate_spacing_m': 'candidate_spacing'}
    data.update({names.get(key, key): value for key, value in fields.items()})
    with pytest.raises(InvalidRequestError, match=text):
        check_instance_format(data)


def test_instance_files_keep_fixed_headings_and_refuse_a_camera_listed_twice():
    instance = fixed_room()
    data = instance_to_dict(instance)
    assert data['candidates'] == CORNERS + CORNERS and data['num_headings'] == 1
    assert np.allclose(data['candidate_headings'], instance.candidate_headings_rad)
    again = instance_from_dict(yaml.safe_load(yaml.safe_dump(data)))
    assert again.fixed_headings
    assert np.array_equal(again.candidate_headings_rad, instance.candidate_headings_rad)
    assert 'candidate_headings' not in instance_to_dict(room())
    # A location may come again at another heading, not at the same one (mod 2 pi).
    twice = dict(data, candidates=CORNERS + [CORNERS[0]],
                 candidate_headings=INWARD + [INWARD[0] + 2.0 * math.pi])
    with pytest.raises(InvalidRequestError, match='candidates 0 and 4 are the same camera '
                                                  r'\(0, 0\) at heading 0.785398 rad'):
        check_instance_format(twice)
    twice['candidate_headings'][-1] = 0.0
    assert instance_from_dict(twice).num_candidates == 5
    # The same camera is refused whatever path it comes by, however 2 pi rounds.
    for heading, again in ((0.01, 0.01 + 2.0 * math.pi), (1e-12, 2.0 * math.pi - 1e-12),
                           (3.0, 3.0 + 1e-12)):
        assert np.mod(again, 2.0 * math.pi) != heading or heading == 3.0
        with pytest.raises(InvalidRequestError, match='candidates 0 and 1 are the same camera'):
            fixed_room(candidates=[[0.0, 0.0], [0.0, 0.0], [10.0, 0.0]],
                       candidate_headings_rad=[heading, again, 0.0])
    # Moving the candidates would lose their headings.
    with pytest.raises(InvalidRequestError, match='needs a heading for each new candidate'):
        instance.with_points(candidates=CORNERS)


def test_the_cli_plans_cameras_at_fixed_headings(tmp_path, capsys):
    instance_file = tmp_path / 'fixed.yaml'
    instance_file.write_text(yaml.safe_dump(instance_to_dict(fixed_room())))
    placement = tmp_path / 'placement.json'
    assert cli.main(['solve', str(instance_file), '--algorithm', 'exact', '--output',
                     str(placement)]) == cli.EXIT_OK
    out = capsys.readouterr().out
    assert '8 candidates (each at its fixed heading; cameras see 90 deg)' in out
    sensors = json.loads(placement.read_text())['sensors']
    assert len(sensors) == 2
    for row in sensors:     # each corner faces the room (facing away, it would see nothing)
        inward = INWARD[CORNERS.index([row['x'], row['y']])] % (2.0 * math.pi)
        assert row['heading'] == pytest.approx(inward)
    assert cli.main(['evaluate', str(instance_file), str(placement), '--quiet']) == cli.EXIT_OK
    broken = tmp_path / 'broken.yaml'
    broken.write_text(yaml.safe_dump(dict(instance_to_dict(fixed_room()),
                                          candidate_headings=INWARD)))
    capsys.readouterr()
    assert cli.main(['solve', str(broken)]) == cli.EXIT_INVALID
    error = capsys.readouterr().err.strip().splitlines()
    assert len(error) == 1 and 'has 4 headings for 8 candidates' in error[0]


@pytest.mark.parametrize('algorithm', ['auto', 'greedy', 'exact'])
@pytest.mark.parametrize('headings, advice', [
    ({'candidate_headings_rad': [0.0, 0.0]}, 'other candidate_headings'),
    ({'num_headings': 1}, 'widen field_of_view or try more num_headings'),
])
def test_uncoverable_directional_targets_name_the_view_in_the_advice(
        algorithm, headings, advice):
    # Both cameras face +x from x = 2: the target at x = 0.5 is behind them.
    instance = make_instance([[0, 0], [10, 0], [10, 8], [0, 8]], [],
                             targets=[[0.5, 4.0], [8.0, 4.0]], candidates=[[2, 1], [2, 7]],
                             model='gdop', max_uncertainty=1000.0, field_of_view_rad=1.5,
                             **headings)
    with pytest.raises(InfeasibleError, match=advice):
        solve(instance, algorithm)


def test_a_too_fine_directional_candidate_grid_names_locations_and_headings():
    with pytest.raises(TooLargeError, match=r'limit of 625 candidate locations \(5000 '
                                            r'candidates at 8 headings\)'):
        make_instance([[0, 0], [100, 0], [100, 80], [0, 80]], [], target_spacing_m=5.0,
                      candidate_spacing_m=1.0, model='constrained', min_angle_rad=0.5,
                      field_of_view_rad=math.pi / 2)
