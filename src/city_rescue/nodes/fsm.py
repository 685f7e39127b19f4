"""Duckiebot FSM node: BoolStamped events in, latched ~mode and node switches out.

The configuration (dt-core schema) is read from the private parameters; a config
that fails validation stops the node with a fatal message naming the problem.
"""
import sys
import threading

import rospy

from city_rescue.duckiebot.fsm import FsmConfigError, StateMachine, parse_config
from city_rescue.msg import BoolStamped, FSMState
from city_rescue.srv import SetFSMState, SetFSMStateResponse
from city_rescue.ros.params import private_mapping


class FsmNode:
    def __init__(self, config):
        self.machine = StateMachine(config)
        self.lock = threading.Lock()  # event callbacks of different topics run in parallel threads
        self.mode_pub = rospy.Publisher("~mode", FSMState, queue_size=1, latch=True)
        self.switch_pubs = {node: rospy.Publisher(topic, BoolStamped, queue_size=1, latch=True)
                            for node, topic in config.nodes.items()}
        self.subscribers = [rospy.Subscriber(topic, BoolStamped, self.on_event, callback_args=topic,
                                             queue_size=10)
                            for topic in config.event_topics()]
        self.service = rospy.Service("~set_state", SetFSMState, self.on_set_state)
        self.publish(rospy.Time.now())

    def publish(self, stamp):
        mode = FSMState(state=self.machine.state)
        mode.header.stamp = stamp
        self.mode_pub.publish(mode)
        for node, on in self.machine.switch_updates().items():
            switch = BoolStamped(data=on)
            switch.header.stamp = stamp
            self.switch_pubs[node].publish(switch)

    def on_event(self, msg, topic):
        with self.lock:
            before = self.machine.state
            for state in self.machine.on_message(topic, msg.data):
                rospy.loginfo("fsm: %s -> %s (%s = %s)", before, state, topic, msg.data)
                self.publish(msg.header.stamp)
                before = state

    def on_set_state(self, request):
        with self.lock:
            try:
                self.machine.set_state(request.state)
            except ValueError as err:
                rospy.logwarn("fsm: ~set_state refused: %s", err)
                raise rospy.ServiceException(str(err))
            rospy.loginfo("fsm: state forced to %s", request.state)
            self.publish(rospy.Time.now())
        return SetFSMStateResponse()


def main():
    rospy.init_node("fsm_node")
    source, params = private_mapping()
    try:
        config = parse_config(params, source)
    except FsmConfigError as err:
        rospy.logfatal("fsm: refusing to start: %s", err)
        sys.exit(1)
    FsmNode(config)
    rospy.loginfo("fsm: started in %s with %d events, %d node switches",
                  config.initial_state, len(config.events), len(config.nodes))
    rospy.spin()
