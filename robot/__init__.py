"""The simulated Baxter, the robot node that serves it over ROS 2 (rclpy), and the agent's world on it."""
