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
User values to numbers, refusing what numpy and float() would turn silently wrong.

``float(True)`` is 1.0 (so ``min_angle: yes`` in YAML became 1 rad), ``float(10**400)``
raises OverflowError, and ``np.asarray([1 + 2j], dtype=float)`` drops the imaginary part
with only a warning: each of these is a typed error here, with the caller's message.
Numeric strings ("1.5") stay accepted, as ``float`` reads them.
"""

import array
import numbers

import numpy as np

__all__ = ['NOT_A_NUMBER', 'float_array', 'integer_at_least', 'is_real', 'real_number', 'shown',
           'xy_rows']

#: What float() and np.asarray(dtype=float) raise for a value that is not a real number.
NOT_A_NUMBER = (TypeError, ValueError, OverflowError)


def is_real(value) -> bool:
    """Return True for a real number (numpy's too), False for booleans and everything else."""
    return isinstance(value, numbers.Real) and not isinstance(value, (bool, np.bool_))


def real_number(value, error: type, message: str) -> float:
    """Return ``float(value)``; raise ``error(message)`` for booleans and non-numbers."""
    if isinstance(value, (bool, np.bool_, np.complexfloating)):
        raise error(message)    # (float() of a numpy complex drops its imaginary part)
    try:
        return float(value)
    except NOT_A_NUMBER:
        raise error(message) from None


def integer_at_least(value, low: int, error: type, what: str) -> None:
    """Raise ``error`` unless ``value`` is an integer (numpy's too, no boolean) >= ``low``."""
    if isinstance(value, (bool, np.bool_)) or not isinstance(value, (int, np.integer)) \
            or value < low:
        raise error(f'{what} must be an integer >= {low}, got {shown(value)}')


def float_array(value, error: type, message: str) -> np.ndarray:
    """
    Return ``value`` as a float array; raise ``error`` when that fails or would lose data.

    ``message`` may hold ``{reason}``, filled with what numpy said.  (No warnings filter is
    involved, so this is safe in any thread.)
    """
    try:
        values = np.asarray(value)
        if np.iscomplexobj(values):
            raise TypeError('complex numbers are not coordinates')
        if _holds_booleans(value, values):
            raise TypeError('booleans are not coordinates (YAML reads yes/no/on/off as '
                            'true/false)')
        return values.astype(float, copy=False)
    except NOT_A_NUMBER as reason:
        raise error(message.format(reason=reason)) from None


def _holds_booleans(value, values: np.ndarray) -> bool:
    """
    Return whether ``value`` (read as ``values``) holds a boolean anywhere.

    numpy turns [True, 2.5] into [1.0, 2.5] without a trace, so lists are looked at leaf by
    leaf; typed containers (numpy arrays, ``array.array`` such as ROS float64[] fields) only
    by their type.
    """
    if values.dtype == bool:
        return True
    if isinstance(value, array.array) or \
            (isinstance(value, np.ndarray) and value.dtype != object):
        return False
    try:
        leaves = np.asarray(value, dtype=object)
    except NOT_A_NUMBER:
        return False
    return not _BOOLEAN_TYPES.isdisjoint(map(type, leaves.flat))


_BOOLEAN_TYPES = frozenset((bool, np.bool_))


def xy_rows(value, error: type, what: str) -> np.ndarray:
    """
    Return ``value`` as finite (K, 2) [x, y] rows (nothing: (0, 2)); raise ``error`` otherwise.

    The one reading of point lists from users (targets, candidates, sensors, points); the
    messages start with ``what``.  A (2, 3) array is refused, never reshaped into other points.
    """
    rows = float_array(value, error, f'{what}: expected a list of [x, y] points ({{reason}})')
    if rows.size == 0:
        return np.zeros((0, 2))
    if rows.ndim != 2 or rows.shape[1] != 2:
        raise error(f'{what}: expected a list of [x, y] points, shape (K, 2), got shape '
                    f'{rows.shape}')
    if not np.all(np.isfinite(rows)):
        raise error(f'{what}: coordinates must be finite (found NaN or inf)')
    return rows


def shown(value, limit: int = 40) -> str:
    """Return ``repr(value)`` cut to ``limit`` characters, for an error message."""
    text = repr(value)
    return text if len(text) <= limit else text[:limit - 3] + '...'
