"""The rotation_converter node as small components (needs rclpy).

settings (the parameter table), inputs (input topics: subscriptions and
their lifecycle), discovery (what the graph says of an input: its rotation,
its QoS), outputs (what each input publishes, and the writers), converter
(one input's messages to its outputs), hot_loop (the loop that takes the
input messages), diagnostics (the /diagnostics array), convert_service
(~/convert), interfaces (this project's message classes), node (the wiring),
main (the command).
Importing this package imports nothing: each module imports rclpy itself.
"""
