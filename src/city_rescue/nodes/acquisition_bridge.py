"""acquisition_bridge_node: relays the allow-listed topics between the bot's and the lab's ROS
masters (config/bridge.yaml), re-labelling duckietown_msgs <-> city_rescue type names.

rospy serves one master per process, so this node (the bot side, on the bot's master)
starts a copy of itself with --lab-side on the lab master (~lab_master_uri, else
LAB_ROS_MASTER_IP), and the two exchange serialized messages over a local socket pair:
every message is forwarded the moment it arrives (2019 polled every 50 ms and forwarded
only the latest). The bot side probes the lab master every ~link_check_period; when it
stops answering, the bot side publishes a zero command on ~stop_topic at once, kills the lab
side (whose connections to the lab's nodes may outlive their master: nothing it still relays
may reach the wheels) and keeps the bot stopped while it is in LANE_RECOVERY until a new lab
side (a fresh registration) relays fresh commands. A moving ~stop_topic command not followed
by another within ~command_timeout also gets a zero (stalled server or link).
"""
import io
import json
import math
import os
import socket
import subprocess
import sys
import threading
import xmlrpc.client

import rosgraph
import roslib.message
import rospy

from city_rescue.duckiebot.bridge import (DATA, READY, TO_BOT, TO_LAB, BridgeConfigError, FrameDecoder, LinkWatchdog,
                                encode_frame, lab_master_uri, parse_config)
from city_rescue.msg import FSMState, Twist2DStamped
from city_rescue.ros.params import private_mapping

LAB_SIDE_READY_TIMEOUT = 30.0   # s a starting lab side may take before it is restarted
LAB_SIDE_EXIT_TIMEOUT = 2.0     # s a lab side gets to unregister on shutdown


def raw_class(rule, package):
    """Raw-bytes message class carrying the rule's type name on a `package` side, with the
    md5sum and definition of our identical message (so connections and tools agree)."""
    template = roslib.message.get_message_class(rule.type_on("city_rescue"))
    if template is None:
        raise BridgeConfigError("message type %s is not available" % rule.type_on("city_rescue"))
    return type("Relayed", (rospy.AnyMsg,), {"__slots__": (), "_type": rule.type_on(package),
                                              "_md5sum": template._md5sum, "_full_text": template._full_text})


def raw_message(data_class, payload):
    msg = data_class()
    msg._buff = payload
    return msg


class Side:
    """One master's half: publishes frames from the other process, forwards local messages."""

    def __init__(self, config, incoming, package):
        self.config = config
        self.classes = {index: raw_class(rule, package) for index, rule in enumerate(config.rules)}
        self.publishers = {index: rospy.Publisher(rule.target, self.classes[index], queue_size=10, latch=rule.latch)
                           for index, rule in config.rules_from(incoming)}

    def subscribe(self, outgoing, callback):
        return [rospy.Subscriber(rule.source, self.classes[index], callback, callback_args=index,
                                 queue_size=10, tcp_nodelay=True)
                for index, rule in self.config.rules_from(outgoing)]

    def publish_frame(self, channel, payload):
        publisher = self.publishers.get(channel)
        if publisher is None:
            rospy.logwarn_throttle(5.0, "bridge: dropping a frame for channel %d, not allow-listed here" % channel)
            return
        publisher.publish(raw_message(self.classes[channel], payload))


def read_frames(sock, on_frame):
    """Blocking loop of the socket's reader thread; returns at EOF or on a socket error."""
    decoder = FrameDecoder()
    while True:
        try:
            data = sock.recv(1 << 16)
        except OSError:
            return
        if not data:
            return
        for frame in decoder.feed(data):
            on_frame(*frame)


