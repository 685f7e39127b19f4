# simple_localization (/simple_localization/loc_node): private parameters.
# launch/simple_localization.launch loads this file and sets ~mode, ~watchtowers_file,
# ~offsets_file, ~tag_mapping_file, ~map_file (floor tags) and ~estimator from its args.

mode: full_chain            # full_chain | legacy (the 2019 planar recipe, for comparison)
tag_ttl: 2.0                # s: detections whose image stamp is older are dropped (2019: 2.0)
max_future: 0.5             # s: detections stamped further ahead of now are dropped
queue_size: 200             # per input topic: 20 towers x 20 Hz for 0.5 s; beyond, the oldest are
                            # dropped (bounded latency, newest kept), counted on ~input_stats
input_stats_period: 1.0     # s: ~input_stats (JSON per input: received, lost, rates)

# Tower poses, best source first: tf (map -> <tower>/camera_optical_frame, e.g. from
# scripts/calibrate_towers), config (~watchtowers_file), cslam (/cslam_markers, ns
# watchtowers; yaw-only markers are taken as cameras looking straight down).
pose_sources: [tf, config, cslam]
map_frame: map
tower_frame_format: "{tower}/camera_optical_frame"
tf_dynamic: false           # false: only /tf_static is read (calibrations are static)
tf_refresh_period: 1.0      # s between TF look-ups of the tower poses
cslam_tower_height: 0.6     # m: optical centre height for cslam markers with z = 0
towers: []                  # extra towers to subscribe <tower>/apriltag_detector_node/detections
                            # for, besides those of ~watchtowers_file
detections_topic_format: "/{tower}/apriltag_detector_node/detections"

# Tag -> bot: empty = Duckietown convention (tag 399 + N is autobotN); otherwise a file of
# 2019 `tag:bot` lines or YAML {tag: bot}, which replaces the convention.
tag_mapping_file: ""
tag_frame: apriltag         # apriltag (library: z into the tag) | apriltag_ros
tag_mount:                  # the roof tag on the bot (base footprint: x forward, z up)
  x: 0.0
  y: 0.0
  height: 0.13              # m above the floor (DB19)
  roll_deg: 180.0           # tag z points down
  pitch_deg: 0.0
  yaw_deg: -90.0            # tag x to the bot's right: the mount 2019's "+90 deg" implies
upright: true               # bots stand on the floor: immune to AprilTag tilt flips
# Full chain, upright bots: where the tag centre is. ray_plane = where the camera ray
# through the tag (PnP translation direction) meets z = the mount's height: PnP's depth,
# the weak part for small far tags, no longer counts; the heading still comes from the
# chain. pnp = the PnP position. upright: false and yaw-only cslam towers always use pnp;
# legacy mode does not use it.
tag_position: auto          # auto | pnp | ray_plane. auto: ray_plane on towers whose pose is refined
                            # from floor tags (tower_refinement), pnp on the others. Measured
                            # (scripts/bench_localization_lab, 2 maps x 3 seeds, towers calibrated
                            # 2 cm / 1 deg off): refined ray_plane 0.2 cm tower agreement (median),
                            # refined pnp 1.4 cm; unrefined (no floor tags) pnp 5.2 cm, ray_plane 6.0 cm
ray_plane_min_angle_deg: 5.0   # rays flatter than this to the floor fall back to pnp
ray_plane_max_shift: 0.30   # m: an intersection farther than this from PnP's falls back to pnp

# Quality checks (full chain).
max_height_error: 0.10      # m: footprint this far off the floor = wrong tower pose / mount
tower_refinement:           # full chain: each tower's pose refined online from the map's floor tags
  enabled: true             # it sees (localization/tower_refinement: their averaged corners, one PnP)
  min_tags: 2               # floor tags a tower must see, each in min_samples frames
  min_samples: 5
  samples: 300              # frames per tag averaged (15-20 s; older ones fade)
  period: 0.5               # s of image time between two fits of a tower
  max_shift: 0.30           # m / deg: a fit this far from the configured pose is not used
  max_angle_deg: 15.0
  max_rms: 0.004            # normalised image units (about 2 px): a worse fit is not used
  settled_samples: 40       # frames of each tag a fit must average before the tower's estimates
                            # teach or carry an estimator offset (its first fits drift by cm)
floor_tag_period: 0.0       # s: one detection per floor tag and tower in this much image time is used
                            # (most of a lab's stream is floor tags; the rest is only counted)
floor_tag_settled_period: 0.0   # s: the same once a tower's running average of the tag is full
                            # (tower_refinement samples): the one used stands for the frames skipped,
                            # so the average spans the same image time (0: every one used). 0.2 cut
                            # the localizer's CPU per detection by a third (10 bots, settled, offline);
                            # its averages are noisier and its effect on bench_localization_lab is not
                            # measured yet (the one run was confounded with another change): off
