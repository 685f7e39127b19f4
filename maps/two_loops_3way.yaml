# Test map: two small loops sharing a middle column of two 3-way tiles (3 x 3 tiles),
# with a row of non-road tiles (asphalt, floor, grass) along the north edge.
tiles:
- [asphalt,      floor,        grass]
- [curve_left/W, 3way_right/E, curve_left/N]
- [curve_left/S, 3way_left/E,  curve_left/E]
tile_size: 0.585
objects:
  tag301:
    kind: floor_tag
    pose:
      ~SE2Transform:
        p: [0.2925, 1.4625]
        theta_deg: 270
    tag:
      ~TagInstance:
        family: 36h11
        size: 0.08
        tag_id: 301
