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

"""
The type of a result never depends on how the input was written: every public function.

One item is given five ways (a tuple of floats, a list of ints, a numpy
array, numpy float64 scalars, numpy int64 scalars, and a float32 array);
each must give a result of the same type and shape, with the same values,
and by the rule of docs/library.md: numpy float64 (or bool) arrays of at
least one dimension, and Python floats and bools for one number per item,
never numpy scalars or 0-d arrays.  A batch of two gives arrays whose
leading shape is (2,), row 0 equal to the single item's result.
"""

import dataclasses
import inspect

import numpy as np
import pytest
import rotation_converter.core as rc

# np126: also run against numpy 1.26 (make test-np126).
pytestmark = [pytest.mark.np126, pytest.mark.filterwarnings('error')]

# Integer-valued numbers, so that every spelling (ints included) is the same input.
QUAT = (1, 2, 3, 4)
QUAT_2 = (-2, 1, 0, 3)
UNIT_QUAT = (0, 1, 0, 0)
UNIT_QUAT_2 = (0, 0, 0, 1)
EULER = (1, 2, 3)
EULER_2 = (0, -1, 2)
MATRIX = ((0, -1, 0), (1, 0, 0), (0, 0, 1))
MATRIX_2 = ((1, 0, 0), (0, 0, -1), (0, 1, 0))
AXIS, ANGLE = (0, 0, 2), 1
AXIS_2, ANGLE_2 = (1, 1, 0), 2
ROTVEC = (1, 2, 3)
ROTVEC_2 = (0, 0, -1)
COVARIANCE = ((1, 0, 0), (0, 2, 0), (0, 0, 3))
COVARIANCE_2 = ((2, 0, 0), (0, 1, 0), (0, 0, 1))
AXIS_ANGLE_VALUES = (0, 0, 2, 1)

