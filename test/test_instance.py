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

"""Tests of instance validation and the JSON/YAML instance file format."""

import json
import math
import os
import time
import tracemalloc

from hypothesis import given, HealthCheck, settings
from hypothesis import strategies as st
import numpy as np
import pytest
from sensor_placement_ros.core.errors import (
    InvalidRequestError, InvalidWorkspaceError, SensorPlacementError, TooLargeError)
from sensor_placement_ros.core.instance import (
    check_instance_format, instance_from_dict, instance_to_dict, load_instance, make_instance,
    MAX_FILE_BYTES, MAX_FILE_VALUES, save_instance, SizeLimits)
from sensor_placement_ros.core.models import make_model
import yaml

SQUARE = [[0.0, 0.0], [1.0, 0.0], [1.0, 1.0], [0.0, 1.0]]
HOLE = [[0.4, 0.4], [0.6, 0.4], [0.6, 0.6], [0.4, 0.6]]
GRIDS = {'target_spacing_m': 0.25, 'candidate_spacing_m': 0.5}


def _make(**overrides):
    arguments = dict(boundary=SQUARE, obstacles=[HOLE], model='gdop', max_uncertainty=2.0,
                     **GRIDS)
    arguments.update(overrides)
    return make_instance(**arguments)


def test_grid_instance_hand_counts():
    instance = _make()
    # Targets: 4 x 4 centres at 0.125 … 0.875 (none in the hole [0.4, 0.6]²) + 4 corners.
    assert instance.num_targets == 20
    # Candidates: 2 x 2 centres at 0.25, 0.75 + 4 corners.
    assert instance.num_candidates == 8
    assert instance.max_uncertainty == 2.0
    assert instance.min_angle_rad == 0.0 and instance.max_distance_m == math.inf
    assert instance.target_spacing_m == 0.25 and instance.candidate_spacing_m == 0.5
    assert not instance.explicit_targets and not instance.explicit_candidates
    without = _make(include_boundary_vertices=False)
    assert (without.num_targets, without.num_candidates) == (16, 4)


@pytest.mark.parametrize('field, value, pattern', [
    ('max_uncertainty', math.nan, 'max_uncertainty'),
    ('max_uncertainty', -1.0, 'max_uncertainty'),
    ('max_uncertainty', 0.0, 'max_uncertainty'),          # 0 = none: gdop needs one
    ('max_uncertainty', None, 'max_uncertainty'),
    ('max_uncertainty', math.inf, 'max_uncertainty'),
    ('max_uncertainty', 'big', 'max_uncertainty'),
    ('min_angle_rad', math.nan, 'min_angle'),
    ('min_angle_rad', -0.1, 'min_angle'),
    ('min_angle_rad', math.pi / 2, 'min_angle'),
    ('min_angle_rad', 2.0, 'min_angle'),
    ('min_angle_rad', 'steep', 'min_angle'),
    ('max_distance_m', math.nan, 'max_distance'),
    ('max_distance_m', -0.5, 'max_distance'),
    ('target_spacing_m', 0.0, 'target_spacing'),
    ('target_spacing_m', -0.1, 'target_spacing'),
    ('target_spacing_m', math.nan, 'target_spacing'),
    ('target_spacing_m', math.inf, 'target_spacing'),
    ('target_spacing_m', None, 'target_spacing'),
    ('candidate_spacing_m', 0.0, 'candidate_spacing'),
    ('candidate_spacing_m', math.nan, 'candidate_spacing'),
    ('model', 'gdop2', 'unknown model'),
    ('model', 7, 'unknown model'),
])
def test_invalid_fields_are_named(field, value, pattern):
    with pytest.raises(InvalidRequestError, match=pattern):
        _make(**{field: value})


def test_threshold_conventions():
    # Just below π/2 is a (narrow) window and accepted.
    assert _make(min_angle_rad=math.pi / 2 - 1e-6).min_angle_rad == pytest.approx(math.pi / 2)
    # max_distance 0 or None means unlimited.
    assert _make(max_distance_m=0.0).max_distance_m == math.inf
    assert _make(max_distance_m=None).max_distance_m == math.inf
    assert _make(max_distance_m=0.4).max_distance_m == 0.4
    # The range model needs U* too; the constrained model needs at least one constraint.
    with pytest.raises(InvalidRequestError, match='max_uncertainty'):
        _make(model='range', max_uncertainty=None)
    # The range model's U = 1/|sin| is never below 1 (paper Eq. 2): a smaller U* is refused,
    # 1 itself (right angles only) is accepted.
    for impossible in (0.999, 0.5, 1e-9):
        with pytest.raises(InvalidRequestError, match='at least 1 for the range model'):
            _make(model='range', max_uncertainty=impossible)
    assert _make(model='range', max_uncertainty=1.0).max_uncertainty == 1.0
    with pytest.raises(InvalidRequestError, match='constrained model needs'):
        _make(model='constrained', max_uncertainty=None)
    for constraint in ({'min_angle_rad': 0.5}, {'max_distance_m': 0.4},
                       {'max_uncertainty': 3.0}):
        arguments = {'max_uncertainty': None, **constraint}
        instance = _make(model='constrained', **arguments)
        assert instance.model.name == 'constrained'
    assert _make(model='constrained', max_uncertainty=None,
                 min_angle_rad=0.5).max_uncertainty == math.inf


