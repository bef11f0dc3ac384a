"""The virtual rig around the model: settings, command gate, flags, pacing (no rclpy)."""
