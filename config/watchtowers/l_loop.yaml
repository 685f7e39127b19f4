# Watchtowers of the l_loop map (maps/l_loop.yaml, 3 x 3 tiles of 0.585 m), placed like a lab:
# posts off the road (non-road tiles, tile corners, around the map edge), optical
# centres 0.58-0.63 m high, pitched 60-80 deg down; every road tile centre is seen by
# two towers and every lane centre point by at least one (test/unit/test_watchtowers.py).
# Two-digit names, as labs other than the AMoD lab use. Format: docs/watchtowers.md.
map: l_loop
towers:
  watchtower01:
    position: [1.41, 1.21, 0.60]
    yaw_deg: -155.0
    pitch_deg: 68.0
    roll_deg: 0.0
  watchtower02:
    position: [0.73, -0.05, 0.62]
    yaw_deg: 80.0
    pitch_deg: 66.0
    roll_deg: 0.0
  watchtower03:
    position: [0.58, 1.75, 0.59]
    yaw_deg: -110.0
    pitch_deg: 68.0
    roll_deg: 0.0
  watchtower04:
    position: [1.12, 0.05, 0.61]
    yaw_deg: 110.0
    pitch_deg: 68.0
    roll_deg: 0.0
  watchtower05:
    position: [0.00, 1.16, 0.63]
    yaw_deg: 40.0
    pitch_deg: 68.0
    roll_deg: 0.0
