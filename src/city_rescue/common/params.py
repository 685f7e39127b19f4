"""One way to build a parameter dataclass from a dict (a YAML file, a node's rosparam tree).

The dataclass defaults are the only defaults: a key that is missing keeps its default, a key
that is no field (a typo), a value of the wrong type, not finite or out of range raises
ParamError naming the source (the file) and the key, so that the node stops at start.
Ranges and choices are declared on the field:

    @dataclass(frozen=True)
    class FusionParams:
        window: float = param(0.06, low=0.0)                  # s
        mode: str = param("full_chain", choices=MODES)
        sources: tuple = param(("tf",), items=("tf", "config"))

A class may declare checks for all its number fields at once (a field's own param() wins):

    @dataclass
    class PlannerParams:
        PARAM_CHECKS = {"low": 0.0, "low_open": True}      # every number > 0
        cell: float = 0.04

Types are the fields' annotations: bool (true/false only), int (whole numbers), float (any
finite number), str, tuple (a list in YAML), Tuple[float, float] (a [low, high] pair),
Optional[...] (null allowed) and nested parameter dataclasses (a mapping, merged with the
nested defaults).
"""
import dataclasses
import math
import typing



class ParamError(ValueError):
    """A bad parameter; the message names the source and the key."""


def param(default=dataclasses.MISSING, *, factory=dataclasses.MISSING, low=None, high=None,
          low_open=False, choices=None, items=None, finite=True, ordered=False, key=None):
    """A dataclass field with checks: low <= value <= high (low < value with low_open),
    value in choices, every element of a sequence in items, finite numbers (unless
    finite=False), a pair with first <= second (ordered). `key`: its name in the config
    file when that is not the field's name. `factory` instead of `default` for a mutable
    default (a nested non-frozen dataclass)."""
    metadata = {"low": low, "high": high, "low_open": low_open, "choices": choices,
                "items": items, "finite": finite, "ordered": ordered, "key": key}
    return dataclasses.field(default=default, default_factory=factory, metadata=metadata)


def _key(spec):
    return spec.metadata.get("key") or spec.name


def field_names(cls):
    """The keys a config file may hold for `cls`."""
    return [_key(f) for f in dataclasses.fields(cls)]


def from_dict(cls, values, source, base=None, ignore=()):
    """An instance of the parameter dataclass `cls` from `values` (a dict; None = {}).

    Keys missing from `values` keep the value of `base` (default: the dataclass defaults).
    Keys in `ignore` are accepted and left out (e.g. metadata a calibration file carries)."""
    if values is None:
        values = {}
    if not isinstance(values, dict):
        raise ParamError("%s must be a mapping, got %r" % (source, values))
    known = field_names(cls)
    _reject_unknown(values, known, ignore, source)
    hints = typing.get_type_hints(cls)
    class_checks = getattr(cls, "PARAM_CHECKS", {})
    converted = {}
    for spec in dataclasses.fields(cls):
        if _key(spec) not in values:
            continue
        key = "%s: %s" % (source, _key(spec))
        nested_base = getattr(base, spec.name) if base is not None else _default(spec)
        checks = dict(class_checks, **{k: v for k, v in spec.metadata.items() if v is not None})
        converted[spec.name] = _convert(values[_key(spec)], hints[spec.name], checks, key,
                                        nested_base)
    try:
        return dataclasses.replace(base, **converted) if base is not None else cls(**converted)
    except ParamError:
        raise
    except (TypeError, ValueError) as error:
        raise ParamError("%s: %s" % (source, error)) from None


def _default(spec):
    if spec.default is not dataclasses.MISSING:
        return spec.default
    if spec.default_factory is not dataclasses.MISSING:
        return spec.default_factory()
    return None


