"""Angle wrapping: one convention for every module, (-pi, pi] and (-180, 180]."""
import math


def wrap_angle(angle):
    """Radians wrapped to (-pi, pi]."""
    wrapped = math.fmod(angle, 2.0 * math.pi)
    if wrapped > math.pi:
        wrapped -= 2.0 * math.pi
    elif wrapped <= -math.pi:
        wrapped += 2.0 * math.pi
    return wrapped + 0.0


def wrap_degrees(angle_deg):
    """Degrees wrapped to (-180, 180] (never -0.0, so printed headings stay tidy)."""
    wrapped = math.fmod(angle_deg, 360.0)
    if wrapped > 180.0:
        wrapped -= 360.0
    elif wrapped <= -180.0:
        wrapped += 360.0
    return wrapped + 0.0


def heading_difference_deg(a, b):
    """a - b in degrees, wrapped to (-180, 180]."""
    return wrap_degrees(a - b)
