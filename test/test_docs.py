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

"""Check that the table of the 24 axes strings in docs/conventions.md says what the code does."""

import os
import re

import numpy as np
import rotation_converter.core as rc
from scipy.spatial.transform import Rotation

DOC = os.path.join(
    os.path.dirname(os.path.dirname(os.path.abspath(__file__))), 'docs', 'conventions.md'
)
ROW = re.compile(
    r'^\| `(\w{4})` \| `(\w{3})` \| (\w+) \| ([\w -]+) \| R = (\S+) '
    r'\| (\S+ \S+) \| ([\w, ]+) \| `(\w{4})`'
)
ELEMENT = re.compile(r'R([xyz])\(a([123])\)')


def table_rows():
    with open(DOC, encoding='utf-8') as f:
        return [m.groups() for m in map(ROW.match, f) if m]


def test_the_table_lists_every_convention_once():
    assert sorted(row[0] for row in table_rows()) == sorted(rc.AXES_STRINGS)


def test_each_row_matches_the_code():
    angles = np.array([0.3, -0.4, 0.7])
    assert len(table_rows()) == 24
    for name, scipy_seq, frame, kind, formula, middle, names, same in table_rows():
        conv = rc.euler_convention(name)
        assert rc.euler_convention(scipy_seq) == conv
        assert frame == ('intrinsic' if conv.intrinsic else 'extrinsic')
        assert kind == ('proper Euler' if conv.proper else 'Tait-Bryan')
        assert middle == ('[0, π]' if conv.proper else '[-π/2, π/2]')
        assert tuple(n.strip() for n in names.split(',')) == rc.euler_angle_names(name)
        product = np.eye(3)
        for axis, index in ELEMENT.findall(formula):
            rotvec = np.zeros(3)
            rotvec['xyz'.index(axis)] = angles[int(index) - 1]
            product = product @ Rotation.from_rotvec(rotvec).as_matrix()
        np.testing.assert_allclose(rc.euler_to_matrix(angles, name), product, atol=1e-15)
        np.testing.assert_allclose(rc.euler_to_matrix(angles[::-1], same), product, atol=1e-15)