# name -> (arguments of one item, arguments of a second item or None for one-rotation
# functions, fixed keyword arguments).  Arguments are numbers (spelled by each test) except
# strings, which are passed as they are.
CASES = {
    'all_representations': ((UNIT_QUAT,), None, {'degrees': True}),
    'axis_angle_to_euler': ((AXIS, ANGLE), (AXIS_2, ANGLE_2), {'axes': 'rzxz'}),
    'axis_angle_to_matrix': ((AXIS, ANGLE), (AXIS_2, ANGLE_2), {}),
    'axis_angle_to_quat': ((AXIS, ANGLE), (AXIS_2, ANGLE_2), {'degrees': True}),
    'axis_angle_to_rotation_vector': ((AXIS, ANGLE), (AXIS_2, ANGLE_2), {'degrees': True}),
    'convert': (('axis_angle', AXIS_ANGLE_VALUES), None, {}),
    'covariance_available': ((COVARIANCE,), (COVARIANCE_2,), {}),
    'euler_covariance': ((UNIT_QUAT, COVARIANCE), (UNIT_QUAT_2, COVARIANCE_2), {}),
    'euler_covariance_with_gimbal_lock': (
        (QUAT, COVARIANCE),
        (QUAT_2, COVARIANCE_2),
        {'normalize': True, 'interpretation': 'body_axes'},
    ),
    'euler_to_axis_angle': ((EULER,), (EULER_2,), {}),
    'euler_to_euler': ((EULER, 'sxyz', 'ryxy'), (EULER_2, 'sxyz', 'ryxy'), {}),
    'euler_to_matrix': ((EULER,), (EULER_2,), {'axes': 'rzyx'}),
    'euler_to_quat': ((EULER,), (EULER_2,), {'degrees': True}),
    'euler_to_rotation_vector': ((EULER,), (EULER_2,), {}),
    'gimbal_lock': ((QUAT,), (QUAT_2,), {'normalize': True}),
    'matrix_to_axis_angle': ((MATRIX,), (MATRIX_2,), {'degrees': True}),
    'matrix_to_euler': ((MATRIX,), (MATRIX_2,), {}),
    'matrix_to_quat': ((MATRIX,), (MATRIX_2,), {}),
    'matrix_to_rotation_vector': ((MATRIX,), (MATRIX_2,), {}),
    'quat_angle': ((QUAT,), (QUAT_2,), {'normalize': True, 'degrees': True}),
    'quat_canonical': ((QUAT,), (QUAT_2,), {'normalize': True}),
    'quat_conjugate': ((QUAT,), (QUAT_2,), {}),
    'quat_from_representation': (('euler', EULER), None, {}),
    'quat_inverse': ((QUAT,), (QUAT_2,), {}),
    'quat_multiply': ((QUAT, QUAT_2), (QUAT_2, QUAT), {}),
    'quat_mean': (((QUAT, QUAT_2),), ((QUAT_2, QUAT_2),), {'normalize': True}),
    'quat_normalize': ((QUAT,), (QUAT_2,), {}),
    'quat_relative': ((QUAT, QUAT_2), (QUAT_2, QUAT), {'normalize': True}),
    'quat_sign_continuity': ((QUAT,), (QUAT_2,), {}),
    'quat_slerp': ((QUAT, QUAT_2, 2), (QUAT_2, QUAT, 3), {'normalize': True}),
    # one series at one stamp: a batch of stamps lists is not a series, an error
    'quat_slerp_at': (((0, 2), (QUAT, QUAT_2), 1), None, {'normalize': True}),
    'quat_to_axis_angle': ((QUAT,), (QUAT_2,), {'normalize': True}),
    'quat_to_euler': ((QUAT,), (QUAT_2,), {'normalize': True, 'axes': 'szxz'}),
    'quat_to_euler_with_gimbal_lock': ((QUAT,), (QUAT_2,), {'normalize': True}),
    'quat_to_matrix': ((QUAT,), (QUAT_2,), {'normalize': True}),
    'quat_to_rotation_vector': ((QUAT,), (QUAT_2,), {'normalize': True, 'degrees': True}),
    'rotation_vector_to_euler': ((ROTVEC,), (ROTVEC_2,), {}),
    'rotation_vector_to_matrix': ((ROTVEC,), (ROTVEC_2,), {}),
    'rotation_vector_to_quat': ((ROTVEC,), (ROTVEC_2,), {}),
    'rotation_vector_to_axis_angle': ((ROTVEC,), (ROTVEC_2,), {'degrees': True}),
    'unwrap_angles': ((EULER,), (EULER_2,), {'degrees': True}),
}
# Public functions that take no numbers.
NOT_NUMERIC = {'euler_angle_names', 'euler_convention'}
# Reports on whole series, with counts and per-name tables: types checked in test_core_compare.
REPORTS = {'compare_orientations', 'statistics'}
# Functions of a time series: a batch of two rows is a series, not two separate items.
SERIES = {'unwrap_angles'}


def _leaves(value, convert):
    if isinstance(value, (tuple, list)):
        return type(value)(_leaves(v, convert) for v in value)
    return convert(value)


SPELLINGS = {
    'tuple of floats': lambda v: _leaves(v, float) if isinstance(v, tuple) else float(v),
    'list of ints': lambda v: list(_leaves(v, int)) if isinstance(v, tuple) else int(v),
    'numpy array': lambda v: np.array(v, dtype=float),
    'numpy float64 scalars': lambda v: _leaves(v, np.float64),
    'numpy int64 scalars': lambda v: _leaves(v, np.int64),
    'float32 array': lambda v: np.array(v, dtype=np.float32),
}


def spelled(arguments, spelling):
    return [a if isinstance(a, str) else SPELLINGS[spelling](a) for a in arguments]


def batched(first, second):
    return [
        a if isinstance(a, str) else np.array([a, b], dtype=float) for a, b in zip(first, second)
    ]


def call(name, arguments):
    _, _, keywords = CASES[name]
    return getattr(rc, name)(*arguments, **keywords)


