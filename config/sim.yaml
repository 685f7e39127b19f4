# city_sim (nodes/city_sim_node): the simulated lab. Loaded as private parameters by
# launch/sim_lab.launch; the map, bots, seed and rtf come from the launch arguments.
physics_rate: 50.0        # Hz of sim time: physics steps
clock_rate: 25.0          # Hz of sim time: /clock, once per control tick (every node spins on each
                          # message: 50 Hz costs a quarter more CPU, bench_lab_profile)
control_rate: 25.0        # Hz of sim time: simulated lane controller (car_cmd) and FSM events
ground_truth_rate: 20.0   # Hz of sim time: /sim/ground_truth
marker_rate: 5.0          # Hz of sim time: /sim/markers
lane_offset: 0.165        # m from the road edge to the lane centre (physical markings)
start_time: 100.0         # s: first /clock value (0 would read as "no time yet" to rospy)
duration: 0.0             # sim s after which the node exits (0: run until shut down)
bot_side: nodes           # nodes: the real fsm/car_cmd_switch/kinematics nodes close the loop;
                          # in_process: their cores inside city_sim (~fsm_config_file,
                          # ~car_cmd_switch_file, ~kinematics_file; same topics for the lab);
                          # internal: the world's simplified FSM, no rescue interface
start_lane_following: true  # call /<veh>/fsm_node/set_state LANE_FOLLOWING once per bot
lockstep: true            # wait (wall time) for each car_cmd's wheels_cmd, and for sim_watchtowers to have
                          # processed the last ground truth (/sim/ground_truth_done), before time runs on
lockstep_timeout: 0.2     # s of wall time (a bot that misses it is not waited for until it answers again)
tower_lockstep_timeout: 5.0  # s of wall time for sim_watchtowers (a loaded machine can take seconds)
server_max_lag: 0.6       # sim s: with lockstep, time runs on only while simple_localization's newest pose of
                          # every bot it still localizes is at most this old (detections arrive 0.15-0.25 s
                          # late); 0: never wait for the server
server_bot_timeout: 1.0   # s of wall time: a bot with no newer pose that long (hidden, unseen) is not waited for
server_lockstep_timeout: 2.0  # s of wall time (a server that gives no pose that long is not waited for until it does)
driving: {'4': stop_and_go, '7': crawl}   # bot name or number -> normal | crawl (0.05 m/s) | stop_and_go
                          # (stands 8 s, drives 6 s at 0.07 m/s); others drive normally (0.19 m/s).
                          # Labs have slow and stopping bots: the demo's 4th bot stops and goes, a
                          # 7th crawls (bots not simulated are skipped); {} for all normal
wait_for_bots: 30.0       # s of wall time: /clock stands still until every bot is in LANE_FOLLOWING (0: no wait)
start_timeout: 120.0      # s of wall time: with start_param (launch/sim_lab.launch) set, /clock stands still until
                          # that ROS parameter is true (scripts/demo: its referee is up), at most this long
world:
  noise_d: 0.005            # m, std of the simulated lane pose d
  noise_phi: 0.02           # rad, std of the simulated lane pose phi
  lane_lost_distance: 0.15  # m: farther from its lane the simulated perception stops the bot
  lane_lost_heading_deg: 60.0
  in_lane_distance: 0.115   # m: truth in_lane needs the axis within half a lane width ...
  in_lane_heading_deg: 30.0 # ... and the heading within this of the lane direction
  follow_distance: 0.30     # m axis to axis: simulated vehicle detection (straight ahead or along
                            # the lane) stops the follower
  follower:                 # PI law of docs/interfaces.md section 6 (2020 gains)
    v_bar: 0.19
    k_d: -6.0
    k_theta: -5.0
    k_Id: -0.3
    d_limit: 0.2615
    integral_limit: 0.3
    curvature_feedforward: true
  intersection:
    stop_line_distance: 0.07  # m of the approach lane left when the wheel axis stops
    wait_min: 2.0             # s in INTERSECTION_COORDINATION
    wait_max: 5.0
    resend_period: 1.0        # s between repeats of an event the FSM has not answered
  motors:                   # the physical plant (kinematics.yaml is the bot's own belief)
    radius: 0.0318
    baseline: 0.1
    k: 27.0
    trim: 0.0               # > 0: right wheel faster than commanded, left slower
    lag: 0.0                # s, first-order motor time constant
  faults:
    off_road_min_push: 0.20
    off_road_max_push: 0.90
    crash_speed: 0.2
    crash_timeout: 20.0
