# Both rescue modes side by side (scripts/scenarios --config config/scenarios/rescue_modes.yaml
# --mode faithful_2019,closed_loop): off-road bots on straights and curves, a wrong heading
# and a stall on each of the project's maps, seeds nobody tuned to (see config/scenarios/default.yaml
# for the fields). Add maps with `map:` per run; a map without config/watchtowers/<map>.yaml
# gets a generated tower layout. Real time (rtf 1): as fast as possible, a loaded machine's
# localization falls seconds behind the simulator and both modes wait for poses.
defaults:
  bots: 3
  rtf: 1.0
  duration: 120.0
  seed: 501
  repeat: 1
runs:
  - name: lab
    map: maps/ethz_amod_lab_k31.yaml
    faults:
      - {at: 5, kind: off_road, tile: straight}
      - {at: 5, kind: off_road, tile: curve}
      - {at: 5, kind: turn_around, tile: straight}
  - name: l_loop
    map: maps/l_loop.yaml
    faults:
      - {at: 5, kind: off_road, tile: straight}
      - {at: 5, kind: off_road, tile: curve}
      - {at: 5, kind: turn_around, tile: straight}
  - name: two_loops_3way
    map: maps/two_loops_3way.yaml
    faults:
      - {at: 5, kind: off_road, tile: curve}
      - {at: 5, kind: off_road, tile: any}
      - {at: 5, kind: stall, tile: curve}
