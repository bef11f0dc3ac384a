"""MCAP recording and reading in the rosbag2 layout (no rclpy: payloads arrive serialized)."""
