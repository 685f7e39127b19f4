"""bench_stop_budget: time from each kind of loss to zero wheels, on the real nodes (README
"Stop budgets"), and the restart time of a killed rescue centre.

Starts a private "bot" master with launch/duckiebot.launch (fsm, car_cmd_switch, kinematics)
for autobot05 and measures, --runs times each, the wall time from the last good input to
the first zero /autobot05/wheels_driver_node/wheels_cmd that ends the motion:
- command: recovery commands at 10 Hz in LANE_RECOVERY, then silence (car_cmd_switch watchdog);
- pose: a rescue agent (launch/rescue_agent.launch) driving on /autobot05/autobot_info poses
  at 15 Hz, the poses stopped at a random point of its command / pause cycle;
- link: the acquisition bridge to a second ("lab") master whose node keeps publishing
  commands at 10 Hz; the lab master is SIGKILLed (its node lives on);
and, on a third master with rescue_server.launch, the time from SIGKILL of the centre to the
respawned centre's first /rescue/status. Prints median and max and writes
reports/stop_budget.md. Keep it bounded: about 5 minutes with the defaults.
"""
import argparse
import os
import random
import signal
import socket
import statistics
import subprocess
import sys
import threading
import time

from city_rescue.common.paths import PACKAGE_ROOT

VEH = "autobot05"
LAB_PEER = """
import rospy, sys, time
from city_rescue.msg import Twist2DStamped
rospy.init_node("bench_lab_peer")
pub = rospy.Publisher("/%s/lane_recovery_node/car_cmd", Twist2DStamped, queue_size=10)
while True:
    cmd = Twist2DStamped(v=-0.2, omega=0.0)
    cmd.header.stamp = rospy.Time.from_sec(time.time())
    pub.publish(cmd)
    time.sleep(0.1)
""" % VEH


def free_port():
    with socket.socket() as sock:
        sock.bind(("localhost", 0))
        return sock.getsockname()[1]


def start(command, env, log):
    return subprocess.Popen(command, env=env, stdout=log, stderr=subprocess.STDOUT,
                            stdin=subprocess.DEVNULL, start_new_session=True)


def stop(process, grace=10.0):
    if process is None or process.poll() is not None:
        return
    os.killpg(process.pid, signal.SIGINT)
    try:
        process.wait(timeout=grace)
    except subprocess.TimeoutExpired:
        os.killpg(process.pid, signal.SIGKILL)
        process.wait()


def master_env(port):
    env = dict(os.environ, ROS_MASTER_URI="http://localhost:%d" % port)
    env.pop("ROS_NAMESPACE", None)
    return env


def wait(condition, timeout, period=0.02):
    """The first value of condition() that is neither None nor False, or None on timeout."""
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline:
        value = condition()
        if value is not None and value is not False:
            return value
        time.sleep(period)
    return None


class Wheels:
    """Every wheels command with its arrival (wall time)."""

    def __init__(self, rospy, msg_class):
        self.lock = threading.Lock()
        self.log = []
        rospy.Subscriber("/%s/wheels_driver_node/wheels_cmd" % VEH, msg_class, self._on, queue_size=100)

    def _on(self, msg):
        with self.lock:
            self.log.append((time.time(), msg.vel_left != 0.0 or msg.vel_right != 0.0))

    def moving_since(self, t0):
        with self.lock:
            return any(moving for t, moving in self.log if t > t0)

    def stopped_after(self, t0):
        """Delay from t0 to the zero that ends the last motion after t0 (0: never moved after
        t0 and zero at t0); None while no such zero arrived yet."""
        with self.lock:
            log = list(self.log)
        before = [moving for t, moving in log if t <= t0]
        after = [(t, moving) for t, moving in log if t > t0]
        moving_after = [t for t, moving in after if moving]
        if not moving_after:
            return 0.0 if not before or not before[-1] else (
                next((t - t0 for t, moving in after if not moving), None))
        last_motion = moving_after[-1]
        zero = next((t for t, moving in after if t > last_motion and not moving), None)
        return None if zero is None else zero - t0


def summary(values):
    values = [v for v in values if v is not None and v == v]
    if not values:
        return "no measurement"
    return "median %.3f s, max %.3f s (n=%d)" % (statistics.median(values), max(values), len(values))


