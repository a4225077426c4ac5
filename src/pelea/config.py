"""PELEA's configuration file (the thesis's configuration4.xml; pelea.md section 4).

Only the attributes id, name and value count, element names do not: a leaf directly under the
root is GENERAL.NAME, a leaf inside a block with an id is ID.NAME. Keys are case-insensitive.
Paths (DOMAIN, PROBLEM, TEMP_DIR, OUTPUT_DIR, PLANNER_DIR, KEY_FILE; Config.path_value) are
relative to the file's folder. KEY_FILE names the mission key (pelea/keys.py): with it, only
nodes holding the key join the hub, and Executions authenticate to their Controllers.
The Monitoring block's NETWORK gives, per node type 1..8, how many nodes to wait for
("1,2,0,0,1,1,1,0": one Decision Support, two Executions, a Low-level planner, a LowToHigh,
Monitoring itself).
"""
import os
from dataclasses import dataclass, field
from typing import Dict

from . import keys
from .core import NodeType
from .xml import XmlError, parse_file

REQUIRED_GENERAL = ("IP", "PORT", "DOMAIN", "PROBLEM")


class ConfigError(ValueError):
    """A missing or wrong key; the message names the file, the line and the key."""


@dataclass
class Config:
    path: str
    values: Dict[str, Dict[str, str]] = field(default_factory=dict)   # scope -> key -> value
    lines: Dict[str, int] = field(default_factory=dict)                # "SCOPE.KEY" -> line

    def get(self, scope, key, default=None):
        return self.values.get(scope.upper(), {}).get(key.upper(), default)

    def require(self, scope, key):
        value = self.get(scope, key)
        if value is None or value == "":
            raise ConfigError("%s: missing %s.%s" % (self.path, scope.upper(), key.upper()))
        return value

    def where(self, scope, key):
        line = self.lines.get("%s.%s" % (scope.upper(), key.upper()))
        return "%s:%s" % (self.path, line) if line else self.path

    def path_value(self, scope, key, default=None):
        value = self.get(scope, key, default)
        if value is None:
            return None
        return os.path.normpath(os.path.join(os.path.dirname(os.path.abspath(self.path)), value))

    def _converted(self, scope, key, default, convert, what):
        value = self.get(scope, key)
        if value is None:
            return default
        try:
            return convert(value)
        except ValueError:
            raise ConfigError("%s: %s.%s must be %s, not %r"
                              % (self.where(scope, key), scope.upper(), key.upper(), what,
                                 value)) from None

    def integer(self, scope, key, default=None):
        return self._converted(scope, key, default, int, "a whole number")

    def number(self, scope, key, default=None):
        return self._converted(scope, key, default, float, "a number")

    def flag(self, scope, key, default=False):
        value = self.get(scope, key)
        return default if value is None else value.strip().lower() in ("true", "yes", "on", "1")

    def mission_key(self):
        """The key of GENERAL.KEY_FILE (bytes; docs/security.md), or None without one."""
        path = self.path_value("GENERAL", "KEY_FILE")
        if path is None or self.get("GENERAL", "KEY_FILE").strip() == "":
            return None
        try:
            return keys.load(path)
        except keys.KeyFileError as e:
            raise ConfigError("%s: GENERAL.KEY_FILE: %s" % (self.where("GENERAL", "KEY_FILE"),
                                                            e)) from None

    @property
    def nodes(self):
        """Block ids that have a TYPE, i.e. the nodes."""
        return [scope for scope, keys in self.values.items() if "TYPE" in keys]

    def node_type(self, name):
        value = self.get(name, "TYPE")
        if value is None:
            raise ConfigError("%s: no node block with id %r (nodes: %s)"
                              % (self.path, name, ", ".join(self.nodes)))
        try:
            return NodeType(int(value))
        except ValueError:
            raise ConfigError("%s: %s.TYPE = %r is not a node type (1..8)"
                              % (self.where(name, "TYPE"), name, value)) from None

    def nodes_of_type(self, node_type):
        return [n for n in self.nodes if self.node_type(n) == node_type]

    def network(self, monitoring):
        """{NodeType: count} that Monitoring waits for."""
        text = self.require(monitoring, "NETWORK")
        parts = [p.strip() for p in text.split(",")]
        if len(parts) != 8:
            raise ConfigError("%s: %s.NETWORK needs 8 comma-separated counts (types 1..8), "
                              "got %r" % (self.where(monitoring, "NETWORK"), monitoring, text))
        try:
            counts = [int(p) for p in parts]
        except ValueError:
            raise ConfigError("%s: %s.NETWORK holds a count that is not a number: %r"
                              % (self.where(monitoring, "NETWORK"), monitoring, text)) from None
        if counts[NodeType.MONITORING - 1] != 1:
            raise ConfigError("%s: %s.NETWORK must count exactly one Monitoring (7th place)"
                              % (self.where(monitoring, "NETWORK"), monitoring))
        return {NodeType(i + 1): c for i, c in enumerate(counts) if c}


def load(path):
    """Read and check a configuration file."""
    try:
        root = parse_file(path)
    except XmlError as e:
        raise ConfigError(str(e)) from None
    config = Config(str(path))
    for child in root:
        if not isinstance(child.tag, str):
            continue                                    # comments, processing instructions
        if len(child):
            scope = child.get("id")
            if not scope:
                raise ConfigError("%s:%d: a block needs an id attribute" % (path, child.sourceline))
            leaves = list(child.iter())[1:]
        else:
            scope, leaves = "GENERAL", [child]
        for leaf in leaves:
            if not isinstance(leaf.tag, str) or len(leaf):
                continue
            name, value = leaf.get("name"), leaf.get("value")
            if name is None or value is None:
                raise ConfigError("%s:%d: <%s> needs name and value attributes"
                                  % (path, leaf.sourceline, leaf.tag))
            key = "%s.%s" % (scope.upper(), name.upper())
            config.values.setdefault(scope.upper(), {})[name.upper()] = value
            config.lines[key] = leaf.sourceline
    for key in REQUIRED_GENERAL:
        config.require("GENERAL", key)
    config.integer("GENERAL", "PORT")
    if config.flag("GENERAL", "TEMPORAL"):
        raise ConfigError("%s: GENERAL.TEMPORAL = %r: temporal PDDL is not supported (the "
                          "Sokoban domains are classical)" % (config.where("GENERAL", "TEMPORAL"),
                                                              config.get("GENERAL", "TEMPORAL")))
    for node in config.nodes:
        config.node_type(node)
    config.mission_key()
    for path_key in ("DOMAIN", "PROBLEM"):
        for item in config.get("GENERAL", path_key).split(","):
            full = os.path.join(os.path.dirname(os.path.abspath(path)), item.strip())
            if not os.path.isfile(full):
                raise ConfigError("%s: GENERAL.%s names %s, which does not exist"
                                  % (config.where("GENERAL", path_key), path_key, full))
    return config
