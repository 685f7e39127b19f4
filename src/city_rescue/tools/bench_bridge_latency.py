"""bench_bridge_latency: relay latency of the acquisition bridge (median, p99) against the 2019 design.

Starts two ROS masters on free ports (bot and lab), the real acquisition_bridge_node between
them, a publisher of Twist2DStamped rescue commands on the lab master and a receiver on the
bot master (same machine, so both read one wall clock). The 2019 bridge slept 50 ms per loop
and forwarded only the latest pending message; it is emulated on the same arrivals: each
message waits for the next 50 ms tick (random phase) and is lost if a newer one arrives
before it. A direct publisher -> subscriber run on one master gives the ROS floor.
Prints the figures and writes reports/bridge_latency.md.

  bench_bridge_latency [--count 300] [--rates 10,30,100] [--seed 1]
"""
import argparse
import json
import math
import os
import random
import signal
import socket
import statistics
import subprocess
import sys
import time

import rosgraph
import yaml
from city_rescue.common.paths import PACKAGE_ROOT
from city_rescue.ros.master import PrivateMaster
from city_rescue.ros.processes import start as start_process, stop_group
from city_rescue.common import topics

VEH = "/autobot01/"
POLL_LOOP_PERIOD = 0.0505   # s, the 2019 bridge's loop: 50 ms sleep + about 0.5 ms of work
POLL_PHASES = 20
REPO = PACKAGE_ROOT


def helper(role, uri, topic, *args):
    env = dict(os.environ, ROS_MASTER_URI=uri)
    env.pop("ROS_NAMESPACE", None)
    return subprocess.Popen([sys.executable, "-m", "city_rescue.tools.bench_bridge_latency", "--" + role, topic] + [str(a) for a in args],
                            env=env, stdout=subprocess.PIPE, universal_newlines=True, start_new_session=True)


def run_receiver(topic, count, timeout):
    """Helper on one master: receive `count` commands, print [sent, received] pairs as JSON."""
    import rospy
    from city_rescue.msg import Twist2DStamped
    samples = {}

    def on_cmd(msg):
        samples[int(msg.v)] = (msg.header.stamp.to_sec(), time.time())

    rospy.init_node("bench_receiver", anonymous=True, disable_signals=True)
    subscriber = rospy.Subscriber(topic, Twist2DStamped, on_cmd, queue_size=1000, tcp_nodelay=True)
    connect_deadline = time.monotonic() + 3.0   # the bridge already publishes; a direct publisher does not yet
    while subscriber.get_num_connections() < 1 and time.monotonic() < connect_deadline:
        time.sleep(0.05)
    print(json.dumps({"ready": True}), flush=True)
    deadline = time.monotonic() + timeout
    while len(samples) < count and time.monotonic() < deadline:
        time.sleep(0.05)
    print(json.dumps({"samples": [samples[i] for i in sorted(samples)], "sent": count}), flush=True)


def run_publisher(topic, count, rate):
    """Helper on one master: publish `count` commands at `rate` Hz, stamped with the wall clock."""
    import rospy
    from city_rescue.msg import Twist2DStamped
    rospy.init_node("bench_publisher", anonymous=True, disable_signals=True)
    publisher = rospy.Publisher(topic, Twist2DStamped, queue_size=1000)
    while publisher.get_num_connections() < 1:
        time.sleep(0.05)
    time.sleep(0.5)
    start = time.time()
    for index in range(count):
        time.sleep(max(0.0, start + index / rate - time.time()))
        cmd = Twist2DStamped(v=float(index), omega=0.0)
        cmd.header.stamp = rospy.Time.from_sec(time.time())
        publisher.publish(cmd)
    time.sleep(1.0)


def measure(master_uri, receive_uri, topic, count, rate):
    receiver = helper("receiver", receive_uri, topic, count, count / rate + 20.0)
    publisher = None
    try:
        assert json.loads(receiver.stdout.readline()).get("ready"), "receiver did not start"
        publisher = helper("publisher", master_uri, topic, count, rate)
        result = json.loads(receiver.stdout.readline())
    finally:
        for process in (publisher, receiver):
            if process is not None:
                stop_group(process, grace=2.0)
    if not result["samples"]:
        raise RuntimeError("no message arrived on %s" % topic)
    return result["samples"]


def percentile(values, fraction):
    ordered = sorted(values)
    return ordered[min(len(ordered) - 1, int(math.ceil(fraction * len(ordered))) - 1)]


