<?xml version="1.0"?>
<?xml-model href="http://download.ros.org/schema/package_format3.xsd" schematypens="http://www.w3.org/2001/XMLSchema"?>
<package format="3">
  <name>auv_live</name>
  <version>0.1.0</version>
  <description>Live Foxglove view of the AUV suite (WebSocket bridge) and its scene topics.</description>
  <maintainer email="maintainers@auv-fsmc.invalid">AUV FSMC maintainers</maintainer>
  <license>Apache-2.0</license>

  <exec_depend>rclpy</exec_depend>
  <exec_depend>nav_msgs</exec_depend>
  <exec_depend>geometry_msgs</exec_depend>
  <exec_depend>visualization_msgs</exec_depend>
  <exec_depend>std_msgs</exec_depend>
  <exec_depend>auv_common</exec_depend>
  <exec_depend>auv_bag_tools</exec_depend>
  <exec_depend>python3-rosbags-pip</exec_depend>
  <exec_depend>python3-foxglove-sdk-pip</exec_depend>  <!-- rosdep/auv_suite.yaml -->

  <test_depend>python3-pytest</test_depend>
  <test_depend>python3-ruff-pip</test_depend>
  <test_depend>python3-numpy</test_depend>
  <test_depend>python3-scipy</test_depend>

  <export>
    <build_type>ament_python</build_type>
  </export>
</package>
