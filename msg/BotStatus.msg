# The rescue centre's record of one bot: what its rescue agent acts on and
# what monitors (rviz, scripts/rescue_status) show. Replaces the 2019 AutobotInfoMsg.
int8 NORMAL_OPERATION=0
int8 OUT_OF_LANE=1
int8 WRONG_HEADING=2
int8 STUCK_AT_INTERSECTION=3
int8 STUCK_IN_INTERSECTION=4
int8 STUCK_GENERAL=5
int8 DEBUG=6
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
