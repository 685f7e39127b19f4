# Topics of a lab that scripts/record writes to a bag and scripts/replay plays back.
# Each entry is a regular expression matched against the whole topic name.
# Server inputs are played into a fresh server by scripts/replay; its decisions are
# compared with the recorded ones; context is recorded for people reading the bag.

# Watchtower and cslam inputs of simple_localization (played with --stage full).
lab_inputs:
  - /poses_acquisition/poses
  - /watchtower[0-9]+/apriltag_detector_node/detections
  - /cslam_markers
  - /tf_static

# Bot inputs of the rescue centre (always played).
bot_inputs:
  - /[A-Za-z][A-Za-z0-9_]*/fsm_mode

# simple_localization -> rescue centre (played instead of lab_inputs with --stage center).
poses:
  - /simple_loc_bots

# What the server decides (see city_rescue/decision_log.py).
decisions:
  - /[A-Za-z][A-Za-z0-9_]*/recovery_mode
  - /[A-Za-z][A-Za-z0-9_]*/distress_classification
  - /[A-Za-z][A-Za-z0-9_]*/lane_recovery_node/car_cmd
  - /rescue/rescue_agents/[A-Za-z][A-Za-z0-9_]*/rescueDone
  - /rescue/rescue_agents/[A-Za-z][A-Za-z0-9_]*/rescueStopped

# Neither played nor compared.
context:
  - /rescue/status
  - /[A-Za-z][A-Za-z0-9_]*/simple_loc/pose2d
