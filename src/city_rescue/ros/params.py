"""A node's private parameters (its rosparam tree) into parameter dataclasses (common/params).

Launch files set ~config_file to the YAML file they load into the node, so that a typo or a
bad value stops the node naming that file and the key; without it the node's private
namespace is named."""
import xmlrpc.client

import rosgraph
import rospy

from city_rescue.common.params import ParamError, field_names, from_dict, split_from_dict

SOURCE_KEY = "config_file"


def source_of_params():
    """What error messages name: the node's config file, else its private namespace."""
    return rospy.get_param("~" + SOURCE_KEY, "") or "private params of %s" % rospy.get_name()


def private_params(*classes, ignore=()):
    """The node's private parameters, every key checked: one class takes them all, several
    split them by field name (a key no class has is a typo). Logs a fatal error naming the
    file and the key and exits on a bad one."""
    values = rospy.get_param("~", {})
    ignore = tuple(ignore) + (SOURCE_KEY,)
    try:
        if len(classes) == 1:
            return from_dict(classes[0], values, source_of_params(), ignore=ignore)
        return split_from_dict(values, source_of_params(), *classes, ignore=ignore)
    except ParamError as error:
        rospy.logfatal("%s: refusing to start: %s", rospy.get_name(), error)
        raise SystemExit(1)


def private_mapping():
    """(source, the node's whole private tree but ~config_file): for the duckiebot nodes whose
    core checks every key itself (fsm.parse_config, car_cmd_switch.load_switch_file,
    bridge.parse_config)."""
    values = dict(rospy.get_param("~", {}))
    values.pop(SOURCE_KEY, None)
    return source_of_params(), values


def live_params(cls):
    """`cls` from the node's private parameters as they are now: for the few that a user sets
    while the node runs (the 2019 rosparam procedures). A bad value is warned about (rate
    limited) and gives None: the node keeps what it does."""
    values = {key: rospy.get_param("~" + key) for key in field_names(cls)
              if rospy.has_param("~" + key)}
    try:
        return from_dict(cls, values, source_of_params())
    except ParamError as error:
        rospy.logwarn_throttle(10.0, "%s: ignoring %s" % (rospy.get_name(), error))
        return None


def get_params(names):
    """{name: value} of many parameters (names resolved as rospy.get_param does) in one request
    to the master, an XML-RPC multicall; a name that is not set is left out. Asking for each of
    100 bots' parameters one request at a time, or for the namespace that also holds every
    agent's whole configuration, cost the centre most of a core."""
    names = list(names)
    if not names:
        return {}
    batch = xmlrpc.client.MultiCall(xmlrpc.client.ServerProxy(rosgraph.get_master_uri()))
    caller = rospy.get_name()
    for name in names:
        batch.getParam(caller, rospy.resolve_name(name))
    return {name: value for name, (code, _, value) in zip(names, batch()) if code == 1}
