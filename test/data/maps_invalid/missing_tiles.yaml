tile_size: 0.585
objects: {}
