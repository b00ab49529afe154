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
Benchmark: ``/localize`` round trip against an empty ``std_srvs/Trigger`` service.

Target (issue 6): the median ``/localize`` round trip within 1.5x of an empty Trigger
service on the same machine in the same run, also while a placement solve runs.

"Same machine, same run" means: both servers are real processes on this machine in one
isolated DDS domain (localhost only), measured in one run, with the same executor set-up:
the placement_node, and a reference server built like it (``rclpy.create_node`` with the
default parameter services, the node's service QoS, its services in a reentrant callback
group, spun by :func:`sensor_placement_ros.node.create_executor`, the executor the node
runs on).  One client calls them in turn (Trigger, empty Localize, localize, Trigger, ...)
so that load drifts hit all alike; first while the node is idle, then while it computes a
long placement (``deploy: false``).
The empty Localize service (same message types, no computation) separates what the message
types cost in rclpy from what the node adds.

Compute edges (:func:`measure_compute_edges`): ``/localize`` called at a steady rate (100 Hz,
each call sent on time whether or not the previous one has been answered) while a
``compute_placement`` with ``deploy: true`` of the room and of a larger hall (about 1,900
targets) runs; every call's latency is kept against its send time, and the maximum and p99
are taken over the calls sent before the compute, around its start (the first 0.5 s after
the request is sent) and around its end (the last 0.5 s before the reply and 0.2 s after).
A pause of the node's executor shows up as the latency of the calls sent during it.  The
room is computed 5 times and the hall 3 times (plus the node's first compute, of the room,
before anything is deployed); the windows pool all calls of a workspace.  The client does not
collect garbage while it samples (its own collections looked like server pauses).

