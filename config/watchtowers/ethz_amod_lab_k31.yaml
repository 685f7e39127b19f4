# Watchtowers of the ETH AMoD lab (ethz_amod_lab_k31, 6 x 6 tiles of 0.585 m).
# Placed like the real lab: posts on asphalt tiles, at tile corners and around the
# map edge; optical centres 0.58-0.63 m above the floor, pitched 62-68 deg down.
# Each sees 3 to 5.5 tiles (bot-tag plane, 40 px image margin); a bot tag (0.13 m)
# on every road tile centre is seen by 2-3 towers, on every lane centre point by at
# least one (test/unit/test_watchtowers.py checks it).
# position = optical centre in the map frame (docs/maps.md), m; yaw_deg = horizontal
# viewing direction, CCW from +x; pitch_deg = below horizontal.
# Format: docs/watchtowers.md; loader: city_rescue.common.watchtowers.load_watchtowers.
map: ethz_amod_lab_k31
camera:   # 640 x 480 calibration of a lab watchtower (docs/watchtowers.md)
  width: 640
  height: 480
  K: [339.45, 0.0, 313.12, 0.0, 338.12, 232.28, 0.0, 0.0, 1.0]
  D: [-0.2862, 0.0602, 0.00135, 0.00195, 0.0]
towers:
  watchtower101:
    position: [0.05, 2.93, 0.61]
    yaw_deg: -30.0
    pitch_deg: 62.0
    roll_deg: 0.0
  watchtower102:
    position: [0.69, 3.70, 0.60]
    yaw_deg: -70.0
    pitch_deg: 64.0
    roll_deg: 0.0
  watchtower103:
    position: [1.12, 2.72, 0.62]
    yaw_deg: -25.0
    pitch_deg: 62.0
    roll_deg: 0.0
  watchtower104:
    position: [1.17, 2.33, 0.59]
    yaw_deg: 65.0
    pitch_deg: 62.0
    roll_deg: 0.0
  watchtower105:
    position: [2.04, 2.87, 0.61]
    yaw_deg: 45.0
    pitch_deg: 68.0
    roll_deg: 0.0
  watchtower106:
    position: [3.51, 2.24, 0.60]
    yaw_deg: 180.0
    pitch_deg: 62.0
    roll_deg: 0.0
  watchtower107:
    position: [2.68, 2.29, 0.62]
    yaw_deg: 5.0
    pitch_deg: 68.0
    roll_deg: 0.0
  watchtower108:
    position: [0.68, 2.19, 0.60]
    yaw_deg: 20.0
    pitch_deg: 68.0
    roll_deg: 0.0
  watchtower109:
    position: [0.05, 1.71, 0.63]
    yaw_deg: 30.0
    pitch_deg: 62.0
    roll_deg: 0.0
  watchtower110:
    position: [-0.15, 1.12, 0.58]
    yaw_deg: 45.0
    pitch_deg: 68.0
    roll_deg: 0.0
  watchtower111:
    position: [0.88, 0.97, 0.61]
    yaw_deg: 5.0
    pitch_deg: 68.0
    roll_deg: 0.0
  watchtower112:
    position: [1.12, 0.68, 0.60]
    yaw_deg: 65.0
    pitch_deg: 68.0
    roll_deg: 0.0
  watchtower113:
    position: [2.53, 1.12, 0.62]
    yaw_deg: -10.0
    pitch_deg: 62.0
    roll_deg: 0.0
  watchtower114:
    position: [2.83, 0.92, 0.59]
    yaw_deg: 95.0
    pitch_deg: 68.0
    roll_deg: 0.0
  watchtower115:
    position: [1.85, 0.83, 0.61]
    yaw_deg: 25.0
    pitch_deg: 68.0
    roll_deg: 0.0
  watchtower116:
    position: [1.71, 0.00, 0.60]
    yaw_deg: 55.0
    pitch_deg: 68.0
    roll_deg: 0.0
  watchtower117:
    position: [2.83, -0.10, 0.62]
    yaw_deg: 110.0
    pitch_deg: 68.0
    roll_deg: 0.0
