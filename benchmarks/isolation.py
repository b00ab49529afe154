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
Helpers of the benchmarks: a fresh process per measurement, peak memory, whole result files.

``run_isolated`` runs ``module.function(*args)`` in a spawned process and waits for its
result with a timeout: a child that dies without a result (OOM kill, segfault, a
``BaseException``) or stays silent past the timeout gives an error row, never a hang.  The
child leads its own session and process group, and whatever is left of that group when the
call returns is killed: a process the child started (CBC, which PuLP runs as a program) does
not outlive it and take CPU from the next measurement.
``MemoryWindow`` measures the peak resident set size of one step and its increase over the
process's baseline, by resetting the kernel's high-water mark (``/proc/self/clear_refs``)
before the step.  ``write_atomic`` replaces a result file only once its new content is
written in full, so a crash or a full disk leaves the previous file, never half a file.
"""

import gc
import importlib
import multiprocessing
import os
from pathlib import Path
import pickle
import queue as queue_module
import resource
import signal
import time
from typing import Any, Dict, Optional, Sequence, Union

__all__ = ['run_isolated', 'MemoryWindow', 'peak_rss_bytes', 'write_atomic']

#: How often the parent checks whether a silent child is still alive [s].
POLL_S = 0.5


def peak_rss_bytes() -> int:
    """Return this process's peak resident set size [bytes] (Linux reports KiB)."""
    return int(resource.getrusage(resource.RUSAGE_SELF).ru_maxrss) * 1024


def write_atomic(path: Union[str, Path], data: Union[str, bytes]) -> None:
    """
    Write ``data`` (text as UTF-8) to ``path`` whole: a temporary file, then a rename.

    The temporary file sits next to ``path`` (the same file system) and is removed when the
    write fails; ``path`` keeps its old content until the new one is complete on disk.
    """
    path = Path(path)
    content = data.encode('utf-8') if isinstance(data, str) else data
    temporary = path.with_name(f'.{path.name}.{os.getpid()}.tmp')
    try:
        with open(temporary, 'wb') as stream:
            stream.write(content)
            stream.flush()
            os.fsync(stream.fileno())
        os.replace(temporary, path)
    except BaseException:
        try:
            os.unlink(temporary)
        except OSError:
            pass
        raise


def _status_bytes(field: str) -> Optional[int]:
    """Return a ``/proc/self/status`` field (``VmHWM``, ``VmRSS``) in bytes, or None."""
    try:
        with open('/proc/self/status', encoding='ascii') as stream:
            for line in stream:
                if line.startswith(field + ':'):
                    return int(line.split()[1]) * 1024
    except (OSError, ValueError, IndexError):
        pass
    return None


class MemoryWindow:
    """
    Peak RSS of one step and its increase over the baseline before it.

    ``start()`` collects garbage, resets the high-water mark and records the resident set as
    the baseline; ``stop()`` reads the high-water mark again.  Without a resettable mark
    (not Linux, no ``/proc``) the process's lifetime peak is used and ``reset`` is False.
    """

    def __init__(self) -> None:
        self.baseline_bytes = 0
        self.peak_bytes = 0
        self.reset = False

    def start(self) -> 'MemoryWindow':
        """Reset the high-water mark and record the baseline."""
        gc.collect()
        try:
            with open('/proc/self/clear_refs', 'w', encoding='ascii') as stream:
                stream.write('5')
            self.reset = True
        except OSError:
            self.reset = False
        hwm = _status_bytes('VmHWM') if self.reset else None
        self.reset = hwm is not None
        self.baseline_bytes = hwm if hwm is not None else peak_rss_bytes()
        return self

    def stop(self) -> 'MemoryWindow':
        """Record the peak since ``start()``."""
        hwm = _status_bytes('VmHWM') if self.reset else None
        self.peak_bytes = hwm if hwm is not None else peak_rss_bytes()
        return self

    @property
    def increase_bytes(self) -> int:
        """Peak during the step minus the baseline before it."""
        return max(0, self.peak_bytes - self.baseline_bytes)


def _child(results, module_name: str, function_name: str, args: Sequence[Any]) -> None:
    os.setsid()     # its own group (and no terminal: Ctrl-C and job control are the parent's)
    try:
        function = getattr(importlib.import_module(module_name), function_name)
        # Pickled here, not in the queue's feeder thread: a result that cannot be pickled
        # is an error with its cause, not a child that 'died without a result'.
        results.put(('ok', pickle.dumps(function(*args))))
    except Exception as error:   # reported, not hidden: the row carries the error
        results.put(('error', f'{type(error).__name__}: {error}'))


def _signal_group(process: Any, signal_number: int) -> None:
    """Send a signal to the child's process group (it leads one), if any of it is left."""
    try:
        os.killpg(process.pid, signal_number)
    except (ProcessLookupError, PermissionError):
        pass


def _stop(process: Any) -> None:
    """Stop the child and its group: SIGTERM, then SIGKILL after 5 s."""
    _signal_group(process, signal.SIGTERM)
    process.terminate()
    process.join(5.0)
    if process.is_alive():
        process.kill()
        process.join(5.0)
    _signal_group(process, signal.SIGKILL)


def run_isolated(module_name: str, function_name: str, args: Sequence[Any],
                 timeout_s: float) -> Dict[str, Any]:
    """
    Run ``module_name.function_name(*args)`` in a fresh (spawned) process; return its dict.

    An exception in the child, a child that exits without a result and a child that gives
    none within ``timeout_s`` (it is killed) all return ``{'error': message}``.
    """
    context = multiprocessing.get_context('spawn')
    results = context.Queue()
    process = context.Process(target=_child,
                              args=(results, module_name, function_name, tuple(args)))
    process.start()
    deadline = time.monotonic() + timeout_s
    outcome = None
    try:
        while outcome is None:
            try:
                outcome = results.get(timeout=POLL_S)
            except queue_module.Empty:
                if not process.is_alive():
                    try:   # a result put just before the exit may still be in the pipe
                        outcome = results.get(timeout=POLL_S)
                    except queue_module.Empty:
                        outcome = ('error', f'the benchmark process died without a result '
                                            f'(exit code {process.exitcode})')
                elif time.monotonic() > deadline:
                    _stop(process)
                    outcome = ('error', f'no result within {timeout_s:g} s: the benchmark '
                                        f'process was killed')
    finally:
        if outcome is not None:     # a result, or a dead child: it exits, or has exited
            process.join(10.0)
        if process.is_alive():      # also on Ctrl-C, which no longer reaches the child
            _stop(process)
        _signal_group(process, signal.SIGKILL)   # what the child left running
        results.close()
    status, value = outcome
    if status != 'ok':
        return {'error': value}
    return pickle.loads(value)
