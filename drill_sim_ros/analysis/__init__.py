"""Offline analysis: metrics over arrays (no rclpy)."""
