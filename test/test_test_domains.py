# Copyright 2026 rotation_converter maintainers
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

"""Test sessions running at the same time on one machine never share a ROS domain."""

import os
import subprocess
import sys

from conftest import claim_domain_id, REPO_ROOT
import pytest

HOLDER = """
import sys
sys.path.insert(0, {test_dir!r})
from conftest import claim_domain_id
domain_id, lock = claim_domain_id({lock_dir!r}, {candidates!r})
print(domain_id, flush=True)
sys.stdin.readline()
"""


def test_a_domain_held_by_another_session_is_not_claimed(tmp_path):
    """Another process holds one of two ids: this one gets the other, then none, then it."""
    lock_dir = str(tmp_path / 'locks')
    code = HOLDER.format(
        test_dir=os.path.join(REPO_ROOT, 'test'), lock_dir=lock_dir, candidates=[41, 42]
    )
    holder = subprocess.Popen(
        [sys.executable, '-c', code], stdin=subprocess.PIPE, stdout=subprocess.PIPE, text=True
    )
    try:
        held = int(holder.stdout.readline())
        assert held in (41, 42)
        mine, lock = claim_domain_id(lock_dir, [41, 42])
        assert mine == ({41, 42} - {held}).pop()
        with pytest.raises(RuntimeError, match='held by another test session'):
            claim_domain_id(lock_dir, [41, 42])
    finally:
        holder.communicate('\n', timeout=30)
    assert claim_domain_id(lock_dir, [held])[0] == held  # its session ended: free again
    lock.close()
