"""Which roof AprilTag belongs to which vehicle: the tag database.

A vehicle has a name (its ROS namespace: /<name>/simple_loc/pose, /<name>/recovery_mode,
its rescue agent), a number (the bot id of /simple_loc_bots and the other 2019 numeric
interfaces) and optionally a model (DB19, DB21: the roof tag's mount, bot_pose.MOUNTS)
or its own mount.

Default: the Duckietown convention (tag 399 + N is autobotNN, number N,
city_rescue.common.naming). A database file replaces it; these layouts are read:
- the 2019 text format, one `tag_id:bot_number` per line (lines without digits and
  `#` comments are ignored), e.g. `425:26`;
- plain YAML `{tag: name or number}`, e.g. `{401: bwstod, 425: 26}`, optionally under
  `tags:`; a value may also be a mapping {name, number, model, mount};
- Duckietown's tag database (apriltagsDB.yaml): a list of {tag_id, tag_type,
  vehicle_name, ...}; entries whose tag_type is not Vehicle are skipped.
A named vehicle's number is N for autobotNN, else tag - 399 (its tag's autobot slot),
else the tag id; numbers must be unique.
"""
import re
from dataclasses import dataclass
from typing import Optional

import yaml

from city_rescue.common.naming import TAG_OFFSET, bot_for_tag, bot_number, veh_name
from city_rescue.localization.bot_pose import MOUNTS, TagMount
from city_rescue.common.errors import FileProblem

_TEXT_LINE = re.compile(r"^\s*(\d+)\s*:\s*(\d+)\s*$")
# A ROS graph name component: the vehicle's namespace.
_VEHICLE_NAME = re.compile(r"^[A-Za-z][A-Za-z0-9_]*$")
_MOUNT_KEYS = set(TagMount.__dataclass_fields__)


class TagMappingError(FileProblem):
    """A tag database file that cannot be used."""


@dataclass(frozen=True)
class Vehicle:
    name: str
    number: int
    model: str = ""                   # "" : the node's default mount
    mount: Optional[TagMount] = None  # its own mount (wins over the model's)

    def tag_mount(self, default):
        """The roof tag's mount on this vehicle: own, else its model's, else `default`."""
        if self.mount is not None:
            return self.mount
        return MOUNTS.get(self.model, default)


class TagMapping:
    """tag id -> Vehicle; `table` None means the Duckietown convention."""

    def __init__(self, table=None, source="Duckietown convention (tag 399+N)"):
        self._table = None if table is None else {
            int(tag): v if isinstance(v, Vehicle) else _vehicle(int(tag), v, source)
            for tag, v in table.items()}
        self._by_number = {v.number: v for v in (self._table or {}).values()}
        self.source = source

    def vehicle_for(self, tag_id):
        """The Vehicle carrying a tag, or None for a tag that is on no known vehicle."""
        if self._table is None:
            number = bot_for_tag(tag_id)
            return Vehicle(veh_name(number), number) if number is not None else None
        return self._table.get(int(tag_id))

    def bot_for(self, tag_id):
        """Number of the vehicle carrying a tag, or None."""
        vehicle = self.vehicle_for(tag_id)
        return vehicle.number if vehicle else None

    def vehicle_by_number(self, number):
        if self._table is None:
            return Vehicle(veh_name(number), int(number))
        return self._by_number.get(int(number))

    def name_for_number(self, number):
        """Vehicle name of a number; autobotNN for numbers the database does not hold."""
        vehicle = self.vehicle_by_number(number)
        return vehicle.name if vehicle else veh_name(number)

    def number_for_name(self, name):
        """Number of a vehicle name, None when the database holds no such vehicle (autobotNN
        names a number the database does not hold, as name_for_number does)."""
        if self._table is None:
            return bot_number(name)
        number = next((v.number for v in self._table.values() if v.name == name), None)
        if number is None:
            number = bot_number(name)
            if number in self._by_number:
                return None
        return number

    def tag_for_number(self, number):
        """The roof tag of vehicle `number` (tag 399 + N for numbers the database does not hold)."""
        if self._table is not None:
            for tag, vehicle in self._table.items():
                if vehicle.number == int(number):
                    return tag
        return TAG_OFFSET + int(number)

    def untagged(self, numbers):
        """The numbers whose roof tag this mapping does not read back as them: a database that
        does not hold them gives them tag 399 + N, another vehicle's or no vehicle's (the
        convention ends at autobot40), so the towers would never localize them."""
        return [int(n) for n in numbers if self.bot_for(self.tag_for_number(n)) != int(n)]

    def vehicles(self):
        return sorted((self._table or {}).values(), key=lambda v: v.number)

    def __len__(self):
        return 40 if self._table is None else len(self._table)


def load_tag_mapping(path):
    """Database from a file in any layout; an empty path gives the default convention."""
    if not path:
        return TagMapping()
    try:
        with open(path) as stream:
            text = stream.read()
    except OSError as error:
        raise TagMappingError(path, "cannot read: %s" % error.strerror)
    return TagMapping(parse_tag_database(text, path), source=path)


def parse_tag_mapping(text, source="<text>"):
    """{tag: number} of a database text (any layout)."""
    return {tag: vehicle.number for tag, vehicle in parse_tag_database(text, source).items()}


