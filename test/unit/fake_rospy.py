"""rospy without a master, for pytest tests of the node modules (city_rescue.nodes.*): the
publishers a node creates keep what it publishes, its subscribers' callbacks can be called
directly, its timers' callbacks are run by run_timers(), parameters live in a dict and the
clock is set by the test."""
import rospy
import tf2_ros


class FakePublisher:
    def __init__(self, ros, name, data_class, **_options):
        self.name, self.data_class, self.messages = name, data_class, []
        ros.publishers.setdefault(name, []).append(self)

    def publish(self, msg):
        self.messages.append(msg)

    def get_num_connections(self):
        return 1


class FakeTfBuffer:
    """tf2_ros.Buffer without a master: static transforms kept, every look-up fails."""

    def __init__(self, *_args, **_kwargs):
        self.static = []

    def set_transform_static(self, transform, _authority):
        self.static.append(transform)

    def lookup_transform(self, target, source, _time, *_args):
        raise tf2_ros.LookupException("%s -> %s: no transform in the fake buffer" % (target, source))


class FakeRos:
    """Install with install(monkeypatch); `now` is the ROS time in seconds."""

    def __init__(self, params=None, now=100.0):
        self.params = dict(params or {})
        self.now = now
        self.publishers = {}    # topic -> [FakePublisher]
        self.callbacks = {}     # topic -> [(callback, callback_args)]
        self.logs = []          # (level, text)
        self.transforms = []    # what TF broadcasters sent
        self.timers = []        # callbacks of the rospy.Timers created

    def install(self, monkeypatch, node_name="/test_node"):
        ros = self
        monkeypatch.setattr(rospy, "Publisher", lambda name, data_class, **kw:
                            FakePublisher(ros, name, data_class, **kw))
        monkeypatch.setattr(rospy, "Subscriber", self._subscribe)
        monkeypatch.setattr(rospy, "Service", lambda *args, **kwargs: None)
        monkeypatch.setattr(rospy, "Timer", lambda _period, callback, *args, **kwargs:
                            self.timers.append(callback))
        monkeypatch.setattr(rospy, "get_name", lambda: node_name)
        monkeypatch.setattr(rospy, "get_param", self._get_param)
        monkeypatch.setattr(rospy, "set_param", self._set_param)
        monkeypatch.setattr(rospy, "has_param", lambda name: self._key(name) in self.params)
        monkeypatch.setattr(rospy, "get_time", lambda: self.now)
        monkeypatch.setattr(tf2_ros, "Buffer", FakeTfBuffer)
        monkeypatch.setattr(tf2_ros, "TransformBroadcaster", lambda: self)
        monkeypatch.setattr(rospy.Time, "now", staticmethod(lambda: rospy.Time.from_sec(self.now)))
        for level in ("logdebug", "loginfo", "logwarn", "logerr", "logfatal"):
            monkeypatch.setattr(rospy, level, self._logger(level))
            monkeypatch.setattr(rospy, level + "_throttle", self._throttled_logger(level))
        return self

    def _subscribe(self, name, _data_class, callback, callback_args=None, **_options):
        self.callbacks.setdefault(name, []).append((callback, callback_args))

    @staticmethod
    def _key(name):
        return name[1:] if name.startswith("~") else name

    def _get_param(self, name, default=KeyError):
        key = self._key(name)
        if key == "":        # the whole private namespace
            return {k: v for k, v in self.params.items() if not k.startswith("/")}
        if key in self.params:
            return self.params[key]
        if default is KeyError:
            raise KeyError(name)
        return default

    def _set_param(self, name, value):
        self.params[self._key(name)] = value

    def _logger(self, level):
        return lambda text, *args: self.logs.append((level, text % args if args else text))

    def _throttled_logger(self, level):
        return lambda _period, text, *args: self.logs.append((level, text % args if args else text))

    def sendTransform(self, transform):     # the node's TransformBroadcaster
        self.transforms.append(transform)

    def deliver(self, topic, msg):
        """Call every callback subscribed to `topic`, as rospy would on a message."""
        for callback, args in self.callbacks[topic]:
            callback(msg) if args is None else callback(msg, args)

    def run_timers(self):
        """Fire every timer once, as rospy would when their periods have passed."""
        for callback in self.timers:
            callback(None)

    def published(self, topic):
        return [m for publisher in self.publishers.get(topic, []) for m in publisher.messages]

    def warnings(self):
        return [text for level, text in self.logs if level in ("logwarn", "logerr", "logfatal")]
