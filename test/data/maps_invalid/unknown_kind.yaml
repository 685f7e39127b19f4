tiles:
- [straight/E, roundabout/N]
tile_size: 0.585
