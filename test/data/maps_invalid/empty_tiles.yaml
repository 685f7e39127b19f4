tiles: []
tile_size: 0.585
