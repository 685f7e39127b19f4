# The rescue centre's record of one bot: what its rescue agent acts on and
# what monitors (rviz, scripts/rescue_status) show. Replaces the 2019 AutobotInfoMsg.
int8 NORMAL_OPERATION=0
int8 OUT_OF_LANE=1
int8 WRONG_HEADING=2
int8 STUCK_AT_INTERSECTION=3
int8 STUCK_IN_INTERSECTION=4
int8 STUCK_GENERAL=5
int8 DEBUG=6
int8 OUT_OF_SIGHT=7      # localized once, then no new pose for out_of_sight_time (not 2019)
int8 CRASHED=8           # footprint touching another bot's (not 2019)
Header header            # stamp: image time of the pose below
string veh               # e.g. autobot26
int32 bot_number
bool monitored
string fsm_state
bool pose_valid          # false until a first pose arrived
float64 x                # map frame, m
float64 y
float64 heading_deg      # (-180, 180]
bool on_road
int8 distress_class      # one of the constants above
string distress_name
bool in_rescue
time last_moved          # last time the bot moved more than the movement threshold
time rescue_since        # zero unless in_rescue
string agent_state       # its rescue agent: "" (none), running, starting, restarting in N s, start failed: ...
uint32 agent_starts      # agent processes started for this bot (restarts + 1)
time last_seen           # ROS time the latest pose arrived (OUT_OF_SIGHT: unseen since)
bool left_map            # OUT_OF_SIGHT with the last pose at or over the map edge
bool held                # kept stopped in LANE_RECOVERY without a rescue of its own
bool rescue_failed       # held after a rescue that did not succeed
string crash_partner     # CRASHED: the other bot of the pair, e.g. autobot27
