# Planar pose (duckietown_msgs/Pose2DStamped wire format).
Header header
float64 x
float64 y
float64 theta
