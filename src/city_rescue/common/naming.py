"""Names that tie a bot number to its ROS namespace and its roof AprilTag.

Duckietown convention (apriltagsDB): tag 399 + N sits on autobotN, and robot
hostnames carry at least two digits (autobot01, autobot26, autobot101).
"""
import re

TAG_OFFSET = 399
_VEH_PATTERN = re.compile(r"^autobot(\d+)$")
_TOWER_PATTERN = re.compile(r"^/?(watchtower(\d{2,3}))(?:/.*)?$")


def veh_name(bot_number):
    """ROS namespace of bot N, e.g. 5 -> 'autobot05', 26 -> 'autobot26'."""
    return "autobot%02d" % int(bot_number)


def bot_number(veh):
    """Inverse of veh_name; None for a name that is not an autobot."""
    match = _VEH_PATTERN.match(veh.strip("/"))
    return int(match.group(1)) if match else None


def tag_for_bot(bot):
    return TAG_OFFSET + int(bot)


def bot_for_tag(tag_id):
    """Default tag -> bot mapping: tags 400..439 are autobots 1..40, others are not bots."""
    bot = int(tag_id) - TAG_OFFSET
    return bot if 1 <= bot <= 40 else None


def tower_number(name):
    """Number of a watchtower hostname: 'watchtower05' -> 5, 'watchtower101' -> 101; None
    for a name that is not a watchtower."""
    match = _TOWER_PATTERN.match(name or "")
    return int(match.group(2)) if match else None


def tower_name(frame_id):
    """Watchtower hostname in a frame id ('watchtower05', '/watchtower101/camera'), or None."""
    match = _TOWER_PATTERN.match(frame_id or "")
    return match.group(1) if match else None
