# Simulated watchtowers and cslam (nodes/sim_watchtowers_node), numbers of
# ../shared/reference/watchtowers.md. The tower poses themselves come from
# config/watchtowers/<map>.yaml (~watchtowers_file, set by the launch file).
seed: 0
publish_detections: true      # false: only /cslam_markers; the rendered cameras detect the tags
                              # (demo.launch cameras:=true, launch/watchtower_cameras.launch)
publish_detection_arrays: true   # /<tower>/apriltag_detector_node/detections, one message per frame
publish_tag_messages: false   # true: also /poses_acquisition/poses, one message per tag (2019); the
                              # localizer drops the copies, which cost both nodes about as much CPU
                              # again (scripts/bench_lab_profile)
marker_rate_hz: 10.0          # /cslam_markers, as the 2019 cslam
delivery_rate_hz: 100.0       # detections leave on time even between ground-truth messages (20 Hz)
floor_tags: true              # the map's floor tags (~map_file) are detected in the same frames, as in
                              # a real lab (most of its stream; the localization refines each tower's
                              # pose from them); false: only the bots (cheaper on a loaded machine)
observer:
  tag_size: 0.065             # black-square edge, m
  tag_height: 0.13            # above the floor, m, of a bot without a model in ~tag_database (the
                              # fleet's models give theirs: DB19 0.130, DB21 0.120 and 8.4 cm behind the axle)
  tag_yaw_deg: -90.0          # tag x to the bot's right, top forward (bot_pose.TagMount)
  noise_px_centre: 0.2        # corner noise std dev, px, at the image centre ...
  noise_px_edge: 0.5          # ... growing to this in the image corners
  max_obliquity_deg: 70.0     # tag normal vs line of sight beyond which nothing is decoded
  min_side_px: 8.0            # smaller tags are not decoded
  border_px: 2.0              # every corner at least this far inside the image
  rate_hz: [15.0, 20.0]       # frames per second, drawn per tower
  latency_s: [0.15, 0.25]     # image time -> server, drawn per frame
  floor_model: linear         # floor tags' poses: linear, each tower's first-order response to the
                              # corner noise, computed once (the same corners; the simulated lab's
                              # towers 0.24 -> 0.19 CPU s per sim s with 10 bots, loads 19 and 12);
                              # ippe, solved per tag as the bots' (scripts/bench_localization_lab keeps
                              # ippe; its one run with linear, ethz_amod_lab_k31 seed 4's still bot
                              # 0.133 -> 0.163 m/s at most, was confounded with a since-reverted change)
  floor_tag_every: 1          # floor tags in every Nth frame (1: as a real detector; 4 saves sim CPU)
cslam:
  tower_position_error_m: 0.04
  tower_angle_error_deg: 3.0
  bot_position_error_m: 0.02
  bot_heading_error_deg: 3.0
  refresh_s: 5.0              # one graph optimisation every 5 s ...
  lag_s: [2.0, 4.0]           # ... whose result is this old when it comes out
publish_calibration: true     # the lab's calibration of its towers on /tf_static, which the lab server
                              # prefers to its watchtower file: the true poses plus calibration_error
                              # (seeded), as a ground-tag calibration leaves them (demo.launch
                              # exact_towers:=true, scripts/demo --exact-towers: not published)
calibration_error:            # also read by the in-process lab (sim.rescue_lab) and bench_camera_accuracy
  position_m: 0.02            # std dev per horizontal axis
  height_m: 0.01
  angle_deg: 1.0              # std dev of yaw, pitch and roll
