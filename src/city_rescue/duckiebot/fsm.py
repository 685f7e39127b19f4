"""Duckiebot finite-state machine (docs/interfaces.md section 3), without ROS.

The configuration uses dt-core's fsm_node schema (initial_state, events, nodes,
global_transitions, states), so one YAML drives both this engine and dt-core's
own node. Validation happens once, up front: a config that names an unknown
state, event or node, or an event without topic / msg_type / trigger, is refused
with a message naming the problem instead of misbehaving on the road.
"""
from dataclasses import dataclass

SUPPORTED_EVENT_TYPES = ("BoolStamped",)
CONFIG_KEYS = ("initial_state", "events", "nodes", "global_transitions", "states")   # dt-core's schema


class FsmConfigError(ValueError):
    """The FSM configuration cannot be used; the message names the problem."""


@dataclass(frozen=True)
class EventSpec:
    name: str
    topic: str
    msg_type: str
    trigger: bool


@dataclass(frozen=True)
class StateSpec:
    name: str
    transitions: dict      # event name -> target state
    active_nodes: tuple    # node keys switched on in this state


@dataclass(frozen=True)
class FsmConfig:
    initial_state: str
    events: dict               # event name -> EventSpec
    nodes: dict                # node key -> switch topic
    global_transitions: dict   # event name -> target state
    states: dict               # state name -> StateSpec

    def events_on_topic(self, topic):
        """Events a message on `topic` can fire (an on/off pair shares one topic)."""
        return [event for event in self.events.values() if event.topic == topic]

    def event_topics(self):
        return sorted({event.topic for event in self.events.values()})


def _mapping(value, where, source):
    if value is None:
        return {}
    if not isinstance(value, dict):
        raise FsmConfigError("%s: %s must be a mapping, got %r" % (source, where, value))
    return value


def _parse_event(name, spec, source):
    where = "events.%s" % name
    if not isinstance(spec, dict):
        raise FsmConfigError("%s: %s must be a mapping with topic, msg_type and trigger" % (source, where))
    for key in ("topic", "msg_type", "trigger"):
        if key not in spec:
            raise FsmConfigError("%s: %s has no '%s'" % (source, where, key))
    topic, msg_type, trigger = spec["topic"], spec["msg_type"], spec["trigger"]
    if not isinstance(topic, str) or not topic.strip("/"):
        raise FsmConfigError("%s: %s.topic must be a non-empty topic name, got %r" % (source, where, topic))
    if msg_type not in SUPPORTED_EVENT_TYPES:
        raise FsmConfigError("%s: %s.msg_type %r is not supported (supported: %s)"
                             % (source, where, msg_type, ", ".join(SUPPORTED_EVENT_TYPES)))
    if not isinstance(trigger, bool):
        raise FsmConfigError("%s: %s.trigger must be True or False, got %r" % (source, where, trigger))
    return EventSpec(name, topic, msg_type, trigger)


def _check_transitions(transitions, where, events, states, source):
    for event, target in transitions.items():
        if event not in events:
            raise FsmConfigError("%s: %s uses undeclared event %r" % (source, where, event))
        if target not in states:
            raise FsmConfigError("%s: %s.%s goes to undeclared state %r" % (source, where, event, target))
    return dict(transitions)


def parse_config(params, source="fsm config"):
    """Validate a dt-core style FSM dict and return an FsmConfig; raises FsmConfigError."""
    if not isinstance(params, dict):
        raise FsmConfigError("%s: expected a mapping with initial_state, events, nodes, "
                             "global_transitions, states" % source)
    for key in ("initial_state", "states", "events"):
        if key not in params:
            raise FsmConfigError("%s: missing '%s'" % (source, key))
    unknown = sorted(set(params) - set(CONFIG_KEYS), key=str)
    if unknown:
        raise FsmConfigError("%s: unknown keys %s (known: %s)" % (source, unknown, sorted(CONFIG_KEYS)))
    raw_states = _mapping(params["states"], "states", source)
    if not raw_states:
        raise FsmConfigError("%s: 'states' declares no state" % source)
    events = {name: _parse_event(name, spec, source)
              for name, spec in _mapping(params["events"], "events", source).items()}
    nodes = _mapping(params.get("nodes"), "nodes", source)
    for key, topic in nodes.items():
        if not isinstance(topic, str) or not topic.strip("/"):
            raise FsmConfigError("%s: nodes.%s must be a switch topic name, got %r" % (source, key, topic))
    global_transitions = _check_transitions(
        _mapping(params.get("global_transitions"), "global_transitions", source),
        "global_transitions", events, raw_states, source)
    states = {}
    for name, spec in raw_states.items():
        spec = _mapping(spec, "states.%s" % name, source)
        transitions = _check_transitions(
            _mapping(spec.get("transitions"), "states.%s.transitions" % name, source),
            "states.%s.transitions" % name, events, raw_states, source)
        active = spec.get("active_nodes") or []
        if not isinstance(active, list):
            raise FsmConfigError("%s: states.%s.active_nodes must be a list" % (source, name))
        for node in active:
            if node not in nodes:
                raise FsmConfigError("%s: states.%s.active_nodes names undeclared node %r" % (source, name, node))
        states[name] = StateSpec(name, transitions, tuple(active))
    initial = params["initial_state"]
    if initial not in states:
        raise FsmConfigError("%s: initial_state %r is not a declared state" % (source, initial))
    return FsmConfig(initial, events, dict(nodes), global_transitions, states)


class StateMachine:
    """Current state plus the bookkeeping of which node switches were already sent."""

    def __init__(self, config):
        self.config = config
        self.state = config.initial_state
        self._sent_switches = None

    def target_for(self, event):
        """Where `event` leads from the current state: state transition first, then global."""
        transitions = self.config.states[self.state].transitions
        if event in transitions:
            return transitions[event]
        return self.config.global_transitions.get(event)

    def fire(self, event):
        """Apply `event`; returns the new state (also for a self-transition) or None."""
        target = self.target_for(event)
        if target is not None:
            self.state = target
        return target

    def on_message(self, topic, data):
        """A BoolStamped arrived on `topic`: fire each matching event, return the states entered."""
        entered = []
        for event in self.config.events_on_topic(topic):
            if event.trigger == bool(data):
                target = self.fire(event.name)
                if target is not None:
                    entered.append(target)
        return entered

    def set_state(self, state):
        if state not in self.config.states:
            raise ValueError("unknown state %r (declared: %s)" % (state, ", ".join(sorted(self.config.states))))
        self.state = state

    def switch_updates(self):
        """Node switches to publish for the current state: all the first time, later only changes."""
        active = set(self.config.states[self.state].active_nodes)
        wanted = {node: node in active for node in self.config.nodes}
        if self._sent_switches is None:
            updates = dict(wanted)
        else:
            updates = {node: on for node, on in wanted.items() if self._sent_switches.get(node) != on}
        self._sent_switches = wanted
        return updates