def _sum_of_distances(sensor_a, sensor_b, targets):
    return (np.hypot(*np.moveaxis(sensor_a - targets, -1, 0))
            + np.hypot(*np.moveaxis(sensor_b - targets, -1, 0)))


def test_custom_model_object_accepted():
    model = make_model('sum', _sum_of_distances)
    instance = _make(model=model, max_uncertainty=1.5)
    assert instance.model is model


def test_an_instance_with_a_custom_model_is_not_written_as_a_built_in_one(tmp_path):
    # Only the model's name is written: a custom model cannot be stored.
    from sensor_placement_ros.core.deployment import Deployment
    instance = _make(model=make_model('sum', _sum_of_distances), max_uncertainty=1.5)
    with pytest.raises(InvalidRequestError, match="custom uncertainty model 'sum' cannot be "
                                                  'written'):
        instance_to_dict(instance)
    with pytest.raises(InvalidRequestError, match='cannot be written'):
        save_instance(instance, tmp_path / 'room.yaml')
    with pytest.raises(InvalidRequestError, match='cannot be written to a file or deployed'):
        Deployment.from_placement(instance, [[0.1, 0.1], [0.9, 0.1]], 1.0, 0.01)
    assert not (tmp_path / 'room.yaml').exists()
    assert instance_to_dict(_make())['model'] == 'gdop'


@pytest.mark.parametrize('name', ['gdop', 'range', 'constrained'])
def test_a_custom_model_under_a_built_in_name_is_refused(name):
    # UncertaintyModel('gdop', f) built by hand passed make_model's refusal of built-in
    # names: solve(algorithm='constant_factor'), which goes by the name, placed GDOP cameras
    # and the checker judged them by f.
    from sensor_placement_ros.core.models import get_model, UncertaintyModel
    with pytest.raises(InvalidRequestError, match=f"may not be called '{name}'"):
        _make(model=UncertaintyModel(name, _sum_of_distances), max_uncertainty=1.5)
    assert _make(model=get_model(name), max_uncertainty=1.5).model is get_model(name)


def test_errors_are_typed():
    with pytest.raises(InvalidWorkspaceError, match='Self-intersection'):
        _make(boundary=[[0, 0], [1, 1], [1, 0], [0, 1]])
    with pytest.raises(InvalidWorkspaceError, match='obstacle 0 lies entirely outside'):
        _make(obstacles=[[[5, 5], [6, 5], [6, 6]]])


@pytest.mark.parametrize('which', ['target_spacing_m', 'candidate_spacing_m'])
@pytest.mark.parametrize('spacing', [1e-4, 1e-9, 1e-160, 1e-300, 5e-324])
def test_absurd_spacing_is_refused_before_allocating(which, spacing):
    # Nothing was allocated: a 1e-4 m grid alone would hold 10^8 points (1.6 GB); the
    # refusal peaks near 1 MB (numpy's arrays are traced, so a grid of 10^6 points is seen).
    tracemalloc.start()
    try:
        with pytest.raises(TooLargeError, match='more than the limit of'):
            _make(**{which: spacing})
        _, peak = tracemalloc.get_traced_memory()
    finally:
        tracemalloc.stop()
    assert peak < 16 * 2**20


def test_size_limits():
    limits = SizeLimits(max_targets=10, max_candidates=100, max_pairs=10_000)
    with pytest.raises(TooLargeError, match='20 targets exceed the limit of 10'):
        _make(limits=limits)
    limits = SizeLimits(max_targets=100, max_candidates=5, max_pairs=10_000)
    with pytest.raises(TooLargeError, match='8 candidates exceed the limit of 5'):
        _make(limits=limits)
    limits = SizeLimits(max_targets=100, max_candidates=100, max_pairs=100)
    with pytest.raises(TooLargeError, match='160 pairs exceed the limit of 100'):
        _make(limits=limits)
    assert _make(limits=SizeLimits(max_targets=20, max_candidates=8, max_pairs=160))


def test_directional_candidates_over_the_limit_say_locations_and_headings():
    # 30 explicit locations x 360 headings: '10800 candidates exceed the limit of 5000' had
    # not said where 10,800 came from.
    locations = [[1.0 + 0.25 * k, 1.0 + 0.2 * (k % 7)] for k in range(30)]
    with pytest.raises(TooLargeError, match=r'^10800 candidates \(30 locations x 360 headings\) '
                                            r'exceed the limit of 5000$'):
        make_instance([[0, 0], [10, 0], [10, 10], [0, 10]], targets=[[5.0, 5.0]],
                      candidates=locations, model='constrained', min_angle_rad=0.5,
                      max_distance_m=5.0, field_of_view_rad=1.0, num_headings=360)


