"""The thesis's command line: pelea -c configuration.xml -n NAME -t TYPE -m MODE
(TYPE: 1 Decision Support, 2 Execution, 5 Low-level planner, 6 LowToHigh, 7 Monitoring;
MODE: 1 server (Monitoring), 2 client). python3 -m pelea.cli runs it too."""
import argparse
import importlib
import sys

from .config import ConfigError, load
from .core import MODE_CLIENT, MODE_SERVER, NodeType


def node_class(config, name, node_type):
    from .nodes import NODE_CLASSES
    wanted = config.get(name, "CLASS")
    if wanted and not wanted.startswith("org.pelea."):     # LPELEA's Java classes: ours
        module, _, cls = wanted.replace(":", ".").rpartition(".")
        try:
            return getattr(importlib.import_module(module), cls)
        except (ImportError, AttributeError) as e:
            raise ConfigError("%s: %s.CLASS = %r cannot be loaded: %s"
                              % (config.where(name, "CLASS"), name, wanted, e)) from None
    if node_type not in NODE_CLASSES:
        raise ConfigError("%s: node type %s is not implemented here" % (config.path,
                                                                       node_type.name))
    return NODE_CLASSES[node_type]


def main(argv=None):
    parser = argparse.ArgumentParser(prog="pelea", description="run one PELEA node")
    parser.add_argument("-c", dest="config", required=True, help="configuration XML")
    parser.add_argument("-n", dest="name", required=True, help="node name (a block id)")
    parser.add_argument("-t", dest="type", type=int, help="node type code (checked)")
    parser.add_argument("-m", dest="mode", type=int, help="1 server, 2 client (checked)")
    args = parser.parse_args(argv)
    try:
        config = load(args.config)
        node_type = config.node_type(args.name)
        if args.type is not None and args.type != int(node_type):
            raise ConfigError("-t %d, but %s is of type %d (%s) in %s"
                              % (args.type, args.name, node_type, node_type.name, args.config))
        expected_mode = MODE_SERVER if node_type == NodeType.MONITORING else MODE_CLIENT
        if args.mode is not None and args.mode != expected_mode:
            raise ConfigError("-m %d, but %s runs as %s (-m %d)" % (
                args.mode, node_type.name, "server" if expected_mode == MODE_SERVER else
                "client", expected_mode))
        node = node_class(config, args.name, node_type)(config, args.name)
    except (ConfigError, OSError) as e:         # OSError: e.g. the hub's port is taken
        print("pelea: %s" % e, file=sys.stderr)
        return 2
    return node.run()


if __name__ == "__main__":
    sys.exit(main())
