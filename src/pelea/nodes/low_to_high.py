"""LowToHigh: the robots' reports -> the high-level state (its model: pelea/lowtohigh.py)."""
from .. import xpddl
from ..core import Msg, NodeType
from ..lowtohigh import GridModel
from ..sokoban import SokobanGrid, location_name
from .client import ClientNode, load_world


class LowToHighNode(ClientNode):
    node_type = NodeType.LOW_TO_HIGH

    def __init__(self, config, name):
        super().__init__(config, name)
        _, self.domain, self.problem = load_world(config)
        self.model = GridModel.from_grid(SokobanGrid.from_problem(self.problem, self.domain),
                                         config.number("GENERAL", "CELL_SIZE", 0.5))

    def handle(self, message):
        if message.type != Msg.TRANSLATELTH:
            return None, None
        items = xpddl.read(message.content)
        low = xpddl.item(message.content, "state")
        if "model" in items:
            # this process was restarted: Monitoring gives back where everything last was
            self.model.sync_to_state(xpddl.state_from_xml(items["model"]))
            self.log("model taken from Monitoring (a restart): %s" % ", ".join(
                "%s %s" % (name, location_name(c)) for name, c in sorted(
                    list(self.model.robots.items()) + list(self.model.stones.items()))))
        if xpddl.low_state_forgets_obstacles(low):
            forgotten = self.model.forget_obstacles()
            self.log("forgetting the sonar's obstacles (%s): the next readings place them "
                     "again" % (", ".join(map(location_name, sorted(forgotten))) or "none"))
        reports = xpddl.low_state_from_xml(low)
        poses = {robot.lower(): r["sensors"] for robot, r in reports.items()
                 if "x" in r["sensors"]}
        for robot, s in poses.items():
            stalled_at = (s["stalled_x"], s["stalled_y"]) if "stalled_x" in s else None
            self.model.observe(robot, s["x"], s["y"], s["yaw"], s.get("frame"), stalled_at)
        for robot, s in poses.items():           # after every robot is in its new cell
            for cell in sorted(self.model.see(robot, s["x"], s["y"], s["yaw"],
                                              s.get("sonar") or (), s.get("frame"))):
                self.log("sonar of %s: an obstacle in %s, which the map holds free"
                         % (robot, location_name(cell)))
        state = self.model.facts(self.problem)
        return Msg.TRANSLATELTH_RES, xpddl.document(
            xpddl.state_to_xml(self.problem, state), xpddl.headings_to_xml(self.model.headings))
