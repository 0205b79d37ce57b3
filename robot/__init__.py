"""The simulated Baxter, its ROS 2 transport, the robot node, and the agent's world on it."""