def _circle(count, radius=1.0, centre=(0.0, 0.0)):
    angles = 2.0 * math.pi * np.arange(count) / count
    return np.column_stack([centre[0] + radius * np.cos(angles),
                            centre[1] + radius * np.sin(angles)]).tolist()


def test_the_vertices_of_boundary_and_obstacles_are_limited(tmp_path, monkeypatch):
    # Instance files had no vertex limit (only the node's requests had max_vertices): a
    # boundary of 10^5 vertices was built and sampled, and each sight line then tested
    # against all 10^5 edges.  Now the count is refused before any polygon is built.
    from sensor_placement_ros.core import workspace as workspace_module
    built = []
    real_vertices = workspace_module._as_vertex_array    # (read first by every polygon)

    def recording_vertices(coordinates, what):
        built.append(what)
        return real_vertices(coordinates, what)

    monkeypatch.setattr(workspace_module, '_as_vertex_array', recording_vertices)
    boundary = _circle(100_000, radius=10.0)
    obstacles = [_circle(3, 0.5, (2.0, 2.0)), _circle(4, 0.5, (-2.0, -2.0))]
    data = {'boundary': boundary, 'obstacles': obstacles, 'target_spacing': 2.0,
            'candidate_spacing': 4.0, 'model': 'gdop', 'max_uncertainty': 100.0}
    message = 'the boundary and 2 obstacles have 100007 vertices, more than the limit of 2000'
    path = tmp_path / 'round.json'
    path.write_text(json.dumps(data), encoding='utf-8')
    for build in (lambda: check_instance_format(data, limits=SizeLimits()),
                  lambda: instance_from_dict(data),
                  lambda: load_instance(path),
                  lambda: make_instance(boundary, obstacles, target_spacing_m=2.0,
                                        candidate_spacing_m=4.0, max_uncertainty=100.0)):
        with pytest.raises(TooLargeError, match=message):
            build()
        assert built == []
    # At the limit it is accepted; the limit is one of the SizeLimits.
    data['boundary'] = _circle(1993, radius=10.0)
    assert len(instance_from_dict(data).workspace.boundary.exterior.coords) == 1994
    assert {'boundary', 'obstacle 0', 'obstacle 1'} <= set(built)     # (the spy sees builds)
    with pytest.raises(TooLargeError, match='have 2000 vertices, more than the limit of 1999'):
        instance_from_dict(data, limits=SizeLimits(max_vertices=1999))
    with pytest.raises(TooLargeError, match='limit of 1999'):
        check_instance_format(data, limits=SizeLimits(max_vertices=1999))
    # Without limits the format check leaves them to the receiver (the operator sends a
    # file to a node, whose max_vertices may be larger).
    data['boundary'] = boundary
    check_instance_format(data)


def test_explicit_points():
    instance = _make(targets=[[0.1, 0.1], [0.9, 0.9]], candidates=[[0, 0], [1, 0], [0.5, 1]])
    assert instance.targets.tolist() == [[0.1, 0.1], [0.9, 0.9]]
    assert instance.num_candidates == 3
    assert instance.explicit_targets and instance.explicit_candidates
    assert instance.target_spacing_m is None and instance.candidate_spacing_m is None
    # Points on the boundary of the hole are in the closed free space.
    assert _make(targets=[[0.4, 0.5]]).num_targets == 1
    # An empty list means "generate on the grid".
    assert _make(targets=[], candidates=[]).num_targets == 20


@pytest.mark.parametrize('targets, pattern', [
    ([[0.2, 0.2], [5.0, 5.0], [6.0, 6.0]], r'2 targets lie outside .* \(5, 5\) \(index 1\)'),
    ([[0.1, 0.1], [0.5, 0.5]], r'1 targets lie outside .* \(0.5, 0.5\) \(index 1\)'),
    ([[0.1, 0.1], [math.nan, 0.5]], 'targets: coordinates must be finite'),
    ([[0.1, 0.1, 0.1]], 'targets: expected'),
    (5, 'targets: expected'),
    ([['a', 'b']], 'targets: expected'),
])
def test_bad_targets(targets, pattern):
    with pytest.raises(InvalidRequestError, match=pattern):
        _make(targets=targets)


@pytest.mark.parametrize('candidates, pattern', [
    ([[0.2, 0.8]], 'at least 2 candidate'),
    ([[0.1, 0.1]], 'at least 2 candidate'),
    ([[0.1, 0.1], [-1.0, 0.5]], r'1 candidates lie outside .* \(-1, 0.5\) \(index 1\)'),
    ([[0.1, 0.1], [0.2, math.inf]], 'candidates: coordinates must be finite'),
])
def test_bad_candidates(candidates, pattern):
    with pytest.raises(InvalidRequestError, match=pattern):
        _make(candidates=candidates)


