<?xml version="1.0"?>
<?xml-model href="http://download.ros.org/schema/package_format3.xsd" schematypens="http://www.w3.org/2001/XMLSchema"?>
<package format="3">
  <name>drill_sim_ros</name>
  <version>0.1.0</version>
  <description>
    A virtual horizontal-well drilling rig: the 6-DOF lumped-mass drill-string model (lateral,
    axial and torsional pipe motion, BHA, wall contact, bit-rock cutting with a state-dependent
    delay) integrated in real time, with MWD-style topics, teleop and MCAP analysis.
  </description>
  <maintainer email="maintainers@drill-sim-ros.invalid">drill_sim_ros maintainers</maintainer>
  <license>Apache-2.0</license>

  <exec_depend>rclpy</exec_depend>
  <exec_depend>std_msgs</exec_depend>
  <exec_depend>geometry_msgs</exec_depend>
  <exec_depend>python3-numpy</exec_depend>
  <exec_depend>python3-yaml</exec_depend>
  <!-- numba is not packaged in rosdep's base keys on every distro: pip install numba -->

  <test_depend>python3-pytest</test_depend>

  <export>
    <build_type>ament_python</build_type>
  </export>
</package>
