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
Run placement solves in a separate process, so the node keeps answering while one runs.

A solve is CPU-bound Python and solver code; in the node's own process it would hold the
GIL and delay every ``/localize`` reply.  :class:`SolverWorker` keeps one long-lived child
process (started with ``spawn``, so it shares no DDS state with the node) that imports the
core once, runs every installed exact back end and one tiny placement once (their one-time
set-up, CP-SAT's 0.25 s among it, then falls on no request; a child that dies before it is
ready, or is not ready within the start-up timeout, is replaced by one that skips this), and
then solves the instances it is sent over a pipe.  While it works the child sends progress
lines and, from a thread of its own, a heartbeat every :data:`HEARTBEAT_PERIOD_S`; the
parent gives up on a child silent for ``time_limit * 2 + grace`` seconds or unanswered after
``time_limit * 2 +``
:data:`JOB_HARD_LIMIT_EXTRA_S`.  A child that is silent, overruns, crashes, runs out of
memory or sends what is not a message of the protocol (an unreadable pickle, a reply of another
shape or type) is killed and replaced, and the call raises :class:`SolverError` (an internal
error), so the node survives everything a solver can do.  On Linux the child dies with its parent
(``PR_SET_PDEATHSIG``), so a SIGKILLed node leaves no orphaned solve behind.  Linux counts
the *thread* that started a child as its parent, so every child is started from one
long-lived launcher thread: one started from a short-lived thread (a computation's, after
a cancel) was killed as that thread ended.

Besides a plain solve (:meth:`SolverWorker.solve`), the child runs a node's whole
computation (:meth:`SolverWorker.compute` of a :class:`ComputeJob`): it builds the Instance
from the request's plain data, solves it, builds the :class:`Deployment`, its uncertainty
map, the serialized ``SensorArray`` and ``MarkerArray`` messages and the deployment file's
content, and sends back a :class:`ComputeOutcome`.  That is all the Python-heavy work of a
``compute_placement``; done in the node's process, it held the GIL for tens of milliseconds
at the start and the end of every computation and paused the node's replies meanwhile.
The node then only unpickles the outcome, fills its response, writes the file and
publishes the bytes.

