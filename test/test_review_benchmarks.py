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

"""The benchmarks' figures: percentiles, lost replies, time-outs, child processes."""

import math
import os
import sys

REPO_ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
if REPO_ROOT not in sys.path:
    sys.path.insert(0, REPO_ROOT)

from benchmarks import bench_service_latency  # noqa: E402


def test_latency_median_and_percentiles_are_the_standard_ones() -> None:
    """Median of an even count is the mean of the middle two; p90/p99 are nearest-rank."""
    values = [k / 1e3 for k in range(1, 101)]       # 1 .. 100 ms, shuffled order irrelevant
    figures = bench_service_latency._summary(list(reversed(values)))
    assert figures['count'] == 100
    assert math.isclose(figures['median_ms'], 50.5)
    assert math.isclose(figures['p90_ms'], 90.0)     # the 90th of 100 values, not the 91st
    assert math.isclose(figures['p99_ms'], 99.0)     # not the maximum
    assert math.isclose(bench_service_latency._percentile([0.003], 0.99), 0.003)
    assert math.isnan(bench_service_latency._percentile([], 0.5))
