"""ROS 2 glue: the sim_node and its parameters and messages (the only layer using rclpy)."""
