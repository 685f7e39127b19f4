# Pose relative to the lane (duckietown_msgs/LanePose wire format, 2019).
Header header
float32 d              # lateral offset, m, positive left of the lane centre
float32 d_ref
float32 sigma_d
float32 phi            # heading error, rad, positive counter-clockwise
float32 phi_ref
float32 sigma_phi
float32 curvature
float32 curvature_ref
float32 v_ref
int32 status
bool in_lane
int32 NORMAL=0
int32 ERROR=1
