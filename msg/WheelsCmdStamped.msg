# Wheel duty cycles in [-1, 1] (duckietown_msgs/WheelsCmdStamped wire format).
Header header
float32 vel_left
float32 vel_right
