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
The rotation_converter node as small components (needs rclpy).

settings (the parameter table), inputs (input topics: subscriptions and
their lifecycle), discovery (what the graph says of an input: its rotation,
its QoS), outputs (what each input publishes, and the writers), converter
(one input's messages to its outputs), hot_loop (the loop that takes the
input messages), diagnostics (the /diagnostics array), convert_service
(~/convert), interfaces (this project's message classes), node (the wiring),
main (the command).
Importing this package imports nothing: each module imports rclpy itself.
"""
