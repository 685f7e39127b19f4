# Watchtowers of the two_loops_3way map (maps/two_loops_3way.yaml, 3 x 3 tiles of 0.585 m), placed like a lab:
# posts off the road (non-road tiles, tile corners, around the map edge), optical
# centres 0.58-0.63 m high, pitched 60-80 deg down; every road tile centre is seen by
# two towers and every lane centre point by at least one (test/unit/test_watchtowers.py).
# Two-digit names, as labs other than the AMoD lab use. Format: docs/watchtowers.md.
map: two_loops_3way
towers:
  watchtower01:
    position: [0.87, -0.05, 0.60]
    yaw_deg: 90.0
    pitch_deg: 64.0
    roll_deg: 0.0
  watchtower02:
    position: [0.92, 1.21, 0.62]
    yaw_deg: -95.0
    pitch_deg: 66.0
    roll_deg: 0.0
  watchtower03:
    position: [0.43, -0.10, 0.59]
    yaw_deg: 70.0
    pitch_deg: 68.0
    roll_deg: 0.0
  watchtower04:
    position: [1.12, 1.50, 0.61]
    yaw_deg: -105.0
    pitch_deg: 68.0
    roll_deg: 0.0
