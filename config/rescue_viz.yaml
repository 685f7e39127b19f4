# rescue_viz_node (launch/rviz.launch): what the rviz view shows and how often.
frame_id: map
publish_rate: 10.0          # Hz: bots and rescues are re-published at most this often
trail_min_step: 0.01        # m: a rescue path gets a new point after this much motion
trail_keep_after: 30.0      # s: a finished rescue's path stays visible this long
desired_pose_from_map: true # show the map's ideal pose while the agent publishes none
