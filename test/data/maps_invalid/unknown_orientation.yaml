tiles:
- [straight/E, curve_left/Q]
tile_size: 0.585
