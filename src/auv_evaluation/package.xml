<?xml version="1.0"?>
<?xml-model href="http://download.ros.org/schema/package_format3.xsd" schematypens="http://www.w3.org/2001/XMLSchema"?>
<package format="3">
  <name>auv_evaluation</name>
  <version>0.1.0</version>
  <description>In-process closed loop, metrics, bag evaluation and report tools.</description>
  <maintainer email="maintainers@auv-fsmc.invalid">AUV FSMC maintainers</maintainer>
  <license>Apache-2.0</license>

  <exec_depend>python3-mcap-pip</exec_depend>  <!-- the raw MCAP reader; rosdep/auv_suite.yaml -->
  <exec_depend>python3-numpy</exec_depend>
  <exec_depend>python3-yaml</exec_depend>
  <exec_depend>python3-matplotlib</exec_depend>
  <exec_depend>python3-rosbags-pip</exec_depend>
  <exec_depend>auv_common</exec_depend>
  <exec_depend>auv_sim_node</exec_depend>
  <exec_depend>auv_los_guidance</exec_depend>
  <exec_depend>auv_fsmc_controller</exec_depend>
  <exec_depend>auv_vehicles</exec_depend>
  <exec_depend>python3-numba</exec_depend>

  <test_depend>python3-pytest</test_depend>
  <test_depend>python3-ruff-pip</test_depend>

  <export>
    <build_type>ament_python</build_type>
  </export>
</package>
