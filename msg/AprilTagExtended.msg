# One detected tag of one watchtower image (duckietown_msgs/AprilTagExtended, cslam era).
# header.stamp is the image time, header.frame_id the watchtower hostname.
Header header
geometry_msgs/Transform transform  # tag pose in the camera optical frame
int32 tag_id
string tag_family
int32 hamming
float32 decision_margin
float32[9] homography
float32[2] center
float32[8] corners
float32 pose_error
