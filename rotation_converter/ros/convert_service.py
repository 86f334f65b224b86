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
The ~/convert service (rotation_converter_interfaces/srv/Convert): one rotation, all its forms.

The request's ``degrees`` covers every angle of request and response (the
degrees rule, rotation_converter.messages.vocabulary); an empty ``euler_axes`` means
the node's ``euler_axes``.  A bad request gets ``success: false`` and a
message saying what was wrong; the callback never raises.
"""

from __future__ import annotations

from typing import Any, Callable

from .converter import CONVERSION_ERRORS
from .. import messages
from ..core import convert

__all__ = ['convert_callback']


def convert_callback(
    service_class: Any,
    default_axes: Callable[[], str],
    internal_error: Callable[[str, BaseException], None],
) -> Callable[[Any, Any], Any]:
    """Return the service callback: (request, response) -> the filled response."""

    def on_convert(request: Any, response: Any) -> Any:
        try:
            representation, values = messages.convert_request_values(request)
            axes = request.euler_axes.strip() or default_axes()
            result = convert(representation, values, axes, request.degrees)
            return messages.fill_convert_response(response, result)
        except CONVERSION_ERRORS as error:
            message = str(error) or type(error).__name__
        except Exception as error:
            internal_error('serving convert', error)
            message = f'internal error: {error!r}'
        failed = service_class.Response()
        failed.success, failed.message = False, message
        return failed

    return on_convert
