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
  <!-- Parameter descriptors and SetParametersResult of the node. -->
  <depend>rcl_interfaces</depend>
  <depend>std_msgs</depend>
  <depend>geometry_msgs</depend>
  <depend>sensor_msgs</depend>
  <depend>nav_msgs</depend>
  <depend>diagnostic_msgs</depend>
  <depend>tf2_msgs</depend>
  <depend>rotation_converter_interfaces</depend>
  <exec_depend>python3-numpy</exec_depend>
  <!-- launch/rotation_converter.launch.py -->
  <exec_depend>ament_index_python</exec_depend>
  <exec_depend>launch</exec_depend>
  <exec_depend>launch_ros</exec_depend>
  <!-- Not declared, because a robot running the node needs neither:
       rotation_converter_bag reads bags through the pip package "rosbags", which has no
       rosdep key (pip install 'rosbags==0.11.*'); its plots need matplotlib
       (apt install python3-matplotlib). Without them the bag tool says so in one line. -->

  <test_depend>ament_copyright</test_depend>
  <test_depend>ament_flake8</test_depend>
  <test_depend>ament_pep257</test_depend>
  <test_depend>python3-pytest</test_depend>
  <test_depend>python3-scipy</test_depend>
  <test_depend>python3-hypothesis</test_depend>
  <!-- The bag tool's plot tests (plots are optional at run time). -->
  <test_depend>python3-matplotlib</test_depend>
  <!-- test_node_covariance_fields: a standard type with several quaternions. -->
  <test_depend>visualization_msgs</test_depend>

  <export>
    <build_type>ament_python</build_type>
  </export>
</package>
