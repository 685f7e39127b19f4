"""Every topic and service name of City Rescue, in one place: nodes, the simulator, tools,
tests and replay name a topic through this module, never by a literal.

Names relative to a bot's namespace (what the Duckiebot-side configs list, e.g.
config/bridge.yaml) are the *_RELATIVE constants; the functions give the absolute name of
one bot (`veh` = its hostname, 'autobot05') or one tower ('watchtower05').
"""

# Lab server
SIMPLE_LOC_BOTS = "/simple_loc_bots"          # Float64MultiArray [bot, x, y, heading_deg, secs, nsecs] (2019)
SIMPLE_LOC_BOTS_BATCH = "/simple_loc_bots_batch"   # SimpleLocBotsBatch: the same rows, one message per frame
RESCUE_STATUS = "/rescue/status"              # BotStatusArray
TAG_DETECTIONS = "/poses_acquisition/poses"   # AprilTagExtended, one per tag
CSLAM_MARKERS = "/cslam_markers"              # MarkerArray of cslam's towers and bots
RESCUE_CENTER_NS = "/rescue/rescue_center"
RESCUE_AGENTS_NS = "/rescue/rescue_agents"
CLOCK = "/clock"
DIAGNOSTICS = "/diagnostics"                 # DiagnosticArray: per-input drop rates of each node
LOCALIZATION_MARKERS = "/simple_loc"         # Marker: simple_localization's bots and towers

# Simulator
SIM_GROUND_TRUTH = "/sim/ground_truth"
SIM_GROUND_TRUTH_DONE = "/sim/ground_truth_done"  # sim_watchtowers: truth processed (city_sim waits)
SIM_MARKERS = "/sim/markers"
SIM_INJECT_FAULT = "/sim/inject_fault"        # service

# rviz view (rescue_viz)
VIZ_MAP = "/rescue/viz/map"
VIZ_WATCHTOWERS = "/rescue/viz/watchtowers"
VIZ_WATCHTOWER_VIEWS = "/rescue/viz/watchtower_views"
VIZ_BOTS = "/rescue/viz/bots"
VIZ_RESCUES = "/rescue/viz/rescues"

# Relative to a bot's namespace
RECOVERY_CAR_CMD_RELATIVE = "lane_recovery_node/car_cmd"
LANE_CONTROLLER_CAR_CMD_RELATIVE = "lane_controller_node/car_cmd"
RECOVERY_MODE_RELATIVE = "recovery_mode"
FSM_MODE_RELATIVE = "fsm_mode"
DISTRESS_CLASSIFICATION_RELATIVE = "distress_classification"


def recovery_car_cmd(veh):
    """The rescue agent's commands to a bot (car_cmd_switch forwards them in LANE_RECOVERY)."""
    return "/%s/%s" % (veh, RECOVERY_CAR_CMD_RELATIVE)


def lane_controller_car_cmd(veh):
    return "/%s/%s" % (veh, LANE_CONTROLLER_CAR_CMD_RELATIVE)


def recovery_mode(veh):
    """BoolStamped from the centre: the bot is (not) in rescue."""
    return "/%s/%s" % (veh, RECOVERY_MODE_RELATIVE)


def fsm_mode(veh):
    """The bot's FSM state as the lab sees it (relayed by the bridge)."""
    return "/%s/%s" % (veh, FSM_MODE_RELATIVE)


def fsm_node_mode(veh):
    """The FSM state on the bot's own master (fsm_node's output)."""
    return "/%s/fsm_node/mode" % veh


def fsm_set_state(veh):
    """Service of fsm_node that forces a state."""
    return "/%s/fsm_node/set_state" % veh


def distress_classification(veh):
    return "/%s/%s" % (veh, DISTRESS_CLASSIFICATION_RELATIVE)


def autobot_info(veh):
    """BotStatus of one bot, from the centre to its rescue agent."""
    return "/%s/autobot_info" % veh


def wheels_cmd(veh):
    return "/%s/wheels_driver_node/wheels_cmd" % veh


def car_cmd_switch_cmd(veh):
    return "/%s/car_cmd_switch_node/cmd" % veh


def bot_pose(veh):
    """PoseWithCovarianceStamped of one bot from simple_localization."""
    return "/%s/simple_loc/pose" % veh


def bot_pose2d(veh):
    """Pose2DStamped of one bot from simple_localization (theta in rad)."""
    return "/%s/simple_loc/pose2d" % veh


def agent_namespace(veh):
    """Namespace of a bot's rescue agent outputs (rescueDone, rescueStopped, desired_pose)."""
    return "%s/%s" % (RESCUE_AGENTS_NS, veh)


def desired_pose(veh):
    return "%s/desired_pose" % agent_namespace(veh)


def rescue_done(veh):
    return "%s/rescueDone" % agent_namespace(veh)


def rescue_stopped(veh):
    return "%s/rescueStopped" % agent_namespace(veh)


def camera_image(tower):
    return "/%s/camera_node/image/compressed" % tower


def camera_info(tower):
    return "/%s/camera_node/camera_info" % tower


def tower_detections(tower):
    """AprilTagDetectionArray of one tower's frame."""
    return "/%s/apriltag_detector_node/detections" % tower
