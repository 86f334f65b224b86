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

"""This project's message and service classes (rotation_converter_interfaces), when installed."""

from __future__ import annotations

from typing import Any, Optional

from ..messages.vocabulary import AXIS_ANGLE_STAMPED_TYPE, EULER_WITH_COVARIANCE_STAMPED_TYPE

__all__ = ['CONVERT_SERVICE', 'INTERFACES_HINT', 'INTERFACES_PACKAGE', 'load_interfaces']

INTERFACES_PACKAGE = 'rotation_converter_interfaces'
CONVERT_SERVICE = '~/convert'
INTERFACES_HINT = (
    f'{INTERFACES_PACKAGE} is not importable, so the axis_angle and euler_covariance outputs '
    f'and the {CONVERT_SERVICE} service are disabled (euler, rotation_vector and quaternion '
    'outputs still work). Build it with `colcon build --base-paths src/rotation_converter '
    'src/rotation_converter/rotation_converter_interfaces` and `source install/setup.bash` '
    '(in this repository: `make setup`)'
)


def load_interfaces() -> tuple[dict[str, Any], Any, Optional[ImportError]]:
    """Return ({type name: class} of our messages, Convert, None), or ({}, None, ImportError)."""
    try:
        from rotation_converter_interfaces.msg import AxisAngleStamped, EulerWithCovarianceStamped
        from rotation_converter_interfaces.srv import Convert
    except ImportError as error:
        return {}, None, error
    classes = {
        AXIS_ANGLE_STAMPED_TYPE: AxisAngleStamped,
        EULER_WITH_COVARIANCE_STAMPED_TYPE: EulerWithCovarianceStamped,
    }
    return classes, Convert, None