``python benchmarks/bench_service_latency.py [--calls 300] [--no-solve] [--no-edges]
[--edges-only]`` prints markdown tables; :func:`run` returns the figures as a dict.
"""

import argparse
import contextlib
import gc
import json
import math
import os
import platform
import queue
import signal
import statistics
import subprocess
import sys
import tempfile
import threading
import time
from typing import Any, Callable, Dict, Iterator, List, Optional

REPO_ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))

#: The room the node deploys before measuring (the tests' small room).
ROOM = {'boundary': [[0.0, 0.0], [10.0, 0.0], [10.0, 10.0], [0.0, 10.0]],
        'obstacles': [[[4.0, 4.0], [6.0, 4.0], [6.0, 6.0], [4.0, 6.0]]],
        'target_spacing': 1.0, 'candidate_spacing': 2.0, 'model': 'gdop',
        'max_uncertainty': 60.0}

#: A hall whose placement takes many seconds (the concurrent load).
HALL = {'boundary': [[0.0, 0.0], [24.0, 0.0], [24.0, 16.0], [0.0, 16.0]],
        'obstacles': [[[6.0, 5.0], [7.0, 5.0], [7.0, 11.0], [6.0, 11.0]],
                      [[16.0, 5.0], [17.0, 5.0], [17.0, 11.0], [16.0, 11.0]]],
        'target_spacing': 0.5, 'candidate_spacing': 1.0, 'model': 'gdop',
        'max_uncertainty': 40.0}

#: The larger workspace of the compute-edges phase: the hall with about 1,900 targets.
HALL_2000 = dict(HALL, target_spacing=0.45, candidate_spacing=1.5)

#: Rate of the /localize calls of the compute-edges phase [Hz].
EDGES_RATE_HZ = 100.0

#: Width of the windows at the compute's start and end [s].
EDGES_WINDOW_S = 0.5

#: A compute-edges call not answered this long after the sampling ends counts as lost [s].
LOST_AFTER_S = 30.0


def _isolate(log_dir: str) -> Dict[str, str]:
    """
    Isolate this process (the client) like the tests do, in its own domain; return its env.

    ``test/ros_helpers.apply_isolation`` drops the variables that would reach another graph
    or middleware (static peers, a discovery server, DDS profiles, ``RMW_IMPLEMENTATION``,
    security) and sets localhost-only discovery and ``log_dir`` for the logs; the domain is
    ``1 + (pid + 50) % 101``, not the one ``bench_reliability`` uses in the same process.
    The returned copy is what the servers are started with.

    """
    test_dir = os.path.join(REPO_ROOT, 'test')
    if test_dir not in sys.path:
        sys.path.insert(0, test_dir)
    import ros_helpers

    ros_helpers.apply_isolation(os.environ, log_dir)
    os.environ['ROS_DOMAIN_ID'] = str(1 + (os.getpid() + 50) % 101)
    return dict(os.environ)


def trigger_server() -> None:
    """
    Serve the two reference services, with placement_node's executor set-up.

    ``bench_trigger``: an empty std_srvs/Trigger.  ``bench_localize_empty``: a Localize
    service that answers a fixed fix without computing anything, the floor that the
    Localize message types alone cost (their (de)serialization and construction in rclpy).

    """
    import rclpy
    from rclpy.callback_groups import ReentrantCallbackGroup
    from rclpy.executors import ExternalShutdownException
    from sensor_placement_interfaces.srv import Localize
    from sensor_placement_ros.node import create_executor, SERVICE_QOS
    from std_srvs.srv import Trigger

    def on_trigger(request: Any, response: Any) -> Any:
        response.success = True
        return response

    def on_localize(request: Any, response: Any) -> Any:
        response.success = True
        response.pose.header.frame_id = 'map'
        response.pose.pose.pose.position.x = 1.0
        response.pose.pose.pose.orientation.w = 1.0
        response.used_sensor_ids = list(request.sensor_ids)
        response.message = 'fix from 2 bearings (all); 1-sigma major axis 0.1 m'
        return response

    rclpy.init()
    node = rclpy.create_node('bench_trigger_server')
    group = ReentrantCallbackGroup()
    node.create_service(Trigger, 'bench_trigger', on_trigger, qos_profile=SERVICE_QOS,
                        callback_group=group)
    node.create_service(Localize, 'bench_localize_empty', on_localize,
                        qos_profile=SERVICE_QOS, callback_group=group)
    executor = create_executor()
    executor.add_node(node)
    print('trigger server ready', flush=True)
    try:
        executor.spin()
    except (KeyboardInterrupt, ExternalShutdownException):
        pass
    finally:
        node.destroy_node()
        rclpy.try_shutdown()


def _start(args: List[str], env: Dict[str, str], ready: str,
           timeout_s: float = 60.0) -> subprocess.Popen:
    """
    Start ``[python, *args]`` and return it once it prints a line containing ``ready``.

    A process that exits, or stays silent, without that line within ``timeout_s`` is stopped
    and ``RuntimeError`` raised with its output.  Its later output is read and dropped.

    """
    process = subprocess.Popen([sys.executable, *args], env=env, cwd=REPO_ROOT,
                               stdin=subprocess.DEVNULL, stdout=subprocess.PIPE,
                               stderr=subprocess.STDOUT, text=True, start_new_session=True)
    lines: queue.Queue = queue.Queue()
    started = threading.Event()

    def read() -> None:
        for line in process.stdout:
            if not started.is_set():
                lines.put(line)
        lines.put(None)
    threading.Thread(target=read, daemon=True).start()
    deadline = time.monotonic() + timeout_s
    seen: List[str] = []
    while True:
        try:
            line = lines.get(timeout=max(0.0, deadline - time.monotonic()))
        except queue.Empty:
            break
        if line is None:
            break
        seen.append(line)
        if ready in line:
            started.set()
            return process
    _stop([process])
    raise RuntimeError(f'{args[0]} did not start within {timeout_s:g} s:\n{"".join(seen)}')


def _stop(processes: List[subprocess.Popen], timeout_s: float = 10.0) -> None:
    """Send SIGINT (Ctrl-C) to every process, then kill those still running after a while."""
    for process in processes:
        if process.poll() is None:
            process.send_signal(signal.SIGINT)
    for process in processes:
        try:
            process.wait(timeout_s)
        except subprocess.TimeoutExpired:
            process.kill()
            process.wait()


@contextlib.contextmanager
def _started(commands: List[tuple], env: Dict[str, str],
             timeout_s: float = 60.0) -> Iterator[List[subprocess.Popen]]:
    """
    Start ``(args, ready line)`` commands in turn (:func:`_start`); stop them all on exit.

    Those already running are stopped also when a later one fails to start, or on Ctrl-C.

    """
    processes: List[subprocess.Popen] = []
    try:
        for args, ready in commands:
            processes.append(_start(args, env, ready, timeout_s))
        yield processes
    finally:
        _stop(processes)


def _percentile(values: List[float], fraction: float) -> float:
    """
    Return the nearest-rank percentile: the ⌈fraction·n⌉-th smallest value (nan if none).

    The p99 of 100 values is the 99th, not the largest.

    """
    ordered = sorted(values)
    if not ordered:
        return math.nan
    rank = math.ceil(fraction * len(ordered) - 1e-9)    # 0.99 × 100 is not 99.000...01
    return ordered[min(len(ordered), max(1, rank)) - 1]


def _median(values: List[float]) -> float:
    """Return the median (the mean of the middle two of an even count; nan if none)."""
    return statistics.median(values) if values else math.nan


def _summary(values: List[float]) -> Dict[str, float]:
    return {'count': len(values), 'median_ms': 1e3 * _median(values),
            'p90_ms': 1e3 * _percentile(values, 0.9), 'p99_ms': 1e3 * _percentile(values, 0.99)}


def run(calls: int = 300, solve: bool = True, solve_algorithm: str = 'exact',
        solve_time_limit_s: float = 20.0, quick: bool = False, edges: bool = True,
        phases: bool = True) -> Dict[str, Any]:
    """
    Measure both services idle and during a solve, then the compute edges (see module doc).

    ``phases`` False skips the idle / solving comparison, ``edges`` False the compute edges.

    """
    if quick:
        calls, solve_time_limit_s = min(calls, 100), min(solve_time_limit_s, 10.0)
    with tempfile.TemporaryDirectory(prefix='bench_latency_') as directory:
        env = _isolate(directory)
        servers = [(['-m', 'sensor_placement_ros.node', '--ros-args', '--params-file',
                     os.path.join(REPO_ROOT, 'config', 'placement_node.yaml'), '-p',
                     f'deployment_file:={os.path.join(directory, "deployment.json")}'],
                    'placement_node ready'),
                   ([os.path.abspath(__file__), '--trigger-server'], 'trigger server ready')]
        with _started(servers, env):
            return _measure(calls, solve, solve_algorithm, solve_time_limit_s, edges, phases)


def _measure(calls: int, solve: bool, solve_algorithm: str, solve_time_limit_s: float,
             edges: bool = True, phases: bool = True,
             edges_repeats: tuple = (5, 3)) -> Dict[str, Any]:
    import rclpy
    from rclpy.context import Context
    from rclpy.executors import SingleThreadedExecutor
    from sensor_placement_interfaces.srv import ComputePlacement, GetAssignment, Localize
    from sensor_placement_ros.conversions import instance_dict_to_request
    from std_srvs.srv import Trigger

    context = Context()
    rclpy.init(context=context)
    node = rclpy.create_node('bench_latency_client', context=context)
    executor = SingleThreadedExecutor(context=context)
    executor.add_node(node)
    # The executor spins in its own thread and each call waits on an event.  (Calling
    # executor.spin_until_future_complete per request instead gets slower with every call
    # in rclpy 7.1.6 — 1 ms at first, 20 ms after 400 calls — which would measure the
    # client library rather than the servers.)
    spinner = threading.Thread(target=executor.spin, daemon=True)
    spinner.start()

    def call_async(client: Any, request: Any) -> tuple:
        done = threading.Event()
        future = client.call_async(request)
        future.add_done_callback(lambda _: done.set())
        return future, done

    def timed_call_async(client: Any, request: Any) -> tuple:
        done = threading.Event()
        reply_time = [math.nan]
        future = client.call_async(request)

        def on_reply(_: Any) -> None:
            reply_time[0] = time.perf_counter()
            done.set()
        future.add_done_callback(on_reply)
        return future, done, reply_time

    def call(client: Any, request: Any, timeout_s: float = 60.0) -> Any:
        future, done = call_async(client, request)
        if not done.wait(timeout_s):
            raise RuntimeError(f'{client.srv_name} gave no answer within {timeout_s} s')
        return future.result()

    try:
        compute = node.create_client(ComputePlacement, 'compute_placement')
        localize = node.create_client(Localize, 'localize')
        assign = node.create_client(GetAssignment, 'get_assignment')
        trigger = node.create_client(Trigger, 'bench_trigger')
        empty = node.create_client(Localize, 'bench_localize_empty')
        for client in (compute, localize, assign, trigger, empty):
            if not client.wait_for_service(timeout_sec=30.0):
                raise RuntimeError(f'{client.srv_name} is not available')
        cold = None
        if edges:
            # The node's first compute (nothing deployed yet: localize is refused, quickly).
            first_request = Localize.Request()
            first_request.sensor_ids = ['cam_00', 'cam_01']
            first_request.bearings = [0.5, 2.0]
            cold = measure_compute_edges(
                lambda: timed_call_async(localize, first_request),
                lambda: call_async(compute, instance_dict_to_request(
                    ROOM, algorithm='greedy', time_limit_s=30.0, deploy=True)))
        deployed = call(compute, instance_dict_to_request(ROOM, algorithm='greedy',
                                                          time_limit_s=30.0), 300.0)
        if not deployed.success:
            raise RuntimeError(f'deploying the room failed: {deployed.message}')
        positions = {s.id: (s.position.x, s.position.y) for s in deployed.placement.sensors}
        point = (2.5, 7.5)
        request = GetAssignment.Request()
        request.position.x, request.position.y = point
        ids = list(call(assign, request).sensor_ids)
        localize_request = Localize.Request()
        localize_request.sensor_ids = ids
        localize_request.bearings = [math.atan2(point[1] - positions[i][1],
                                                point[0] - positions[i][0]) for i in ids]
        trigger_request = Trigger.Request()

        def sample(count: int, stop: Optional[threading.Event] = None) -> Dict[str, Any]:
            times: Dict[str, List[float]] = {'trigger': [], 'localize_empty': [],
                                             'localize': []}
            for _ in range(count):
                if stop is not None and stop.is_set():
                    break
                for name, client, request in (('trigger', trigger, trigger_request),
                                              ('localize_empty', empty, localize_request),
                                              ('localize', localize, localize_request)):
                    started = time.perf_counter()
                    response = call(client, request)
                    times[name].append(time.perf_counter() - started)
                    if not response.success:
                        raise RuntimeError(f'{name} failed: {response.message}')
            figures: Dict[str, Any] = {name: _summary(values) for name, values in times.items()}
            trigger_median = _median(times['trigger'])
            figures['ratio'] = _median(times['localize']) / trigger_median
            figures['floor_ratio'] = _median(times['localize_empty']) / trigger_median
            return figures

        sample(100)                                  # warm-up (first calls are slower)
        result: Dict[str, Any] = {
            'machine': f'{platform.machine()}, {os.cpu_count()} CPUs, Python '
                       f'{platform.python_version()}, load {os.getloadavg()[0]:.1f}',
        }
        if phases:
            result['idle'] = sample(calls)
        if edges:
            result['edges'] = {'room_first': pool_compute_edges([cold])}
            for name, data, repeats in (('room', ROOM, edges_repeats[0]),
                                        ('hall_2000', HALL_2000, edges_repeats[1])):
                request_of_data = instance_dict_to_request(data, algorithm='greedy',
                                                           time_limit_s=60.0, deploy=True)
                result['edges'][name] = pool_compute_edges([
                    measure_compute_edges(
                        lambda: timed_call_async(localize, localize_request),
                        lambda: call_async(compute, request_of_data))
                    for _ in range(repeats)])
            # Deploy the room again: the phases below localize in it.
            call(compute, instance_dict_to_request(ROOM, algorithm='greedy',
                                                   time_limit_s=30.0), 300.0)
        if solve and phases:
            hall = instance_dict_to_request(HALL, algorithm=solve_algorithm,
                                            time_limit_s=solve_time_limit_s, deploy=False)
            future, solved = call_async(compute, hall)
            started = time.monotonic()
            time.sleep(0.5)
            result['solving'] = sample(calls, stop=solved)
            solve_running = not solved.is_set()
            answer = future.result() if solved.wait(1.0) else None
            result['solving'].update({
                'solve': (f'{solve_algorithm}, time limit {solve_time_limit_s:g} s, '
                          f'{time.monotonic() - started:.1f} s: '
                          f'{answer.message[:100] if answer else "still running"}'),
                'solve_still_running_after_sampling': solve_running,
            })
        return result
    finally:
        executor.shutdown()
        node.destroy_node()
        rclpy.try_shutdown(context=context)


def measure_compute_edges(send_localize: Callable[[], tuple],
                          send_compute: Callable[[], tuple], rate_hz: float = EDGES_RATE_HZ,
                          window_s: float = EDGES_WINDOW_S, before_s: float = 1.0,
                          after_s: float = 1.0, timeout_s: float = 300.0) -> Dict[str, Any]:
    """
    Call /localize at ``rate_hz`` around one compute_placement; return its latency figures.

    ``send_compute`` sends one request and returns (future, event), the event set when the
    reply is in; ``send_localize`` returns (future, event, [reply time]) (time.perf_counter,
    taken when the reply arrives).  Localize calls are sent on a fixed schedule (not after
    the previous reply), for ``before_s`` before the compute request and ``after_s`` after
    its reply.  Returns the windows' figures (``before``, ``start``, ``end``, ``during``:
    count, max and p99 [ms]), the compute's duration and reply, and the timeline of
    (send time relative to the compute request [s], latency [ms]).

    """
    period = 1.0 / rate_hz
    sent: List[tuple] = []            # (send time, future, event, [reply time])
    # The client's own garbage collector would pause its executor thread (a full
    # collection of this process took 12-15 ms, showing up as a server pause): off while
    # sampling, on again before returning.
    gc.collect()
    gc.disable()
    try:
        return _sample_compute_edges(send_localize, send_compute, sent, period, window_s,
                                     before_s, after_s, timeout_s)
    finally:
        gc.enable()


def _sample_compute_edges(send_localize: Callable[[], tuple],
                          send_compute: Callable[[], tuple], sent: List[tuple],
                          period: float, window_s: float, before_s: float, after_s: float,
                          timeout_s: float) -> Dict[str, Any]:
    compute_sent = compute_done = math.nan
    compute = None
    origin = time.perf_counter()
    deadline = origin + timeout_s
    tick = 0
    while True:
        now = time.perf_counter()
        if compute is None and now >= origin + before_s:
            compute_sent = time.perf_counter()
            compute = send_compute()
        if compute is not None and math.isnan(compute_done) and compute[1].is_set():
            compute_done = time.perf_counter()
        if not math.isnan(compute_done) and now >= compute_done + after_s:
            break
        if now > deadline:
            raise RuntimeError(f'compute_placement gave no answer within {timeout_s} s')
        started = time.perf_counter()
        sent.append((started, *send_localize()))
        tick += 1
        pause = origin + tick * period - time.perf_counter()
        if pause > 0.0:
            time.sleep(pause)
    latencies: List[tuple] = []
    replies_by = time.perf_counter() + LOST_AFTER_S
    for started, _, done, reply_time in sent:
        done.wait(max(0.0, replies_by - time.perf_counter()))
        # No reply by then: lost, its latency nan (counted apart, not a latency).
        latencies.append((started - compute_sent, 1e3 * (reply_time[0] - started)))
    answer = compute[0].result()

    duration = compute_done - compute_sent
    return {'compute_s': duration, 'compute': answer.message[:120],
            'success': bool(answer.success), 'timeline': latencies,
            **_edge_windows([(duration, latencies)], window_s)}


def _edge_windows(runs: List[tuple], window_s: float = EDGES_WINDOW_S) -> Dict[str, Any]:
    """
    Return the windows' figures pooled over runs of (compute duration [s], timeline).

    ``count`` is the calls sent in the window, ``lost`` those never answered (latency nan);
    ``max_ms`` and ``p99_ms`` are over the answered ones.

    """
    def window(low: Callable[[float], float],
               high: Callable[[float], float]) -> Dict[str, float]:
        values = [latency for duration, timeline in runs for offset, latency in timeline
                  if low(duration) <= offset < high(duration)]
        answered = [latency for latency in values if not math.isnan(latency)]
        return {'count': len(values), 'lost': len(values) - len(answered),
                'max_ms': max(answered) if answered else math.nan,
                'p99_ms': _percentile(answered, 0.99)}

    return {'before': window(lambda d: -math.inf, lambda d: 0.0),
            'start': window(lambda d: 0.0, lambda d: window_s),
            'end': window(lambda d: d - window_s, lambda d: d + 0.2),
            'during': window(lambda d: 0.0, lambda d: d + 0.2)}


def pool_compute_edges(runs: List[Dict[str, Any]]) -> Dict[str, Any]:
    """Pool :func:`measure_compute_edges` runs of one workspace (windows over all calls)."""
    durations = [run['compute_s'] for run in runs]
    return {'runs': len(runs), 'compute_s': _median(durations),
            'compute': runs[-1]['compute'], 'success': all(run['success'] for run in runs),
            'per_run_max_ms': {window: [run[window]['max_ms'] for run in runs]
                               for window in ('before', 'start', 'end', 'during')},
            'timelines': [run['timeline'] for run in runs],
            **_edge_windows([(run['compute_s'], run['timeline']) for run in runs])}


def markdown(result: Dict[str, Any]) -> str:
    """Return the figures as a markdown table (the form benchmarks/run_all.py uses)."""
    lines = [f'Machine: {result["machine"]}.']
    if 'idle' in result:
        lines += ['Ratio: median / median of the empty Trigger. `localize_empty` is a '
                  'Localize service that computes nothing (the floor the message types '
                  'cost).', '',
                  '| phase | service | calls | median [ms] | p90 [ms] | p99 [ms] | ratio |',
                  '|---|---|---:|---:|---:|---:|---:|']
    for phase in ('idle', 'solving'):
        if phase not in result:
            continue
        figures = result[phase]
        ratios = {'trigger': '1.00', 'localize_empty': f'{figures["floor_ratio"]:.2f}',
                  'localize': f'{figures["ratio"]:.2f}'}
        for service in ('trigger', 'localize_empty', 'localize'):
            row = figures[service]
            lines.append(f'| {phase} | {service} | {row["count"]} | {row["median_ms"]:.3f} | '
                         f'{row["p90_ms"]:.3f} | {row["p99_ms"]:.3f} | {ratios[service]} |')
    if 'solving' in result:
        lines += ['', f'Concurrent solve: {result["solving"]["solve"]}']
    if 'edges' in result:
        lines += ['', f'/localize at {EDGES_RATE_HZ:g} Hz around compute_placement (deploy: '
                  f'true, greedy); windows by send time: before the request, start = first '
                  f'{EDGES_WINDOW_S:g} s, end = last {EDGES_WINDOW_S:g} s before the reply '
                  "and 0.2 s after, during = the whole compute. room_first: the node's "
                  'first compute (nothing deployed: /localize is refused). Max and p99 are '
                  f'over the answered calls; "lost": no reply {LOST_AFTER_S:g} s after the '
                  'sampling ended.', '',
                  '| workspace | runs | compute [s] | window | calls | max [ms] | p99 [ms] | '
                  'max per run [ms] |', '|---|---:|---:|---|---:|---:|---:|---|']
        for name, figures in result['edges'].items():
            for window in ('before', 'start', 'end', 'during'):
                row = figures[window]
                per_run = ', '.join(f'{value:.1f}' for value in
                                    figures['per_run_max_ms'][window])
                lost = f' ({row["lost"]} lost)' if row.get('lost') else ''
                lines.append(f'| {name} | {figures["runs"]} | {figures["compute_s"]:.2f} | '
                             f'{window} | {row["count"]}{lost} | {row["max_ms"]:.1f} | '
                             f'{row["p99_ms"]:.1f} | {per_run} |')
        for name, figures in result['edges'].items():
            lines.append(f'\n{name}: {figures["compute"]}')
    return '\n'.join(lines)


def main() -> None:
    """Run the benchmark (or the Trigger server) from the command line."""
    parser = argparse.ArgumentParser(description=__doc__.split('\n\n')[0])
    parser.add_argument('--calls', type=int, default=300)
    parser.add_argument('--no-solve', action='store_true')
    parser.add_argument('--solve-algorithm', default='exact')
    parser.add_argument('--solve-time-limit', type=float, default=20.0)
    parser.add_argument('--no-edges', action='store_true',
                        help='skip the compute-edges phase')
    parser.add_argument('--edges-only', action='store_true',
                        help='only the compute-edges phase')
    parser.add_argument('--timeline', metavar='FILE',
                        help='write the compute-edges timelines (JSON) to FILE')
    parser.add_argument('--trigger-server', action='store_true', help=argparse.SUPPRESS)
    args = parser.parse_args()
    if args.trigger_server:
        trigger_server()
        return
    result = run(args.calls, not args.no_solve, args.solve_algorithm, args.solve_time_limit,
                 edges=not args.no_edges, phases=not args.edges_only)
    if args.timeline and 'edges' in result:
        with open(args.timeline, 'w') as stream:
            json.dump({name: figures['timelines'] for name, figures in result['edges'].items()},
                      stream)
    print(markdown(result))


if __name__ == '__main__':
    main()
