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
The installed commands ``sensor-placement``, ``placement_node`` and ``placement_operator``.

Each imports its module only after taking Ctrl-C over: the imports (numpy, shapely, rclpy,
yaml) take 0.3-0.6 s, and a Ctrl-C in that time ended in a KeyboardInterrupt traceback from
whichever module was loading.  It now ends the command as a Ctrl-C after the start does:
``sensor-placement`` says it was interrupted and exits 130, ``placement_node`` exits 0
without a word, as it does when Ctrl-C stops its start-up, and ``placement_operator`` says
it was interrupted and exits 130 (its ``main`` imports rclpy and handles a Ctrl-C there
itself, with the same line).  Python's own handler is back before the command's ``main``
runs.  ``python -m`` of the cli and operator modules comes here too.
"""

import importlib
import os
import signal
from typing import Callable, Optional

__all__ = ['cli', 'node', 'operator']


class _Interrupted(BaseException):
    """Ctrl-C during the imports (a BaseException, so no ``except Exception`` takes it)."""


def _raise_interrupted(signum: int, frame) -> None:
    raise _Interrupted


def _run(module: str, interrupted_line: Optional[str], interrupted_code: int) -> int:
    """Import ``module`` (dotted name) with Ctrl-C quiet, then return its main()."""
    ours = signal.getsignal(signal.SIGINT) is signal.default_int_handler
    if ours:
        signal.signal(signal.SIGINT, _raise_interrupted)
    try:
        main: Callable[[], int] = importlib.import_module(module).main
    except _Interrupted:
        if interrupted_line is not None:
            try:
                os.write(2, (interrupted_line + '\n').encode())
            except OSError:     # no stderr, or its reader is gone
                pass
        return interrupted_code
    finally:
        if ours:
            signal.signal(signal.SIGINT, signal.default_int_handler)
    return main()


def cli() -> int:
    """Run ``sensor-placement`` (:func:`sensor_placement_ros.cli.main`)."""
    return _run('sensor_placement_ros.cli', 'sensor-placement: interrupted', 130)


def node() -> int:
    """Run ``placement_node`` (:func:`sensor_placement_ros.node.main`)."""
    return _run('sensor_placement_ros.node', None, 0)


def operator() -> int:
    """Run ``placement_operator`` (:func:`sensor_placement_ros.operator.main`)."""
    return _run('sensor_placement_ros.operator', 'placement_operator: interrupted (Ctrl-C)', 130)
