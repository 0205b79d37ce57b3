"""The simulated Baxter and its ROS 2 transport (arrives with the robot issue)."""
