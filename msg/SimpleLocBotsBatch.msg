# The bot poses of one localization cycle (one tower frame's detections) in one message,
# published by simple_localization beside /simple_loc_bots (2019: one Float64MultiArray per
# pose, kept for rviz, tools and bags). The rescue centre takes every pose from here: one
# message per frame instead of one per bot (rospy's receive threads cost per message).
Header header      # stamp: the image time; frame_id: the map frame
float64[] rows     # /simple_loc_bots rows back to back, 6 values each: bot, x, y, heading_deg, secs, nsecs