def emulate_polling(samples, rng):
    """2019 design on the same arrivals: wait for the next loop tick, keep only the latest per
    tick. The loop period is the 50 ms sleep plus its work, so it drifts against the publisher;
    pooled over POLL_PHASES random phases. Returns (latencies, sent count) of the pooled runs."""
    latencies = []
    for _ in range(POLL_PHASES):
        phase = rng.uniform(0.0, POLL_LOOP_PERIOD)
        delivered = {}
        for sent, received in samples:
            tick = phase + math.ceil((sent - phase) / POLL_LOOP_PERIOD) * POLL_LOOP_PERIOD
            delivered[tick] = tick - sent + (received - sent)   # a later message replaces this one
        latencies += delivered.values()
    return latencies, POLL_PHASES * len(samples)


def summary(latencies, sent):
    ms = [1000.0 * value for value in latencies]
    return {"median_ms": statistics.median(ms), "p99_ms": percentile(ms, 0.99), "max_ms": max(ms),
            "delivered": len(ms), "lost_pct": 100.0 * (sent - len(ms)) / sent}


def write_report(rows, count, path):
    lines = ["# Acquisition bridge relay latency", "",
             "`scripts/bench_bridge_latency --count %d` on %s (%d cores). Lab master -> bridge -> bot master, "
             "Twist2DStamped on `lane_recovery_node/car_cmd`, %d messages per rate; latency = receive "
             "wall time - send wall time (one machine). *2019 polling* replays the same arrivals through "
             "a 50 ms loop that forwards only the latest pending message (arrival at the bridge taken "
             "as the send time, then the measured transport added; loop period 50.5 ms, pooled over %d random "
             "phases). Load average at the end: %.1f "
             "(tails are the machine's, not the relay's)." % (count, socket.gethostname(), os.cpu_count(), count,
                                                             POLL_PHASES, os.getloadavg()[0]), "",
             "| rate | design | median ms | p99 ms | max ms | lost |", "|---|---|---|---|---|---|"]
    for rate, design, stats in rows:
        lines.append("| %g Hz | %s | %.2f | %.2f | %.2f | %.1f %% |" % (rate, design, stats["median_ms"],
                                                                       stats["p99_ms"], stats["max_ms"],
                                                                       stats["lost_pct"]))
    os.makedirs(os.path.dirname(path), exist_ok=True)
    with open(path, "w") as stream:
        stream.write("\n".join(lines) + "\n")


def run_benchmark():
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--count", type=int, default=300)
    parser.add_argument("--rates", default="10,30,100")
    parser.add_argument("--seed", type=int, default=1)
    args = parser.parse_args()
    signal.signal(signal.SIGTERM, lambda *_: sys.exit("bench_bridge_latency: terminated"))
    rng = random.Random(args.seed)
    bot = PrivateMaster(("rosmaster", "--core"), host="127.0.0.1")
    bridge = lab = None
    try:
        lab = PrivateMaster(("rosmaster", "--core"), host="127.0.0.1")
        bot_uri, lab_uri = bot.uri, lab.uri
        with open(os.path.join(REPO, "config", "bridge.yaml")) as stream:
            params = yaml.safe_load(stream)
        params.update(bot_msg_package="city_rescue", lab_master_uri=lab_uri)
        rosgraph.Master("/bench_bridge_latency", master_uri=bot_uri).setParam(VEH + "acquisition_bridge_node", params)
        bridge = start_process([os.path.join(REPO, "nodes", "acquisition_bridge_node"), "__ns:=" + VEH],
                               env=bot.env)
        rows = []
        for rate in [float(r) for r in args.rates.split(",")]:
            direct = measure(bot_uri, bot_uri, VEH + "bench_direct", args.count, rate)
            bridged = measure(lab_uri, bot_uri, VEH + topics.RECOVERY_CAR_CMD_RELATIVE, args.count, rate)
            rows.append((rate, "direct (one master, no bridge)", summary([r - s for s, r in direct], args.count)))
            rows.append((rate, "bridge (this node)", summary([r - s for s, r in bridged], args.count)))
            rows.append((rate, "2019 polling 50 ms (emulated)", summary(*emulate_polling(bridged, rng))))
        for rate, design, stats in rows:
            print("%6g Hz  %-32s median %7.2f ms  p99 %7.2f ms  max %7.2f ms  lost %5.1f %%"
                  % (rate, design, stats["median_ms"], stats["p99_ms"], stats["max_ms"], stats["lost_pct"]))
        path = os.path.join(REPO, "reports", "bridge_latency.md")
        write_report(rows, args.count, path)
        print("report: %s" % path)
    finally:
        if bridge is not None:
            stop_group(bridge)
        if lab is not None:
            lab.stop()
        bot.stop()


def main():
    if len(sys.argv) > 1 and sys.argv[1] == "--receiver":
        run_receiver(sys.argv[2], int(sys.argv[3]), float(sys.argv[4]))
    elif len(sys.argv) > 1 and sys.argv[1] == "--publisher":
        run_publisher(sys.argv[2], int(sys.argv[3]), float(sys.argv[4]))
    else:
        run_benchmark()


if __name__ == "__main__":
    main()
