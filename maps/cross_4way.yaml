# Test map: one 4-way intersection with four straight arms ending at the map edge
# (3 x 3 tiles, TTIC tile size), grass and a calibration tile in the corners.
tiles:
- [grass,    straight/N, grass]
- [straight, 4way/N,     straight/W]
- [grass,    straight/S, calibration_tile]
tile_size: 0.595