def run_bot_cases(args, rospy, msgs, log):
    from city_rescue.msg import BotStatus, BoolStamped, Twist2DStamped
    results = {}
    wheels = Wheels(rospy, msgs.WheelsCmdStamped)
    recovery = rospy.Publisher("/%s/recovery_mode" % VEH, BoolStamped, queue_size=1, latch=True)
    commands = rospy.Publisher("/%s/lane_recovery_node/car_cmd" % VEH, Twist2DStamped, queue_size=10)
    assert wait(lambda: bool(commands.get_num_connections() and recovery.get_num_connections()), 60), \
        "duckiebot nodes did not subscribe"
    from city_rescue.srv import SetFSMState
    rospy.wait_for_service("/%s/fsm_node/set_state" % VEH, timeout=60)
    # joystick control (the initial state) ignores recovery_on: hand the bot to lane following
    rospy.ServiceProxy("/%s/fsm_node/set_state" % VEH, SetFSMState)("LANE_FOLLOWING")
    recovery.publish(BoolStamped(data=True))
    time.sleep(1.0)
    delays = []
    for _ in range(args.runs):
        for _ in range(5):
            cmd = Twist2DStamped(v=-0.2, omega=0.0)
            cmd.header.stamp = rospy.Time.now()
            commands.publish(cmd)
            last = time.time()
            time.sleep(0.1)
        delay = wait(lambda: wheels.stopped_after(last), 5.0)
        delays.append(delay)
        time.sleep(0.3)
    results["last rescue command (car_cmd_switch watchdog)"] = delays
    print("command:", summary(delays), flush=True)

    agent = start(["roslaunch", "city_rescue", "rescue_agent.launch", "botID:=5"], os.environ, log)
    info = rospy.Publisher("/%s/autobot_info" % VEH, BotStatus, queue_size=10, latch=True)
    try:
        assert wait(lambda: info.get_num_connections() > 0, 60), "the agent did not subscribe"
        rng = random.Random(5)
        delays = []
        for run in range(args.runs):
            since = rospy.Time.now()
            status = BotStatus(veh=VEH, bot_number=5, monitored=True, in_rescue=True,
                               distress_class=BotStatus.OUT_OF_LANE, distress_name="OUT_OF_LANE",
                               pose_valid=True, x=0.62, y=2.3, heading_deg=60.0, rescue_since=since)
            start_time = time.time()
            while not wheels.moving_since(start_time) and time.time() - start_time < 10.0:
                status.header.stamp = rospy.Time.now()
                info.publish(status)
                time.sleep(1.0 / 15)
            cut = time.time() + rng.uniform(0.0, 1.3)
            while time.time() < cut:
                status.header.stamp = rospy.Time.now()
                info.publish(status)
                last = time.time()
                time.sleep(1.0 / 15)
            delay = wait(lambda: wheels.stopped_after(last), 5.0)
            delays.append(delay)
            status.in_rescue = False            # end this rescue; the next run starts a new one
            status.header.stamp = rospy.Time.now()
            info.publish(status)
            time.sleep(0.5)
        results["last pose (rescue agent)"] = delays
        print("pose:", summary(delays), flush=True)
    finally:
        stop(agent)
    return results


def run_link_case(args, rospy, msgs, bot_env, log):
    from city_rescue.msg import BoolStamped
    wheels = Wheels(rospy, msgs.WheelsCmdStamped)
    recovery = rospy.Publisher("/%s/recovery_mode" % VEH, BoolStamped, queue_size=1, latch=True)
    lab_port = free_port()
    lab_env = master_env(lab_port)
    delays, moving_after = [], []
    bridge = None
    for run in range(args.runs):
        lab = start(["rosmaster", "--core", "-p", str(lab_port)], lab_env, log)
        peer = start([sys.executable, "-c", LAB_PEER], lab_env, log)
        try:
            if bridge is None:
                bridge = start(["roslaunch", "city_rescue", "bridge.launch", "veh:=" + VEH,
                                "lab_master_uri:=http://localhost:%d" % lab_port,
                                "bot_msg_package:=city_rescue"], bot_env, log)
            recovery.publish(BoolStamped(data=True))
            begun = time.time()
            if not wait(lambda: wheels.moving_since(begun), 90.0):
                print("link run %d: the bridge never relayed the lab's commands" % run)
                continue
            os.killpg(lab.pid, signal.SIGKILL)
            killed = time.time()
            lab.wait()
            time.sleep(1.5)                     # the lab node keeps publishing meanwhile
            delay = wheels.stopped_after(killed)
            delays.append(delay if delay is not None else float("nan"))
            moving_after.append(wheels.moving_since(killed + 0.5))
        finally:
            stop(peer, 2.0)
            stop(lab, 2.0)
    stop(bridge)
    print("link:", summary(delays), "; motion more than 0.5 s after the kill in %d of %d runs"
          % (sum(moving_after), len(moving_after)), flush=True)
    return {"lab master killed, its nodes alive (bridge)": delays}, sum(moving_after)