def test_too_coarse_target_grid_is_empty():
    thin = [[0.0, 0.0], [10.0, 0.0], [10.0, 0.01], [0.0, 0.01]]
    # One row of centres at y = 0.005 (inside) still exists: spacing 20 m gives 1 point.
    assert make_instance(thin, target_spacing_m=20.0, candidate_spacing_m=1.0,
                         max_uncertainty=5.0, include_boundary_vertices=False).num_targets == 1
    ring = [[0.0, 0.0], [3.0, 0.0], [3.0, 3.0], [0.0, 3.0]]
    hole = [[0.5, 0.5], [2.5, 0.5], [2.5, 2.5], [0.5, 2.5]]
    # The only centre (1.5, 1.5) is in the hole.
    with pytest.raises(InvalidRequestError, match='no targets'):
        make_instance(ring, [hole], target_spacing_m=10.0, candidate_spacing_m=0.5,
                      max_uncertainty=5.0, include_boundary_vertices=False)


def _assert_same(first, second):
    assert np.array_equal(first.targets, second.targets)
    assert np.array_equal(first.candidates, second.candidates)
    assert first.workspace.free_space.equals(second.workspace.free_space)
    assert first.workspace.boundary.equals(second.workspace.boundary)
    assert len(first.workspace.obstacles) == len(second.workspace.obstacles)
    for name in ('max_uncertainty', 'min_angle_rad', 'max_distance_m', 'target_spacing_m',
                 'candidate_spacing_m', 'include_boundary_vertices', 'name'):
        assert getattr(first, name) == getattr(second, name), name
    assert first.model.name == second.model.name


@pytest.mark.parametrize('suffix', ['.json', '.yaml', '.yml'])
@pytest.mark.parametrize('overrides', [
    {},
    {'model': 'range', 'max_uncertainty': 1.5, 'min_angle_rad': 0.3, 'name': 'office'},
    {'model': 'constrained', 'max_uncertainty': None, 'min_angle_rad': math.pi / 4,
     'max_distance_m': 0.4, 'include_boundary_vertices': False},
    {'targets': [[0.1, 0.2], [0.3, 0.9]], 'candidates': [[0.0, 0.0], [1.0, 1.0], [0.2, 0.8]]},
    {'boundary': SQUARE[::-1], 'obstacles': [[[0.5, 0.5], [1.5, 0.5], [1.5, 1.5]]]},
])
def test_round_trip(tmp_path, suffix, overrides):
    original = _make(**overrides)
    path = tmp_path / f'instance{suffix}'
    save_instance(original, path)
    text = path.read_text()
    data = json.loads(text) if suffix == '.json' else yaml.safe_load(text)
    assert 'boundary' in data and 'model' in data
    loaded = load_instance(path)
    _assert_same(original, loaded)
    assert loaded.explicit_targets == original.explicit_targets


@pytest.mark.parametrize('suffix', ['.json', '.yaml'])
def test_round_trip_with_points(tmp_path, suffix):
    original = _make()
    path = tmp_path / f'points{suffix}'
    save_instance(original, path, with_points=True)
    loaded = load_instance(path)
    assert np.array_equal(original.targets, loaded.targets)
    assert np.array_equal(original.candidates, loaded.candidates)
    assert loaded.explicit_targets and loaded.explicit_candidates


def test_to_dict_writes_unlimited_as_zero():
    data = instance_to_dict(_make(model='constrained', max_uncertainty=None,
                                  min_angle_rad=0.5))
    assert data['max_uncertainty'] == 0.0 and data['max_distance'] == 0.0
    assert data['min_angle'] == 0.5
    assert 'targets' not in data and 'candidates' not in data
    assert data['target_spacing'] == 0.25
    json.dumps(data)          # plain types only


def test_documented_yaml_file(tmp_path):
    path = tmp_path / 'office.yaml'
    path.write_text("""
name: office_floor
boundary: [[0, 0], [4, 0], [4, 3], [0, 3]]
obstacles:
  - [[1, 1], [2, 1], [2, 2], [1, 2]]
target_spacing: 0.5
candidate_spacing: 1.0
include_boundary_vertices: true
model: constrained
max_uncertainty: 0
min_angle: 0.785398
max_distance: 2.5
""")
    instance = load_instance(path)
    assert instance.name == 'office_floor'
    assert instance.model.name == 'constrained'
    assert instance.max_uncertainty == math.inf
    assert instance.min_angle_rad == pytest.approx(math.pi / 4, abs=1e-6)
    assert instance.max_distance_m == 2.5
    assert instance.workspace.area_m2 == pytest.approx(11.0)
    # 8 x 6 centres minus the 4 in the box, plus 4 corners.
    assert instance.num_targets == 48 - 4 + 4