class LabLink:
    """One running lab-side process and its socket; on_frame(link, kind, channel, payload)."""

    def __init__(self, uri, params, namespace, on_frame):
        self.ready = threading.Event()
        self.send_lock = threading.Lock()
        self.sock, child_sock = socket.socketpair()
        for end in (self.sock, child_sock):
            end.setblocking(True)   # rospy sets a default socket timeout; this link must block
        env = dict(os.environ, ROS_MASTER_URI=uri, ROS_NAMESPACE=namespace)
        self.process = subprocess.Popen(
            [sys.executable, "-m", "city_rescue.nodes.acquisition_bridge", "--lab-side", str(child_sock.fileno()), json.dumps(params)],
            pass_fds=[child_sock.fileno()], env=env, stdin=subprocess.DEVNULL)
        child_sock.close()
        self.master_pid = None
        self.reader = threading.Thread(target=read_frames, daemon=True,
                                       args=(self.sock, lambda *frame: on_frame(self, *frame)))
        self.reader.start()

    def alive(self):
        return self.process.poll() is None

    def send(self, kind, channel, payload=b""):
        with self.send_lock:
            try:
                self.sock.sendall(encode_frame(kind, channel, payload))
                return True
            except OSError:
                return False

    def close(self, wait):
        """Close the socket (the lab side exits on EOF); kill it unless it exits within `wait`."""
        try:
            self.sock.shutdown(socket.SHUT_RDWR)
        except OSError:
            pass
        self.sock.close()
        try:
            self.process.wait(timeout=wait)
        except subprocess.TimeoutExpired:
            self.process.kill()
            self.process.wait()


class _TimeoutTransport(xmlrpc.client.Transport):
    def __init__(self, timeout):
        super().__init__()
        self.timeout = timeout

    def make_connection(self, host):
        connection = super().make_connection(host)
        connection.timeout = self.timeout
        return connection


def probe_master(uri, timeout):
    """PID of the master at `uri`, or None when it does not answer within `timeout` s."""
    try:
        code, _, pid = xmlrpc.client.ServerProxy(uri, transport=_TimeoutTransport(timeout)).getPid("/bridge_probe")
    except (OSError, xmlrpc.client.Error):
        return None
    return pid if code == 1 else None


class BotSide(Side):
    def __init__(self, config, params, uri, fsm_topic):
        super().__init__(config, TO_BOT, config.bot_msg_package)
        self.params, self.uri = params, uri
        self.watchdog = LinkWatchdog(config.command_timeout)
        self.command_lock = threading.Lock()
        self.fsm_state = None
        self.latched = {}   # channel -> last payload of a latched to_lab topic, re-sent to a new lab side
        self.link = None
        self.link_started = None
        self.lock = threading.Lock()
        self.stop_channel, _ = config.stop_rule()
        fsm_topic = rospy.resolve_name(fsm_topic)
        self.fsm_channels = {index for index, rule in config.rules_from(TO_LAB)
                             if rospy.resolve_name(rule.source) == fsm_topic}
        self.subscribers = self.subscribe(TO_LAB, self.on_local)
        if not self.fsm_channels:
            self.subscribers.append(rospy.Subscriber(fsm_topic, FSMState, self.on_fsm_state, queue_size=1))
        self.timer = rospy.Timer(rospy.Duration(config.link_check_period), self.check_link)
        self.command_timer = rospy.Timer(rospy.Duration(config.command_check_period), self.check_commands)
        rospy.on_shutdown(self.shutdown)

    def on_fsm_state(self, msg):
        self.fsm_state = msg.state

    def on_local(self, msg, channel):
        payload = msg._buff
        if channel in self.fsm_channels:
            self.fsm_state = FSMState().deserialize(payload).state
        if self.config.rules[channel].latch:
            self.latched[channel] = payload
        link = self.link
        if link is not None and link.ready.is_set():
            link.send(DATA, channel, payload)

    def on_frame(self, link, kind, channel, payload):
        if link is not self.link:
            return      # a lab side declared lost: what it still relays is stale
        if kind == DATA:
            if channel == self.stop_channel and not self.on_rescue_command(payload):
                return
            self.publish_frame(channel, payload)
        elif kind == READY:
            for latched_channel, latched in list(self.latched.items()):
                link.send(DATA, latched_channel, latched)
            link.ready.set()

    def on_rescue_command(self, payload):
        """Account a rescue command for the freshness check; False drops it (malformed)."""
        try:
            cmd = Twist2DStamped().deserialize(payload)
        except Exception as error:      # genpy raises several kinds on truncated input
            rospy.logwarn_throttle(5.0, "bridge: dropping an undecodable rescue command: %s" % error)
            return False
        if not (math.isfinite(cmd.v) and math.isfinite(cmd.omega)):
            rospy.logwarn_throttle(5.0, "bridge: dropping a non-finite rescue command v=%r omega=%r"
                                   % (cmd.v, cmd.omega))
            return False
        with self.command_lock:
            self.watchdog.on_command(rospy.get_time(), cmd.v != 0.0 or cmd.omega != 0.0)
        return True

    def check_commands(self, _event):
        with self.command_lock:
            stale = self.watchdog.command_stale(rospy.get_time())
        if stale:
            rospy.logwarn_throttle(5.0, "bridge: no rescue command for %.2f s after a moving one: "
                                   "stopping the bot" % self.config.command_timeout)
            self.publish_stop()

    def publish_stop(self):
        cmd = Twist2DStamped(v=0.0, omega=0.0)
        cmd.header.stamp = rospy.Time.now()
        buff = io.BytesIO()
        cmd.serialize(buff)
        self.publish_frame(self.stop_channel, buff.getvalue())

    def check_link(self, _event):
        with self.lock:
            pid = probe_master(self.uri, self.config.link_probe_timeout)
            link = self.link
            if link is not None and (not link.alive() or pid is None or pid != link.master_pid
                                     or (not link.ready.is_set()
                                         and rospy.get_time() - self.link_started > LAB_SIDE_READY_TIMEOUT)):
                # the lab side died or hangs, or the lab master restarted and forgot its registrations
                self.link = None
                link.close(wait=0.0)
            if self.link is None and pid is not None:
                self.link = LabLink(self.uri, self.params, rospy.get_namespace(), self.on_frame)
                self.link.master_pid = pid
                self.link_started = rospy.get_time()
            event = self.watchdog.on_probe(pid is not None, self.link is not None and self.link.ready.is_set())
            if event == "lost":
                rospy.logwarn("bridge: lab master %s unreachable: stopping the bot", self.uri)
                self.publish_stop()
            elif event == "restored":
                rospy.loginfo("bridge: linked to the lab master %s", self.uri)
            elif self.watchdog.hold_stop(self.fsm_state):
                self.publish_stop()

    def shutdown(self):
        self.timer.shutdown()
        self.command_timer.shutdown()
        with self.lock:
            if self.link is not None:
                self.link.close(wait=LAB_SIDE_EXIT_TIMEOUT)
                self.link = None


