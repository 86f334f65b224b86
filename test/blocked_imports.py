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

"""Run Python code in a child process in which some top-level packages cannot be imported."""

import os
import subprocess
import sys
import textwrap

from conftest import REPO_ROOT

# The first lines of such a child: sys.argv[1] is the comma-separated packages to block.
BLOCK = textwrap.dedent("""
    import sys

    blocked = set(sys.argv[1].split(','))

    class Block:
        def find_spec(self, name, path=None, target=None):
            if name.split('.')[0] in blocked:
                raise ModuleNotFoundError(f'{name} is blocked by this test', name=name)

    sys.meta_path.insert(0, Block())
""")
# Its last lines: none of them was loaded after all.
CHECK = textwrap.dedent("""
    loaded = sorted(m for m in sys.modules if m.split('.')[0] in blocked)
    assert not loaded, loaded
""")


def run_blocked(body: str, blocked, *args: str) -> subprocess.CompletedProcess:
    """Run ``body`` (its own arguments from sys.argv[2:]) with ``blocked`` unimportable."""
    env = dict(os.environ)
    env['PYTHONPATH'] = os.pathsep.join(filter(None, [REPO_ROOT, env.get('PYTHONPATH')]))
    return subprocess.run(
        [sys.executable, '-c', BLOCK + textwrap.dedent(body) + CHECK, ','.join(blocked), *args],
        env=env, cwd=REPO_ROOT, capture_output=True, text=True, timeout=120,
    )