@pytest.mark.parametrize('data, pattern', [
    ({'boundary': SQUARE, 'target_spacing': 0.5, 'candidate_spacing': 0.5,
      'max_uncertainty': 2.0, 'colour': 'red'}, 'unknown instance keys: colour'),
    ({'boundary': SQUARE, 'max_uncertainty': 2.0, 'spacing': 1, 'U': 2},
     'unknown instance keys: U, spacing'),
    ({'target_spacing': 0.5, 'candidate_spacing': 0.5, 'max_uncertainty': 2.0},
     'needs a boundary'),
    ([SQUARE], 'must be a mapping'),
    ('boundary', 'must be a mapping'),
    (None, 'must be a mapping'),
    ({'boundary': SQUARE, 'obstacles': 5, 'target_spacing': 0.5, 'candidate_spacing': 0.5,
      'max_uncertainty': 2.0}, 'obstacles'),
    ({'boundary': SQUARE, 'targets': 5, 'candidate_spacing': 0.5, 'max_uncertainty': 2.0},
     'targets'),
    ({'boundary': SQUARE, 'model': ['gdop'], 'target_spacing': 0.5, 'candidate_spacing': 0.5,
      'max_uncertainty': 2.0}, 'unknown model'),
    ({'boundary': SQUARE, 'target_spacing': 0.5, 'candidate_spacing': 0.5,
      'max_uncertainty': 2.0, 'min_angle': [1]}, 'min_angle'),
])
def test_instance_from_dict_rejections(data, pattern):
    with pytest.raises(InvalidRequestError, match=pattern):
        instance_from_dict(data)


_GRIDS = {'boundary': SQUARE, 'target_spacing': 0.5, 'candidate_spacing': 0.5,
          'max_uncertainty': 2.0}


@pytest.mark.parametrize('changes, pattern', [
    # YAML's yes/on/true are booleans; float() would read them as 1.
    ({'min_angle': True}, r'min_angle must be a number, got True'),
    ({'target_spacing': True}, r'target_spacing must be a number, got True'),
    ({'max_distance': True}, r'max_distance must be a number, got True'),
    ({'max_uncertainty': True}, r'max_uncertainty must be a number, got True'),
    # Integers float() cannot hold: a message, not an OverflowError (cut to 40 characters).
    ({'min_angle': 10**400}, r'min_angle must be a number, got 10{36}\.\.\.$'),
    ({'target_spacing': 10**400}, r'target_spacing must be a number'),
    ({'boundary': [[0, 0], [10**400, 0], [1, 1]]}, r'boundary: vertices are not numbers'),
    ({'targets': [[10**400, 0.5]]}, r'targets: expected a list of \[x, y\] points'),
    # Complex numbers would lose their imaginary part.
    ({'targets': [[0.5 + 1j, 0.5]]}, r'targets: expected a list of \[x, y\] points'),
    ({'boundary': [[0, 0], [1j, 0], [1, 1]]}, r'boundary: vertices are not numbers'),
    # Falsy values are values, not "missing".
    ({'obstacles': 0}, r'obstacles: expected a list of polygons'),
    ({'obstacles': ''}, r'obstacles: expected a list of polygons'),
    # (a mapping was iterated for its keys: "obstacle 0: vertices are not numbers ... 'a'")
    ({'obstacles': {'a': 1}}, r"obstacles: expected a list of polygons .*, got \{'a': 1\}"),
    ({'min_angle': ''}, r'min_angle must be a number'),
    # Spacings are checked even where explicit points make them unused.
    ({'targets': [[0.5, 0.5]], 'target_spacing': -5},
     r'target_spacing must be a positive number of metres, got -5$'),
    # (-1 was called 'not non-negative', although 0 is refused too; 0 passed the file
    # check, so the operator sent it as 'the node's default' where the CLI refused it)
    ({'targets': [[0.5, 0.5]], 'target_spacing': 0},
     r'target_spacing must be a positive number of metres, got 0$'),
    ({'candidate_spacing': float('nan')},
     r'candidate_spacing must be a positive number of metres, got nan$'),
    ({'candidates': [[0.1, 0.1], [0.9, 0.9]], 'candidate_spacing': 'abc'},
     r'candidate_spacing must be a number'),
    # A repeated candidate is named (it used to fail later as "add candidates near them").
    ({'candidates': [[0.1, 0.1], [0.9, 0.1], [0.9, 0.9], [0.9, 0.1]]},
     r'candidates 1 and 3 are the same point \(0\.9, 0\.1\)'),
])
def test_values_that_would_be_read_wrong_are_refused(changes, pattern):
    with pytest.raises(InvalidRequestError, match=pattern):
        instance_from_dict({**_GRIDS, **changes})


@pytest.mark.parametrize('key', [1, None, 2.5])
def test_instance_keys_must_be_names(key):
    with pytest.raises(InvalidRequestError, match='instance keys must be names'):
        instance_from_dict({**_GRIDS, key: 2})


