# Every parameter of the rotation_converter node with its default.
#   ros2 run rotation_converter rotation_converter_node --ros-args --params-file config/rotation_converter.yaml
/**:
  ros__parameters:
    # Euler convention of the euler outputs and of vector_input: euler. One of the 24
    # strings s|r + three axes (sxyz = roll, pitch, yaw about fixed axes; rzyx = yaw,
    # pitch, roll about moving axes; ...), scipy's spellings (xyz, ZYX, ...) or rpy.
    euler_axes: sxyz
    # Every angle in degrees instead of radians, in and out: Euler angles, the axis-angle
    # angle and rotation vectors (outputs, and what the vector topic holds).
    degrees: false
    # What the vector topic (and every Vector3/Vector3Stamped input) holds:
    # rotation_vector or euler.
    vector_input: rotation_vector
    # More input topics, types discovered from the graph (Pose, PoseStamped,
    # PoseWithCovariance[Stamped], Quaternion[Stamped], Transform[Stamped],
    # Vector3[Stamped], sensor_msgs/Imu, nav_msgs/Odometry), e.g. [imu/data, odom].
    # Any other type with one geometry_msgs/Quaternion field is found by introspection;
    # topic:field.path names the field, e.g. "/robot_state:base.orientation",
    # "/poses:poses[2].orientation", "/model_states:pose[*].orientation" ([*]: one set of
    # outputs per element, <topic>/<child_frame_id>/... or <topic>/element_<i>/...).
    # An empty list leaves the parameter unset, which means no extra inputs.
    inputs: []
    # Outputs of every input, as <input>/<output>: euler, axis_angle, rotation_vector,
    # quaternion, euler_covariance (inputs with a rotational covariance only: Imu, Odometry,
    # PoseWithCovariance[Stamped]).
    outputs: [euler, axis_angle]
    # What the inputs' rotational covariance means, for euler_covariance: fixed_axes
    # (rotation about the fixed axes, the geometry_msgs reading), body_axes, or rpy (already
    # a covariance of roll, pitch, yaw). See docs/conventions.md, "Orientation uncertainty".
    covariance_interpretation: fixed_axes
    # QoS of the input subscriptions: auto (match the publishers' reliability and
    # durability), sensor_data, reliable, best_effort.
    qos: auto
    # QoS of the output publishers: reliable (serves reliable and best-effort subscribers
    # alike), best_effort, or input (the input subscription's reliability and durability).
    output_qos: reliable
    # Keep-last history depth of every subscription and publisher, 1..10000.
    queue_depth: 10
