# The objects the robot sees, and what each hand holds. The arrays names, shapes
# and poses have one entry for each object seen, in the same order.

# When the objects were seen, and the frame their poses are given in.
std_msgs/Header header
# Each object's name, e.g. a.
string[] names
# Each object's shape: block or roof.
string[] shapes
# Each object's pose, in the frame header.frame_id.
geometry_msgs/Pose[] poses
# The object the left hand holds; empty when it holds none.
string left_hand
# The object the right hand holds; empty when it holds none.
string right_hand
