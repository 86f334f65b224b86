<?xml version="1.0"?>
<?xml-model href="http://download.ros.org/schema/package_format3.xsd" schematypens="http://www.w3.org/2001/XMLSchema"?>
<package format="3">
  <name>rotation_converter</name>
  <version>0.1.0</version>
  <description>Convert between rotation representations (quaternion, Euler angles, axis-angle, rotation vector, matrix): a Python library, a CLI, a ROS 2 node and a bag tool.</description>
  <maintainer email="maintainers@example.com">rotation_converter maintainers</maintainer>
  <license>Apache-2.0</license>

  <!-- Run time: the node and the bag tool. -->
  <depend>rclpy</depend>
  <depend>std_msgs</depend>
  <depend>geometry_msgs</depend>
  <depend>sensor_msgs</depend>
  <depend>nav_msgs</depend>
  <depend>diagnostic_msgs</depend>
  <depend>tf2_msgs</depend>
  <depend>rotation_converter_interfaces</depend>
  <exec_depend>python3-numpy</exec_depend>
  <!-- Plots of rotation_converter_bag. -->
  <exec_depend>python3-matplotlib</exec_depend>
  <!-- rotation_converter_bag reads bags without ROS through the pip package
       "rosbags", which has no rosdep key: pip install rosbags==0.11.9
       (see README.md). -->

  <test_depend>python3-pytest</test_depend>
  <test_depend>python3-scipy</test_depend>
  <test_depend>python3-hypothesis</test_depend>
  <!-- test_node_covariance_fields: a standard type with several quaternions. -->
  <test_depend>visualization_msgs</test_depend>

  <export>
    <build_type>ament_python</build_type>
  </export>
</package>
