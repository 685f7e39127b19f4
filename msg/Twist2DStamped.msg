# Planar car command (duckietown_msgs/Twist2DStamped wire format).
Header header
float32 v      # forward velocity, m/s
float32 omega  # angular velocity, rad/s, positive counter-clockwise
