# Test map: an L-shaped one-lane-pair loop (3 x 3 tiles). Seven curves, one of them
# the concave right turn (1,1); a bare `straight` (= straight/E); grass in the NE corner.
tiles:
- [curve_left/W, curve_left/N,  grass]
- [straight/S,   curve_right/W, curve_left/N]
- [curve_left/S, straight,      curve_left/E]
tile_size: 0.585
