# Watchtowers of the localization rostests: one tower pitched 70 deg with known extrinsics
# (two-digit name on purpose) and one three-digit tower elsewhere.
map: ethz_amod_lab_k31
towers:
  watchtower05:
    position: [1.0, 0.5, 0.6]
    yaw_deg: 90.0
    pitch_deg: 70.0
    roll_deg: 0.0
  watchtower101:
    position: [3.0, 3.0, 0.62]
    yaw_deg: -135.0
    pitch_deg: 66.0
