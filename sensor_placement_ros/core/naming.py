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
Names: sensor ids and frame ids, the rules shared by the deployment, the node and the CLI.

Sensor ``k`` of a placement (in the order the placement lists them) is called
``cam_00``, ``cam_01``, ..., ``cam_99``, ``cam_100``, ...: two digits at least, so that
ids sort the same way as numbers for every network of up to 100 cameras.  A surveyed network
(``sensor-placement deploy``) may keep its own ids: non-empty, at most
``MAX_SENSOR_ID_CHARS`` characters, no white space or control characters, and no leading
``/`` (the camera frames drop it, so ``/door`` and ``door`` would be one frame).  Frame ids follow
tf2: no leading ``/``, no white space (nor control characters), and here at most
``MAX_FRAME_ID_CHARS`` characters (a frame id travels in every localize answer and every
camera's transform).  A camera's tf2 frame is
``camera_frame_prefix`` + its sensor id (:func:`camera_frame_id`), e.g. ``floor1/cam_03``.
"""

from typing import List, Optional

from .values import shown

__all__ = ['SENSOR_ID_PREFIX', 'MAX_SENSOR_ID_CHARS', 'MAX_FRAME_ID_CHARS', 'sensor_id',
           'sensor_ids',
           'sensor_id_problem', 'frame_id_problem', 'camera_frame_id']

#: Longest sensor id a deployment accepts [characters].
MAX_SENSOR_ID_CHARS = 64

#: Longest frame id accepted [characters] (network frames, camera frame prefixes + ids).
MAX_FRAME_ID_CHARS = 256

#: Prefix of every generated sensor id.
SENSOR_ID_PREFIX = 'cam_'


def sensor_id(index: int) -> str:
    """Return the id of sensor number ``index`` (0-based): 7 gives ``cam_07``."""
    if int(index) < 0:
        raise ValueError(f'a sensor index must be non-negative, got {index!r}')
    return f'{SENSOR_ID_PREFIX}{int(index):02d}'


def sensor_ids(count: int) -> List[str]:
    """Return the ids of a network of ``count`` sensors, in placement order."""
    return [sensor_id(index) for index in range(int(count))]


def sensor_id_problem(name: object) -> Optional[str]:
    """Return why ``name`` is not a usable sensor id (see the module notes), or None."""
    if not isinstance(name, str):
        return f'{shown(name)} ({type(name).__name__}) is not a string'
    if not name:
        return f'{shown(name)} is not a non-empty string'
    if len(name) > MAX_SENSOR_ID_CHARS:
        return f'{shown(name)} is longer than {MAX_SENSOR_ID_CHARS} characters'
    if any(character.isspace() for character in name):
        return f'{shown(name)} holds white space'
    if not name.isprintable():
        return f'{shown(name)} holds a control character'
    if name.startswith('/'):
        stripped = name.lstrip('/')
        hint = '' if sensor_id_problem(stripped) else f' (use {stripped!r})'
        return (f'{shown(name)} starts with "/"; a camera\'s tf2 frame is the prefix + its '
                f'id without one{hint}')
    return None


def frame_id_problem(frame_id: str) -> Optional[str]:
    """Return why ``frame_id`` is not a tf2 frame id (empty, leading '/', spaces...), or None."""
    if not frame_id:
        return 'is empty'
    if len(frame_id) > MAX_FRAME_ID_CHARS:
        return f'{shown(frame_id)} is longer than {MAX_FRAME_ID_CHARS} characters'
    if frame_id.startswith('/'):
        stripped = frame_id.lstrip('/')
        # ('/' and '/ map' must not be told to use '' and ' map')
        hint = '' if frame_id_problem(stripped) else f' (use {stripped!r})'
        return f'{shown(frame_id)} starts with "/"; tf2 frame ids have none{hint}'
    if any(character.isspace() for character in frame_id):
        return f'{shown(frame_id)} holds white space'
    if not frame_id.isprintable():
        return f'{shown(frame_id)} holds a control character'
    return None


def camera_frame_id(prefix: str, sensor: str) -> str:
    """
    Return the tf2 frame of camera ``sensor``: ``prefix`` + id, without a leading ``/``.

    ``camera_frame_id('floor1/', 'cam_03')`` is ``floor1/cam_03``.  Sensor ids hold no white
    space, so the result is a frame id whenever it is not empty.
    """
    return (prefix + sensor).lstrip('/')
