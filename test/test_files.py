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

"""Tests of core/files.py: the atomic writer and the test for a stream nobody reads."""

import os

import pytest
from sensor_placement_ros.core.files import reader_gone, write_atomically


def test_a_pipe_whose_reader_closed_is_gone_and_others_are_not(tmp_path):
    read_end, write_end = os.pipe()
    with os.fdopen(write_end, 'w') as stream:
        assert not reader_gone(stream)              # open at both ends, nothing written
        os.close(read_end)
        assert reader_gone(stream)
    with open(tmp_path / 'out.txt', 'w') as regular, open(os.devnull, 'w') as null:
        assert not reader_gone(regular) and not reader_gone(null)
    assert reader_gone(None)                        # Python's stdout with descriptor 1 closed


def test_a_write_that_fails_before_the_rename_leaves_the_old_file(tmp_path):
    target = tmp_path / 'placement.json'
    target.write_bytes(b'old')

    def refuse() -> None:
        raise OSError(28, 'No space left on device')

    with pytest.raises(OSError, match='No space left'):
        write_atomically(target, b'new content', before_commit=refuse)
    assert target.read_bytes() == b'old'
    assert sorted(p.name for p in tmp_path.iterdir()) == ['placement.json']   # no .tmp left
    write_atomically(tmp_path / 'new' / 'deeper' / 'file.json', b'{}')
    assert (tmp_path / 'new' / 'deeper' / 'file.json').read_bytes() == b'{}'
    assert oct((tmp_path / 'new' / 'deeper' / 'file.json').stat().st_mode & 0o777) == '0o644'
