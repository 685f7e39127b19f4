# Every fault kind once per run, short runs, for a sweep across many maps (a benchmark run by
# hand, not a test):
#   nice -n 10 ./scripts/scenarios --config config/scenarios/public_maps.yaml \
#       --maps '../shared/duckietown-world-maps/*.yaml' --jobs 2 --out reports/public_maps.json
# A map gets as many of the 3 bots as it holds; faults it cannot have (no intersection, no
# curve, no ground off the road, one bot only, no bot that can still reach the situation along
# its lanes) are reported not applicable with the reason.
# Each fault is placed by its deadline (the duration minus SCORED_WITHIN_S of sim.fault_script:
# freeze by 75 s, hold and crash by 90 s, hide by 100 s, the others by 105 s), the most urgent
# first. 150 s: from placement to score the 7 faults need about 230 bot-seconds on 3 bots (a
# freeze 55 s, a hold 45 s, a hidden bot 41 s, a crash 2 x 22 s), more where a frozen bot blocks
# the crossing for the others; at 100 s the freeze had to be placed by 25 s and the hold and the
# crash by 40 s, and at 120 s the last short faults still found every bot busy on 4way.
defaults:
  bots: 3
  rtf: 0.0
  duration: 150.0     # sim s at most (a run ends earlier once every fault is scored)
  seed: 1
  repeat: 2
runs:
  - name: all_faults
    faults:               # give_up_s past every deadline: the deadline decides
      - {at: 0, kind: crash, give_up_s: 150}
      - {at: 0, kind: hold_at_stop_line, give_up_s: 150}
      - {at: 0, kind: off_road, give_up_s: 150}
      - {at: 0, kind: turn_around, give_up_s: 150}
      - {at: 0, kind: stall, give_up_s: 150}
      - {at: 0, kind: freeze_in_intersection, give_up_s: 150}
      - {at: 20, kind: hide, give_up_s: 150}
