"""Checks shared by the from_dict constructors of parameter dataclasses: a typo or a bad
value in a config file must stop the node with a message naming the source, never pass."""
from dataclasses import fields


def reject_unknown_keys(cls, values, source, also_allowed=()):
    """Raise ValueError naming `source` when `values` has a key that is no field of `cls`."""
    known = {f.name for f in fields(cls)}
    unknown = sorted(set(values) - known - set(also_allowed))
    if unknown:
        raise ValueError("%s: unknown keys %s (known: %s)" % (source, unknown, sorted(known)))


def value_range(value, name, source, positive=False):
    """A [low, high] pair of floats with 0 <= low (0 < low when `positive`) and low <= high."""
    try:
        low, high = (float(v) for v in value)
    except (TypeError, ValueError):
        raise ValueError("%s: %s must be [low, high], got %r" % (source, name, value))
    if (low <= 0.0 if positive else low < 0.0) or low > high:
        raise ValueError("%s: %s must be [low, high] with %s low <= high, got %r"
                         % (source, name, "0 <" if positive else "0 <=", value))
    return low, high