def split_from_dict(values, source, *classes, ignore=()):
    """One flat mapping (one YAML file) shared by several parameter dataclasses: each key goes
    to the class that has it as a field; a key no class has is an error. A tuple of instances."""
    values = {} if values is None else values
    if not isinstance(values, dict):
        raise ParamError("%s must be a mapping, got %r" % (source, values))
    owned = [set(field_names(cls)) for cls in classes]
    _reject_unknown(values, set().union(*owned), ignore, source)
    return tuple(from_dict(cls, {k: v for k, v in values.items() if k in names}, source)
                 for cls, names in zip(classes, owned))


def _reject_unknown(values, known, ignore, source):
    unknown = sorted(set(values) - set(known) - set(ignore), key=str)
    if unknown:
        raise ParamError("%s: unknown keys %s (known: %s)" % (source, unknown, sorted(known)))


def _convert(value, kind, checks, key, base):
    origin = typing.get_origin(kind)
    arguments = typing.get_args(kind)
    if origin is typing.Union and type(None) in arguments:       # Optional[X]
        if value is None:
            return None
        kind = next(a for a in arguments if a is not type(None))
        origin, arguments = typing.get_origin(kind), typing.get_args(kind)
    if dataclasses.is_dataclass(kind):
        return from_dict(kind, value, key, base=base if base is not None else kind())
    if kind is bool:
        if not isinstance(value, bool):
            raise ParamError("%s must be true or false, got %r" % (key, value))
        return value
    if kind is int:
        number = _number(value, key)
        if number != int(number):
            raise ParamError("%s must be a whole number, got %r" % (key, value))
        return _in_range(int(number), checks, key)
    if kind is float:
        return _in_range(_number(value, key, checks.get("finite", True)), checks, key)
    if kind is str:
        if not isinstance(value, str):
            raise ParamError("%s must be a string, got %r" % (key, value))
        return _in_choices(value, checks, key)
    if origin is tuple and arguments and arguments[-1] is not Ellipsis:   # fixed-length tuple
        items = _sequence(value, key)
        if len(items) != len(arguments):
            raise ParamError("%s must be a list of %d values, got %r" % (key, len(arguments), value))
        pair = tuple(_convert(v, a, checks, "%s[%d]" % (key, i), None)
                     for i, (v, a) in enumerate(zip(items, arguments)))
        if checks.get("ordered") and list(pair) != sorted(pair):
            raise ParamError("%s must be [low, high] with low <= high, got %r" % (key, value))
        return pair
    if kind is tuple or origin is tuple or kind is list or origin is list:
        items = _sequence(value, key)
        allowed = checks.get("items")
        if allowed is not None:
            wrong = [v for v in items if v not in allowed]
            if wrong or not items:
                raise ParamError("%s must be a non-empty list of %s, got %r"
                                 % (key, ", ".join(map(str, allowed)), value))
        return tuple(items) if (kind is tuple or origin is tuple) else list(items)
    return _in_choices(value, checks, key)


def _number(value, key, finite=True):
    if isinstance(value, bool) or not isinstance(value, (int, float)):
        raise ParamError("%s must be a number, got %r" % (key, value))
    if finite and not math.isfinite(value):
        raise ParamError("%s must be finite, got %r" % (key, value))
    return float(value)


def _sequence(value, key):
    if not isinstance(value, (list, tuple)):
        raise ParamError("%s must be a list, got %r" % (key, value))
    return list(value)


def _in_range(number, checks, key):
    low, high = checks.get("low"), checks.get("high")
    if low is not None and (number <= low if checks.get("low_open") else number < low):
        raise ParamError("%s must be %s %g, got %r" % (key, ">" if checks.get("low_open") else ">=",
                                                       low, number))
    if high is not None and number > high:
        raise ParamError("%s must be <= %g, got %r" % (key, high, number))
    return _in_choices(number, checks, key)


def _in_choices(value, checks, key):
    choices = checks.get("choices")
    if choices is not None and value not in choices:
        raise ParamError("%s must be one of %s, got %r" % (key, ", ".join(map(str, choices)), value))
    return value
