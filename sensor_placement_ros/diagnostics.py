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
placement_node's health on ``/diagnostics`` (``diagnostic_msgs/DiagnosticArray``).

As ROS's ``diagnostic_updater`` does it: the absolute topic ``/diagnostics`` (so
``rqt_robot_monitor`` and ``diagnostic_aggregator`` find every node's statuses there), one
``DiagnosticStatus`` per task, named ``<node>: <task>``, the host name as ``hardware_id``,
published once per period and at once when something changes.  One difference: where
diagnostic_updater's ``<node>`` is the node's plain name, here it is its fully qualified
name without the leading slash (``floor1/placement_node``), so that the statuses of the
nodes of two floors stay apart.  Four tasks:

- ``network``: the deployed network.  OK with its size, model and achieved U; WARN when none
  is deployed (``localize`` and ``get_assignment`` refuse with ``RESULT_NO_DEPLOYMENT``),
  when it was loaded from the ``.bak`` copy because the file was damaged, or when
  ``workspace_file`` could not be read at start-up to check the loaded network against it
  (the loaded network is served; until the next deploy); ERROR when the last
  deploy could not be written (the previous network stays deployed) or no network could be
  loaded at start-up: the deployment file was unusable, or the ``workspace_file``
  computation failed with no network loaded.
- ``planner``: ``compute_placement``.  OK while idle or computing (for how long); WARN while
  the last computation failed with an internal error (a bad request is the caller's and
  stays OK).
- ``queries``: ``localize`` and ``get_assignment`` since the last periodic status (a status
  sent on an event repeats the last periodic one, so that events never cut a period short).
  OK with the call rates; WARN when more than half of the calls of the last period were
  refused (a robot sends unknown ids or another frame, bearings that disagree beyond their
  noise, or no network is deployed), with the last refusal's message.
  Answers that say the network cannot serve a position (not covered, outside the free space,
  degenerate geometry) are counted apart and stay OK: robots drive there.
- ``parameters``: ERROR while a configured value (parameter file, ``-p``) was refused at
  start-up and its default is in use (the node comes up, but not as configured), naming each
  one; OK otherwise.

The node records what happens in a :class:`NodeHealth` (plain attribute updates from its
callbacks) and :class:`DiagnosticsBuilder` turns that into the message.
"""

from dataclasses import dataclass, field
import datetime
import math
import socket
import time
from typing import Any, Dict, List, Optional

from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus, KeyValue

__all__ = ['DiagnosticsBuilder', 'NodeHealth', 'QueryCounts', 'TOPIC', 'OK', 'WARN', 'ERROR',
           'MAX_TEXT_CHARS']

#: The topic diagnostic_updater publishes on (absolute, whatever the node's namespace).
TOPIC = '/diagnostics'

OK = DiagnosticStatus.OK
WARN = DiagnosticStatus.WARN
ERROR = DiagnosticStatus.ERROR


@dataclass
class QueryCounts:
    """Calls of one query service since the node started, and the last refusal's message."""

    calls: int = 0
    #: requests the caller must fix (bad input, unknown ids, wrong frame, no network, internal)
    refused: int = 0
    last_refusal: str = ''
    #: monotonic time [s] of ``last_refusal`` (-inf before any)
    last_refusal_at: float = -math.inf
    #: well-formed requests the network cannot serve there (not covered, outside the free
    #: space, degenerate geometry): robots driving where the cameras do not reach
    unserved: int = 0

    def refuse(self, message: str) -> None:
        """Count a refusal with its message, now."""
        self.refused += 1
        self.last_refusal = message
        self.last_refusal_at = time.monotonic()


@dataclass
class NodeHealth:
    """What placement_node records for its diagnostics (see the module notes)."""

    localize: QueryCounts = field(default_factory=QueryCounts)
    get_assignment: QueryCounts = field(default_factory=QueryCounts)
    #: monotonic time [s] the running computation started; None when idle.
    computing_since: Optional[float] = None
    #: what runs: 'compute_placement' or 'workspace_file <path>'.
    computing_what: str = ''
    computations: int = 0
    busy_refusals: int = 0
    last_result: str = ''
    last_message: str = ''
    last_duration_s: float = math.nan
    #: the last computation's internal error ('' when it succeeded or was a bad request).
    internal_error: str = ''
    #: why the last deploy could not be written ('' when it was).
    deploy_error: str = ''
    #: why no network could be loaded at start-up ('' when none was to load or it loaded).
    load_error: str = ''
    #: why the network loaded at start-up could not be checked against ``workspace_file``
    #: (the file could not be read; the loaded network is served); '' after the next deploy.
    workspace_error: str = ''
    #: parameter name -> why its configured value was refused at start-up (its default is in
    #: use); an entry leaves when the parameter is set successfully.  Replaced, never mutated,
    #: so that a status built on another thread reads one consistent mapping.
    parameter_errors: Dict[str, str] = field(default_factory=dict)

    def started(self, what: str) -> None:
        """Record that a computation (``what``) started."""
        self.computing_what = what
        self.computing_since = time.monotonic()

    def finished(self, result: str, message: str, internal_error: bool) -> None:
        """Record how the running computation ended (``result``: a RESULT_* name)."""
        since = self.computing_since
        self.last_duration_s = time.monotonic() - since if since is not None else math.nan
        self.computing_since = None
        self.computations += 1
        self.last_result = result
        self.last_message = message
        self.internal_error = message if internal_error else ''


