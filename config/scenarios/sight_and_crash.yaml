# Seeded scenarios of the two classes beyond 2019 (scripts/scenarios --config this file):
# OUT_OF_SIGHT (hide: detection delay, no rescue, normal again once seen) and CRASHED (crash
# pairs rescued one at a time; three pairs per run of six bots). Format: default.yaml.
defaults:
  map: maps/ethz_amod_lab_k31.yaml
  bots: 6
  rtf: 0.0
  duration: 300.0
  seed: 1601
  repeat: 7
runs:
  - name: crash_pairs           # 3 crash pairs at once: 21 pairs over 7 seeds
    faults:
      - {at: 5, kind: crash, give_up_s: 120}
      - {at: 5, kind: crash, give_up_s: 120}
      - {at: 5, kind: crash, give_up_s: 120}
  - name: hidden                # OUT_OF_SIGHT detection delay; 2 healthy bots count false alarms
    bots: 3
    repeat: 4
    faults:
      - {at: 5, kind: hide}
