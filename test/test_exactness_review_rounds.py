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
Exactness review of the MIP back ends' rounds: a proven bound must never exceed the optimum.

Given a MIP start, HiGHS 1.16 (through PuLP) can report the optimum of the model (status
Optimal, objective and dual bound 12) and still hand back the start's column values (13
sensors).  ``exact._solve_rounds`` took ``len(placement)`` of an optimal round as a lower
bound, so ``solve_exact(solver='highs')`` called the 13-sensor start proven optimal, with
lower bound 13, in a room whose optimum is 12.  With a ``mip_gap`` the same answer of every
round (start values, bound 12) made the rounds spin until the time limit: 1,078 rounds in 30 s
on paper-size grid seed 0 (optimum 13), ending 'at the time limit' with a 7.7 % gap for a
requested 5 %.  The fault lies in HiGHS's presolve with a start (without presolve it returns
the solution it found): a HiGHS MIP with a start now runs without presolve, the rounds take
their bound from the solver's dual bound only, and a round that brings neither a better
placement nor a higher bound ends them.
"""

import numpy as np
import pytest

from sensor_placement_ros.core.placement import exact
from sensor_placement_ros.core.placement.exact import available_solvers, solve_exact
from sensor_placement_ros.core.placement.result import STATUS_OPTIMAL

#: A valid 13-sensor cover of paper-size uniform seed 2 (optimum 12).
COVER_OF_13 = [3, 11, 14, 22, 23, 26, 32, 35, 54, 56, 68, 75, 77]
OPTIMUM = 12


@pytest.fixture(scope='module')
def room():
    from benchmarks.instances import make_benchmark_instance
    return make_benchmark_instance(65, 80, seed=2, sampling='uniform')


SOLVERS = [name for name in ('highs', 'cbc', 'cpsat') if name in available_solvers()]


@pytest.mark.parametrize('solver', SOLVERS)
def test_a_mip_start_above_the_optimum_is_not_proven_optimal(room, solver, monkeypatch):
    # No swap search: the MIP gets the warm start (13) as its start.
    monkeypatch.setattr(exact, 'SWAP_SEARCH_MAX_S', 0.0)
    result = solve_exact(room, solver=solver, warm_start=np.array(COVER_OF_13),
                         time_limit_s=30.0)
    assert result.lower_bound <= OPTIMUM
    assert result.status == STATUS_OPTIMAL and result.num_sensors == OPTIMUM
    assert result.check.valid


def test_the_reference_optimum_is_twelve(room):
    # The tree proves 12, and the cover above is a valid one of 13.
    result = solve_exact(room, time_limit_s=30.0)
    assert result.status == STATUS_OPTIMAL and result.num_sensors == OPTIMUM
    from sensor_placement_ros.core.coverage import check_placement
    assert check_placement(room, room.candidates[COVER_OF_13]).valid


@pytest.mark.skipif('highs' not in available_solvers(), reason='needs highspy')
def test_a_requested_gap_is_met_without_spinning_to_the_time_limit():
    from benchmarks.instances import make_benchmark_instance
    room = make_benchmark_instance(65, 80, seed=0, sampling='grid')
    result = solve_exact(room, solver='highs', mip_gap=0.05, time_limit_s=3.0)
    assert not result.details['timed_out']
    assert result.lower_bound <= 13 <= result.num_sensors
    assert (result.num_sensors - result.lower_bound) / result.num_sensors <= 0.05
