"""topic_relay_node: republishes ~input on ~output byte for byte, on one ROS master.

In simulation and tests the bot and the lab share one master, so nothing crosses a bridge:
this relay makes the rescue center's /<veh>/fsm_mode carry the bot's /<veh>/fsm_node/mode,
as the acquisition bridge does between two masters. The type is taken from the first
message's connection header, so the relay works for any message; ~latch (default true) keeps
the last message for late subscribers, as the latched FSM mode needs.
"""
from dataclasses import dataclass

import rospy

from city_rescue.ros.params import private_params


@dataclass(frozen=True)
class RelaySettings:
    input: str = ""                  # both required, two different topics
    output: str = ""
    latch: bool = True               # keep the last message for late subscribers


def relay_class(header):
    """A raw-bytes message class advertising the type, md5sum and definition of `header`."""
    return type("Relayed", (rospy.AnyMsg,), {"__slots__": (), "_type": header["type"],
                                              "_md5sum": header["md5sum"],
                                              "_full_text": header.get("message_definition", "")})


class TopicRelay:
    def __init__(self, input_topic, output_topic, latch):
        self.output_topic, self.latch = output_topic, latch
        self.publisher = None
        self.subscriber = rospy.Subscriber(input_topic, rospy.AnyMsg, self.on_message, queue_size=10)

    def on_message(self, msg):
        header = msg._connection_header
        if self.publisher is None or self.publisher.data_class._md5sum != header["md5sum"]:
            if self.publisher is not None:
                self.publisher.unregister()
            self.publisher = rospy.Publisher(self.output_topic, relay_class(header), queue_size=10,
                                             latch=self.latch)
            rospy.loginfo("relay: %s -> %s as %s", self.subscriber.resolved_name,
                          self.publisher.resolved_name, header["type"])
        self.publisher.publish(msg)


def main():
    rospy.init_node("topic_relay_node")
    settings = private_params(RelaySettings)
    input_topic, output_topic = settings.input, settings.output
    if not input_topic or not output_topic or rospy.resolve_name(input_topic) == rospy.resolve_name(output_topic):
        rospy.logfatal("relay: ~input and ~output must name two different topics (got %r, %r)",
                       input_topic, output_topic)
        raise SystemExit(1)
    TopicRelay(input_topic, output_topic, settings.latch)
    rospy.spin()
