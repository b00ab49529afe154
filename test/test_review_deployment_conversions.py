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
Tests from the review of deployment files, localize's blame and the message conversions.

Each reproduces a defect found in that review: a hostile deployment file that escaped as a
raw exception or loaded with another meaning, a far-off bearing test that named a good
camera, a conversion that let a raw error through.
"""

import hashlib
import json
import re

import numpy as np
import pytest
from rclpy.serialization import deserialize_message, serialize_message
from sensor_placement_interfaces.srv import ComputePlacement
from sensor_placement_ros.conversions import instance_dict_to_request
from sensor_placement_ros.core.deployment import _canonical, Deployment, load_deployment
from sensor_placement_ros.core.errors import (DeploymentFileError, InconsistentBearingsError,
                                              InvalidRequestError)
from sensor_placement_ros.core.instance import make_instance
from sensor_placement_ros.core.triangulation import bearing_rad

ROOM = [[0.0, 0.0], [10.0, 0.0], [10.0, 10.0], [0.0, 10.0]]
CORNERS = [[1.0, 1.0], [9.0, 1.0], [9.0, 9.0], [1.0, 9.0]]


def corner_network(**kwargs):
    """Return four gdop cameras near the corners of the empty 10 m x 10 m room."""
    instance = make_instance(ROOM, [], target_spacing_m=2.0, candidate_spacing_m=2.0,
                             model='gdop', max_uncertainty=200.0)
    return Deployment.from_placement(instance, CORNERS, max_uncertainty=12.5,
                                     bearing_stddev_rad=0.01, stamp_s=1.0, **kwargs)


def write_document(path, deployment_payload, **fields):
    """Write a deployment file of ``deployment_payload`` with its checksum (and ``fields``)."""
    document = {'format': 'sensor_placement_ros.deployment', 'version': 1,
                'sha256': hashlib.sha256(_canonical(deployment_payload)).hexdigest(),
                'deployment': deployment_payload, **fields}
    path.write_text(json.dumps(document))


@pytest.mark.parametrize('text', ['[' * 100_000 + ']' * 100_000,
                                  '{"a": ' * 50_000 + '1' + '}' * 50_000])
def test_a_file_nested_too_deeply_is_a_deployment_file_error_and_the_backup_serves(
        tmp_path, text):
    # json's decoder raised RecursionError, which load_deployment let through: the node's
    # start-up catches SensorPlacementError only, so one such file stopped it.
    path = tmp_path / 'deployment.json'
    path.write_text(text)
    with pytest.raises(DeploymentFileError, match='nests JSON arrays or objects too deeply'):
        load_deployment(path, fallback=False)
    good = corner_network()
    (tmp_path / 'deployment.json.bak').write_bytes(good.file_bytes())
    loaded = load_deployment(path)
    assert loaded.network_id == good.network_id and 'too deeply' in loaded.load_warning


@pytest.mark.parametrize('where, key, value, message', [
    # 'no' and 'false' are true in Python: an edited file had loaded as an open-plane network.
    ('top', 'open_plane', 'false', "open_plane must be true or false, got 'false'"),
    ('top', 'open_plane', 0, 'open_plane must be true or false, got 0'),
    # Strings and booleans had been read as the numbers float() made of them.
    ('sensor', 'x', '3', "the x of cam_01 must be a number, got '3'"),
    ('sensor', 'y', True, 'the y of cam_01 must be a number, got True'),
    ('sensor', 'heading', '1.0', "the heading of cam_01 must be a number, got '1.0'"),
    ('sensor', 'bearing_stddev', '0.01', 'the bearing_stddev of cam_01 must be a number'),
    ('top', 'stamp', '5', "stamp must be a number, got '5'"),
    ('top', 'stamp', True, 'stamp must be a number, got True'),
    ('top', 'max_uncertainty', True, 'max_uncertainty must be a number, got True'),
    ('top', 'max_uncertainty', -1.0, 'max_uncertainty must be a number >= 0 or null'),
    ('top', 'uncertainty_factor', '6', "uncertainty_factor must be a number, got '6'"),
    # int() had cut 2.7 to 2 and taken '7' and -5 for counts.
    ('top', 'lower_bound', 2.7, 'lower_bound must be an integer >= 0, got 2.7'),
    ('top', 'lower_bound', -5, 'lower_bound must be an integer >= 0, got -5'),
    ('top', 'num_targets', '7', "num_targets must be an integer >= 0, got '7'"),
    ('top', 'num_candidates', True, 'num_candidates must be an integer >= 0, got True'),
    # str() had made names of any value.
    ('top', 'algorithm', ['greedy'], "algorithm must be a string, got ['greedy']"),
    ('top', 'status', {}, 'status must be a string, got {}'),
    ('top', 'model', 5, 'model must be a string, got 5'),
    # dict() of a list had said 'cannot convert dictionary update sequence element #0'.
    ('top', 'instance', [1, 2], 'instance must be a mapping, got [1, 2]'),
    ('top', 'sensors', {'a': 1}, 'sensors must be a list of {id, x, y, ...} mappings'),
])
def test_a_field_of_the_wrong_type_is_a_deployment_file_error_naming_it(
        tmp_path, where, key, value, message):
    data = corner_network().to_dict()
    if where == 'sensor':
        data['sensors'][1][key] = value
    else:
        data[key] = value
    path = tmp_path / 'deployment.json'
    write_document(path, data)
    with pytest.raises(DeploymentFileError) as raised:
        load_deployment(path, fallback=False)
    assert message in str(raised.value) and str(path) in str(raised.value)


def test_a_boolean_format_version_is_no_version_1(tmp_path):
    # true == 1 in Python: a file of version true had loaded as version 1.
    path = tmp_path / 'deployment.json'
    write_document(path, corner_network().to_dict(), version=True)
    with pytest.raises(DeploymentFileError, match='has format version True; this node reads '
                                                  'version 1'):
        load_deployment(path, fallback=False)


@pytest.mark.parametrize('heading, view, message', [
    # Wider than a full turn: served as omnidirectional, published with 7 rad.
    (None, 7.0, r'the field_of_view of cam_02 must be in \[0.03491, 2\*pi\] rad'),
    (1.0, 7.0, r'the field_of_view of cam_02 must be in \[0.03491, 2\*pi\] rad'),
    # Narrower than make_instance allows (2 deg).
    (1.0, 1e-6, r'the field_of_view of cam_02 must be in \[0.03491, 2\*pi\] rad'),
    # A view without a heading: served as omnidirectional, published as a 3 rad camera.
    (None, 3.0, 'cam_02 has no heading .* but a field_of_view of 3 rad'),
])
def test_a_field_of_view_no_camera_of_make_instance_has_is_refused(tmp_path, heading, view,
                                                                   message):
    data = corner_network().to_dict()
    data['sensors'][2].update(heading=heading, field_of_view=view)
    path = tmp_path / 'deployment.json'
    write_document(path, data)
    with pytest.raises(DeploymentFileError, match=message):
        load_deployment(path, fallback=False)


def test_a_good_bearing_contradicted_by_the_others_fix_is_not_blamed_alone():
    # cam_01's bearing is 0.36 rad off the robot at (3, 9); the others are within 0.007 rad.
    # The fix of all four is drawn onto cam_03.  Without cam_01 the others meet at (3.0, 8.95)
    # (chi2 0.007), but without cam_03 the three left, cam_01 among them, bend to (3.7, 7.8)
    # (chi2 1.5 for 1 degree of freedom, p = 0.22) and put cam_03's bearing 62 sigma off,
    # more than cam_01's 18 sigma: the message had named cam_03 alone ('check its bearing,
    # id and calibration, or send the bearings without it'), a good camera.
    instance = make_instance(ROOM, [], target_spacing_m=2.0, candidate_spacing_m=2.0,
                             model='gdop', max_uncertainty=200.0)
    cameras = [[5.7, 4.8], [6.7, 8.5], [6.1, 3.5], [2.9, 8.2]]
    network = Deployment.from_placement(instance, cameras, 12.5, 0.01, stamp_s=1.0)
    truth = bearing_rad(np.array(cameras), np.array([3.0, 9.0]))
    bearings = [2.149, 3.37, 2.088, 1.444]
    assert np.abs(np.delete(np.subtract(bearings, truth), 1)).max() < 0.007
    with pytest.raises(InconsistentBearingsError) as raised:
        network.localize(network.ids, bearings)
    message = str(raised.value)
    assert re.search(r'without cam_01 the others fix \(2.995, 8.949\), from where its '
                     r'bearing is 0.349 rad off \(17.9 sigma', message), message
    assert 'contradicts cam_03 too, so which bearing is wrong is not certain' in message
    assert 'agree best without cam_01: chi2 0.00728 for 1 degree(s) of freedom' in message
    assert message.endswith('check the bearings, ids and calibration of cam_01, cam_03')


@pytest.mark.parametrize('extra, message', [
    # Raw exceptions, where the docstring promises InvalidRequestError for non-numbers.
    ({'target_spacing': 10 ** 400}, 'int too large to convert to float'),      # OverflowError
    ({'candidate_headings': [10 ** 400]}, 'int too large to convert to float'),
    ({'num_headings': float('inf')}, 'num_headings must be a whole number'),    # OverflowError
    ({'boundary': [{'x': 0.0, 'y': 0.0}] * 3}, 'not a number or a'),           # KeyError 0
    # int() had cut 2.7 to 2 headings and read true as 1 and '3' as 3.
    ({'num_headings': 2.7}, 'num_headings must be a whole number in 0..65535, got 2.7'),
    ({'num_headings': True}, 'num_headings must be a whole number in 0..65535, got True'),
    ({'num_headings': '3'}, "num_headings must be a whole number in 0..65535, got '3'"),
    # The uint16 field is not checked when set: -1 failed serialisation with a SystemError.
    ({'num_headings': -1}, 'num_headings must be a whole number in 0..65535, got -1'),
    ({'num_headings': 65896}, 'num_headings must be a whole number in 0..65535, got 65896'),
])
def test_an_instance_value_no_request_can_carry_is_an_invalid_request(extra, message):
    data = {'boundary': ROOM, 'field_of_view': 1.5, **extra}
    with pytest.raises(InvalidRequestError, match=re.escape(message)):
        instance_dict_to_request(data)


def test_num_headings_goes_over_the_wire_as_given():
    # 65,896 had been serialised as 65,896 mod 65,536 = 360, a count the node accepts.
    for count in (0, 8, 8.0, np.int64(360), 65535):
        request = instance_dict_to_request({'boundary': ROOM, 'num_headings': count})
        wire = deserialize_message(serialize_message(request), ComputePlacement.Request)
        assert wire.num_headings == int(count)
