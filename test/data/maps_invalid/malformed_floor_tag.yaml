tiles:
- [straight/E]
tile_size: 0.585
objects:
  tag5:
    kind: floor_tag
    pose: {p: [1, 2]}
