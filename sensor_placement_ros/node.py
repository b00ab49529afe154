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
The ROS 2 node ``placement_node``: plans, deploys and serves a camera network.

Services (relative names, so a namespace per floor works): ``compute_placement``,
``localize``, ``get_assignment``.  Action: ``plan_placement`` (PlanPlacement), the same
computation as ``compute_placement`` with feedback (stage, elapsed time, the solver's progress
lines) and cancellation (the solver process is stopped and replaced; nothing is deployed).
Topics: ``deployed_sensors`` (SensorArray), ``placement_markers`` (MarkerArray) and, with
``publish_tf``, the cameras as static frames on ``/tf_static`` (TFMessage), RELIABLE +
TRANSIENT_LOCAL + depth 1, republished whole on every change and at start-up when a network
is loaded; the node's health on
``/diagnostics`` (:mod:`sensor_placement_ros.diagnostics`), every ``diagnostics_period`` and at
once when the network or the planner changes.

Concurrency: the node runs on one thread, rclpy's ``SingleThreadedExecutor``
(:func:`create_executor`).  ``localize`` and ``get_assignment`` are plain callbacks that
answer in well under a millisecond.  ``compute_placement`` is a coroutine: it hands its
blocking body to a worker thread and awaits the result, so the executor keeps serving
queries during a solve.  That body does little in this process: it copies the request's
fields, and the solver process (:mod:`sensor_placement_ros.solver_worker`, a
``SCHED_IDLE`` child) builds the instance, solves, and builds the deployment, its
serialized SensorArray and MarkerArray and its file content; the thread then unpickles
that, fills the response, writes the file and publishes the bytes.  (In this process that
Python work held the GIL for 10-30 ms at the start and the end of each computation, and
the executor's replies waited for it.)
A ``compute_placement`` (or ``plan_placement`` goal) that arrives while one computes gets
``RESULT_BUSY`` at once (a non-blocking lock; goals are accepted, then aborted with it)
instead of queueing behind it.  A deployment swap happens under a lock:
first the file is written atomically (when ``deployment_file`` is set; a failure returns
``RESULT_DEPLOY_FAILED`` and keeps the old network), then the in-memory network is replaced,
then both topics are published.  Readers take the current network with one attribute read.

Why one thread: with rclpy's ``MultiThreadedExecutor`` every request wakes the executor's
Python wait loop again while a pool thread runs the callback, and the two threads contend
for the GIL; on the 2-core test machine that made ``/localize`` about 1.8 times as slow as
an empty service and timed out replies at 400 requests/s
(``benchmarks/bench_service_latency.py``, ``benchmarks/bench_reliability.py``).

Every callback catches everything: a core error becomes its ``RESULT_*`` constant and its
message, anything else ``RESULT_INTERNAL_ERROR`` with the exception text; each failure is
logged once (warnings for bad requests, errors with a traceback for internal ones).
"""

import gc
import math
import os
import signal
import sys
import threading
import time
import traceback
from typing import Any, Callable, Dict, List, Optional, Tuple
import warnings

from diagnostic_msgs.msg import DiagnosticArray
from rcl_interfaces.msg import (FloatingPointRange, IntegerRange, ParameterDescriptor,
                                SetParametersResult)
import rclpy
from rclpy.action import ActionServer, CancelResponse, GoalResponse
from rclpy.action.server import ServerGoalHandle
from rclpy.callback_groups import ReentrantCallbackGroup
from rclpy.context import Context
from rclpy.exceptions import (InvalidParameterTypeException, InvalidParameterValueException)
from rclpy.executors import Executor, SingleThreadedExecutor
from rclpy.impl.implementation_singleton import rclpy_implementation
from rclpy.node import Node
from rclpy.parameter import Parameter
from rclpy.qos import DurabilityPolicy, HistoryPolicy, QoSProfile, ReliabilityPolicy
from rclpy.task import Future
from rclpy.utilities import remove_ros_args
from sensor_placement_interfaces.action import PlanPlacement
from sensor_placement_interfaces.msg import SensorArray
from sensor_placement_interfaces.srv import ComputePlacement, GetAssignment, Localize
from sensor_placement_ros.conversions import (deployment_to_markers,
                                              deployment_to_sensor_array, deployment_to_tf,
                                              error_message,
                                              fill_localize_response, fill_placement_response,
                                              MAX_TIME_LIMIT_S, PlacementDefaults, request_data,
                                              request_options, result_code, result_name,
                                              result_type)
from sensor_placement_ros.core.deployment import (DEFAULT_CONSISTENCY_P, Deployment,
                                                  load_deployment, LOCALIZE_MODES,
                                                  MAX_VERTICES, remove_stale_temporaries)
from sensor_placement_ros.core.errors import (CanceledError, DeploymentFileError,
                                              InvalidRequestError, NetworkChangedError,
                                              NoDeploymentError, SensorPlacementError)
from sensor_placement_ros.core.instance import (instance_to_dict, load_instance,
                                                model_settings_problem, SizeLimits)
from sensor_placement_ros.core.models import MODELS
from sensor_placement_ros.core.naming import camera_frame_id, frame_id_problem
from sensor_placement_ros.core.placement import ALGORITHMS
from sensor_placement_ros.core.placement.exact import MAX_THREADS, SOLVERS
from sensor_placement_ros.core.triangulation import (MAX_BEARING_STDDEV_RAD,
                                                     MIN_BEARING_STDDEV_RAD)
from sensor_placement_ros.diagnostics import DiagnosticsBuilder, NodeHealth
from sensor_placement_ros.diagnostics import TOPIC as DIAGNOSTICS_TOPIC
from sensor_placement_ros.ros_arguments import arguments_problem, domain_problem, rcl_message
from sensor_placement_ros.shutdown import spin_until_shutdown
from sensor_placement_ros.solver_worker import ComputeJob, ComputeOutcome, SolverWorker
from tf2_msgs.msg import TFMessage
from visualization_msgs.msg import MarkerArray

__all__ = ['PlacementNode', 'LATCHED_QOS', 'TF_STATIC_TOPIC', 'create_executor',
           'default_deployment_file', 'default_camera_frame_prefix', 'main']

#: QoS of the deployment topics and /tf_static: late subscribers get the current network.
LATCHED_QOS = QoSProfile(depth=1, history=HistoryPolicy.KEEP_LAST,
                         reliability=ReliabilityPolicy.RELIABLE,
                         durability=DurabilityPolicy.TRANSIENT_LOCAL)
#: Where the cameras' static transforms go (absolute, as tf2_ros's static broadcaster).
TF_STATIC_TOPIC = '/tf_static'

#: QoS of the services.  The ROS default keeps the last 10 requests: when more robots than
#: that call in one burst while the executor threads are busy, the oldest requests are
#: overwritten in the reader's history and never answered (20 robots at 10 Hz lost 40 %).
SERVICE_QOS = QoSProfile(depth=1000, history=HistoryPolicy.KEEP_LAST,
                         reliability=ReliabilityPolicy.RELIABLE,
                         durability=DurabilityPolicy.VOLATILE)


#: Niceness of the solver process (0 = the node's own priority, 19 = the lowest); it only
#: matters where the SCHED_IDLE policy (Linux) cannot be set.
SOLVER_NICENESS = 10
#: Longest message of a plan_placement feedback [characters].
MAX_FEEDBACK_CHARS = 500
#: Shortest diagnostics_period other than 0 (off) [s].
MIN_DIAGNOSTICS_PERIOD_S = 0.1


def create_executor(context: Optional[Context] = None) -> Executor:
    """
    Return the executor placement_node runs on: rclpy's SingleThreadedExecutor.

    The benchmarks' reference services use this too, so that a comparison is like for like.
    (``rclpy.experimental.EventsExecutor`` of the PyPI Jazzy rclpy 7.1 was tried: it spins at
    100 % CPU and never answers, even for a single std_srvs/Trigger service.)

    """
    return SingleThreadedExecutor(context=context)


def _available_solvers() -> List[str]:
    try:
        from sensor_placement_ros.core.placement.exact import available_solvers
        return list(available_solvers())
    except Exception:  # noqa: B902 - a missing back-end must not stop the node
        return []


def default_deployment_file(namespace: str, name: str) -> str:
    """Return ``$ROS_HOME/sensor_placement/<namespace__>name.json`` (ROS_HOME: ~/.ros)."""
    home = os.environ.get('ROS_HOME') or os.path.join(os.path.expanduser('~'), '.ros')
    parts = [part for part in namespace.split('/') if part] + [name]
    return os.path.join(home, 'sensor_placement', '__'.join(parts) + '.json')


def default_camera_frame_prefix(namespace: str) -> str:
    """Return the camera frame prefix of a node in ``namespace``: ``floor1/`` in /floor1."""
    parts = [part for part in namespace.split('/') if part]
    return '/'.join(parts) + '/' if parts else ''


def _float_range(low: float, high: float) -> List[FloatingPointRange]:
    return [FloatingPointRange(from_value=float(low), to_value=float(high), step=0.0)]


def _int_range(low: int, high: int) -> List[IntegerRange]:
    return [IntegerRange(from_value=int(low), to_value=int(high), step=1)]


# name, default, description, floating/integer range, read-only.  (The model and its
# thresholds are checked together once all are declared: _check_model_settings_at_start.)
_PARAMETERS = (
    ('frame_id', 'map', 'Frame of computed placements when a request leaves header.frame_id '
     'empty.', None, False),
    ('max_uncertainty', 0.0, 'Default U* [gdop: m^2, range: -, at least 1]; 0 = none '
     '(constrained model only).', _float_range(0.0, 1e12), False),
    ('min_angle', math.pi / 6.0, 'Default alpha* [rad]: a pair is valid when the angle '
     'at the target is in [min_angle, pi - min_angle]; 0 = no angle constraint.',
     _float_range(0.0, math.pi / 2.0), False),
    ('max_distance', 8.0, 'Default D* [m]: maximum sensor-to-target distance; 0 = '
     'unlimited.', _float_range(0.0, 1e9), False),
    ('model', 'constrained', 'Default uncertainty model: gdop, range or constrained.', None,
     False),
    ('target_spacing', 1.0, 'Grid spacing of generated targets [m] when a request gives '
     'none.', _float_range(1e-3, 1e6), False),
    ('candidate_spacing', 2.0, 'Grid spacing of generated candidate positions [m] when a '
     'request gives none.', _float_range(1e-3, 1e6), False),
    ('algorithm', 'auto', 'Default placement algorithm: auto, exact, greedy or '
     'constant_factor.', None, False),
    ('solver', 'auto', 'ILP back-end of exact/auto: auto or an installed one (highs, cbc, '
     'cpsat, ...).', None, False),
    ('time_limit', 30.0, 'Default solver time limit [s].', _float_range(0.01, MAX_TIME_LIMIT_S),
     False),
    ('solver_threads', 0, 'Threads of the exact tree search; 0 = auto: the cores the solver '
     'process may use, at most 2, from 150 candidates up (the solver process is niced, so '
     'the node answers first).', _int_range(0, MAX_THREADS), False),
    ('bearing_stddev', 0.01, '1-sigma bearing noise [rad] given to the cameras of each network '
     "computed from now on; a deployed network keeps its cameras' own values, which localize "
     'uses when a request gives none.',
     _float_range(MIN_BEARING_STDDEV_RAD, MAX_BEARING_STDDEV_RAD), False),
    ('max_targets', 20000, 'Requests with more targets are refused with RESULT_TOO_LARGE.',
     _int_range(1, 10_000_000), False),
    ('max_candidates', 5000, 'Requests with more candidates are refused with '
     'RESULT_TOO_LARGE.', _int_range(2, 10_000_000), False),
    ('max_pairs', 40_000_000, 'Requests with more targets x candidates are refused with '
     'RESULT_TOO_LARGE.', _int_range(2, 10_000_000_000), False),
    ('max_vertices', 2000, 'Requests whose boundary and obstacles have more vertices in all '
     f'are refused with RESULT_TOO_LARGE. A network of more than {MAX_VERTICES:,} '
     '(deployment.MAX_VERTICES) can be computed but not deployed to a deployment_file '
     '(RESULT_DEPLOY_FAILED).', _int_range(3, 10_000_000), False),
    ('localize_mode', 'all', 'With more than 2 bearings: all = weighted least squares over '
     'all of them, best_pair = the fix of assign(w, S) among the measuring sensors.', None,
     False),
    ('diagnostics_period', 1.0, 'Period of the statuses of the node on /diagnostics [s]; they are '
     'also published at once when the network or the planner changes; 0 = none, else at least '
     '0.1 s.', _float_range(0.0, 3600.0), False),
    ('workspace_tolerance', 3.0, 'A fix may lie this many standard deviations (major axis) '
     'outside the free space or behind a wall, and a bearing this many bearing standard '
     'deviations outside the view of a directional camera, before localize refuses it '
     '[sigma].',
     _float_range(0.0, 100.0), False),
    ('consistency_p_value', DEFAULT_CONSISTENCY_P, 'With more than 2 bearings, localize '
     'refuses a fix whose bearing residuals fail the chi-square test at this level (p-value '
     'of their chi-square, N - 2 degrees of freedom, below it) with '
     'RESULT_INCONSISTENT_BEARINGS, naming from 4 bearings on the most suspect one (largest '
     'standardised residual); 0 = no test.', _float_range(0.0, 0.5), False),
    ('workspace_file', '', 'Instance file (YAML/JSON) computed and deployed at start-up '
     'unless deployment_file holds a network computed from the same content; empty = none.',
     None, True),
    ('deployment_file', None, 'Where the deployed network is persisted (atomic JSON + .bak) '
     'and reloaded from at start-up; default $ROS_HOME/sensor_placement/<namespace__>'
     'placement_node.json; empty = no persistence.', None, True),
    ('publish_tf', True, 'Publish each deployed camera as a static transform on /tf_static '
     '(network frame -> camera_frame_prefix + sensor id).', None, True),
    ('camera_frame_prefix', None, 'Prefix of the camera frames on /tf_static; default the '
     'node namespace + "/" ("floor1/" in /floor1, so floors do not share cam_00), "" at the '
     'root namespace.', None, True),
)
_NAMES = frozenset(entry[0] for entry in _PARAMETERS)
#: The parameters that together set up the default model (see model_settings_problem).
_MODEL_SETTINGS = ('model', 'max_uncertainty', 'min_angle', 'max_distance')

#: Query answers that say the network cannot serve that position (robots drive there), not
#: that the request was wrong; /diagnostics counts them apart from refusals.
_NOT_SERVABLE = {
    Localize: frozenset((Localize.Response.RESULT_OUTSIDE_WORKSPACE,
                         Localize.Response.RESULT_DEGENERATE_GEOMETRY)),
    GetAssignment: frozenset((GetAssignment.Response.RESULT_NOT_COVERED,
                              GetAssignment.Response.RESULT_OUTSIDE_WORKSPACE)),
}


class PlacementNode(Node):
    """Plan, deploy and serve a camera network (see the module docstring)."""

    def __init__(self, **kwargs: Any) -> None:
        """Declare parameters, create services and topics, load the persisted network."""
        with warnings.catch_warnings():
            # (a node rcl cannot create also warns that its rosout publisher cannot be
            # finalized: noise next to the RCLError, which main reports in one line)
            warnings.simplefilter('ignore', RuntimeWarning)
            super().__init__('placement_node', **kwargs)
        self._compute_lock = threading.Lock()
        self._state_lock = threading.Lock()
        self._log_lock = threading.Lock()
        self._refusals: Dict[str, tuple] = {}
        self._deployment: Optional[Deployment] = None
        self._values: Dict[str, Any] = {}
        self._worker = SolverWorker(on_start=self._lower_priority)
        self._closing = False         # set by destroy_node: a solve cut short is not an error
        self._health = NodeHealth()
        self._diagnostics = DiagnosticsBuilder(self.get_fully_qualified_name())
        self._diagnostics_lock = threading.Lock()
        self._diagnostics_timer = None
        self._model_settings_fell_back = False  # see _check_model_settings_at_start
        self.add_on_set_parameters_callback(self._validate_parameters)
        self._declaring = True      # each configured value is checked alone, then together
        self._declare_all()
        self._declaring = False
        self._check_model_settings_at_start()
        self._values['use_sim_time'] = bool(self.get_parameter('use_sim_time').value)
        self.add_post_set_parameters_callback(self._store_parameters)

        self._sensors_publisher = self.create_publisher(SensorArray, 'deployed_sensors',
                                                        LATCHED_QOS)
        self._markers_publisher = self.create_publisher(MarkerArray, 'placement_markers',
                                                        LATCHED_QOS)
        # The cameras as static frames, with tf2's static-broadcaster QoS (reliable,
        # transient local, depth 1): the last message holds every camera of this node.
        self._tf_publisher = (self.create_publisher(TFMessage, TF_STATIC_TOPIC, LATCHED_QOS)
                              if self._values['publish_tf'] else None)
        self._diagnostics_publisher = self.create_publisher(DiagnosticArray, DIAGNOSTICS_TOPIC,
                                                            10)
        # compute_placement must be reentrant: while one computation awaits its worker
        # thread, the next request is taken at once (and refused with RESULT_BUSY); in a
        # mutually exclusive group it would wait, and so would everything else in the group.
        self._compute_group = ReentrantCallbackGroup()
        self._query_group = ReentrantCallbackGroup()
        self.create_service(ComputePlacement, 'compute_placement', self._on_compute,
                            qos_profile=SERVICE_QOS, callback_group=self._compute_group)
        self.create_service(Localize, 'localize', self._on_localize,
                            qos_profile=SERVICE_QOS, callback_group=self._query_group)
        self.create_service(GetAssignment, 'get_assignment', self._on_get_assignment,
                            qos_profile=SERVICE_QOS, callback_group=self._query_group)
        # The same computation as a goal: feedback while it runs, and cancellation.
        self._plan_server = ActionServer(
            self, PlanPlacement, 'plan_placement', execute_callback=self._on_plan,
            goal_callback=lambda goal: GoalResponse.ACCEPT,
            cancel_callback=lambda goal_handle: CancelResponse.ACCEPT,
            callback_group=self._compute_group)
        self._start_worker()
        self._startup()
        self._set_diagnostics_timer()
        self._publish_diagnostics()

    def _start_worker(self) -> None:
        """Start the solver process if it is not running (see :meth:`_lower_priority`)."""
        self._worker.start()

    def _lower_priority(self, pid: int) -> None:
        """
        Give a new solver process (the first, and every replacement) the lowest CPU priority.

        A solve keeps a core busy for up to its time limit.  Under Linux's SCHED_IDLE
        policy it runs on CPU time no other process wants and is preempted the moment a
        request wakes this process, so localize and get_assignment answer during a solve
        as fast as when idle, even where the solver shares their core.  On the 2-core test
        machine the ratio of /localize to an empty service during a solve ranged over
        1.25-1.55 in 6 runs at nice 10, 1.39-1.87 at nice 19, and 1.29-1.46 in 12 runs under
        SCHED_IDLE.  On a machine whose cores are all busy the solve gets little CPU; its
        time limit still bounds the search.

        """
        try:
            os.setpriority(os.PRIO_PROCESS, pid, SOLVER_NICENESS)
            os.sched_setscheduler(pid, os.SCHED_IDLE, os.sched_param(0))
        except (AttributeError, OSError) as error:   # not on this OS, or not allowed
            self.get_logger().warning(f'cannot lower the solver priority fully: {error}')

    # ------------------------------------------------------------------ parameters

    def _declare_all(self) -> None:
        # What a range cannot say, for `ros2 param describe` (_check_value enforces it).
        constraints = {
            'model': f'one of: {", ".join(MODELS)}; gdop and range need max_uncertainty > 0 '
                     f'(range: >= 1)',
            'max_uncertainty': '> 0 for the gdop model, >= 1 for the range model',
            'min_angle': 'below pi/2 (the range excludes its upper end)',
            'algorithm': f'one of: {", ".join(ALGORITHMS)}',
            # (the known names: probing what is installed would load PuLP and HiGHS into
            # this process, which never solves)
            'solver': f'auto or an installed one of: {", ".join(SOLVERS)}',
            'localize_mode': f'one of: {", ".join(LOCALIZE_MODES)}',
            'diagnostics_period': f'0 (off) or at least {MIN_DIAGNOSTICS_PERIOD_S:g} s',
        }
        self._coerce_whole_number_overrides()
        for name, default, description, value_range, read_only in _PARAMETERS:
            if name == 'deployment_file':
                default = default_deployment_file(self.get_namespace(), self.get_name())
            elif name == 'camera_frame_prefix':
                default = default_camera_frame_prefix(self.get_namespace())
            descriptor = ParameterDescriptor(description=description, read_only=read_only,
                                             additional_constraints=constraints.get(name, ''))
            if value_range and isinstance(value_range[0], FloatingPointRange):
                descriptor.floating_point_range = value_range
            elif value_range:
                descriptor.integer_range = value_range
            try:
                value = self.declare_parameter(name, default, descriptor).value
            except (InvalidParameterValueException, InvalidParameterTypeException) as error:
                reason = ' '.join(str(error).split())
                self._health.parameter_errors = {
                    **self._health.parameter_errors,
                    name: f'the configured value is refused ({reason}); the default '
                          f'{default!r} is in use'}
                self.get_logger().error(
                    f'parameter {name}: the configured value is refused ({reason}); using '
                    f'the default {default!r}')
                value = self.declare_parameter(name, default, descriptor,
                                               ignore_override=True).value
            self._values[name] = value

    def _coerce_whole_number_overrides(self) -> None:
        """
        Read ``max_distance: 5`` as 5.0 (and ``max_targets: 2.0e4`` as 20000).

        YAML and ``-p name:=5`` give an integer, and a double parameter refuses an integer
        (the node would fall back to the default).  Only start-up overrides are coerced;
        ``ros2 param set`` keeps ROS's own type check and its answer.
        """
        overrides = getattr(self, '_parameter_overrides', None)
        if not isinstance(overrides, dict):
            return
        for name, default, *_ in _PARAMETERS:
            given = overrides.get(name)
            value = getattr(given, 'value', None)
            if isinstance(default, float) and isinstance(value, int) \
                    and not isinstance(value, bool):
                overrides[name] = Parameter(name, value=float(value))
            elif isinstance(default, int) and not isinstance(default, bool) \
                    and isinstance(value, float) and value.is_integer():
                overrides[name] = Parameter(name, value=int(value))

    def _check_value(self, name: str, value: Any) -> Optional[str]:
        """Return why ``value`` alone is not acceptable for ``name``, None when it is."""
        if isinstance(value, float) and not math.isfinite(value):
            return f'{name} must be finite, got {value!r}'
        if name == 'model':
            if value not in MODELS:
                return f'model must be one of {", ".join(sorted(MODELS))}, got {value!r}'
        elif name == 'min_angle' and not 0.0 <= value < math.pi / 2.0:
            return f'min_angle must be in [0, pi/2) rad, got {value!r}'
        elif name == 'algorithm' and value not in ALGORITHMS:
            return f'algorithm must be one of {", ".join(ALGORITHMS)}, got {value!r}'
        elif name == 'solver' and value != 'auto' and value not in _available_solvers():
            return (f'solver {value!r} is not installed; available: auto, '
                    f'{", ".join(_available_solvers()) or "(none)"}')
        elif name == 'localize_mode' and value not in LOCALIZE_MODES:
            return f'localize_mode must be one of {", ".join(LOCALIZE_MODES)}, got {value!r}'
        elif name == 'frame_id' and frame_id_problem(str(value)):
            return f'frame_id {frame_id_problem(str(value))}'
        elif name == 'camera_frame_prefix' and \
                frame_id_problem(camera_frame_id(str(value), 'cam_00')):
            return (f'camera_frame_prefix gives camera frames that tf2 refuses: '
                    f'{frame_id_problem(camera_frame_id(str(value), "cam_00"))}')
        elif name == 'diagnostics_period' and 0.0 < value < MIN_DIAGNOSTICS_PERIOD_S:
            # Faster timers would keep the one executor thread from answering robots.
            return (f'diagnostics_period must be 0 (off) or at least '
                    f'{MIN_DIAGNOSTICS_PERIOD_S:g} s, got {value!r}')
        elif name in ('target_spacing', 'candidate_spacing', 'time_limit',
                      'bearing_stddev') and not value > 0.0:
            return f'{name} must be > 0, got {value!r}'
        return None

    def _validate_parameters(self, parameters: List[Parameter]) -> SetParametersResult:
        pending = {parameter.name: parameter.value for parameter in parameters}
        for parameter in parameters:
            if parameter.name not in _NAMES:
                continue
            reason = self._check_value(parameter.name, parameter.value)
            if reason is not None:
                return SetParametersResult(successful=False, reason=reason)
        if any(name in pending for name in _MODEL_SETTINGS):
            reason = self._model_settings_problem(pending)
            if reason is not None:
                return SetParametersResult(
                    successful=False, reason=f'{reason}; this change would leave the '
                    f'default model unusable')
        return SetParametersResult(successful=True)

    def _model_settings_problem(self, pending: Dict[str, Any]) -> Optional[str]:
        """
        Return why the default model and thresholds, with ``pending``, are unusable.

        The rule of :func:`model_settings_problem`; None while the parameters are being
        declared (:meth:`_check_model_settings_at_start` checks them together after).
        """
        if self._declaring:
            return None
        merged = {name: pending.get(name, self._values.get(name)) for name in _MODEL_SETTINGS}
        if merged['model'] not in MODELS:
            return None
        return model_settings_problem(MODELS[merged['model']],
                                      merged['max_uncertainty'] or math.inf,
                                      merged['min_angle'], merged['max_distance'] or math.inf)

    def _check_model_settings_at_start(self) -> None:
        """Fall back to the default model and thresholds when the configured ones clash."""
        reason = self._model_settings_problem({})
        if reason is None:
            return
        defaults = [Parameter(name, value=default) for name, default, *_ in _PARAMETERS
                    if name in _MODEL_SETTINGS]
        self._health.parameter_errors = {
            **self._health.parameter_errors,
            'model': f'the configured model settings are refused ({reason}); the defaults of '
                     f'{", ".join(_MODEL_SETTINGS)} are in use'}
        self.get_logger().error(f'parameters {", ".join(_MODEL_SETTINGS)}: the configured '
                                f'values are refused ({reason}); using their defaults')
        self.set_parameters_atomically(defaults)
        self._model_settings_fell_back = True
        # The post-set callback that copies values into _values is not registered yet (it
        # would clear the error just recorded): computations read _values.
        self._values.update({parameter.name: parameter.value for parameter in defaults})

    def _store_parameters(self, parameters: List[Parameter]) -> None:
        # A new mapping, swapped in with one assignment: a computation thread that takes
        # ``self._values`` once reads the whole set or none of it, never half of it.
        values = dict(self._values)
        values.update((parameter.name, parameter.value) for parameter in parameters)
        self._values = values
        fixed = {parameter.name for parameter in parameters}
        if 'diagnostics_period' in fixed and self._diagnostics_timer is not None:
            self._set_diagnostics_timer()
        if self._model_settings_fell_back and fixed & set(_MODEL_SETTINGS):
            # One of the settings that fell back together, set at run time: the defaults
            # are no longer all in use, and the error under 'model' saying so is over.
            self._model_settings_fell_back = False
            fixed.add('model')
        if fixed & set(self._health.parameter_errors):
            # A refused start-up value set right at run time: its error is over.
            self._health.parameter_errors = {
                name: reason for name, reason in self._health.parameter_errors.items()
                if name not in fixed}
            if self._diagnostics_timer is not None:
                self._publish_diagnostics()

    # ------------------------------------------------------------------ diagnostics

    def _set_diagnostics_timer(self) -> None:
        """(Re)start the /diagnostics timer with the diagnostics_period parameter."""
        if self._diagnostics_timer is not None:
            self.destroy_timer(self._diagnostics_timer)
            self._diagnostics_timer = False
        period = float(self._values['diagnostics_period'])
        if period > 0.0:
            self._diagnostics_timer = self.create_timer(
                period, lambda: self._publish_diagnostics(periodic=True))
        else:
            self._diagnostics_timer = False     # off, but set: a later change restarts it

    def _publish_diagnostics(self, periodic: bool = False) -> None:
        """
        Publish the node's statuses on /diagnostics (see :mod:`.diagnostics`); never raise.

        ``periodic``: the timer's call (it starts the next period of the queries status);
        the calls on events repeat the last periodic queries status.

        """
        if self._closing or not self._values.get('diagnostics_period'):
            return
        try:
            with self._diagnostics_lock:
                array = self._diagnostics.build(
                    self._deployment, self._health, self._values['deployment_file'],
                    self._worker.pid, self.get_clock().now().to_msg(), periodic=periodic)
                self._diagnostics_publisher.publish(array)
        except Exception as error:  # noqa: B902 - diagnostics must never stop the node
            self.get_logger().error(f'/diagnostics not published: {error!r}',
                                    throttle_duration_sec=60.0)

    def _defaults(self, values: Optional[Dict[str, Any]] = None) -> PlacementDefaults:
        """Return the placement defaults of ``values`` (a snapshot of the parameters)."""
        values = self._values if values is None else values
        return PlacementDefaults(
            model=values['model'], max_uncertainty=values['max_uncertainty'],
            min_angle_rad=values['min_angle'], max_distance_m=values['max_distance'],
            target_spacing_m=values['target_spacing'],
            candidate_spacing_m=values['candidate_spacing'], algorithm=values['algorithm'],
            time_limit_s=values['time_limit'],
            limits=SizeLimits(max_targets=values['max_targets'],
                              max_candidates=values['max_candidates'],
                              max_pairs=values['max_pairs'],
                              max_vertices=values['max_vertices']))

    # ------------------------------------------------------------------ state

    @property
    def deployment(self) -> Optional[Deployment]:
        """Return the deployed network (None when there is none)."""
        return self._deployment

    def _deploy(self, deployment: Deployment, persist: bool = True,
                prepared: Optional[ComputeOutcome] = None) -> None:
        """
        Persist (atomically), swap and publish; DeploymentFileError keeps the old one.

        ``prepared``: the solver process's outcome for ``deployment``, whose serialized
        messages and file content are used instead of building them here.

        """
        # Everything that can fail for reasons other than the file is done before the lock.
        sensors: Any = prepared.sensors_message if prepared is not None else None
        markers: Any = prepared.markers_message if prepared is not None else None
        if sensors is None:
            sensors = deployment_to_sensor_array(deployment)
        if markers is None:
            markers = deployment_to_markers(deployment)
        frames = (deployment_to_tf(deployment, self._values['camera_frame_prefix'])
                  if self._tf_publisher is not None else None)
        path = self._values['deployment_file']
        with self._state_lock:
            if persist and path:
                try:
                    if prepared is not None and prepared.file_bytes is None:
                        raise DeploymentFileError(prepared.file_error)
                    warning = deployment.save(
                        os.path.expanduser(path),
                        prepared.file_bytes if prepared is not None else None,
                        before_commit=self._refuse_when_shutting_down)
                except DeploymentFileError as error:
                    self._health.deploy_error = str(error)
                    raise
                if warning:
                    self.get_logger().warning(warning)
            self._deployment = deployment
            self._health.deploy_error = ''
            self._health.load_error = ''
            self._health.workspace_error = ''
            try:
                self._sensors_publisher.publish(sensors)
                self._markers_publisher.publish(markers)
                if frames is not None:
                    self._tf_publisher.publish(frames)
            except Exception:  # noqa: B902 - rclpy's RCLError once the context is shut down
                if self.context.ok():
                    raise
                self.get_logger().info('shutting down: the network deployed just now is '
                                       'saved but was not published')

    def _refuse_when_shutting_down(self) -> None:
        """Raise DeploymentFileError once the node shuts down: a deploy it cannot answer."""
        if self._closing or not self.context.ok():
            raise DeploymentFileError('the node is shutting down: the new network was not '
                                      'written (its answer could not be sent)')

    def _startup(self) -> None:
        """Load the persisted network (or schedule workspace_file); never raise."""
        try:
            self._load_or_schedule()
        except Exception as error:  # noqa: B902 - the node must come up whatever the files
            self.get_logger().error(
                f'start-up failed: {type(error).__name__}: {error}; starting with no deployed '
                f'network\n{traceback.format_exc()}')
        self.get_logger().info(
            'placement_node ready: services compute_placement, localize, get_assignment; '
            'action plan_placement; '
            f'deployment_file {self._values["deployment_file"] or "(none)"}; '
            f'{self._deployment.num_sensors if self._deployment else "no"} sensors deployed')

    def _load_or_schedule(self) -> None:
        path = os.path.expanduser(self._values['deployment_file'])
        workspace_file = os.path.expanduser(self._values['workspace_file'])
        loaded = None
        if path:
            for stale in remove_stale_temporaries(path):
                self.get_logger().info(f'removed {stale}, left by a save that was cut short')
            try:
                loaded = load_deployment(path)
            except SensorPlacementError as error:
                self._health.load_error = f'deployment file unusable: {error}'
                self.get_logger().error(
                    f'deployment file unusable: {error}; starting with no deployed network')
            if loaded is not None and loaded.load_warning:
                self.get_logger().warning(f'deployment file damaged: {loaded.load_warning}')
        unchecked = ''
        if loaded is not None and workspace_file:
            loaded, unchecked = self._check_loaded(loaded, workspace_file)
        if loaded is not None:
            self._deploy(loaded, persist=False)
            self.get_logger().info(
                f'deployed network loaded from {loaded.source}: {loaded.num_sensors} sensors '
                f'({loaded.model}, U = {loaded.max_uncertainty:.4g}), frame '
                f'{loaded.frame_id}')
            if unchecked:
                # (after _deploy, which clears the start-up's errors)
                self._health.workspace_error = unchecked
                self.get_logger().error(unchecked)
        elif workspace_file:
            # Computed in a worker thread, so the node serves (RESULT_BUSY, queries) meanwhile.
            self._compute_lock.acquire()
            self._health.started(f'workspace_file {workspace_file}')
            try:
                threading.Thread(target=self._compute_workspace_file, args=(workspace_file,),
                                 name='placement_startup', daemon=True).start()
            except BaseException:
                self._compute_lock.release()
                raise

    def _check_loaded(self, loaded: Deployment,
                      workspace_file: str) -> Tuple[Optional[Deployment], str]:
        """
        Return (the loaded network to serve, None to recompute; why it is served unchecked).

        A network computed from another content than ``workspace_file``'s, or in another
        frame than the frame_id parameter (unless surveyed: measured positions stay in their
        frame), is recomputed; one that the unreadable file cannot check is served.
        """
        try:
            same = self._same_workspace(loaded, workspace_file)
        except Exception as error:  # noqa: B902 - a broken file keeps the network that exists
            return loaded, (f'workspace_file {workspace_file} is unusable '
                            f'({error_message(error)}); the network loaded from '
                            f'{loaded.source} is served without being checked against it')
        frame_id = self._values['frame_id']
        if not same:
            self.get_logger().info(f'{workspace_file} differs from the workspace of '
                                   f'{loaded.source}; recomputing')
            return None, ''
        if loaded.frame_id == frame_id:
            return loaded, ''
        if loaded.algorithm == 'surveyed':
            self.get_logger().warning(
                f'the surveyed network of {loaded.source} stays in its frame '
                f'{loaded.frame_id!r}; the frame_id parameter ({frame_id!r}) applies to '
                f'computed placements')
            return loaded, ''
        self.get_logger().info(
            f'the network of {workspace_file} in {loaded.source} is in frame '
            f'{loaded.frame_id!r}, the frame_id parameter is {frame_id!r}; recomputing')
        return None, ''

    def _same_workspace(self, deployment: Deployment, workspace_file: str) -> bool:
        """Return whether ``deployment`` was computed from ``workspace_file`` (may raise)."""
        instance = load_instance(workspace_file, limits=self._defaults().limits)
        return instance_to_dict(instance) == deployment.instance_data

    def _compute_workspace_file(self, workspace_file: str) -> None:
        """Compute and deploy ``workspace_file`` (the caller holds the compute lock)."""
        try:
            def report(info: Dict[str, Any]) -> None:
                if 'num_targets' in info:       # (not the solver's progress lines)
                    self.get_logger().info(
                        f'computing the placement of {workspace_file}: '
                        f'{info["num_targets"]} targets, {info["num_candidates"]} candidates')

            values = self._values
            outcome = self._run_job(values, report, instance_file=workspace_file,
                                    algorithm=values['algorithm'],
                                    time_limit_s=values['time_limit'],
                                    frame_id=values['frame_id'], messages=True)
            result, deployment = outcome.result, outcome.deployment
            self._deploy(deployment, prepared=outcome)
            self.get_logger().info(
                f'deployed {deployment.num_sensors} sensors for {workspace_file} '
                f'({result.status}, {result.algorithm}, lower bound {result.lower_bound}, '
                f'{result.solve_time_s:.2f} s)')
            self._health.finished(f'RESULT_{result.status.upper()}',
                                  f'deployed {deployment.num_sensors} sensors for '
                                  f'{workspace_file}', internal_error=False)
        except Exception as error:  # noqa: B902 - a worker thread must not raise
            code = result_code(ComputePlacement, error)
            self._health.finished(
                result_name(ComputePlacement, code),
                f'workspace_file {workspace_file}: {error_message(error)}',
                internal_error=not isinstance(error, SensorPlacementError)
                or code == ComputePlacement.Response.RESULT_INTERNAL_ERROR)
            if not self._deployment and not self._health.load_error:
                self._health.load_error = f'workspace_file {workspace_file} failed: ' \
                                          f'{error_message(error)}'
            if self._closing:
                pass
            elif isinstance(error, SensorPlacementError):
                self.get_logger().error(f'workspace_file {workspace_file}: {error}')
            else:
                self.get_logger().error(
                    f'workspace_file {workspace_file}: internal error {error!r}\n'
                    f'{traceback.format_exc()}')
        finally:
            self._compute_lock.release()
            self._publish_diagnostics()

    def _run_job(self, values: Dict[str, Any], progress: Callable[[Dict[str, Any]], None],
                 should_stop: Optional[Callable[[], bool]] = None,
                 **fields: Any) -> ComputeOutcome:
        """
        Run a :class:`ComputeJob` (``fields`` and the settings) in the solver process.

        ``values``: the caller's snapshot of the parameters, the one its request was read
        with (a parameter set that arrives meanwhile applies to the next computation).

        The child builds the instance, solves, and builds the deployment, its messages and
        its file content; this thread only waits for and unpickles the outcome.

        """
        self._start_worker()          # (again after a crash; every new one is niced)
        # The child stamps the deployment with the system clock, the node's clock unless it
        # uses simulated time, which the child cannot read: then the deployment (its file,
        # the response, deployed_sensors) takes the node's clock at the start of the job.
        # (The markers are stamped 0, the latest transform, either way.)
        sim_time = values['use_sim_time']
        job = ComputeJob(defaults=self._defaults(values), solver=values['solver'],
                         threads=values['solver_threads'] or None,
                         bearing_stddev_rad=values['bearing_stddev'],
                         stamp_s=self.get_clock().now().nanoseconds * 1e-9 if sim_time
                         else None, **fields)
        return self._worker.compute(job, progress, should_stop=should_stop)

    # ------------------------------------------------------------------ callbacks

    def _fail(self, service_type: Any, response: Any, error: BaseException,
              what: str, deployment: Optional[Deployment] = None) -> Any:
        response.success = False
        response.result = result_code(service_type, error)
        response.message = error_message(error)
        if service_type in (Localize, GetAssignment):
            # The network that refused (``deployment``: the one the query read, None when
            # none was deployed), not one a deploy swapped in since: the refusal (an unknown
            # id, RESULT_NETWORK_CHANGED naming it) is about that one's ids.
            response.network_id = deployment.network_id if deployment is not None else ''
        counts = self._health.localize if what == 'localize' else \
            self._health.get_assignment if what == 'get_assignment' else None
        if counts is not None and response.result in _NOT_SERVABLE[service_type]:
            counts.unserved += 1
        elif counts is not None:
            counts.refuse(response.message)
        if isinstance(error, CanceledError):
            self.get_logger().info(f'{what}: canceled by the caller; nothing was deployed')
        elif isinstance(error, SensorPlacementError) and \
                response.result != result_type(service_type).RESULT_INTERNAL_ERROR:
            self._log_refusal(what, response.message)
        elif isinstance(error, SensorPlacementError):
            # A core or solver-process failure: its message says what happened; a traceback
            # of this process would only show the hand-over.
            self.get_logger().error(f'{what} failed: {response.message}')
        else:
            self.get_logger().error(
                f'{what} failed: {response.message}\n{traceback.format_exc()}')
        return response

    def _log_refusal(self, what: str, message: str) -> None:
        """
        Log a refused request as a warning.

        ``compute_placement`` and ``plan_placement`` refusals are always logged.  ``localize`` and
        ``get_assignment`` refusals are logged at most once per second per service, with the
        number of refusals not logged since, so a misbehaving robot at 10 Hz cannot flood the
        log (and /rosout); every caller still gets its own answer and message.
        """
        if what in ('compute_placement', 'plan_placement'):
            self.get_logger().warning(f'{what} refused: {message}')
            return
        now = time.monotonic()
        with self._log_lock:
            last, suppressed = self._refusals.get(what, (-math.inf, 0))
            if now - last < 1.0:
                self._refusals[what] = (last, suppressed + 1)
                return
            self._refusals[what] = (now, 0)
        extra = f' ({suppressed} more refusals in the last second not logged)' \
            if suppressed else ''
        self.get_logger().warning(f'{what} refused: {message}{extra}')

    async def _on_compute(self, request: ComputePlacement.Request,
                          response: ComputePlacement.Response) -> ComputePlacement.Response:
        """Answer a compute_placement request with :meth:`_computation`."""
        return await self._computation(ComputePlacement, 'compute_placement', request,
                                       response)

    async def _on_plan(self, goal_handle: ServerGoalHandle) -> PlanPlacement.Result:
        """Run a plan_placement goal as compute_placement, with feedback and cancellation."""
        started = time.monotonic()
        sizes = {'num_targets': 0, 'num_candidates': 0}

        def publish(stage: str, message: str) -> None:
            feedback = PlanPlacement.Feedback(stage=stage, message=message[:MAX_FEEDBACK_CHARS],
                                              elapsed_s=time.monotonic() - started, **sizes)
            try:
                goal_handle.publish_feedback(feedback)
            except Exception:  # noqa: B902 - the goal ended or the node shuts down
                pass

        def progress(info: Dict[str, Any]) -> None:
            if 'num_targets' in info:
                sizes.update(num_targets=int(info['num_targets']),
                             num_candidates=int(info['num_candidates']))
                publish(PlanPlacement.Feedback.STAGE_SOLVING,
                        f'{sizes["num_targets"]} targets, {sizes["num_candidates"]} '
                        f'candidates, {info.get("model", "")}')
            elif info.get('stage') == 'building':
                publish(PlanPlacement.Feedback.STAGE_BUILDING, 'checking the goal and '
                        'building the instance')
            elif info.get('stage') == 'deploying':
                publish(PlanPlacement.Feedback.STAGE_DEPLOYING, 'writing and publishing the '
                        'deployment')
            elif 'message' in info:
                publish(PlanPlacement.Feedback.STAGE_SOLVING, str(info['message']))

        result = await self._computation(
            PlanPlacement, 'plan_placement', goal_handle.request, PlanPlacement.Result(),
            progress=progress, should_stop=lambda: goal_handle.is_cancel_requested)
        try:
            if result.result == PlanPlacement.Result.RESULT_CANCELED and \
                    goal_handle.is_cancel_requested:
                goal_handle.canceled()
            elif result.success:
                goal_handle.succeed()
            else:
                goal_handle.abort()
        except Exception as error:  # noqa: B902 - e.g. the node shuts down under the goal
            self.get_logger().warning(f'plan_placement: the goal could not end: {error!r}')
        return result

    async def _computation(self, interface: Any, what: str, request: Any, response: Any,
                           progress: Optional[Callable[[Dict[str, Any]], None]] = None,
                           should_stop: Optional[Callable[[], bool]] = None) -> Any:
        """Refuse with RESULT_BUSY while one computes, else run :meth:`_compute` off-thread."""
        results = result_type(interface)
        if not self._compute_lock.acquire(blocking=False):
            response.success = False
            response.result = results.RESULT_BUSY
            response.message = (
                f'another placement is being computed (for '
                f'{time.monotonic() - (self._health.computing_since or time.monotonic()):.1f}'
                f' s); retry later')
            self._health.busy_refusals += 1
            self.get_logger().warning(f'{what} refused: {response.message}')
            return response
        self._health.started(what)
        self._publish_diagnostics()
        try:
            response = await self._in_thread(self._compute, request, response, interface,
                                             what, progress, should_stop)
        except Exception as error:  # noqa: B902 - a callback must never raise
            response = self._fail(interface, response, error, what)
        finally:
            self._health.finished(
                result_name(interface, response.result), response.message,
                internal_error=response.result == results.RESULT_INTERNAL_ERROR)
            self._compute_lock.release()
        self._publish_diagnostics()
        return response

    async def _in_thread(self, function: Callable[..., Any], *args: Any) -> Any:
        """
        Run ``function(*args)`` in a new worker thread; await and return its result.

        The executor thread is free meanwhile.  rclpy futures are polled: an awaiting
        coroutine resumes when the executor next wakes, so the worker wakes it with
        ``Executor.wake`` (it triggers the executor's guard condition, which rcl allows from
        any thread).

        """
        done = Future()
        executor = self.executor

        def work() -> None:
            try:
                done.set_result(function(*args))
            except BaseException as error:  # noqa: B902 - handed to the awaiting callback
                done.set_exception(error)
            finally:
                try:
                    if executor is not None:
                        executor.wake()
                except Exception:  # noqa: B902 - the executor was shut down meanwhile
                    pass

        threading.Thread(target=work, name='placement_compute', daemon=True).start()
        return await done

    def _compute(self, request: ComputePlacement.Request, response: ComputePlacement.Response,
                 interface: Any = ComputePlacement, what: str = 'compute_placement',
                 progress: Optional[Callable[[Dict[str, Any]], None]] = None,
                 should_stop: Optional[Callable[[], bool]] = None) -> ComputePlacement.Response:
        """
        Convert, solve, fill and (with ``deploy``) deploy; blocking, never raises.

        ``request``/``response``: of ``interface`` (ComputePlacement, or PlanPlacement's goal
        and result, which hold the same fields).  ``progress`` gets ``{'stage': 'building'}``,
        the solver's reports and ``{'stage': 'deploying'}``; once ``should_stop`` returns True
        (during the solve, or before its result is used) the solve is stopped and the answer
        is RESULT_CANCELED: nothing is returned or deployed.  A cancel that comes while the
        network is being written and published is too late.

        """
        results = result_type(interface)
        progress = progress or (lambda info: None)
        try:
            progress({'stage': 'building'})
            # One snapshot of the parameters for the whole computation (a set that arrives
            # meanwhile applies to the next one).
            values = self._values
            defaults = self._defaults(values)
            data = request_data(request, defaults)
            algorithm, time_limit = request_options(request, defaults)
            frame_id = request.header.frame_id or values['frame_id']
            if frame_id_problem(frame_id):
                raise InvalidRequestError(f'header.frame_id {frame_id_problem(frame_id)}')
            deploy = bool(request.deploy)

            def report(info: Dict[str, Any]) -> None:
                if 'num_targets' in info:
                    self.get_logger().info(
                        f'{what}: {info["num_targets"]} targets, {info["num_candidates"]} '
                        f'candidates, {info["model"]}, {algorithm}, time limit '
                        f'{time_limit:g} s, deploy={deploy}')
                progress(info)

            outcome = self._run_job(values, report, should_stop, request=data,
                                    algorithm=algorithm, time_limit_s=time_limit,
                                    frame_id=frame_id, messages=deploy)
            if should_stop is not None and should_stop():
                # Canceled after the solve ended: still nothing is returned or deployed.
                raise CanceledError()
            deployment = outcome.deployment
            fill_placement_response(response, outcome.result, deployment)
            if deploy:
                progress({'stage': 'deploying'})
                try:
                    self._deploy(deployment, prepared=outcome)
                except SensorPlacementError as error:
                    old = self._deployment
                    response.success = False
                    response.result = results.RESULT_DEPLOY_FAILED
                    kept = (f'the previous network ({old.num_sensors} sensors) stays '
                            f'deployed' if old is not None else 'no network is deployed')
                    response.message = f'placement computed but not deployed: {error}; {kept}'
                    self.get_logger().error(response.message)
                    return response
                response.message = 'deployed: ' + response.message
            self.get_logger().info(f'{what}: {response.message}')
            return response
        except Exception as error:  # noqa: B902 - a callback must never raise
            if self._closing:       # the node shuts down under the solve; nobody waits,
                response.success = False    # but the answer still says what happened
                response.result = results.RESULT_INTERNAL_ERROR
                response.message = 'placement_node is shutting down; the computation stopped'
                return response
            return self._fail(interface, response, error, what)

    def _current(self) -> Deployment:
        deployment = self._deployment
        if deployment is None:
            raise NoDeploymentError('no network is deployed yet; call compute_placement with '
                                    'deploy: true')
        return deployment

    @staticmethod
    def _check_network(network_id: str, deployment: Deployment) -> None:
        if network_id != deployment.network_id:
            shown = repr(network_id) if len(network_id) <= 40 else \
                repr(network_id[:37] + '...')
            raise NetworkChangedError(
                f'network_id {shown} is not the deployed network {deployment.network_id!r}: '
                f'it was replaced and its sensor ids name other cameras now; read '
                f'deployed_sensors again (or leave network_id empty)')

    @staticmethod
    def _check_frame(frame_id: str, deployment: Deployment) -> None:
        if frame_id and frame_id != deployment.frame_id:
            shown = repr(frame_id) if len(frame_id) <= 40 else repr(frame_id[:37] + '...')
            raise InvalidRequestError(
                f'header.frame_id {shown} is not the frame of the deployed network '
                f'{deployment.frame_id!r} (leave it empty or transform first'
                + ('; tf2 frame ids have no leading "/")' if frame_id.lstrip('/') ==
                   deployment.frame_id else ')'))

    def _on_localize(self, request: Localize.Request,
                     response: Localize.Response) -> Localize.Response:
        self._health.localize.calls += 1
        deployment = self._deployment
        try:
            if deployment is None:
                deployment = self._current()               # raises NoDeploymentError
            header = request.header
            if header.frame_id:
                self._check_frame(header.frame_id, deployment)
            if request.network_id:
                self._check_network(request.network_id, deployment)
            stamp = header.stamp
            if stamp.sec < 0 or stamp.nanosec >= 1_000_000_000:
                # The pose carries this stamp: rclpy's Time.from_msg and rclcpp::Time refuse
                # a negative one, and a nanosec from 1e9 on is no builtin_interfaces/Time.
                raise InvalidRequestError(
                    f'header.stamp ({stamp.sec} s, {stamp.nanosec} ns) is not a time: sec '
                    f'must not be negative and nanosec must be below 1e9 (zero = the time '
                    f'of the answer)')
            values = self._values
            localization = deployment.localize(
                request.sensor_ids, request.bearings, request.bearing_stddevs,
                mode=values['localize_mode'], tolerance_sigma=values['workspace_tolerance'],
                camera_frames=request.bearings_in_camera_frames,
                consistency_p=values['consistency_p_value'])
            if stamp.sec == 0 and stamp.nanosec == 0:
                # Now, written into the response's own stamp.  Without simulated time the
                # node's clock is the system clock, read here without building rclpy Time
                # objects (about 15 us per call with cold caches).
                now_ns = self.get_clock().now().nanoseconds if values['use_sim_time'] \
                    else time.time_ns()
                stamp = response.pose.header.stamp
                stamp.sec, stamp.nanosec = divmod(now_ns, 1_000_000_000)
            return fill_localize_response(response, localization, deployment, stamp)
        except Exception as error:  # noqa: B902 - a callback must never raise
            return self._fail(Localize, response, error, 'localize', deployment)

    def _on_get_assignment(self, request: GetAssignment.Request,
                           response: GetAssignment.Response) -> GetAssignment.Response:
        self._health.get_assignment.calls += 1
        deployment = self._deployment
        try:
            if deployment is None:
                deployment = self._current()               # raises NoDeploymentError
            frame_id = request.header.frame_id
            if frame_id:
                self._check_frame(frame_id, deployment)
            if request.network_id:
                self._check_network(request.network_id, deployment)
            position = request.position
            ids, value = deployment.assign((position.x, position.y))
            response.success = True
            response.result = GetAssignment.Response.RESULT_SUCCESS
            response.sensor_ids = ids
            response.uncertainty = float(value)
            response.network_id = deployment.network_id
            response.message = f'best pair {ids[0]}, {ids[1]}: U = {value:.4g}'
            return response
        except Exception as error:  # noqa: B902 - a callback must never raise
            return self._fail(GetAssignment, response, error, 'get_assignment', deployment)

    def destroy_node(self) -> None:
        """Stop the solver process, then destroy the node."""
        self._closing = True
        self._worker.stop()
        super().destroy_node()


def main(args: Optional[List[str]] = None) -> int:
    """
    Run placement_node on :func:`create_executor` until Ctrl-C or shutdown; return 0.

    ROS arguments that rcl refuses (``-p name:=`` with its value lost to shell quoting, an
    unknown one), a ROS_DOMAIN_ID that is not a decimal number 0-232 without leading zeros
    (rcl reads ``010`` as octal) and an environment rcl cannot create the node in (a
    ROS_STATIC_PEERS host that does not resolve) are one line on stderr, and main returns 2
    without starting the node.
    """
    problem = domain_problem(os.environ)
    if problem is None:
        try:
            # remove_ros_args refuses what rclpy.init would, without rcl's log line first.
            remove_ros_args(args)
            rclpy.init(args=args)
        except (rclpy_implementation.RCLError,
                rclpy_implementation.UnknownROSArgsError) as error:
            problem = arguments_problem(error)
    if problem is not None:
        print(f'placement_node: {problem}', file=sys.stderr)
        return 2
    node = None
    try:
        try:
            node = PlacementNode()
        except rclpy_implementation.RCLError as error:
            print(f'placement_node: ROS cannot start: {rcl_message(error).rstrip()}',
                  file=sys.stderr)
            return 2
        executor = create_executor()
        executor.add_node(node)
        # The start-up's objects (modules, message types, the loaded network: about 40,000)
        # go to the permanent generation, so that a full collection of the garbage
        # collector, which runs in whichever callback allocates at that moment, no longer
        # scans them: 7-12 ms (a /localize reply held up that long) -> about 0.1 ms (with
        # the default floor deployed, 44,000 objects: 7.5 ms -> under 0.01 ms, 2026-12-19).
        gc.freeze()
        spin_until_shutdown(executor)
    except KeyboardInterrupt:
        pass    # Ctrl-C during the start-up
    finally:
        # A second Ctrl-C (or SIGTERM) while the node shuts down must not cut the clean-up
        # short with a KeyboardInterrupt traceback and exit status -2.
        for number in (signal.SIGINT, signal.SIGTERM):
            signal.signal(number, signal.SIG_IGN)
        if node is not None:
            node.destroy_node()
        rclpy.try_shutdown()
    return 0


if __name__ == '__main__':
    sys.exit(main())
