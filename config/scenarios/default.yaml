# Seeded rescue scenarios for scripts/scenarios (headless, city_sim as fast as the CPU allows).
# Each run starts the whole lab (launch/demo.launch) once per seed and injects its faults
# when a bot is in the situation a fault needs (city_rescue.sim.fault_script):
#   at: earliest sim s after the start; kind: off_road | turn_around | stall |
#   freeze_in_intersection | hold_at_stop_line | crash | hide; tile: any | straight | curve |
#   intersection; optional bot, other_bot, give_up_s, force_state (FSM state set once the
#   fault is in effect), deadline (sim s after the start after which it is no longer placed).
# A run ends when every fault is scored (success = back in LANE_FOLLOWING in its lane for
# 10 s, driving on) or at `duration`. Healthy bots of a run count the false alarms.
# `repeat: N` runs seeds seed .. seed+N-1; `scripts/scenarios --repeat N` overrides it for all runs.
defaults:
  map: maps/ethz_amod_lab_k31.yaml
  bots: 3
  rtf: 0.0            # as fast as possible
  duration: 240.0     # sim s at most
  seed: 1
  repeat: 4
runs:
  - name: straights             # OUT_OF_LANE, WRONG_HEADING and STUCK_GENERAL on straights
    faults:
      - {at: 5, kind: off_road, tile: straight}
      - {at: 5, kind: turn_around, tile: straight}
      - {at: 5, kind: stall, tile: straight}
  - name: curves                # OUT_OF_LANE and STUCK_GENERAL on curves; one healthy bot
    seed: 101
    faults:
      - {at: 5, kind: off_road, tile: curve}
      - {at: 5, kind: stall, tile: curve}
  - name: intersections         # STUCK_AT_INTERSECTION and STUCK_IN_INTERSECTION
    seed: 201
    faults:
      - {at: 5, kind: hold_at_stop_line}
      - {at: 5, kind: freeze_in_intersection, force_state: LANE_FOLLOWING}
  - name: crash                 # two bots driven into each other
    seed: 301
    faults:
      - {at: 5, kind: crash}
