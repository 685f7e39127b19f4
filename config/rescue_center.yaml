# rescue_center_node (/rescue/rescue_center). Defaults reproduce the 2019 rescue centre,
# except distress/stuck_rule (2019's rescued slow bots of a real lab; "2019" restores it).
# map_file is set by launch/rescue_server.launch (default: the AMoD lab map).

# Bots classified and rescued: "all" or a list of bot numbers or vehicle names. 2019 watched no bot until
# `rosparam set /rescue/rescue_center/add_duckiebot N`; remove_duckiebot N stops watching.
monitored: []
add_duckiebot: -1
remove_duckiebot: -1

distress:
  stuck_time: 10.0              # s without moving before STUCK_GENERAL / STUCK_IN_INTERSECTION
  intersection_wait_time: 30.0  # s allowed stationary in INTERSECTION_COORDINATION / _CONTROL
  max_heading_error_deg: 70.0   # WRONG_HEADING on straights (2019 code: 70; report text: 90)
  movement_threshold: 0.5       # m; 2019 launch dist_thres 0.5, compared against metres
  stuck_rule: motion            # motion (slow and stop-and-go bots are not stuck) | 2019
  motion_threshold: 0.04        # m (motion): averaged position this far from where it last moved = moving
  motion_smoothing: 1.0         # s (motion): position averaging window
  out_of_sight_time: 5.0        # s without a new pose (any tower, cslam) before OUT_OF_SIGHT;
                                # above cslam's 5 s refresh, so a cslam-only bot is not lost
  map_edge_margin: 0.15         # m: an OUT_OF_SIGHT bot last seen this close to the edge left the map
  crash_margin: 0.05            # m: footprints closer than this touch (queued bots keep ~0.12 m)
  crash_release_margin: 0.03    # m: a contact under way ends only beyond crash_margin + this
                                # (poses are a cm noisy; queued bots still keep clear of 0.08 m)
  crash_contact_time: 1.0       # s of touching before both bots are CRASHED
  crash_swap_after: 8.0         # s: a crash pair's first rescue that has not moved or widened the gap to
                                # the partner by crash_swap_progress is held, the partner rescued first; 0: never
  crash_swap_progress: 0.04     # m (a wriggle against the map edge moved ~0 net in 60 s)
  queue_gap: 0.25               # m (motion): a bot whose nose is this close behind another waits in a queue, not stuck
  rescue_spacing: 0.36          # m between footprints (two body lengths): a bot in distress this close to a
                                # bot in rescue is held stopped until that rescue is over; 0: no hold (2019)
  rescue_wait_max: 10.0         # s: a rescue nearby running longer holds no one and makes no one yield
                                # (the held or yielding bot may block it)
  yield_reach: 0.35             # m of lane ahead of a lane follower: a bot in rescue its footprint would come
                                # within yield_margin of there holds it stopped (it yields) until clear; 0: never
  yield_margin: 0.08            # m (pose error 2-3 cm, the rescued bot's motion in a pose's 0.25 s delay)
  yield_release_margin: 0.04    # m more before the yielding bot is released (no stop-and-go on pose noise)

out_of_sight_action: stop       # stop: recovery_mode, zero commands, remote e-stop | alert: report only
remote_estop: true              # publish /<veh>/toggleEmergencyStop (True stop, False release)

tag_database: ""                # set by rescue_server.launch (tag_database:=FILE): vehicle names
                                # of the bot numbers; empty: number N is autobotNN
input:                          # malformed input is dropped with a warning naming topic and reason
  max_pose_age: 5.0             # s: older /simple_loc_bots stamps (centre's clock) are dropped; < stuck_time
  max_pose_future: 1.0          # s: stamps further in the future are dropped
  cslam_max_age: 10.0           # s: the same for /cslam_markers bot markers (seconds old by design)
  cslam_latency: 3.0            # s: age assumed for a cslam marker with a zero stamp
  map_margin: 0.3               # m: poses further outside the map are dropped
  warn_period: 5.0              # s: at most one warning per topic and reason

cslam_fallback_after: 2.0       # s without a /simple_loc_bots pose before /cslam_markers is used
spawn_agents: true              # start and supervise one rescue agent per monitored bot
agent_mode: in_process          # in_process: all agents in this process (same topics and parameters);
                                # processes: one rescue_agent_node each (2019)
agent_restart_delay: 1.0        # s between noticing a dead agent and restarting it; doubled
agent_max_restart_delay: 30.0   # after each short-lived agent, up to this (crash loops back off)
agent_stable_after: 10.0        # s an agent must live for the delay to start again from 1 s
agent_output: log               # log | screen (agent console output)
supervision_rate: 4.0           # Hz: agent supervision, add/remove/trigger params
status_rate: 2.0                # Hz: /rescue/status refresh (also published on every change)
