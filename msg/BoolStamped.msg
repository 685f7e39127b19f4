# A boolean with a time stamp (duckietown_msgs/BoolStamped wire format).
Header header
bool data