This module imports no ROS package in the parent; the child imports the message types
(through :mod:`sensor_placement_ros.conversions`) to build the messages.  The core stays free
of process management.
"""

import concurrent.futures
from dataclasses import dataclass
import math
import multiprocessing
from multiprocessing.connection import Connection
from multiprocessing.reduction import ForkingPickler
import os
import pickle
import signal
import sys
import threading
import time
from typing import Any, Callable, Dict, Optional

from sensor_placement_ros.core.deployment import Deployment
from sensor_placement_ros.core.errors import CanceledError, DeploymentFileError, \
    InvalidRequestError, SensorPlacementError, SolverError
from sensor_placement_ros.core.instance import Instance
from sensor_placement_ros.core.placement import PlacementResult
from sensor_placement_ros.core.placement.exact import check_time_limit
from sensor_placement_ros.core.values import shown

__all__ = ['SolverWorker', 'RemoteError', 'ComputeJob', 'ComputeOutcome', 'run_compute_job']

#: Seconds a solve may run beyond twice its time limit before the child is killed.
DEFAULT_GRACE_S = 30.0
#: While it runs a job the child says it is alive this often [s], from a thread of its own,
#: so the steps before a search that report no progress (a pair structure, a greedy start:
#: a minute at 23 M pairs) are not mistaken for a hung solver.
HEARTBEAT_PERIOD_S = 5.0
#: However much it reports, a job is stopped after twice its time limit plus this [s].
JOB_HARD_LIMIT_EXTRA_S = 900.0
#: How often a cancelable job checks whether it should stop [s].
CANCEL_POLL_S = 0.1
#: Solver progress lines are forwarded to the parent at most this often [s]; a line that
#: follows the last forwarded one sooner is dropped (the tree search reports every 2 s).
PROGRESS_MIN_INTERVAL_S = 0.2


class RemoteError(SensorPlacementError):
    """A core error raised in the worker, re-raised in the parent with the same code."""

    def __init__(self, code: str, kind: str, message: str) -> None:
        super().__init__(message)
        self.code = code
        self.kind = kind


@dataclass(frozen=True)
class ComputeJob:
    """
    One computation of the node, run in the child by :func:`run_compute_job`.

    Exactly one of ``request`` (the output of
    :func:`sensor_placement_ros.conversions.request_data`, built with ``defaults``),
    ``instance_file`` (an instance file's path, read with ``defaults.limits``) or
    ``instance`` gives the problem.  ``messages``: also build the serialized SensorArray, the
    MarkerArray (with ``markers``; stamped 0, which RViz draws with the latest transform) and the
    deployment file's content, for a deployment.  ``stamp_s``: the deployment's stamp (the
    node's clock when it started the job, for a node on simulated time, which this process
    cannot read); None: the system clock when the deployment is built.

    """

    defaults: Any                       # conversions.PlacementDefaults
    algorithm: str
    solver: str
    time_limit_s: float
    frame_id: str
    bearing_stddev_rad: float
    request: Optional[Dict[str, Any]] = None
    instance_file: str = ''
    instance: Optional[Instance] = None
    messages: bool = False
    markers: bool = True
    threads: Optional[int] = None       # of the exact tree search; None = by instance size
    stamp_s: Optional[float] = None     # the deployment's stamp [s]; None = system clock


@dataclass
class ComputeOutcome:
    """
    What the child sends back for a :class:`ComputeJob`.

    ``sensors_message`` / ``markers_message``: the serialized SensorArray and MarkerArray
    (None unless the job asked for them, ``markers_message`` also None with ``markers``
    False); ``file_bytes``: the deployment file's content, or None with ``file_error`` the
    reason it cannot be written.

    """

    result: PlacementResult
    deployment: Deployment
    num_targets: int
    num_candidates: int
    sensors_message: Optional[bytes] = None
    markers_message: Optional[bytes] = None
    file_bytes: Optional[bytes] = None
    file_error: str = ''


def run_compute_job(job: ComputeJob,
                    progress: Callable[[Dict[str, Any]], None] = lambda info: None
                    ) -> ComputeOutcome:
    """
    Build the instance, solve, build the deployment and its messages (see the module doc).

    ``progress`` gets the instance's sizes once it is built (``num_targets``,
    ``num_candidates``, ``model``), then the solver's progress lines (``message``, at most one
    per PROGRESS_MIN_INTERVAL_S).  Raises the core's errors.
    The node runs this in the child; it needs no process of its own.

    """
    import shapely
    from sensor_placement_ros import conversions
    from sensor_placement_ros.core.instance import load_instance
    from sensor_placement_ros.core.placement import solve

    if job.request is not None:
        instance = conversions.instance_from_request_data(job.request, job.defaults)
    elif job.instance_file:
        instance = load_instance(job.instance_file, limits=job.defaults.limits)
    elif job.instance is not None:
        instance = job.instance
    else:
        raise ValueError('a ComputeJob needs a request, an instance_file or an instance')
    progress({'num_targets': instance.num_targets, 'num_candidates': instance.num_candidates,
              'model': instance.model.name})
    shapely.prepare(instance.workspace.free_space)
    last_sent = [-math.inf]

    def report(message: str) -> None:
        # Throttled: HiGHS and CBC can log hundreds of lines a second through here.
        now = time.monotonic()
        if now - last_sent[0] >= PROGRESS_MIN_INTERVAL_S:
            last_sent[0] = now
            progress({'message': str(message)})

    result = solve(instance, algorithm=job.algorithm, solver=job.solver,
                   time_limit_s=job.time_limit_s, threads=job.threads, progress=report)
    progress({'message': f'{result.num_sensors} sensors placed; building the deployment'})
    deployment = Deployment.from_placement(
        instance, result.sensors, result.max_uncertainty,
        bearing_stddev_rad=job.bearing_stddev_rad, frame_id=job.frame_id,
        algorithm=result.algorithm, status=result.status, lower_bound=result.lower_bound,
        stamp_s=job.stamp_s, open_plane=result.candidate_indices is None,
        headings_rad=result.headings_rad,
        uncertainty_factor=max(1.0, float(result.details.get('uncertainty_factor', 1.0))))
    outcome = ComputeOutcome(result=result, deployment=deployment,
                             num_targets=instance.num_targets,
                             num_candidates=instance.num_candidates)
    if job.messages:
        from rclpy.serialization import serialize_message
        outcome.sensors_message = serialize_message(
            conversions.deployment_to_sensor_array(deployment))
        if job.markers:
            outcome.markers_message = serialize_message(
                conversions.deployment_to_markers(deployment))
        else:
            deployment.uncertainty_map()        # cached in the deployment it sends
        try:
            outcome.file_bytes = deployment.file_bytes()
        except DeploymentFileError as error:
            outcome.file_error = str(error)
    return outcome


def _die_with_parent(parent_pid: Optional[int]) -> None:
    """
    Ask Linux to SIGKILL this process when its parent exits (no-op elsewhere).

    A parent that died before this call (the child's imports take a second) sends no
    signal any more: a child whose parent is no longer ``parent_pid`` exits at once, instead
    of running its warm-up as an orphan.
    """
    try:
        import ctypes
        libc = ctypes.CDLL('libc.so.6', use_errno=True)
        pr_set_pdeathsig = 1
        libc.prctl(pr_set_pdeathsig, signal.SIGKILL)
    except (OSError, AttributeError):
        return
    if parent_pid is not None and os.getppid() != parent_pid:
        os._exit(0)


def _warm_up() -> Dict[str, Any]:
    """
    Run each installed exact back end once on a tiny model, and one tiny exact placement.

    The first call of a back end in a process pays a one-time set-up (CP-SAT about 0.25 s),
    and the first placement pays the first calls of the geometry and LP code (about 50 ms at
    paper size); done here, before the child reports ready, neither falls on the first
    request.  Returns the seconds each took, or the error it raised (the child serves
    requests either way: a back end that fails here fails again, with its message, when a
    request names it).

    """
    from sensor_placement_ros.core.instance import make_instance
    from sensor_placement_ros.core.placement import solve
    from sensor_placement_ros.core.placement.exact import available_solvers, warm_up_solver

    report: Dict[str, Any] = {}

    def timed(name: str, work: Callable[[], Any]) -> None:
        started = time.monotonic()
        try:
            work()
            report[name] = round(time.monotonic() - started, 4)
        except Exception as error:  # noqa: B902 - reported, and the child goes on
            report[name] = f'{type(error).__name__}: {error}'

    for name in available_solvers():
        timed(name, lambda name=name: warm_up_solver(name))
    square = [[0.0, 0.0], [1.0, 0.0], [1.0, 1.0], [0.0, 1.0]]
    timed('exact', lambda: solve(
        make_instance(square, [[[0.45, 0.3], [0.55, 0.3], [0.55, 0.7], [0.45, 0.7]]],
                      target_spacing_m=0.25, candidate_spacing_m=0.25, model='constrained',
                      min_angle_rad=0.7854, max_distance_m=0.6),
        algorithm='exact', time_limit_s=10.0))
    return report


def _silence_native_stdout() -> None:
    """
    Point this process's file descriptor 1 at /dev/null.

    The child reports through its connection only; what the solver libraries print from C
    code (the HiGHS banner at the first model, CBC's log) would otherwise reach the node's
    terminal past its logger.  Tracebacks and warnings go to stderr, which is kept.

    """
    try:
        if sys.stdout is not None:
            sys.stdout.flush()
        null = os.open(os.devnull, os.O_WRONLY)
        os.dup2(null, 1)
        os.close(null)
    except (OSError, ValueError):   # no usable descriptor 1 or a closed sys.stdout
        pass


def _worker_main(connection: Connection, warm_up: bool = True,
                 heartbeat_s: float = HEARTBEAT_PERIOD_S) -> None:
    """
    Child process loop: receive jobs, send results (after :func:`_warm_up`, if ``warm_up``).

    A job is (instance, algorithm, solver, time limit) for a plain solve, or a
    :class:`ComputeJob`; before the result of a ComputeJob the child sends
    ``('progress', sizes)`` once the instance is built.

    """
    parent = multiprocessing.parent_process()
    _die_with_parent(parent.pid if parent is not None else None)
    signal.signal(signal.SIGINT, signal.SIG_IGN)   # Ctrl-C is the parent's business
    _silence_native_stdout()
    import shapely
    from sensor_placement_ros import conversions  # noqa: F401 - imported once, here
    from sensor_placement_ros.core.placement import solve
    report = _warm_up() if warm_up else {}
    lock = threading.Lock()

    def send(message: Any) -> None:
        with lock:      # the heartbeat thread sends too
            connection.send(message)

    try:
        send(('ready', report))
    except OSError:     # the parent stopped this child during its warm-up (a cancel)
        return
    while True:
        try:
            data = connection.recv_bytes()
        except (EOFError, OSError):
            return
        try:
            job = pickle.loads(data)
        except Exception as error:  # noqa: B902 - a class this process cannot import, say
            send(('error', ('invalid_request', type(error).__name__,
                            f'the solver process cannot read the job: '
                            f'{type(error).__name__}: {error}')))
            continue
        if job is None:
            return
        heartbeat = _Heartbeat(send, heartbeat_s)
        try:
            if isinstance(job, ComputeJob):
                reply = ('ok', run_compute_job(job, lambda info: send(('progress', info))))
            else:
                instance, algorithm, solver, time_limit_s = job
                shapely.prepare(instance.workspace.free_space)
                reply = ('ok', solve(instance, algorithm=algorithm, solver=solver,
                                     time_limit_s=time_limit_s))
        except SensorPlacementError as error:
            reply = ('error', (error.code, type(error).__name__, str(error)))
        except MemoryError:
            reply = ('error', ('internal_error', 'MemoryError', 'the solver ran out of memory'))
        except Exception as error:  # noqa: B902 - everything must reach the parent
            reply = ('error', ('internal_error', type(error).__name__,
                               f'{type(error).__name__}: {error}'))
        finally:
            heartbeat.stop()
        try:
            send(reply)
        except Exception as error:  # noqa: B902 - e.g. an unpicklable result
            try:
                send(('error', ('internal_error', type(error).__name__,
                                f'cannot return the result: {error}')))
            except (OSError, EOFError):
                return


def _exit_text(code: Optional[int]) -> str:
    """Return how a child ended, from its exit code (negative: the signal that killed it)."""
    if code is None:
        return 'exit code unknown'
    if code < 0:
        try:
            name = signal.Signals(-code).name
        except ValueError:
            name = f'signal {-code}'
        # SIGKILL comes from the kernel's out-of-memory killer or from someone's kill -9;
        # nothing in the exit code tells which.
        hint = ': out of memory, or a kill -9' if -code == signal.SIGKILL else ''
        return f'killed by {name}{hint}'
    return f'exit code {code}'


#: What a child sends: ('ready', its warm-up report) once, then for each job ('progress',
#: info) and ('heartbeat', None) any number of times and one ('ok', answer) or ('error',
#: (code, kind, message)).
_KINDS = ('ready', 'progress', 'heartbeat', 'ok', 'error')


class _ProtocolError(Exception):
    """A message of the child that is not one of the protocol's (its text says what came)."""


def _is_message(message: Any) -> bool:
    """Return whether ``message`` is a (kind, payload) pair of one of the protocol's kinds."""
    return (isinstance(message, tuple) and len(message) == 2 and isinstance(message[0], str)
            and message[0] in _KINDS)


class _Heartbeat:
    """A daemon thread of the child that sends ``('heartbeat', None)`` every period."""

    def __init__(self, send: Callable[[Any], None],
                 period_s: float = HEARTBEAT_PERIOD_S) -> None:
        self._send = send
        self._period_s = period_s
        self._stopped = threading.Event()
        self._thread = threading.Thread(target=self._beat, name='solver-heartbeat',
                                        daemon=True)
        self._thread.start()

    def _beat(self) -> None:
        while not self._stopped.wait(self._period_s):
            try:
                self._send(('heartbeat', None))
            except (OSError, EOFError, ValueError):
                return

    def stop(self) -> None:
        """Stop the beats (before the job's answer is sent)."""
        self._stopped.set()
        self._thread.join()


class SolverWorker:
    """
    One solver child process, replaced after a failure.

    Started by :meth:`start` or on first use.  :meth:`solve` is serialised by the caller (the
    node refuses overlapping computations); it is not meant for concurrent use.
    """

    def __init__(self, grace_s: float = DEFAULT_GRACE_S,
                 on_start: Optional[Callable[[int], None]] = None,
                 heartbeat_s: float = HEARTBEAT_PERIOD_S) -> None:
        self._context = multiprocessing.get_context('spawn')
        self._grace_s = float(grace_s)
        self._heartbeat_s = float(heartbeat_s)
        #: Called with the pid of every child started (the first, and each replacement after
        #: a cancel, a timeout or a crash), for example to lower its priority.
        self._on_start = on_start
        self._process = None
        self._connection: Optional[Connection] = None
        self._ready = False
        self._lock = threading.Lock()
        # Set by stop(), cleared by start(): a child lost after stop() is not replaced.
        self._stopped = False
        # The one thread that starts children (see the module notes on PR_SET_PDEATHSIG).
        self._launcher = concurrent.futures.ThreadPoolExecutor(
            max_workers=1, thread_name_prefix='solver_launcher')
        #: What the running child's start-up warm-up took per back end (seconds, or the
        #: error it raised), from its ready message; None until the first job has read it.
        self.warm_up_report: Optional[Dict[str, Any]] = None
        # Cleared when a child dies before it is ready: a back end that crashes the process
        # in the warm-up must not take every later child down too, only requests naming it.
        self._warm_up = True

    def start(self) -> None:
        """Start the child if it is not running (returns at once; it imports in the background)."""
        self._start(replacing=False)

    def _start(self, replacing: bool) -> None:
        with self._lock:
            if replacing and self._stopped:
                return
            self._stopped = False
            if self._process is not None and self._process.is_alive():
                return
            self._stop_locked()
            parent, child = self._context.Pipe(duplex=True)
            process = self._context.Process(target=_worker_main,
                                            args=(child, self._warm_up,
                                                  self._heartbeat_s),
                                            name='placement_solver', daemon=True)
            self._launcher.submit(process.start).result()
            child.close()
            self._process, self._connection, self._ready = process, parent, False
            if self._on_start is not None:
                self._on_start(process.pid)

    def _receive(self, deadline: float, should_stop: Optional[Callable[[], bool]] = None):
        # (read once: stop() from another thread clears them; a closed one raises OSError)
        connection, process = self._connection, self._process
        if connection is None or process is None:
            raise EOFError
        while True:
            if should_stop is not None and should_stop():
                raise CanceledError()
            remaining = deadline - time.monotonic()
            if remaining <= 0.0:
                raise TimeoutError
            poll_s = CANCEL_POLL_S if should_stop is not None else 0.5
            if connection.poll(min(remaining, poll_s)):
                try:
                    return connection.recv()
                except (EOFError, OSError):
                    raise
                except Exception as error:  # noqa: B902 - truncated, or names what is not here
                    raise _ProtocolError(f'an unreadable message ({type(error).__name__}: '
                                         f'{error})') from None
            if not process.is_alive():
                raise EOFError

    def solve(self, instance: Instance, algorithm: str, solver: str,
              time_limit_s: float, startup_timeout_s: float = 120.0) -> PlacementResult:
        """
        Solve ``instance`` in the child; re-raise its core errors with their codes.

        A time limit that is not a positive number of seconds is refused here, as the core
        refuses it (InvalidRequestError): the watchdog's times are made of it.  So is a job
        that cannot be pickled; one the child cannot unpickle (a class it cannot import) is
        a RemoteError ``invalid_request``.  Either way the child stays.

        Raises SolverError when the child dies, is silent for ``2 * time_limit_s + grace``,
        has not answered after ``2 * time_limit_s +`` :data:`JOB_HARD_LIMIT_EXTRA_S`, sends
        what is not a message of the protocol or cannot be started; such a child is killed
        and a replacement started at once.

        """
        seconds = check_time_limit(time_limit_s, 'time_limit')
        return self._run((instance, algorithm, solver, seconds), PlacementResult, seconds,
                         startup_timeout_s)

    def compute(self, job: ComputeJob,
                progress: Callable[[Dict[str, Any]], None] = lambda info: None,
                startup_timeout_s: float = 120.0,
                should_stop: Optional[Callable[[], bool]] = None) -> ComputeOutcome:
        """
        Run :func:`run_compute_job` in the child; errors as :meth:`solve`.

        ``progress`` is called in this thread with the instance's sizes once the child has
        built it (``{'num_targets', 'num_candidates', 'model'}``), then with each progress
        line of the solver (``{'message'}``).  The time limit of the answer covers the whole
        job.  ``should_stop`` is polled every CANCEL_POLL_S: once it returns True the child
        is stopped (and replaced at once) and CanceledError is raised.

        """
        return self._run(job, ComputeOutcome, check_time_limit(job.time_limit_s, 'time_limit'),
                         startup_timeout_s, progress, should_stop)

    def _run(self, job: Any, answer_type: type, time_limit_s: float, startup_timeout_s: float,
             progress: Optional[Callable[[Dict[str, Any]], None]] = None,
             should_stop: Optional[Callable[[], bool]] = None) -> Any:
        started = time.monotonic()
        hard_limit = math.inf
        try:
            data = ForkingPickler.dumps(job)
        except Exception as error:  # noqa: B902 - a lambda or a local class in it, say
            raise InvalidRequestError(f'the job cannot be sent to the solver process: '
                                      f'{type(error).__name__}: {error}') from None
        self.start()
        try:
            if not self._ready:
                message = self._receive(time.monotonic() + startup_timeout_s, should_stop)
                if not (_is_message(message) and message[0] == 'ready'
                        and isinstance(message[1], dict)):
                    raise _ProtocolError(f'{shown(message)} where its ready message was due')
                self._ready = True
                self.warm_up_report = message[1]
            self._connection.send_bytes(data)
            # A child that reports progress or beats is working (the steps before and after
            # a search are not bounded by the time limit); one silent this long is stopped,
            # and so is any job past the hard limit.
            silence_s = 2.0 * time_limit_s + self._grace_s
            hard_limit = time.monotonic() + 2.0 * time_limit_s + JOB_HARD_LIMIT_EXTRA_S
            deadline = min(time.monotonic() + silence_s, hard_limit)
            while True:
                message = self._receive(deadline, should_stop)
                if not _is_message(message) or message[0] == 'ready':
                    raise _ProtocolError(f'{shown(message)} during a job')
                kind, payload = message
                if kind not in ('progress', 'heartbeat'):
                    break
                deadline = min(time.monotonic() + silence_s, hard_limit)
                if kind == 'heartbeat':
                    continue
                if progress is not None:
                    try:
                        progress(payload)
                    except Exception:  # noqa: B902 - a report must not break the protocol
                        pass
            if kind == 'ok' and not isinstance(payload, answer_type):
                raise _ProtocolError(f'a {type(payload).__name__} where a '
                                     f'{answer_type.__name__} was due')
            if kind == 'error' and not (isinstance(payload, tuple) and len(payload) == 3
                                        and all(isinstance(text, str) for text in payload)):
                raise _ProtocolError(f'the error {shown(payload)}')
        except _ProtocolError as error:
            # Whatever it is doing, it no longer follows the protocol: the next job must not
            # read the rest of this one.
            self._replace()
            raise SolverError(f'the solver process sent {error}; it was stopped and a new one '
                              f'started') from None
        except CanceledError:
            self._replace()     # the child may be deep in a solve
            raise
        except TimeoutError:
            ready = self._ready
            if not ready:   # a warm-up that slow would fail every restart the same way
                self._warm_up = False
            self._replace()
            if not ready:
                raise SolverError(
                    f'the solver process was not ready within {startup_timeout_s:g} s '
                    f'(its imports and warm-up); it was stopped and a new one, without the '
                    f'warm-up, started') from None
            if time.monotonic() >= hard_limit:
                raise SolverError(
                    f'the solver gave no answer within {time.monotonic() - started:.0f} s '
                    f'(time limit {time_limit_s:g} s, at most 2 x the limit + '
                    f'{JOB_HARD_LIMIT_EXTRA_S:.0f} s); it was stopped') from None
            raise SolverError(
                f'the solver gave no answer and no sign of life for '
                f'{2.0 * time_limit_s + self._grace_s:.0f} s (time limit {time_limit_s:g} s); '
                f'it was stopped') from None
        except (EOFError, OSError, BrokenPipeError):
            if self._stopped:
                raise SolverError('the solver process was stopped (stop() was called '
                                  'during the job)') from None
            process = self._process
            if process is not None:
                process.join(timeout=1.0)       # the exit code is known once it is reaped
            code = process.exitcode if process is not None else None
            if not self._ready:     # it died before it was ready: no warm-up next time
                self._warm_up = False
            self._replace()
            raise SolverError(f'the solver process died ({_exit_text(code)}); '
                              f'a new one was started') from None
        except BaseException:
            # Anything else (a should_stop or a Ctrl-C that raised, a reply that could not be
            # read whole) leaves the child in the middle of this job, with its progress, beats
            # and result still to come: the next job would read them as its own.
            with self._lock:
                self._stop_locked()
            raise
        if kind == 'ok':
            return payload
        raise RemoteError(*payload)

    def _replace(self) -> None:
        """
        Stop the child and start its replacement at once, unless :meth:`stop` was called.

        The replacement imports and warms up while no job waits for it.  One that cannot be
        started is left to the next job's :meth:`start`, which raises the reason.
        """
        with self._lock:
            self._stop_locked()
        try:
            self._start(replacing=True)
        except Exception:  # noqa: B902 - the failure of the job is the answer here
            pass

    def _stop_locked(self) -> None:
        process, connection = self._process, self._connection
        self._process = self._connection = None
        self._ready = False
        self.warm_up_report = None
        if connection is not None:
            try:
                connection.send(None)
            except (OSError, EOFError, ValueError):
                pass
            connection.close()
        if process is not None:
            process.join(timeout=0.5)
            if process.is_alive():
                process.kill()
                process.join(timeout=5.0)

    def stop(self) -> None:
        """Stop the child (kill it if it does not exit at once); none replaces it until start()."""
        with self._lock:
            self._stopped = True
            self._stop_locked()

    @property
    def pid(self) -> Optional[int]:
        """Return the child's process id, None when not running."""
        process = self._process
        return process.pid if process is not None and process.is_alive() else None