#: Longest text of a status message or value [characters] (a refusal may quote a long input).
MAX_TEXT_CHARS = 300


def _short(text: str) -> str:
    text = ' '.join(str(text).split())
    return text if len(text) <= MAX_TEXT_CHARS else text[:MAX_TEXT_CHARS - 3] + '...'


def _value(key: str, value: Any) -> KeyValue:
    if isinstance(value, float):
        text = f'{value:.6g}' if math.isfinite(value) else '-'
    else:
        text = _short(value)
    return KeyValue(key=key, value=text)


def _status(name: str, hardware_id: str, level: bytes, message: str,
            values: List[KeyValue]) -> DiagnosticStatus:
    return DiagnosticStatus(level=level, name=name, message=_short(message),
                            hardware_id=hardware_id, values=values)


def _utc(stamp_s: float) -> str:
    if not (math.isfinite(stamp_s) and stamp_s > 0.0):
        return '-'
    return datetime.datetime.fromtimestamp(stamp_s, datetime.timezone.utc).isoformat(
        timespec='seconds')


class DiagnosticsBuilder:
    """Build placement_node's DiagnosticArray from its deployment and :class:`NodeHealth`."""

    def __init__(self, fully_qualified_name: str, hardware_id: Optional[str] = None) -> None:
        """``fully_qualified_name``: the node's (``/floor1/placement_node``)."""
        self.prefix = fully_qualified_name.lstrip('/')
        self.hardware_id = hardware_id if hardware_id is not None else socket.gethostname()
        self._last_counts = (0, 0, 0, 0, 0)
        self._last_time = time.monotonic()
        self._last_queries: Optional[DiagnosticStatus] = None

    def build(self, deployment: Any, health: NodeHealth, deployment_file: str,
              solver_pid: Optional[int], stamp: Any = None,
              periodic: bool = True) -> DiagnosticArray:
        """
        Return the four statuses (``stamp``: a builtin_interfaces/Time for the header).

        ``periodic``: a status of the timer, whose ``queries`` covers the calls since the
        previous one; a status sent on an event (``periodic=False``) repeats the last
        periodic ``queries`` instead, so that an event never cuts the next period short.

        """
        array = DiagnosticArray()
        if stamp is not None:
            array.header.stamp = stamp
        if periodic or self._last_queries is None:
            queries = self.queries(health, advance=periodic)
        else:
            queries = self._last_queries
        array.status = [self.network(deployment, health, deployment_file),
                        self.planner(health, solver_pid),
                        queries,
                        self.parameters(health)]
        return array

    def _name(self, task: str) -> str:
        return f'{self.prefix}: {task}'

    def network(self, deployment: Any, health: NodeHealth,
                deployment_file: str) -> DiagnosticStatus:
        """Return the ``network`` status (see the module notes)."""
        values = [_value('deployment_file', deployment_file or '(none)')]
        if deployment is None:
            if health.load_error:
                level, message = ERROR, (f'no network deployed: {health.load_error}')
            elif health.computing_since is not None and \
                    health.computing_what.startswith('workspace_file'):
                level, message = WARN, f'no network deployed yet: computing the ' \
                                       f'{health.computing_what}'
            else:
                level, message = WARN, ('no network deployed: localize and get_assignment '
                                        'answer RESULT_NO_DEPLOYMENT; call compute_placement '
                                        'with deploy: true')
            if health.deploy_error:
                level, message = ERROR, f'{message}; the last deploy failed: ' \
                                        f'{health.deploy_error}'
            values.insert(0, _value('sensors', 0))
            return _status(self._name('network'), self.hardware_id, level, message, values)
        summary = (f'{deployment.num_sensors} sensors deployed ({deployment.model}, max U '
                   f'{deployment.max_uncertainty:.4g}, {deployment.status or "loaded"})')
        level = OK
        warnings = [text for text in (deployment.load_warning, health.workspace_error) if text]
        if health.deploy_error:
            level, summary = ERROR, (f'the last deploy failed: {health.deploy_error}; the '
                                     f'previous network stays deployed: {summary}')
        elif warnings:
            level, summary = WARN, '; '.join([summary] + warnings)
        values = [_value('sensors', deployment.num_sensors),
                  _value('network_id', deployment.network_id),
                  _value('frame_id', deployment.frame_id),
                  _value('model', deployment.model),
                  _value('max_uncertainty', float(deployment.max_uncertainty)),
                  _value('algorithm', deployment.algorithm or '-'),
                  _value('status', deployment.status or '-'),
                  _value('lower_bound', deployment.lower_bound),
                  _value('targets', deployment.num_targets),
                  _value('candidates', deployment.num_candidates),
                  _value('computed_at', _utc(float(deployment.stamp_s))),
                  _value('source', deployment.source or 'compute_placement')] + values
        return _status(self._name('network'), self.hardware_id, level, summary, values)

    def planner(self, health: NodeHealth, solver_pid: Optional[int]) -> DiagnosticStatus:
        """Return the ``planner`` status (see the module notes)."""
        since = health.computing_since
        if since is not None:
            message = f'computing ({health.computing_what}) for {time.monotonic() - since:.1f} s'
        elif health.computations:
            message = f'idle; last: {health.last_result} in {health.last_duration_s:.2f} s'
        else:
            message = 'idle'
        level = OK
        if health.internal_error and since is None:
            level, message = WARN, f'the last computation failed: {health.internal_error}'
        values = [_value('computations', health.computations),
                  _value('busy_refusals', health.busy_refusals),
                  _value('last_result', health.last_result or '-'),
                  _value('last_message', health.last_message or '-'),
                  _value('last_duration_s', health.last_duration_s),
                  _value('solver_process', f'running, pid {solver_pid}' if solver_pid
                         else 'not running (starts with the next computation)')]
        return _status(self._name('planner'), self.hardware_id, level, message, values)

    def parameters(self, health: NodeHealth) -> DiagnosticStatus:
        """Return the ``parameters`` status: ERROR while a configured value was refused."""
        errors = dict(health.parameter_errors)
        if not errors:
            return _status(self._name('parameters'), self.hardware_id, OK,
                           'every configured value is in use', [])
        message = (f'{len(errors)} configured value{"s" if len(errors) > 1 else ""} refused '
                   f'at start-up, the defaults are in use: '
                   + '; '.join(f'{name}: {reason}' for name, reason in errors.items()))
        return _status(self._name('parameters'), self.hardware_id, ERROR, message,
                       [_value(name, reason) for name, reason in errors.items()])

    def queries(self, health: NodeHealth, advance: bool = True) -> DiagnosticStatus:
        """
        Return the ``queries`` status over the calls since the last periodic one.

        ``advance``: start the next period now (the timer's statuses) and keep this status
        for the statuses sent on events in between.

        """
        now = time.monotonic()
        period = max(1e-3, now - self._last_time)
        counts = (health.localize.calls, health.localize.refused,
                  health.get_assignment.calls, health.get_assignment.refused,
                  health.localize.unserved + health.get_assignment.unserved)
        delta = [new - old for new, old in zip(counts, self._last_counts)]
        if advance:
            self._last_counts, self._last_time = counts, now
        calls, refused = delta[0] + delta[2], delta[1] + delta[3]
        message = (f'{delta[0] / period:.1f} localize/s, {delta[2] / period:.1f} '
                   f'get_assignment/s, {refused} of {calls} refused, {delta[4]} not servable '
                   f'there, in the last {period:.1f} s')
        level = OK
        if calls and 2 * refused > calls:
            # The more recent of the two services' last refusals (more than half refused:
            # there is one in this period).
            last = max((health.localize, health.get_assignment),
                       key=lambda counted: counted.last_refusal_at).last_refusal
            level, message = WARN, f'{message}; last refusal: {last}'
        values = []
        for service, counted in (('localize', health.localize),
                                 ('get_assignment', health.get_assignment)):
            values += [_value(f'{service}_calls', counted.calls),
                       _value(f'{service}_refused', counted.refused),
                       _value(f'{service}_not_servable', counted.unserved),
                       _value(f'{service}_last_refusal', counted.last_refusal or '-')]
        status = _status(self._name('queries'), self.hardware_id, level, message, values)
        if advance:
            self._last_queries = status
        return status
