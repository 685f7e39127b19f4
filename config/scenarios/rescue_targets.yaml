# The runs of scripts/bench_rescue (--plan all) in the full ROS lab, to check that the in-process
# benchmark and the lab agree: every run plays every distress class once (off-road on a straight
# and on a curve, wrong heading, a stall, a bot held at its stop line = STUCK_AT_INTERSECTION, one
# frozen in an intersection turn = STUCK_IN_INTERSECTION, a crash pair). Use it on maps the rescue
# was not tuned on, the same seeds as the bench, e.g.
#   scripts/scenarios --config config/scenarios/rescue_targets.yaml --mode faithful_2019,closed_loop \
#     --maps ../shared/duckietown-world-maps/udem1.yaml ../shared/duckietown-world-maps/TTIC_ripltown.yaml
# (maps without config/watchtowers/<map>.yaml get a generated tower layout). Format: default.yaml.
defaults:
  bots: 5
  rtf: 0.0
  duration: 400.0
  seed: 2001
  repeat: 2
runs:
  - name: every_class
    map: maps/ethz_amod_lab_k31.yaml
    faults:
      - {at: 3, kind: off_road, tile: straight}
      - {at: 3, kind: off_road, tile: curve}
      - {at: 3, kind: turn_around, tile: straight}
      - {at: 3, kind: stall, tile: any}
      - {at: 3, kind: hold_at_stop_line}
      - {at: 3, kind: freeze_in_intersection, force_state: LANE_FOLLOWING}
      - {at: 3, kind: crash}
