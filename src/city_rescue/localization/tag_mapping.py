"""Which roof AprilTag belongs to which bot.

Default: the Duckietown convention (tag 399 + N is autobotN, city_rescue.common.naming).
A mapping file replaces it; two formats are read:
- the 2019 text format, one `tag_id:bot_number` per line (lines without digits and
  `#` comments are ignored), e.g. `425:26`;
- YAML, either `{425: 26, 426: 27}` or `{tags: {425: 26}}`.
"""
import re

import yaml

from city_rescue.common.naming import bot_for_tag

_TEXT_LINE = re.compile(r"^\s*(\d+)\s*:\s*(\d+)\s*$")


class TagMappingError(Exception):
    """A mapping file that cannot be used; the message names the file and the problem."""

    def __init__(self, source, problem):
        super().__init__("%s: %s" % (source, problem))


class TagMapping:
    """tag id -> bot number; `table` None means the Duckietown convention."""

    def __init__(self, table=None, source="Duckietown convention (tag 399+N)"):
        self._table = dict(table) if table is not None else None
        self.source = source

    def bot_for(self, tag_id):
        """Bot number of a tag, or None for a tag that is not on a known bot."""
        if self._table is None:
            return bot_for_tag(tag_id)
        return self._table.get(int(tag_id))

    def __len__(self):
        return 40 if self._table is None else len(self._table)


def load_tag_mapping(path):
    """Mapping from a file in either format; an empty path gives the default convention."""
    if not path:
        return TagMapping()
    try:
        with open(path) as stream:
            text = stream.read()
    except OSError as error:
        raise TagMappingError(path, "cannot read: %s" % error.strerror)
    return TagMapping(parse_tag_mapping(text, path), source=path)


def parse_tag_mapping(text, source="<text>"):
    """{tag: bot} from the text of a mapping file (2019 `tag:bot` lines or YAML)."""
    lines = [line.split("#", 1)[0] for line in text.splitlines()]
    meaningful = [line for line in lines if any(ch.isdigit() for ch in line)]
    matches = [_TEXT_LINE.match(line) for line in meaningful]
    if meaningful and all(matches):
        table = {}
        for match in matches:
            _add(table, int(match.group(1)), int(match.group(2)), source)
        return table
    try:
        data = yaml.safe_load(text)
    except yaml.YAMLError as error:
        raise TagMappingError(source, "neither `tag:bot` lines nor YAML: %s" % error)
    if isinstance(data, dict) and set(data) == {"tags"}:
        data = data["tags"]
    if not isinstance(data, dict) or not data:
        raise TagMappingError(source, "expected `tag:bot` lines or a YAML mapping tag -> bot")
    table = {}
    for tag, bot in data.items():
        if not (isinstance(tag, int) and isinstance(bot, int)) or isinstance(bot, bool):
            raise TagMappingError(source, "tag %r -> bot %r: both must be integers" % (tag, bot))
        _add(table, tag, bot, source)
    return table


def _add(table, tag, bot, source):
    if tag in table and table[tag] != bot:
        raise TagMappingError(source, "tag %d is mapped to bots %d and %d" % (tag, table[tag], bot))
    if bot < 1:
        raise TagMappingError(source, "tag %d: bot number must be >= 1, got %d" % (tag, bot))
    table[tag] = bot
