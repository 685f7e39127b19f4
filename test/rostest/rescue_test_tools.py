"""A tiny simulated lab for the rescue-centre rostests: a test-driven /clock (needs
/use_sim_time) and bots that publish their poses on /simple_loc_bots, their FSM state on
/<veh>/fsm_mode, and obey /<veh>/lane_recovery_node/car_cmd (unicycle integration) while the
centre holds them in recovery mode, like car_cmd_switch does on a real bot."""
import math
import threading
import xmlrpc.client

import rosgraph
import rospy
from rosgraph_msgs.msg import Clock
from std_msgs.msg import Float64MultiArray, String

from city_rescue.msg import BoolStamped, BotStatusArray, FSMState, Pose2DStamped, Twist2DStamped
from city_rescue.common import topics
from city_rescue.ros.waiting import publishers_connected, publishers_of  # noqa: F401 (the tests' import)

CLOCK_STEP = 0.05          # s of sim time per tick
POSE_EVERY = 2             # ticks between poses (10 Hz sim)


QUEUE = 10000       # nothing a test counts may be dropped


class SimBot:
    def __init__(self, bot, pose, fsm_state="LANE_FOLLOWING"):
        self.bot = bot
        self.veh = "autobot%02d" % bot
        self.lock = threading.Lock()
        self.pose = list(pose)
        self.publishing = True
        self.in_recovery = False
        self.command = (0.0, 0.0)
        self.commands = []          # (sim time, v, omega)
        self.classifications = []   # (sim time, class number)
        self.recovery = []          # (sim time, bool)
        self.desired_poses = []     # (x, y, theta) the agent steered to
        self.fsm_pub = rospy.Publisher(topics.fsm_mode(self.veh), FSMState, queue_size=1,
                                       latch=True)
        self.set_fsm_state(fsm_state)
        # Sim time runs 10x: an agent's 20 Hz commands come at 200 a wall second, and a queue
        # of 20 behind a slow callback (a loaded machine) kept only the last ones of a rescue.
        self.command_sub = rospy.Subscriber(topics.recovery_car_cmd(self.veh), Twist2DStamped,
                                            self._on_command, queue_size=QUEUE)
        rospy.Subscriber(topics.distress_classification(self.veh), String,
                         self._on_classification, queue_size=QUEUE)
        rospy.Subscriber(topics.recovery_mode(self.veh), BoolStamped, self._on_recovery,
                         queue_size=QUEUE)
        rospy.Subscriber(topics.desired_pose(self.veh), Pose2DStamped,
                         self._on_desired_pose, queue_size=QUEUE)

    def set_fsm_state(self, state):
        self.fsm_pub.publish(FSMState(state=state))

    def place(self, x, y, heading_deg):
        with self.lock:
            self.pose = [x, y, heading_deg]

    def _on_command(self, msg):
        with self.lock:
            self.commands.append((rospy.Time.now().to_sec(), msg.v, msg.omega))
            self.command = (msg.v, msg.omega)

    def _on_desired_pose(self, msg):
        with self.lock:
            self.desired_poses.append((msg.x, msg.y, msg.theta))

    def _on_classification(self, msg):
        with self.lock:
            self.classifications.append((rospy.Time.now().to_sec(), int(msg.data)))

    def _on_recovery(self, msg):
        with self.lock:
            self.recovery.append((rospy.Time.now().to_sec(), msg.data))
            self.in_recovery = msg.data
            if not msg.data:
                self.command = (0.0, 0.0)

    def advance(self, dt):
        """Drive the last rescue command for dt seconds (held wheels, as on a real bot)."""
        with self.lock:
            if not self.in_recovery:
                return
            v, omega = self.command
            x, y, heading = self.pose
            steps = 5
            for _ in range(steps):
                x += v * math.cos(math.radians(heading)) * dt / steps
                y += v * math.sin(math.radians(heading)) * dt / steps
                heading += math.degrees(omega * dt / steps)
            self.pose = [x, y, (heading + 180.0) % 360.0 - 180.0]

    def pose_message(self, now):
        with self.lock:
            x, y, heading = self.pose
        secs = math.floor(now)
        return Float64MultiArray(data=[self.bot, x, y, heading, secs, round((now - secs) * 1e9)])


class SimLab:
    """Clock thread: advance sim time `speed` times faster than wall time, move the bots,
    publish their poses."""

    def __init__(self, bots, speed=10.0, start=100.0):
        self.bots = {bot.bot: bot for bot in bots}
        self.tick_wall = CLOCK_STEP / speed
        self.now = start
        self.clock_pub = rospy.Publisher(topics.CLOCK, Clock, queue_size=10)
        self.pose_pub = rospy.Publisher(topics.SIMPLE_LOC_BOTS, Float64MultiArray, queue_size=100)
        self.status = None
        self.status_condition = threading.Condition()
        rospy.Subscriber(topics.RESCUE_STATUS, BotStatusArray, self._on_status, queue_size=5)
        self._stop = threading.Event()
        self._publish_clock()
        self.thread = threading.Thread(target=self._run, daemon=True)
        self.thread.start()

    def _publish_clock(self):
        self.clock_pub.publish(Clock(clock=rospy.Time.from_sec(self.now)))

    def _on_status(self, msg):
        with self.status_condition:
            self.status = {b.bot_number: b for b in msg.bots}
            self.status_condition.notify_all()

    def _run(self):
        tick = 0
        while not self._stop.wait(self.tick_wall):
            self.now += CLOCK_STEP
            self._publish_clock()
            for bot in list(self.bots.values()):
                bot.advance(CLOCK_STEP)
                if tick % POSE_EVERY == 0 and bot.publishing:
                    self.pose_pub.publish(bot.pose_message(self.now))
            tick += 1

    def stop(self):
        self._stop.set()
        self.thread.join()


def node_pid(name):
    """pid of a registered node, or None (asks the node itself over XML-RPC)."""
    try:
        uri = rosgraph.Master("/rescue_test").lookupNode(name)
        code, _, pid = xmlrpc.client.ServerProxy(uri).getPid("/rescue_test")
        return pid if code == 1 else None
    except Exception:       # not registered, or registered but already dead
        return None


def subscribers_of(topic):
    _, subscribers, _ = rosgraph.Master("/rescue_test").getSystemState()
    for name, nodes in subscribers:
        if name == topic:
            return nodes
    return []