floor_tag_weight: 1          # tower frames each floor-tag detection stands for in the refinement's averages:
                            # 1 as a detector reports every frame; the simulated lab's fast mode
                            # (demo.launch fast:=true) detects them in every 4th frame only and sets 4
floor_correction: true      # towers without a refined pose: a tower's estimate of a bot minus the misfit
                            # of the floor tags around it (weights 1 / (d^2 + 0.3^2))
floor_tolerance: 0.04       # m: a tower whose floor tags (~map_file's) are further (median) from
                            # the map's is warned about and drawn orange: its pose is off
max_tilt_deg: 45.0          # upright false only: tag poses tilted more are dropped (upright
                            # bots resolve AprilTag's two-pose ambiguity with the level tag)

# Weights: sigma^2 = (sigma_at_1m * distance)^2 + pose_error_gain * pose_error.
sigma_at_1m: 0.01
pose_error_gain: 10.0
planar_tower_sigma_factor: 3.0   # towers known only by a yaw-only cslam marker
unrefined_tower_sigma: 0.04      # m, added (in quadrature) to the estimates of a tower whose pose
                                 # is not refined from floor tags: a calibration's 2 cm and 1 deg
                                 # at 1-2 m (such a tower is biased by cm; refined ones by mm)

# Per-bot state estimator between the tower estimates and the outputs. kalman: a
# constant-velocity Kalman filter per bot that takes every tower's estimate at its image
# stamp, however late and in whatever order it arrives (a late one is inserted and the
# filter replayed), outputs in stamp order, at most one per output_period, plus
# /<veh>/simple_loc/velocity. fusion: the windowed fusion (an estimate older than the
# bot's last output gives no output).
estimator: kalman           # kalman | fusion
kalman:
  acceleration_sigma: 0.2       # m/s^2: process noise (white acceleration)
  yaw_acceleration_sigma: 6.0   # rad/s^2
  initial_speed_sigma: 0.3      # m/s: velocity uncertainty of a new track
  initial_yaw_rate_sigma: 2.0   # rad/s
  history: 0.6              # s of image time kept for late estimates (towers deliver 0.15-0.25 s late)
  gate_sigma: 5.0           # an estimate beyond this many sigmas ...
  gate_distance: 0.08       # ... and this far (m) from the prediction is an outlier
  gate_heading_deg: 45.0
  reset_after_outliers: 8   # outliers in a row restart the track (a bot carried elsewhere)
  reset_gap: 1.0            # s without a used estimate restart the track
  output_period: 0.05       # s of image time at least between two outputs of a bot
  still_window: 0.5         # s: zero-velocity hypothesis (estimator): a least-squares speed of the
  still_speed: 0.02         # used estimates of the last still_window below still_speed (m/s) ...
  still_min_estimates: 6
  still_distance: 0.005     # ... with the filter within still_distance (m) of their mean: standing,
                            # output at that mean with zero velocity (mixed in smoothly)
  distrust_sigma: 3.0       # a tower most of whose recent estimates of a bot failed the gate is
                            # used only within this many sigmas (a biased far PnP tower)
  offset_gain: 0.02         # tower offsets (estimator): a tower's steady offset from the other towers
  offset_window: 0.04       # seeing the bot within offset_window (s) is learnt by this share per
  offset_max: 0.03          # estimate, at most offset_max (m), and subtracted from its estimates;
  offset_memory: 2.0        # forgotten after offset_memory s without a used estimate of the bot
fusion:
  window: 0.06              # s: frames of different towers this close in image time are fused
  outlier_distance: 0.10    # m
  outlier_heading_deg: 30.0

# Offset calibration (2019 procedure; see the README). Offsets are kept per mode in
# ~offsets_file (empty: $ROS_HOME/city_rescue/simple_localization_offsets.yaml).
measuring_offset: false
offset_tower_id: -1         # tower number (101, 5); -1: none
offset_bot_id: 26           # bot placed in that tower's view (2019 default autobot26)
offset_match_window: 0.25   # s: cslam pose and own estimate paired when this close in time
cslam_latency: 3.0          # s: age assumed for cslam bot markers with a zero stamp
calibration_poll_period: 1.0   # s between reads of the three rosparams above
offsets_file: ""

# Outputs.
tf_child_suffix: simple_loc      # TF map -> <veh>/<suffix>
publish_tf: true
publish_markers: true            # /simple_loc: bots red arrows, towers cubes
tower_marker_period: 1.0         # s
warn_period: 10.0                # s: at most one warning per kind of dropped input
                                 # (copies of a detection on both inputs are dropped
                                 # silently, counted as "duplicate" in ~profile_stats)
profile: false                   # true: per-detection CPU/wall times via ~profile_stats