class LabSide(Side):
    def __init__(self, config, sock):
        super().__init__(config, TO_LAB, config.lab_msg_package)
        self.sock = sock
        self.send_lock = threading.Lock()
        self.subscribers = self.subscribe(TO_BOT, self.on_local)
        self.send(READY, 0)

    def send(self, kind, channel, payload=b""):
        with self.send_lock:
            try:
                self.sock.sendall(encode_frame(kind, channel, payload))
            except OSError:
                rospy.signal_shutdown("bot side of the bridge is gone")

    def on_local(self, msg, channel):
        self.send(DATA, channel, msg._buff)

    def on_frame(self, kind, channel, payload):
        if kind == DATA:
            self.publish_frame(channel, payload)


def lab_side_main(fd, params):
    """The lab half, started by the bot half with ROS_MASTER_URI set to the lab master."""
    sock = socket.socket(fileno=fd)
    sock.setblocking(True)
    rospy.init_node("acquisition_bridge_node")
    side = LabSide(parse_config(params, "bridge config from the bot side"), sock)
    read_frames(sock, side.on_frame)
    rospy.signal_shutdown("bot side of the bridge closed the link")


def bot_side_main():
    """The bot half, on the bot's master; it starts the lab half itself."""
    rospy.init_node("acquisition_bridge_node")
    source, params = private_mapping()
    try:
        config = parse_config(params, source)
        uri = lab_master_uri(config.lab_master_uri, os.environ)
    except BridgeConfigError as err:
        rospy.logfatal("bridge: refusing to start: %s", err)
        sys.exit(1)
    if uri.rstrip("/") == rosgraph.get_master_uri().rstrip("/"):
        rospy.logfatal("bridge: refusing to start: the lab master %s is this bot's own master "
                       "(on a single master use topic_relay_node instead)", uri)
        sys.exit(1)
    BotSide(config, params, uri, config.fsm_mode_topic)
    rospy.loginfo("bridge: relaying %d topics to the bot and %d to the lab master %s",
                  len(config.rules_from(TO_BOT)), len(config.rules_from(TO_LAB)), uri)
    rospy.spin()


def main():
    if len(sys.argv) >= 4 and sys.argv[1] == "--lab-side":
        lab_side_main(int(sys.argv[2]), json.loads(sys.argv[3]))
    else:
        bot_side_main()


if __name__ == "__main__":
    main()
