"""Checks shared by the from_dict constructors of parameter dataclasses: a typo or a bad
value in a config file must stop the node with a message naming the source, never pass."""
import math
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


def finite_number(value, name, source, low=None, high=None, low_open=False):
    """A finite float in [low, high] (low excluded when `low_open`); bools and strings are
    refused (YAML `.inf`, `"1.0"` and `true` are typos, not numbers)."""
    if isinstance(value, bool) or not isinstance(value, (int, float)):
        raise ValueError("%s: %s must be a number, got %r" % (source, name, value))
    number = float(value)
    if not math.isfinite(number):
        raise ValueError("%s: %s must be finite, got %r" % (source, name, value))
    if low is not None and (number <= low if low_open else number < low):
        raise ValueError("%s: %s must be %s %g, got %r" % (source, name, ">" if low_open else ">=",
                                                           low, value))
    if high is not None and number > high:
        raise ValueError("%s: %s must be <= %g, got %r" % (source, name, high, value))
    return number