@pytest.mark.parametrize('name, text, pattern', [
    ('repeated.yaml', 'boundary: [[0, 0], [1, 0], [1, 1], [0, 1]]\nmin_angle: 0.1\n'
     'max_uncertainty: 2\ntarget_spacing: 0.5\ncandidate_spacing: 0.5\nmin_angle: 0.7\n',
     r"repeated\.yaml: line 6: the key 'min_angle' appears twice in one mapping"),
    ('repeated.json', '{"boundary": [[0, 0], [1, 0], [1, 1], [0, 1]], "max_uncertainty": 2, '
     '"max_uncertainty": 3}', r"repeated\.json: the key 'max_uncertainty' appears twice"),
    ('two.yaml', 'boundary: [[0, 0], [1, 0], [1, 1]]\n---\nboundary: [[0, 0], [2, 0], [2, 2]]\n',
     r'two\.yaml holds 2 YAML documents'),
])
def test_instance_files_that_say_two_things_are_refused(tmp_path, name, text, pattern):
    path = tmp_path / name
    path.write_text(text, encoding='utf-8')
    with pytest.raises(InvalidRequestError, match=pattern):
        load_instance(path)


@pytest.mark.parametrize('text, suffix, message', [
    ('[1, 2, 3]', '.json', r'holds \[1, 2, 3\], not a mapping of the documented keys'),
    ('[1, 2, 3]', '.yaml', r'holds \[1, 2, 3\], not a mapping of the documented keys'),
    ('42', '.json', 'holds 42, not a mapping of the documented keys'),
    ('42', '.yaml', 'holds 42, not a mapping of the documented keys'),
    ('just a string', '.yaml', "holds 'just a string', not a mapping of the documented keys"),
    ('', '.yaml', 'is empty: it holds one mapping of the documented keys'),
    # An empty JSON file had said 'is not valid JSON/YAML: Expecting value' (test audit).
    ('', '.json', 'is empty: it holds one mapping of the documented keys'),
    (' \n', '.json', 'is empty: it holds one mapping of the documented keys'),
    ('just a string', '.json', 'is not valid JSON/YAML: Expecting value: line 1 column 1'),
])
def test_non_mapping_files_rejected(tmp_path, text, suffix, message):
    path = tmp_path / f'bad{suffix}'
    path.write_text(text)
    with pytest.raises(InvalidRequestError, match=message):
        load_instance(path)


@pytest.mark.parametrize('text, suffix, where', [
    ('{"boundary": [', '.json', 'line 1 column 15'),
    ('boundary: [[0, 0]', '.yaml', 'at line 1, column 18 (while parsing a flow sequence)'),
    ('a: b: c', '.yaml', 'mapping values are not allowed here at line 1, column 5'),
    # The problem and its place, not PyYAML's first line alone ('while parsing a flow
    # sequence'), which named neither (found by the operator review).
    ('boundary: [[0, 0], [10, 0]\nmodel: gdop\n', '.yaml',
     "expected ',' or ']', but got '<scalar>' at line 2, column 1"),
])
def test_malformed_files_rejected(tmp_path, text, suffix, where):
    path = tmp_path / f'broken{suffix}'
    path.write_text(text)
    with pytest.raises(InvalidRequestError, match='not valid JSON/YAML') as error:
        load_instance(path)
    assert where in str(error.value) and '\n' not in str(error.value)


def test_unreadable_paths(tmp_path):
    with pytest.raises(InvalidRequestError, match='cannot read instance file'):
        load_instance(tmp_path / 'missing.yaml')
    with pytest.raises(InvalidRequestError, match='cannot read instance file'):
        load_instance(tmp_path)                      # a directory
    binary = tmp_path / 'binary.yaml'
    binary.write_bytes(b'\xff\xfe\x00boundary')
    with pytest.raises(InvalidRequestError, match='cannot read instance file'):
        load_instance(binary)


def test_yaml_reader_accepts_json_text(tmp_path):
    path = tmp_path / 'instance.yaml'
    path.write_text(json.dumps({'boundary': SQUARE, 'target_spacing': 0.5,
                                'candidate_spacing': 0.5, 'max_uncertainty': 3.0}))
    assert load_instance(path).num_targets == 4 + 4


junk = st.one_of(
    st.none(), st.booleans(), st.integers(-3, 3), st.floats(allow_nan=True),
    st.text(max_size=4), st.just(SQUARE), st.just([HOLE]), st.just('gdop'),
    st.lists(st.lists(st.floats(-2, 2), max_size=3), max_size=4),
    # What YAML/JSON and Python callers can also hand over: integers no float holds, complex
    # numbers, mappings, and those inside point lists.
    st.just(10**400), st.complex_numbers(max_magnitude=2.0), st.just({'x': 1.0}),
    st.lists(st.lists(st.one_of(st.floats(-2, 2), st.just(10**400),
                                st.complex_numbers(max_magnitude=2.0)),
                      min_size=2, max_size=2), min_size=3, max_size=4))
