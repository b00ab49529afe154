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
Review tests of the deployment file's load and save paths: sizes and what a file may hold.

The deployments are test_deployment's four cameras in a 10 m x 10 m room with a pillar; the
files are written with a valid checksum, so each one is refused (or loaded) for its content.
"""

import pytest
from sensor_placement_ros.core import deployment as module
from sensor_placement_ros.core.deployment import Deployment, load_deployment, MAX_VERTICES
from sensor_placement_ros.core.errors import DeploymentFileError
from sensor_placement_ros.core.workspace import Workspace
from test_core_review_deployment import write_with_checksum
from test_deployment import make_deployment


def room_with_vertices(count):
    """Return make_deployment's payload with ``count`` vertices in all: its floor subdivided."""
    payload = make_deployment().to_dict()
    pillar = payload['instance']['obstacles'][0]
    floor = count - len(pillar) - 2          # the floor's points, (0, 0) to (10, 0)
    payload['instance']['boundary'] = [[10.0 * k / (floor - 1), 0.0] for k in range(floor)] \
        + [[10.0, 10.0], [0.0, 10.0]]
    return payload


def test_a_file_over_max_vertices_is_refused_before_its_workspace_is_built(tmp_path,
                                                                           monkeypatch):
    # 33,331 small triangles east of the cameras, a valid room of 100,001 vertices: it had
    # been built (seconds here; 650,000 triangles, 64 MB, had held a node's start-up 150 s).
    payload = make_deployment().to_dict()
    columns = 1389
    payload['instance']['boundary'] = [[0.0, 0.0], [12.0 + 0.4 * columns, 0.0],
                                       [12.0 + 0.4 * columns, 10.0], [0.0, 10.0]]
    triangles = [[[x, y], [x + 0.1, y], [x, y + 0.1]]
                 for x in (11.0 + 0.4 * i for i in range(columns))
                 for y in (0.2 + 0.4 * j for j in range(24))][:33_331]
    payload['instance']['obstacles'] += triangles
    built = []
    original = Workspace.from_coordinates.__func__

    def spy(cls, *args, **kwargs):
        built.append(args)
        return original(cls, *args, **kwargs)

    monkeypatch.setattr(Workspace, 'from_coordinates', classmethod(spy))
    path = tmp_path / 'deployment.json'
    write_with_checksum(path, payload)
    with pytest.raises(DeploymentFileError, match=r'deployment.json: the instance boundary and '
                                                  r'obstacles have 100001 vertices, more than '
                                                  r'the limit of 100000 of a deployment'):
        load_deployment(path)
    assert built == []


def test_a_file_at_max_vertices_loads_and_saves_again(tmp_path):
    payload = room_with_vertices(MAX_VERTICES)
    write_with_checksum(tmp_path / 'deployment.json', payload)
    loaded = load_deployment(tmp_path / 'deployment.json')
    assert len(loaded.instance_data['boundary']) == MAX_VERTICES - 4
    assert loaded.assign([5.0, 3.5]) == make_deployment().assign([5.0, 3.5])
    loaded.save(tmp_path / 'again.json')
    assert load_deployment(tmp_path / 'again.json', fallback=False) == loaded


def test_a_deployment_over_max_vertices_is_not_written(tmp_path):
    # A node with max_vertices above the limit can compute such a network; its file had been
    # written and then refused at the next start-up.
    payload = room_with_vertices(MAX_VERTICES + 1)
    loaded = make_deployment()
    large = Deployment(sensors=loaded.sensors, instance_data=payload['instance'],
                       model=loaded.model, max_uncertainty=loaded.max_uncertainty)
    assert large.assign([5.0, 3.5]) == loaded.assign([5.0, 3.5])
    with pytest.raises(DeploymentFileError, match=r'not written: its boundary and obstacles '
                                                  r'have 100001 vertices, more than the limit '
                                                  r'of 100000'):
        large.save(tmp_path / 'deployment.json')
    assert list(tmp_path.iterdir()) == []


@pytest.mark.parametrize('key, given, twice', [
    ('format', '"format": "sensor_placement_ros.deployment"',
     '"format": "other", "format": "sensor_placement_ros.deployment"'),
    ('sha256', '"sha256": "', '"sha256": "0", "sha256": "'),
    ('model', '"model": "gdop"', '"model": "range", "model": "gdop"'),     # the deployment's
    ('x', '"x": 1.0, "y": 1.0', '"x": 5.0, "x": 1.0, "y": 1.0'),           # cam_00's
    ('max_uncertainty', '"max_uncertainty": 200.0',                          # the instance's
     '"max_uncertainty": 0.0, "max_uncertainty": 200.0'),
])
def test_a_key_given_twice_at_any_depth_is_refused(tmp_path, key, given, twice):
    # json keeps the last value and the checksum covers what was parsed: an edited copy, the
    # first value of a key what a reader of the file sees, had loaded and been served.
    path = tmp_path / 'deployment.json'
    write_with_checksum(path, make_deployment().to_dict())
    text = path.read_text()
    assert given in text
    path.write_text(text.replace(given, twice, 1))
    with pytest.raises(DeploymentFileError,
                       match=f'deployment.json is no deployment file the package wrote: the '
                             f"key '{key}' appears twice in one object"):
        load_deployment(path)


def test_a_deployment_whose_file_would_exceed_max_file_bytes_is_not_written(tmp_path,
                                                                            monkeypatch):
    # The instance's explicit targets are written too: with a raised max_targets a node
    # could compute a network whose file (2 million targets, 120 MB) it then could not load.
    deployment = make_deployment()
    size = len(deployment.file_bytes())
    monkeypatch.setattr(module, 'MAX_FILE_BYTES', size)
    deployment.save(tmp_path / 'deployment.json')
    assert load_deployment(tmp_path / 'deployment.json', fallback=False) == deployment
    monkeypatch.setattr(module, 'MAX_FILE_BYTES', size - 1)
    with pytest.raises(DeploymentFileError, match=f'not written: its file would be {size} '
                                                  f'bytes, more than the limit of {size - 1}'):
        deployment.save(tmp_path / 'other.json')
    assert not (tmp_path / 'other.json').exists()


def test_a_file_of_more_than_max_sensors_is_refused_before_its_rows_are_read(tmp_path,
                                                                             monkeypatch):
    # Each row had been read and checked first: a file of a million rows (51 MB) took 18 s
    # to be refused for its count.
    payload = make_deployment().to_dict()
    payload['sensors'] = [dict(payload['sensors'][0], id=f'c{k}')
                          for k in range(module.MAX_SENSORS + 1)]
    path = tmp_path / 'deployment.json'
    write_with_checksum(path, payload)
    rows_read = []
    original = module._sensor_from_dict
    monkeypatch.setattr(module, '_sensor_from_dict',
                        lambda row: rows_read.append(row) or original(row))
    with pytest.raises(DeploymentFileError, match='10001 sensors exceed the limit of 10000'):
        load_deployment(path)
    assert rows_read == []
    payload['sensors'] = payload['sensors'][:module.MAX_SENSORS]
    write_with_checksum(path, payload)
    assert load_deployment(path).num_sensors == module.MAX_SENSORS
    assert len(rows_read) == module.MAX_SENSORS
