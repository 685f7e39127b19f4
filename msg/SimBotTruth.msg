# Ground truth of one simulated bot (what the rescue is judged against).
string veh
int32 bot_number
float64 x                # map frame, m (wheel-axis centre)
float64 y
float64 theta            # rad, CCW from +x
float64 v                # m/s
float64 omega            # rad/s
int32 tile_i             # -1 when off the map
int32 tile_j
string tile_kind
bool on_road
float64 lane_error       # m, distance to the nearest lane centre line of the right driving direction
bool in_lane             # on a lane of the right direction, heading within 30 deg
bool in_collision
string fsm_state
string fault             # active fault kind, empty when none
time fault_since
