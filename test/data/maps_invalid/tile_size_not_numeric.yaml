tiles:
- [straight/E, straight/E]
tile_size: large
