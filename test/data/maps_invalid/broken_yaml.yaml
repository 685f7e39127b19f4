tiles: [[straight/E, straight/E]
tile_size: 0.585
