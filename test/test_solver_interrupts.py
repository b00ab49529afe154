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

"""A Ctrl-C during a PuLP HiGHS MIP stops it and reaches the caller as KeyboardInterrupt."""

import os
import signal
import threading
import time

import numpy as np
import pulp
import pytest

from sensor_placement_ros.core.placement import exact


def _hard_cover(size: int = 120, rows: int = 2000):
    """Return a random cover MIP (problem, variables) HiGHS does not close in 15 s on 2 cores."""
    rng = np.random.default_rng(0)
    problem = pulp.LpProblem('cover', pulp.LpMinimize)
    y = [exact._binary_variable(problem, f'y{j}') for j in range(size)]
    problem += pulp.lpSum(y)
    for _ in range(rows):
        problem += pulp.lpSum(y[j] for j in rng.choice(size, 6, replace=False)) >= 2
    return problem, y


@pytest.mark.parametrize('with_progress', [False, True])
def test_a_ctrl_c_stops_a_highs_mip_and_is_raised(capfd, with_progress):
    # With a progress callback, HiGHS caught the KeyboardInterrupt raised in its log callback,
    # printed 'ERROR: Exception KeyboardInterrupt' with a stack and went on; without one,
    # Python saw the signal only when HiGHS returned at its time limit (30 s here).
    problem, y = _hard_cover()
    lines = []
    interrupt = threading.Timer(1.0, lambda: os.kill(os.getpid(), signal.SIGINT))
    started = time.monotonic()
    interrupt.start()
    with pytest.raises(KeyboardInterrupt):
        exact._run_pulp(problem, y, 'highs', 30.0, None,
                        lines.append if with_progress else None, 0.0)
    assert time.monotonic() - started < 10.0
    interrupt.join()
    assert not any(thread.name == 'highs_solve' for thread in threading.enumerate())
    output = capfd.readouterr()
    assert 'KeyboardInterrupt' not in output.out + output.err
    assert 'KeyboardInterrupt' not in '\n'.join(lines)
    if with_progress:
        assert any('HiGHS' in line for line in lines)      # the log still reached progress
