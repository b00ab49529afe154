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
Bounded reads of input files, atomic writes of output files, and writes to standard streams.

:func:`read_regular_file` reads regular files only, at most a given number of bytes;
:func:`write_atomically` replaces a file by a complete new one or leaves it as it was;
:func:`write_to_stream` writes to ``sys.stdout`` or ``sys.stderr`` and drops a stream nobody
reads any more (``| head`` has read enough) instead of failing; :func:`reader_gone` tells
that without writing.  :func:`unique_json_object` is the ``object_pairs_hook`` with which
instance and deployment files are parsed: a key given twice in one object is refused.
"""

import os
from pathlib import Path
import select
import stat
import tempfile
from typing import Any, Callable, Dict, List, Optional, TextIO, Tuple

from .errors import InvalidRequestError

__all__ = ['NotRegularFileError', 'FileTooLargeError', 'read_regular_file', 'write_atomically',
           'write_to_stream', 'reader_gone', 'unique_json_object']


class NotRegularFileError(OSError):
    """The path is a directory, a FIFO, a device or a socket (``is_directory`` says which)."""

    def __init__(self, is_directory: bool) -> None:
        super().__init__('not a regular file')
        self.is_directory = is_directory


class FileTooLargeError(OSError):
    """The file holds more than the limit; ``size`` is its reported size when that told."""

    def __init__(self, size: Optional[int]) -> None:
        super().__init__('larger than the limit')
        self.size = size


def read_regular_file(path: str | Path, max_bytes: int) -> bytes:
    """
    Return the bytes of ``path``, a regular file of at most ``max_bytes``.

    Opened without blocking and refused unless it is a regular file (NotRegularFileError): a
    FIFO would block the reader forever, and a device such as /dev/zero reports size 0 and
    never ends.  At most ``max_bytes`` + 1 bytes are read, whatever size the file reported
    (FileTooLargeError beyond).  Other failures are the OSError of the open or the read.
    """
    descriptor = os.open(path, os.O_RDONLY | os.O_NONBLOCK | getattr(os, 'O_CLOEXEC', 0))
    try:
        status = os.fstat(descriptor)
        if not stat.S_ISREG(status.st_mode):
            raise NotRegularFileError(stat.S_ISDIR(status.st_mode))
        if status.st_size > max_bytes:
            raise FileTooLargeError(int(status.st_size))
        chunks, total = [], 0
        while total <= max_bytes:
            chunk = os.read(descriptor, min(1 << 20, max_bytes + 1 - total))
            if not chunk:
                break
            chunks.append(chunk)
            total += len(chunk)
        if total > max_bytes:
            raise FileTooLargeError(None)
        return b''.join(chunks)
    finally:
        os.close(descriptor)


def write_atomically(path: str | Path, data: bytes,
                     before_commit: Optional[Callable[[], None]] = None) -> None:
    """
    Write ``data`` to ``path`` so that ``path`` holds either its old content or all of ``data``.

    The bytes go to a temporary file ``.<name>.<random>.tmp`` in the same directory (created
    with its parents if missing), which is fsynced and renamed over ``path``; the directory is
    fsynced after.  A full disk, a killed process or a failing ``before_commit`` (called just
    before the rename) leave ``path`` untouched and remove the temporary file, unless the
    process died.  The new file has mode 0644.  Failures are the OSError raised.
    """
    path = Path(path)
    directory = path.parent if str(path.parent) else Path('.')
    temporary = None
    try:
        directory.mkdir(parents=True, exist_ok=True)
        descriptor, temporary = tempfile.mkstemp(prefix=f'.{path.name}.', suffix='.tmp',
                                                 dir=directory)
        with os.fdopen(descriptor, 'wb') as stream:
            os.fchmod(stream.fileno(), 0o644)
            stream.write(data)
            stream.flush()
            os.fsync(stream.fileno())
        if before_commit is not None:
            before_commit()
        os.replace(temporary, path)
        temporary = None
        _fsync_directory(directory)
    finally:
        if temporary is not None:
            try:
                os.unlink(temporary)
            except OSError:
                pass


def _fsync_directory(directory: Path) -> None:
    """Make a rename in ``directory`` durable; a directory that cannot be opened is left."""
    try:
        descriptor = os.open(directory, os.O_RDONLY)
    except OSError:
        return
    try:
        os.fsync(descriptor)
    except OSError:
        pass
    finally:
        os.close(descriptor)


def write_to_stream(stream: Optional[TextIO], text: str) -> bool:
    """
    Write ``text`` to ``stream`` (``sys.stdout`` or ``sys.stderr``) and flush it.

    Return False when nobody reads the stream: its reader is gone (a closed pipe, as after
    ``| head -1`` has read its line, or a ``| tee`` ended by the same Ctrl-C) or there is no
    stream (Python sets ``sys.stdout`` to None when it starts with descriptor 1 closed).  The
    stream's descriptor then goes to /dev/null, so that later writes and the flush at exit
    neither fail nor print 'Exception ignored'.  Other OSErrors (a full disk) are raised.
    """
    if stream is None:
        return False
    try:
        stream.write(text)
        stream.flush()
        return True
    except BrokenPipeError:
        try:
            null = os.open(os.devnull, os.O_WRONLY)
            try:
                os.dup2(null, stream.fileno())
            finally:
                os.close(null)
        except (OSError, ValueError, AttributeError):   # no descriptor (a test's capture)
            pass
        return False


def reader_gone(stream: Optional[TextIO]) -> bool:
    """
    Return True when nobody can read ``stream`` any more, found without writing to it.

    That is a pipe or socket whose reading end is closed (``| head`` has exited: poll reports
    POLLERR) or hung up, or no stream at all.  A terminal, a file, /dev/null or a stream
    without a descriptor (a test's capture) is never gone.  A program that waits long
    between writes (``echo`` of a topic) learns so at once instead of at its next write.
    """
    if stream is None:
        return True
    try:
        descriptor = stream.fileno()
    except (AttributeError, ValueError, OSError):
        return False
    poller = select.poll()
    poller.register(descriptor, 0)      # POLLERR and POLLHUP are always reported
    try:
        events = poller.poll(0)
    except OSError:
        return False
    return any(event & (select.POLLERR | select.POLLHUP) for _, event in events)


def unique_json_object(pairs: List[Tuple[str, Any]]) -> Dict[str, Any]:
    """Return the dict of a JSON object (``object_pairs_hook``); a repeated key is refused."""
    result: Dict[str, Any] = {}
    for key, value in pairs:
        if key in result:
            raise InvalidRequestError(f'the key {key!r} appears twice in one object')
        result[key] = value
    return result
