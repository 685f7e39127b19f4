# rescue_agent_node (/rescue/rescue_agents/rescue_agent_N). Defaults reproduce 2019 (Table I).
# bot_number, distressed_veh and map_file come from the launch file or the rescue centre.
# Manual rescue: rosparam set /rescue/rescue_agents/rescue_agent_N/trigger_rescue true
# (default false: the rescue centre creates it for every bot it sees; cleared after a rescue).
tick_rate: 20.0                 # Hz of the loop's clock checks (2019 loop ran at 4 Hz, sleeping)

rescue:
  command_time: 0.3             # s each command is held
  stop_time: 1.0                # s stopped between commands
  commands_per_check: 3         # commands before checking readiness for lane following
  position_tolerance_tiles: 0.25   # ready within a quarter tile (0.14625 m at 0.585 m tiles)
  heading_tolerance_deg: 30.0   # and within 30 deg of the lane heading
  initial_stop_time: 0.0        # s held stopped before the first command (2019 demo mode: 3)
  pose_timeout: 1.0             # s; an older pose stops the bot until poses return
  max_rescue_time: 60.0         # s; then stop the bot and report rescueStopped (failure)
  everything_ok: false          # debug (2019 everythingOK): always ready for lane following

controller:                     # PI stuck controller, report Table I
  v_ref: 0.3                    # m/s, always backwards (report: -0.3)
  c1: -5.0
  c2: 1.0
  k_p: 6.0
  k_i: 0.1
  dt: 0.3                       # s, integration step = command hold
  distance_sign: coordinate_sum # 2019 rule; signed_lateral = left/right of the lane line