def signature(result):
    """Describe the type structure of a result: types, dtypes and shapes, not values."""
    if isinstance(result, np.ndarray):
        return ('ndarray', result.dtype.str, result.shape)
    if dataclasses.is_dataclass(result):
        fields = dataclasses.fields(result)
        return (type(result).__name__,) + tuple(
            (f.name, signature(getattr(result, f.name))) for f in fields
        )
    if isinstance(result, tuple):
        return (type(result).__name__,) + tuple(signature(v) for v in result)
    return (type(result).__name__,)


def leaves(result):
    """List every number, bool and string of a result, in order."""
    if dataclasses.is_dataclass(result):
        result = tuple(getattr(result, f.name) for f in dataclasses.fields(result))
    if isinstance(result, tuple):
        return [leaf for value in result for leaf in leaves(value)]
    return [result]


def test_every_public_function_has_a_case():
    functions = {name for name in rc.__all__ if inspect.isfunction(getattr(rc, name))}
    assert functions - NOT_NUMERIC - REPORTS - set(rc.ROTVEC_ALIASES) == set(CASES)


def test_the_old_rotation_vector_names_are_the_same_functions():
    assert sorted(rc.ROTVEC_ALIASES) == [
        'euler_to_rotvec', 'matrix_to_rotvec', 'quat_to_rotvec', 'rotvec_to_euler',
        'rotvec_to_matrix', 'rotvec_to_quat',
    ]
    for old, function in rc.ROTVEC_ALIASES.items():
        assert getattr(rc, old) is function
        assert function.__name__ == old.replace('rotvec', 'rotation_vector')


def test_the_example_of_the_angle_is_a_float_however_written():
    for quat in ((0.0, 0.0, 0.0, 1.0), [0, 0, 0, 1], np.array([0, 0, 0, 1]), np.eye(4)[3]):
        axis, angle = rc.quat_to_axis_angle(quat)
        assert type(angle) is float and angle == 0.0
        assert type(axis) is np.ndarray and axis.shape == (3,) and axis.dtype == np.float64


@pytest.mark.parametrize('name', sorted(CASES))
def test_one_item_gives_the_same_type_and_values_however_written(name):
    first, _, _ = CASES[name]
    results = {spelling: call(name, spelled(first, spelling)) for spelling in SPELLINGS}
    reference = results['tuple of floats']
    for spelling, result in results.items():
        assert signature(result) == signature(reference), spelling
        for got, want in zip(leaves(result), leaves(reference)):
            np.testing.assert_array_equal(got, want, err_msg=spelling)


@pytest.mark.parametrize('name', sorted(CASES))
def test_one_item_follows_the_documented_rule(name):
    first, _, _ = CASES[name]
    for leaf in leaves(call(name, spelled(first, 'numpy float64 scalars'))):
        if isinstance(leaf, np.ndarray):
            assert leaf.ndim >= 1 and leaf.dtype in (np.float64, np.bool_), leaf
        else:  # never a numpy scalar (np.float64 is a float subclass: compare types exactly)
            assert type(leaf) in (float, bool, str), (type(leaf), leaf)


@pytest.mark.parametrize('name', sorted(CASES))
def test_a_batch_gives_arrays_of_the_batch_shape(name):
    first, second, _ = CASES[name]
    if second is None:  # functions of one rotation
        with pytest.raises(rc.ConversionError):
            call(name, batched(first, first))
        return
    single = call(name, spelled(first, 'tuple of floats'))
    batch = call(name, batched(first, second))
    if isinstance(single, tuple):  # the same NamedTuple, of arrays
        assert type(batch) is type(single)
    for got, one in zip(leaves(batch), leaves(single)):
        if isinstance(one, str):
            assert got == one
            continue
        assert isinstance(got, np.ndarray) and got.dtype in (np.float64, np.bool_)
        if name in SERIES:
            assert got.shape == (2, np.size(one))
            continue
        assert got.shape == (2,) + np.shape(one)
        np.testing.assert_allclose(got[0], one, rtol=0, atol=1e-15)
