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

"""The MIP back ends' review: CBC's process and files, time limits, Ctrl-C."""

import os
import signal
import tempfile
import threading
import time

import numpy as np
import pytest

from sensor_placement_ros.core.placement import exact
from test_mip_backends import _hard_cover


def _children() -> list:
    """Return the process ids of this process's living children (Linux /proc)."""
    found = []
    for task in os.listdir(f'/proc/{os.getpid()}/task'):
        try:
            with open(f'/proc/{os.getpid()}/task/{task}/children') as handle:
                found += [int(pid) for pid in handle.read().split()]
        except OSError:
            continue
    alive = []
    for pid in found:
        try:
            with open(f'/proc/{pid}/stat') as handle:
                if handle.read().rsplit(')', 1)[1].split()[0] != 'Z':
                    alive.append(pid)
        except OSError:
            continue
    return alive


def _temporary_files() -> set:
    return set(os.listdir(tempfile.gettempdir()))


@pytest.mark.skipif(not os.path.isdir('/proc/self/task'), reason='reads /proc')
def test_a_ctrl_c_stops_cbc_and_leaves_no_process_and_no_files():
    # PuLP waited for CBC in Popen.wait(): the KeyboardInterrupt came out of it at once, but
    # CBC (which a SIGINT sent to the Python process alone does not reach) ran on to its 30 s
    # limit, and its MPS and start files stayed in the temporary directory.
    problem, y = _hard_cover()
    before_children = set(_children())
    before_files = _temporary_files()
    interrupt = threading.Timer(1.5, lambda: os.kill(os.getpid(), signal.SIGINT))
    started = time.monotonic()
    interrupt.start()
    with pytest.raises(KeyboardInterrupt):
        exact._run_pulp(problem, y, 'cbc', 30.0, np.arange(120), None, 0.0)
    assert time.monotonic() - started < 5.0
    interrupt.join()
    left = set(_children()) - before_children
    for pid in left:        # do not leave it running whatever the verdict
        os.kill(pid, signal.SIGKILL)
    assert not left
    assert not {name for name in _temporary_files() - before_files
                if 'pulp' in name or 'cbc' in name}


@pytest.mark.skipif(not os.path.isdir('/proc/self/task'), reason='reads /proc')
def test_cbc_is_stopped_at_its_time_limit_even_in_its_root_lp():
    # CBC looks at its -sec limit only after its root LP: on this paper model a 1 s limit
    # took 28 s (250 x 150: over 900 s against 0.5 s).  It is now killed 0.5 s after the
    # limit and the call is a time-out; the greedy cover is the result.
    from benchmarks.instances import make_benchmark_instance
    room = make_benchmark_instance(120, 70, 0, sampling='grid')
    before_children = set(_children())
    started = time.monotonic()
    result = exact.solve_exact(room, solver='cbc', formulation='paper', time_limit_s=1.0)
    elapsed = time.monotonic() - started
    assert not set(_children()) - before_children
    assert elapsed < 4.0        # 1 s, CBC_KILL_GRACE_S, the build, the check, a loaded machine
    assert result.status == 'feasible' and result.check.valid
    assert result.details['timed_out'] and 'at the time limit' in result.message
