# A command for the joints of one of Baxter's arms, as Rethink Robotics defines it:
# one value in command for each joint in names (same order), read in the given mode.

# How to read command: one of the modes below.
int32 mode
# The commanded values: radians (position modes), rad/s (velocity) or newton metres (torque).
float64[] command
# The joints commanded, e.g. left_s0 ... left_w2.
string[] names

# Move to the commanded positions, smoothed by the robot's controller.
int32 POSITION_MODE=1
# Turn at the commanded velocities.
int32 VELOCITY_MODE=2
# Apply the commanded torques.
int32 TORQUE_MODE=3
# Move to the commanded positions with no smoothing.
int32 RAW_POSITION_MODE=4
