# Every fault kind once per run, short runs, for a sweep across many maps (a benchmark run by
# hand, not a test):
#   nice -n 10 ./scripts/scenarios --config config/scenarios/public_maps.yaml \
#       --maps '../shared/duckietown-world-maps/*.yaml' --jobs 2 --out reports/public_maps.json
# A map gets as many of the 3 bots as it holds; faults it cannot have (no intersection, no
# curve, no ground off the road, one bot only) are reported not applicable with the reason.
defaults:
  bots: 3
  rtf: 0.0
  duration: 100.0     # sim s at most (a run ends earlier once every fault is scored)
  seed: 1
  repeat: 2
runs:
  - name: all_faults
    faults:
      - {at: 0, kind: crash, give_up_s: 50}
      - {at: 0, kind: hold_at_stop_line, give_up_s: 50}
      - {at: 0, kind: off_road, give_up_s: 50}
      - {at: 0, kind: turn_around, give_up_s: 50}
      - {at: 0, kind: stall, give_up_s: 50}
      - {at: 0, kind: freeze_in_intersection, give_up_s: 50}
      - {at: 20, kind: hide, give_up_s: 50}
