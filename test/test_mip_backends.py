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
How the PuLP MIP back ends end when something goes wrong.

A Ctrl-C stops a HiGHS MIP and reaches the caller as KeyboardInterrupt; CBC cut short by its
time limit, saying 'infeasible', is a time-out.
"""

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


def _cbc_says_infeasible(monkeypatch, after_s: float) -> None:
    """Make every CBC solve report 'infeasible' after ``after_s`` (its preprocessing's fault)."""
    real_solve = pulp.LpProblem.solve

    def solve(problem, solver=None, **kwargs):
        status = real_solve(problem, solver, **kwargs)
        if isinstance(solver, pulp.PULP_CBC_CMD):
            time.sleep(after_s)
            problem.status = pulp.LpStatusInfeasible
            problem.sol_status = pulp.LpSolutionInfeasible
            return problem.status
        return status

    monkeypatch.setattr(pulp.LpProblem, 'solve', solve)


def test_cbc_cut_short_saying_infeasible_is_a_time_out(monkeypatch):
    # CBC's preprocessing, cut short by a budget of a fraction of a second, said the (always
    # feasible) model was infeasible: solve_exact raised SolverError and lost its incumbent.
    from benchmarks.instances import make_benchmark_instance
    room = make_benchmark_instance(65, 80, seed=2, sampling='grid')
    _cbc_says_infeasible(monkeypatch, after_s=1.0)
    result = exact.solve_exact(room, solver='cbc', time_limit_s=1.5)
    assert result.status == 'feasible' and result.check.valid
    assert result.details['timed_out'] and 'at the time limit' in result.message
    problem, y = _hard_cover(40, 200)
    assert exact._run_pulp(problem, y, 'cbc', 1.5, None, None, 0.0) == (None, None, False)


def test_cbc_saying_infeasible_early_is_still_a_solver_failure(monkeypatch):
    problem, y = _hard_cover(40, 200)
    _cbc_says_infeasible(monkeypatch, after_s=0.0)
    with pytest.raises(exact.SolverError, match='cbc reports the model infeasible'):
        exact._run_pulp(problem, y, 'cbc', 30.0, None, None, 0.0)


@pytest.mark.parametrize('mip_gap', [0.2, 0.3])
def test_cbc_stopped_within_its_gap_claims_its_log_bound_not_its_objective(monkeypatch, mip_gap):
    # PuLP reads CBC's 'Optimal solution found (within gap tolerance)' as optimal, and its
    # objective was taken as the round's bound: with only the greedy start (14 sensors), grid
    # seed 3, whose optimum is 10, came back 'optimal' with 11 sensors (gap 0.2), or with a
    # lower bound of 11 (gap 0.3).
    from benchmarks.instances import make_benchmark_instance
    room = make_benchmark_instance(65, 80, seed=3, sampling='grid')
    optimum = exact.solve_exact(room, solver='bc', time_limit_s=30.0)
    assert optimum.status == 'optimal' and optimum.num_sensors == 10
    monkeypatch.setattr(exact, 'SWAP_SEARCH_WARM_STALL', 0)
    result = exact.solve_exact(room, solver='cbc', mip_gap=mip_gap, time_limit_s=30.0)
    assert result.check.valid
    assert result.lower_bound <= optimum.num_sensors <= result.num_sensors
    assert result.status == 'feasible' or result.num_sensors == optimum.num_sensors
    assert result.details['timed_out'] or result.gap <= mip_gap
