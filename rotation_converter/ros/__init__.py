"""The rotation_converter node as small components (needs rclpy).

settings (the parameter table), inputs (input topics: discovery,
subscriptions, lifecycle), outputs (what each input publishes, and the
writers), converter (one input's messages to its outputs), hot_loop (the
loop that takes and converts input messages), diagnostics (the /diagnostics
array), convert_service (~/convert), node (the wiring), main (the command).
Importing this package imports nothing: each module imports rclpy itself.
"""
