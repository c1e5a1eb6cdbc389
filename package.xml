<?xml version="1.0"?>
<?xml-model href="http://download.ros.org/schema/package_format3.xsd" schematypens="http://www.w3.org/2001/XMLSchema"?>
<package format="3">
  <name>muscle_ros</name>
  <version>0.1.0</version>
  <description>Real-time muscle and tendon forces (Hill-type models 1a-3b of Anderson 2007, and OpenSim's Thelen 2003 curves) for ROS 2: a node, MCAP recording and replay, .osim import.</description>
  <maintainer email="maintainers@muscle-ros.invalid">muscle_ros maintainers</maintainer>
  <license>Apache-2.0</license>

  <exec_depend>rclpy</exec_depend>
  <exec_depend>builtin_interfaces</exec_depend>
  <exec_depend>std_msgs</exec_depend>
  <exec_depend>std_srvs</exec_depend>
  <exec_depend>sensor_msgs</exec_depend>
  <exec_depend>diagnostic_msgs</exec_depend>
  <exec_depend>rcl_interfaces</exec_depend>
  <exec_depend>rosgraph_msgs</exec_depend>
  <exec_depend>launch</exec_depend>
  <exec_depend>launch_ros</exec_depend>
  <exec_depend>python3-numpy</exec_depend>
  <exec_depend>python3-yaml</exec_depend>
  <exec_depend>python3-scipy</exec_depend>  <!-- EMG filter design at run time (emg_node) -->
  <!-- Without a rosdep key (ros/rosdistro, rosdep/python.yaml), installed with pip (README): mcap, zstandard,
       lz4, distributed, cma, and numba (the key's Debian and Ubuntu packages are older than numba 0.60). -->

  <test_depend>python3-pytest</test_depend>
  <test_depend>python3-hypothesis</test_depend>

  <export>
    <build_type>ament_python</build_type>
  </export>
</package>
