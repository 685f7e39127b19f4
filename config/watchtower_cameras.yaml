# Watchtower cameras (issue 7): the simulated tower cameras (nodes/watchtower_sim_node),
# the server-side AprilTag processor (nodes/apriltag_processor_node) and the tower
# calibration from ground tags (scripts/calibrate_towers). launch/watchtower_cameras.launch
# loads this file into each node's private namespace; each node reads its own section.
# Tower poses and intrinsics: config/watchtowers/<map>.yaml (~watchtowers_file).
sim:
  fps: 10.0                 # frames per second per tower (real towers: ~17 with tags)
  static_fps: 1.0           # ... while it sees no bot (0: none); enough for calibrate_towers
  resolution: [640, 480]    # [1296, 972] possible; K scales with the size ratio
  encoding: jpeg            # jpeg or png
  jpeg_quality: 90
  noise_sigma: 2.0          # grey levels of Gaussian sensor noise
  seed: 0
processor:
  rectify: corners          # corners: undistort tag corners; image: remap the whole image
  tag_size: 0.065           # m, black-square edge of every tag (docs/watchtowers.md)
  tag_sizes: {}             # {tag_id: edge m} exceptions
  detector:                 # python3-apriltag options (decimate 2.0 suits 1296 x 972)
    family: tag36h11
    threads: 1
    decimate: 1.0
    blur: 0.0
    refine_edges: true
    max_hamming: 1
calibration:
  frames: 10                # images per tower whose ground-tag corners are averaged
  timeout: 30.0             # s: towers without enough frames by then use what they have
  min_tags: 2               # fewer ground tags seen: the tower is not calibrated
