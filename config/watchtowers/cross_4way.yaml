# Watchtowers of the cross_4way map (maps/cross_4way.yaml, 3 x 3 tiles of 0.595 m), placed like a lab:
# posts off the road (non-road tiles, tile corners, around the map edge), optical
# centres 0.58-0.63 m high, pitched 60-80 deg down; every road tile centre is seen by
# two towers and every lane centre point by at least one (test/unit/test_watchtowers.py).
# Two-digit names, as labs other than the AMoD lab use. Format: docs/watchtowers.md.
map: cross_4way
towers:
  watchtower01:
    position: [0.59, 1.24, 0.60]
    yaw_deg: -70.0
    pitch_deg: 68.0
    roll_deg: 0.0
  watchtower02:
    position: [0.54, 0.54, 0.62]
    yaw_deg: 35.0
    pitch_deg: 68.0
    roll_deg: 0.0
  watchtower03:
    position: [1.68, 0.59, 0.59]
    yaw_deg: 170.0
    pitch_deg: 68.0
    roll_deg: 0.0
  watchtower04:
    position: [0.54, 1.68, 0.61]
    yaw_deg: -75.0
    pitch_deg: 68.0
    roll_deg: 0.0