def run_centre_restart(args, log):
    port = free_port()
    env = master_env(port)
    core = start(["rosmaster", "--core", "-p", str(port)], env, log)
    launch = start(["roslaunch", "-p", str(port), "city_rescue", "rescue_server.launch",
                    "monitored:=all"], env, log)
    times = []
    try:
        import rosgraph
        import xmlrpc.client

        def centre_pid():
            try:
                uri = rosgraph.Master("/bench", master_uri=env["ROS_MASTER_URI"]).lookupNode(
                    "/rescue/rescue_center")
                code, _, pid = xmlrpc.client.ServerProxy(uri).getPid("/bench")
                return pid if code == 1 else None
            except Exception:
                return None

        def status_publisher_up():
            try:
                pubs, _, _ = rosgraph.Master("/bench", master_uri=env["ROS_MASTER_URI"]).getSystemState()
            except Exception:
                return False
            return any(t == "/rescue/status" and "/rescue/rescue_center" in n for t, n in pubs)

        for run in range(args.restarts):
            pid = wait(centre_pid, 120)
            assert pid and wait(status_publisher_up, 60), "no centre"
            os.kill(pid, signal.SIGKILL)
            killed = time.monotonic()
            back = wait(lambda: (centre_pid() not in (None, pid)) and status_publisher_up(), 120)
            times.append(time.monotonic() - killed if back else float("nan"))
            print("centre restart %d: %.2f s" % (run + 1, times[-1]), flush=True)
    finally:
        stop(launch, 20)
        stop(core)
    return times


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--runs", type=int, default=20)
    parser.add_argument("--restarts", type=int, default=5)
    parser.add_argument("--report", default=os.path.join(PACKAGE_ROOT, "reports", "stop_budget.md"))
    args = parser.parse_args()
    os.makedirs(os.path.dirname(args.report), exist_ok=True)
    load_before = os.getloadavg()
    log = open(os.path.splitext(args.report)[0] + ".log", "w")
    bot_port = free_port()
    bot_env = master_env(bot_port)
    os.environ.update(bot_env)
    core = start(["rosmaster", "--core", "-p", str(bot_port)], bot_env, log)
    bot = start(["roslaunch", "city_rescue", "duckiebot.launch", "veh:=" + VEH], bot_env, log)
    results, late = {}, 0
    try:
        import rospy
        import city_rescue.msg as msgs
        time.sleep(2.0)
        rospy.init_node("bench_stop_budget", disable_signals=True)
        results.update(run_bot_cases(args, rospy, msgs, log))
        link, late = run_link_case(args, rospy, msgs, bot_env, log)
        results.update(link)
    finally:
        stop(bot, 20)
        stop(core)
    restarts = run_centre_restart(args, log)
    load_after = os.getloadavg()
    lines = ["# Stop budgets (`scripts/bench_stop_budget --runs %d --restarts %d`)" % (args.runs, args.restarts),
             "", "Load average %.1f before, %.1f after (1 min)." % (load_before[0], load_after[0]), "",
             "| loss | median | max | runs | within 0.5 s |", "|---|---|---|---|---|"]
    for name, values in results.items():
        clean = [v for v in values if v is not None and v == v]
        if not clean:
            lines.append("| %s | - | - | 0 | - |" % name)
            continue
        lines.append("| %s | %.3f s | %.3f s | %d | %d |" % (name, statistics.median(clean), max(clean),
                                                             len(clean), sum(v <= 0.5 for v in clean)))
    lines += ["", "Link runs with motion later than 0.5 s after the kill: %d." % late, "",
              "Restart of a SIGKILLed rescue centre (kill to the new centre's /rescue/status): "
              + ", ".join("%.1f s" % t for t in restarts)]
    with open(args.report, "w") as stream:
        stream.write("\n".join(lines) + "\n")
    print("\n".join(lines))
