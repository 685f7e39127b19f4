"""Which topics of a lab scripts/record writes and scripts/replay plays back
(config/record_topics.yaml: groups of regular expressions on whole topic names)."""
import re
from dataclasses import dataclass
from typing import Dict, Tuple

import yaml

GROUPS = ("lab_inputs", "bot_inputs", "poses", "decisions", "context")
# What a replay plays into the fresh server: everything simple_localization and the
# centre read (full), or the recorded localization output and the bots (center).
STAGES = {"full": ("lab_inputs", "bot_inputs"), "center": ("poses", "bot_inputs")}


class TopicConfigError(ValueError):
    """A topic file that cannot be used; the message names the file and the problem."""


@dataclass(frozen=True)
class TopicConfig:
    patterns: Dict[str, Tuple[str, ...]]   # group -> regular expressions

    def matches(self, topic, groups):
        return any(re.fullmatch(p, topic) for g in groups for p in self.patterns[g])

    def select(self, topics, groups):
        """The topics (sorted) that belong to any of the groups."""
        return sorted(t for t in topics if self.matches(t, groups))

    def record_regex(self, groups=GROUPS):
        """One expression for `rosbag record --regex` covering the groups."""
        return "^(%s)$" % "|".join(p for g in groups for p in self.patterns[g])


def load_topic_config(path):
    try:
        with open(path) as stream:
            data = yaml.safe_load(stream)
    except OSError as error:
        raise TopicConfigError("%s: cannot read: %s" % (path, error.strerror))
    except yaml.YAMLError as error:
        raise TopicConfigError("%s: not valid YAML: %s" % (path, error))
    return parse_topic_config(data, str(path))


def parse_topic_config(data, source="<memory>"):
    if not isinstance(data, dict):
        raise TopicConfigError("%s: must be a mapping of the groups %s" % (source, ", ".join(GROUPS)))
    unknown = sorted(set(map(str, data)) - set(GROUPS))
    if unknown:
        raise TopicConfigError("%s: unknown groups %s (known: %s)"
                               % (source, unknown, ", ".join(GROUPS)))
    patterns = {}
    for group in GROUPS:
        entries = data.get(group) or []
        if not isinstance(entries, list) or not all(isinstance(e, str) and e for e in entries):
            raise TopicConfigError("%s: %s must be a list of topic expressions" % (source, group))
        for entry in entries:
            try:
                re.compile(entry)
            except re.error as error:
                raise TopicConfigError("%s: %s: bad expression %r: %s"
                                       % (source, group, entry, error))
        patterns[group] = tuple(entries)
    return TopicConfig(patterns)
