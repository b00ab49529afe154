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

"""Install sensor_placement_ros (ament_python layout, also installable with pip)."""

from glob import glob
import os

from setuptools import find_packages
from setuptools import setup

package_name = 'sensor_placement_ros'


def _share_files(directory: str) -> list:
    """Return the regular, non-hidden files directly inside ``directory``, sorted."""
    return sorted(
        path for path in glob(os.path.join(directory, '*'))
        if os.path.isfile(path) and not os.path.basename(path).startswith('.'))


data_files = [
    ('share/ament_index/resource_index/packages', ['resource/' + package_name]),
    ('share/' + package_name, ['package.xml']),
]
for _directory in ('config', 'launch'):
    if _share_files(_directory):
        data_files.append(
            (os.path.join('share', package_name, _directory), _share_files(_directory)))

setup(
    name=package_name,
    version='0.1.0',
    packages=find_packages(exclude=['test', 'test.*']),
    data_files=data_files,
    install_requires=['setuptools'],
    zip_safe=True,
    maintainer='sensor_placement_ros maintainers',
    maintainer_email='maintainers@sensor-placement.example.org',
    description='Camera placement for triangulation-based localization, served over ROS 2.',
    license='Apache License 2.0',
    python_requires='>=3.10',
    entry_points={
        'console_scripts': [
            'placement_node = sensor_placement_ros.entry_points:node',
            'sensor-placement = sensor_placement_ros.entry_points:cli',
            'placement_operator = sensor_placement_ros.entry_points:operator',
        ],
    },
)
