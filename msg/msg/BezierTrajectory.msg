# The exact planned trajectory, for controllers that evaluate Bézier curves themselves.
std_msgs/Header header
string[] joint_names
BezierSegment[] segments
