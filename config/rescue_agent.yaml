# rescue_agent_node (/rescue/rescue_agents/<veh>, e.g. autobot26). rescue/mode selects the loop:
# faithful_2019 reproduces 2019 (Table I); closed_loop plans a path onto the lane and sends a
# command every tick from the latency-compensated pose (README "Rescue agent").
# bot_number, distressed_veh and map_file come from the launch file or the rescue centre.
# Manual rescue: rosparam set /rescue/rescue_agents/<veh>/trigger_rescue true
# (default false: the rescue centre creates it for every bot it sees; cleared after a rescue).
tick_rate: 20.0                 # Hz of the loop's clock checks; closed_loop: commands per s

rescue:
  mode: closed_loop             # closed_loop | faithful_2019 (the 2019 loop); README "Rescue agent"
  no_pose_fallback: reverse     # faithful_2019 without a desired pose: reverse (2019) | nearest_lane
  command_time: 0.3             # s each command is held
  stop_time: 1.0                # s stopped between commands
  commands_per_check: 3         # commands before checking readiness for lane following
  position_tolerance_tiles: 0.25   # ready within a quarter tile (0.14625 m at 0.585 m tiles)
  heading_tolerance_deg: 30.0   # and within 30 deg of the lane heading
  initial_stop_time: 0.0        # s held stopped before the first command (2019 demo mode: 3)
  pose_timeout: 0.4             # s without a new pose: stop the bot until poses return (stop
                                # budget 0.5 s: timeout + one tick, README "Stop budgets")
  max_pose_age: 1.0             # s from a pose's image time: an older pose also stops it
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

closed_loop:                    # rescue/mode closed_loop (city_rescue.rescue.closed_loop)
  ready_distance: 0.05          # m from the lane centre for the hand-over to lane following ...
  ready_heading_deg: 15.0       # ... and this close to the lane direction, on a straight or curve
  lookahead: 0.12               # m, pure-pursuit carrot distance along the path
  approach_speed: 0.25          # m/s toward the lane
  lane_speed: 0.2               # m/s along the lane
  slow_speed: 0.08              # m/s within slow_near_bot of a bot on the side it drives toward, or slow_near_edge of the edge
  slow_near_bot: 0.45           # m between wheel axes
  slow_near_edge: 0.2           # m
  clearance: 0.26               # m between wheel axes: closer to another bot and no path, drive straight
                                # away from it at slow_speed (instead of standing until max_rescue_time)
  turn_in_place_deg: 45.0       # carrot farther off the driving direction: turn in place first
  turn_gain: 4.0                # rad/s per rad when turning in place ...
  max_turn_rate: 4.0            # ... at most
  max_merge: 0.35               # m along the lane past the nearest lane point where the path joins
  lane_leg: 0.6                 # m of lane in the path after the join
  min_lane_ahead: 0.25          # m of lane needed before an intersection, else join behind
  exit_reach: 0.6               # m: in an intersection, head for a lane point ahead this close (finish
                                # the crossing) before any other lane point
  replan_distance: 0.10         # m off the path: plan again
  replan_period: 2.0            # s: plan again anyway (other bots move)
  retry_period: 0.5             # s between attempts while no path exists (bot stopped)
  pose_timeout: 0.4             # s without a new pose: stop (stop budget 0.5 s: timeout + one tick)
  max_pose_age: 1.0             # s from a pose's image time: older stops the bot (prediction horizon)
  nominal_pose_age: 0.3         # s; older poses slow the bot down by nominal / age
  guard_horizon: 0.3            # s of each command's motion checked against the footprints around:
  guard_margin: 0.10            # m; a motion that brings the footprint this close to another's and
                                # narrows the gap becomes a slow straight move away (or a stop). The
                                # simulator's contact is 0.04 m, each tower pose 2-3 cm off: with 0.06,
                                # 6 rescue-caused contacts on crash plans (seeds 2001-2004), 0.10: 1
  wriggle_margin: 0.06          # m kept instead when every motion with guard_margin is blocked (a crash
                                # partner pinned against the map edge): the command slowed to ...
  wriggle_turn_rate: 1.0        # ... slow_speed and this many rad/s, else the slow motion that narrows least
  planner:                      # grid A* (city_rescue.rescue.path_planner)
    cell: 0.04                  # m
    edge_forbidden: 0.14        # m from the map edge: no path
    edge_costly: 0.22           # m: costlier up to here
    bot_forbidden: 0.32         # m between wheel axes: no path (footprints touch from 0.28 m);
                                # a bot that starts closer may only move away
    bot_costly: 0.40            # m: costlier up to here
    costly_factor: 4.0
    off_road_factor: 2.0        # non-road tiles cost this much more per metre
    start_free_radius: 0.10     # m around the start never forbidden by the edge or coverage
    hole_reach: 0.6             # m: a start the coverage model misses may leave that hole (the way to its
                                # nearest covered cell) from this close at most
