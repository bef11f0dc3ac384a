"""drill_sim_ros: a virtual horizontal-well drilling rig (6-DOF lumped drill-string) on ROS 2."""

__version__ = "0.1.0"
