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

"""The one result type every placement algorithm returns."""

from dataclasses import dataclass, field
import math
from typing import Any, Dict, Optional

import numpy as np

from ..coverage import PlacementCheck

__all__ = ['PlacementResult', 'STATUS_OPTIMAL', 'STATUS_FEASIBLE', 'relative_gap']

#: Proven optimal (the lower bound equals the number of sensors).
STATUS_OPTIMAL = 'optimal'
#: A valid placement whose optimality is not proven (time limit, or an approximation).
STATUS_FEASIBLE = 'feasible'


def relative_gap(num_sensors: int, lower_bound: int) -> float:
    """Return (|S| − LB) / |S|, 0 for an empty placement."""
    return 0.0 if num_sensors <= 0 else max(0.0, (num_sensors - lower_bound) / num_sensors)


@dataclass
class PlacementResult:
    """
    A placement and what is proven about it.

    ``sensors`` are (K, 2) positions [m]; ``candidate_indices`` index the instance's
    candidates (None for algorithms that place sensors anywhere, like the constant-factor
    one); ``headings_rad`` (K,) holds the cameras' headings [rad] for a directional
    instance (None: omnidirectional).  ``lower_bound`` is a proven lower bound on the optimum
    number of sensors and ``gap`` = (K − lower_bound) / K.  ``max_uncertainty`` is U(S, W)
    over the planning targets, ``check`` the independent checker's verdict including the finer
    verification grid.
    """

    status: str
    algorithm: str
    sensors: np.ndarray = field(repr=False)
    candidate_indices: Optional[np.ndarray] = field(repr=False)
    lower_bound: int
    solve_time_s: float
    check: Optional[PlacementCheck] = field(default=None, repr=False)
    solver: str = ''
    formulation: str = ''
    message: str = ''
    details: Dict[str, Any] = field(default_factory=dict, repr=False)
    headings_rad: Optional[np.ndarray] = field(default=None, repr=False)

    @property
    def num_sensors(self) -> int:
        """Return the number of sensors placed."""
        return len(self.sensors)

    @property
    def gap(self) -> float:
        """Return the relative optimality gap, 0 when proven optimal."""
        return relative_gap(self.num_sensors, self.lower_bound)

    @property
    def max_uncertainty(self) -> float:
        """Return U(S, W) over the planning targets (inf if any target is uncovered)."""
        return self.check.max_uncertainty if self.check is not None else math.nan