keys = st.one_of(
    st.sampled_from(['name', 'boundary', 'obstacles', 'targets', 'candidates',
                     'target_spacing', 'candidate_spacing', 'include_boundary_vertices',
                     'model', 'max_uncertainty', 'min_angle', 'max_distance', 'other']),
    st.sampled_from([1, None, 2.5]))     # YAML allows keys that are not strings


@settings(max_examples=300, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(st.dictionaries(keys, junk, max_size=12))
def test_property_junk_dicts_give_typed_errors(data):
    """Whatever the file holds, the reader returns an instance or a SensorPlacementError."""
    _check_instance_or_typed_error(data)


def _check_instance_or_typed_error(data):
    """Read ``data``; a SensorPlacementError is fine, an instance must be sound."""
    limits = SizeLimits(max_targets=200, max_candidates=200, max_pairs=40_000)
    try:
        instance = instance_from_dict(data, limits=limits)
    except SensorPlacementError:
        return
    assert instance.num_targets >= 1 and instance.num_candidates >= 2
    assert np.all(np.isfinite(instance.targets)) and np.all(np.isfinite(instance.candidates))
    assert instance.workspace.contains(instance.targets).all()


plausible = st.one_of(st.floats(0.3, 2.0), st.sampled_from(['gdop', 'range', 'constrained']),
                      st.just([HOLE]), st.just('lab'), st.just(True))
names = st.sampled_from(['name', 'obstacles', 'targets', 'candidates', 'target_spacing',
                         'candidate_spacing', 'include_boundary_vertices', 'model',
                         'max_uncertainty', 'min_angle', 'max_distance'])


@settings(max_examples=200, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(st.dictionaries(names, st.one_of(junk, plausible), max_size=2))
def test_property_junk_in_a_valid_file_gives_an_instance_or_a_typed_error(changes):
    # Junk or plausible values in one or two keys of a valid file, so that some examples
    # build (about 15 of 200; in the test above every one of 300 ended in the error).
    data = {'boundary': SQUARE, 'target_spacing': 0.5, 'candidate_spacing': 0.5,
            'max_uncertainty': 3.0}
    data.update(changes)
    _check_instance_or_typed_error(data)


def test_the_valid_file_of_the_property_test_builds_with_harmless_changes():
    # So the property test above also checks built instances, not only errors.
    # The 1 m square at 0.5 m: 4 cell centres (0.25, 0.75)^2 plus the 4 corners, of targets
    # and of candidates; HOLE covers no centre.  Each change is read, not dropped.
    corners_and_centres = sorted([[x, y] for x in (0.0, 1.0) for y in (0.0, 1.0)]
                                 + [[x, y] for x in (0.25, 0.75) for y in (0.25, 0.75)])
    for changes, read in (({}, {}), ({'name': 'lab'}, {'name': 'lab'}),
                          ({'obstacles': [HOLE]}, {'obstacles': 1}),
                          ({'max_distance': 2}, {'max_distance_m': 2.0})):
        data = {'boundary': SQUARE, 'target_spacing': 0.5, 'candidate_spacing': 0.5,
                'max_uncertainty': 3.0, **changes}
        instance = instance_from_dict(data)
        assert sorted(instance.targets.tolist()) == corners_and_centres
        assert sorted(instance.candidates.tolist()) == corners_and_centres
        assert instance.max_uncertainty == 3.0
        assert (instance.name, len(instance.workspace.obstacles), instance.max_distance_m) == \
            (read.get('name', ''), read.get('obstacles', 0), read.get('max_distance_m', math.inf))


_NUMBERS = ('target_spacing', 'candidate_spacing', 'max_uncertainty', 'min_angle',
            'max_distance')


@settings(max_examples=100, deadline=None)
@given(st.sampled_from(_NUMBERS), st.booleans())
def test_property_a_boolean_is_never_read_as_a_number(key, flag):
    """No numeric field reads a boolean (YAML's yes/no/on/off) as 1 or 0."""
    data = {'boundary': SQUARE, 'target_spacing': 0.5, 'candidate_spacing': 0.5,
            'model': 'gdop', 'max_uncertainty': 2.0, key: flag}
    with pytest.raises(InvalidRequestError, match=f'{key} must be a number, got {flag}'):
        instance_from_dict(data)


def test_the_format_check_leaves_the_model_set_up_to_the_node():
    # No model, no threshold: the node fills them in, so the format is fine ...
    check_instance_format({'boundary': SQUARE, 'target_spacing': 0.1})
    with pytest.raises(InvalidRequestError, match='needs a positive finite max_uncertainty'):
        instance_from_dict({'boundary': SQUARE, 'target_spacing': 0.1})   # ... not a model
    # ... but what any node would refuse or misread is refused here.
    for data, pattern in [({'boundary': SQUARE, 'target_spacing': True}, 'must be a number'),
                          ({'boundary': SQUARE, 'colour': 'red'}, 'unknown instance keys'),
                          ({'boundary': [[0, 0], [1, 1], [1, 0], [0, 1]]}, 'not simple'),
                          ({'boundary': SQUARE, 'candidates': [[1, 1], [1, 1]]},
                           'are the same point'),
                          ({'obstacles': []}, 'needs a boundary')]:
        with pytest.raises(InvalidRequestError, match=pattern):
            check_instance_format(data)


def test_an_instance_name_must_be_a_string_and_null_means_none():
    base = {'boundary': SQUARE, 'target_spacing': 0.5, 'candidate_spacing': 1.0,
            'model': 'gdop', 'max_uncertainty': 2.0}
    for bad in ([1, 2], {'a': 1}, 3, True):
        with pytest.raises(InvalidRequestError, match='name must be a string'):
            instance_from_dict(dict(base, name=bad))
    assert instance_from_dict(dict(base, name=None)).name == ''   # not 'None'
    assert instance_from_dict(dict(base, name='office')).name == 'office'


@pytest.mark.parametrize('suffix', ['.yaml', '.json'])
def test_a_deeply_nested_file_is_an_invalid_request_not_a_recursion_error(tmp_path, suffix):
    path = tmp_path / f'deep{suffix}'
    path.write_text('{"boundary": ' + '[' * 100_000 + ']' * 100_000 + '}', encoding='utf-8')
    with pytest.raises(InvalidRequestError, match='nested too deeply'):
        load_instance(path)


def test_a_fifo_or_a_device_is_refused_without_reading_it(tmp_path):
    fifo = tmp_path / 'fifo.yaml'
    os.mkfifo(fifo)
    start = time.monotonic()
    for path in (fifo, '/dev/zero'):     # (a FIFO blocked; /dev/zero ran out of memory)
        with pytest.raises(InvalidRequestError, match='not a regular file'):
            load_instance(path)
    assert time.monotonic() - start < 5.0


def test_files_beyond_the_byte_and_value_limits_are_too_large(tmp_path):
    huge = tmp_path / 'huge.json'
    huge.write_bytes(b' ' * (MAX_FILE_BYTES + 1))
    with pytest.raises(TooLargeError, match=f'limit of {MAX_FILE_BYTES} bytes'):
        load_instance(huge)
    # A few hundred bytes whose aliases expand to 2 x 10^7 numbers: refused before numpy
    # walks them (it took seconds and memory for each level more).
    nested = '&a0 [1.0, 2.0]'
    for k in range(1, 8):
        nested = f'&a{k} [{nested}' + f', *a{k - 1}' * 9 + ']'
    laughs = tmp_path / 'laughs.yaml'
    laughs.write_text('boundary: [[0, 0], [1, 0], [1, 1]]\nmax_uncertainty: 2\n'
                      f'target_spacing: 0.5\ncandidate_spacing: 0.5\nobstacles: {nested}\n',
                      encoding='utf-8')
    assert laughs.stat().st_size < 1000
    with pytest.raises(TooLargeError, match=f'limit of {MAX_FILE_VALUES} values'):
        load_instance(laughs)


@pytest.mark.parametrize('text, message', [
    ('', 'is empty'), ('# only a comment\n', 'is empty'),
    ('[1, 2]', 'holds [1, 2], not a mapping')])
def test_an_empty_or_non_mapping_instance_file_says_so(tmp_path, text, message):
    path = tmp_path / 'room.yaml'
    path.write_text(text, encoding='utf-8')
    with pytest.raises(InvalidRequestError) as caught:
        load_instance(path)
    assert message in str(caught.value) and str(path) in str(caught.value)


def test_an_empty_path_is_named_as_such_not_as_the_current_directory():
    with pytest.raises(InvalidRequestError, match='the path is empty'):
        load_instance('')


@pytest.mark.parametrize('key', ['target_spacing', 'candidate_spacing'])
def test_an_infinite_spacing_is_not_said_to_mean_none(key):
    data = {'boundary': SQUARE, 'target_spacing': 0.5, 'candidate_spacing': 0.5,
            'max_uncertainty': 2.0, key: math.inf}
    with pytest.raises(InvalidRequestError) as caught:
        check_instance_format(data)
    assert f'{key} must be a positive number of metres, got inf' in str(caught.value)
    assert 'none' not in str(caught.value)       # (0 is refused for a spacing)


@pytest.mark.parametrize('value', [0, 0.0, -1.0])
def test_the_format_check_refuses_a_spacing_make_instance_refuses(value):
    # check_instance_format passed a spacing of 0, so the operator sent it to the node as
    # 'the node's default' where the CLI (make_instance) refused the same file.
    for key in ('target_spacing', 'candidate_spacing'):
        with pytest.raises(InvalidRequestError,
                           match=f'{key} must be a positive number of metres'):
            check_instance_format({**_GRIDS, key: value})
