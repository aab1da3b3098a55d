<?xml version="1.0"?>
<?xml-model href="http://download.ros.org/schema/package_format3.xsd" schematypens="http://www.w3.org/2001/XMLSchema"?>
<package format="3">
  <name>auv_campaign</name>
  <version>0.1.0</version>
  <description>Robustness campaigns: sampled scenarios on the closed loop of auv-offline.</description>
  <maintainer email="maintainers@auv-fsmc.invalid">AUV FSMC maintainers</maintainer>
  <license>Apache-2.0</license>

  <exec_depend>python3-dask-distributed-pip</exec_depend>  <!-- a Dask scheduler; rosdep/auv_suite.yaml -->
  <exec_depend>python3-numpy</exec_depend>
  <exec_depend>python3-matplotlib</exec_depend>
  <exec_depend>auv_common</exec_depend>
  <exec_depend>auv_evaluation</exec_depend>

  <test_depend>python3-pytest</test_depend>
  <test_depend>python3-ruff-pip</test_depend>
  <test_depend>python3-scipy</test_depend>

  <export>
    <build_type>ament_python</build_type>
  </export>
</package>