def parse_tag_database(text, source="<text>"):
    """{tag: Vehicle} from the text of a database file (module docstring)."""
    lines = [line.split("#", 1)[0] for line in text.splitlines()]
    meaningful = [line for line in lines if any(ch.isdigit() for ch in line)]
    matches = [_TEXT_LINE.match(line) for line in meaningful]
    if meaningful and all(matches):
        table = {}
        for match in matches:
            number = int(match.group(2))
            _add(table, int(match.group(1)), _numbered(number, source, match.group(1)), source)
        return table
    try:
        data = yaml.safe_load(text)
    except yaml.YAMLError as error:
        raise TagMappingError(source, "neither `tag:bot` lines nor YAML: %s" % error)
    if isinstance(data, list):
        return _duckietown_db(data, source)
    if isinstance(data, dict) and set(data) == {"tags"}:
        data = data["tags"]
    if not isinstance(data, dict) or not data:
        raise TagMappingError(source, "expected `tag:bot` lines, a YAML mapping tag -> vehicle "
                              "or Duckietown's list of {tag_id, tag_type, vehicle_name}")
    table = {}
    for tag, value in data.items():
        if not isinstance(tag, int) or isinstance(tag, bool):
            raise TagMappingError(source, "tag %r must be an integer" % (tag,))
        _add(table, tag, _vehicle(tag, value, source), source)
    return table


def _duckietown_db(entries, source):
    table = {}
    for entry in entries:
        if not isinstance(entry, dict) or "tag_id" not in entry:
            raise TagMappingError(source, "entry %r has no tag_id" % (entry,))
        if str(entry.get("tag_type") or "").lower() != "vehicle":
            continue
        tag = entry["tag_id"]
        if not isinstance(tag, int) or isinstance(tag, bool):
            raise TagMappingError(source, "tag_id %r must be an integer" % (tag,))
        name = entry.get("vehicle_name")
        _add(table, tag, _vehicle(tag, name if name else _default_number(tag, source), source),
             source)
    if not table:
        raise TagMappingError(source, "no entry with tag_type Vehicle")
    return table


def _vehicle(tag, value, source):
    if isinstance(value, bool):
        raise TagMappingError(source, "tag %d -> %r: not a vehicle" % (tag, value))
    if isinstance(value, int):
        return _numbered(value, source, tag)
    if isinstance(value, str):
        return Vehicle(_name(value, tag, source), _number_of(value, tag))
    if isinstance(value, dict):
        unknown = set(value) - {"name", "number", "model", "mount"}
        if unknown or "name" not in value:
            raise TagMappingError(source, "tag %d: expected {name, number, model, mount}, got %r"
                                  % (tag, value))
        name = _name(value["name"], tag, source)
        number = value.get("number", _number_of(name, tag))
        if not isinstance(number, int) or isinstance(number, bool) or number < 1:
            raise TagMappingError(source, "tag %d: number must be an integer >= 1" % tag)
        model = str(value.get("model", ""))
        if model and model not in MOUNTS:
            raise TagMappingError(source, "tag %d: unknown model %r (models: %s)"
                                  % (tag, model, ", ".join(MOUNTS)))
        return Vehicle(name, number, model, _mount(value.get("mount"), tag, source))
    raise TagMappingError(source, "tag %d -> %r: expected a vehicle name or number" % (tag, value))


def _mount(value, tag, source):
    if value is None:
        return None
    if not isinstance(value, dict) or set(value) - _MOUNT_KEYS:
        raise TagMappingError(source, "tag %d: mount must be a mapping of %s"
                              % (tag, ", ".join(sorted(_MOUNT_KEYS))))
    try:
        return TagMount(**{k: float(v) for k, v in value.items()})
    except (TypeError, ValueError) as error:
        raise TagMappingError(source, "tag %d: bad mount (%s)" % (tag, error))


def _name(value, tag, source):
    if not isinstance(value, str) or not _VEHICLE_NAME.match(value):
        raise TagMappingError(source, "tag %d: %r is not a vehicle name (letters, digits, _; "
                              "a ROS namespace)" % (tag, value))
    return value


def _number_of(name, tag):
    number = bot_number(name)
    if number is not None:
        return number
    return tag - TAG_OFFSET if tag > TAG_OFFSET else tag


def _default_number(tag, source):
    number = bot_for_tag(tag)
    if number is None:
        raise TagMappingError(source, "Vehicle tag %d has no vehicle_name and is outside 400-439"
                              % tag)
    return number


def _numbered(number, source, tag):
    if number < 1:
        raise TagMappingError(source, "tag %s: bot number must be >= 1, got %d" % (tag, number))
    return Vehicle(veh_name(number), number)


def _add(table, tag, vehicle, source):
    if tag in table and table[tag] != vehicle:
        raise TagMappingError(source, "tag %d is mapped to %s and %s"
                              % (tag, table[tag].name, vehicle.name))
    for other_tag, other in table.items():
        if other_tag != tag and (other.number == vehicle.number or other.name == vehicle.name):
            raise TagMappingError(source, "tags %d and %d: both give vehicle %s / number %d "
                                  "(numbers and names must be unique)"
                                  % (other_tag, tag, vehicle.name, vehicle.number))
    table[tag] = vehicle
