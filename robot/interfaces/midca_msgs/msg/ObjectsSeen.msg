# The objects the robot sees, and what each hand holds. The arrays names, shapes
# and poses have one entry for each object seen, in the same order.

# When the objects were seen, and the frame their poses are given in.
std_msgs/Header header
# The run the view belongs to: the id the agent gave the node when it started it
# (a node started by hand draws one). An agent takes views of its own run only.
string run
# The view's number in its run: 1, 2, 3, ... in the order they were published; a
# view numbered at or below one already taken is stale. 0: the node numbers none.
uint64 seq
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
