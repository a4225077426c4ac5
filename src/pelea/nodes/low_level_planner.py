"""The Low-level planner: high-level actions -> the robots' low-level moves
(pelea/lowlevel.py)."""
from .. import lowlevel, xpddl
from ..core import Msg, NodeType
from .client import ClientNode


class LowLevelPlannerNode(ClientNode):
    node_type = NodeType.LOW_LEVEL_PLANNER

    def __init__(self, config, name):
        super().__init__(config, name)
        advance = config.number("GENERAL", "ADVANCE_SPEED", 0.3)
        self.speeds = lowlevel.Speeds(advance, config.number("GENERAL", "TURN_SPEED", 0.8),
                                      config.number("GENERAL", "CELL_SIZE", 0.5),
                                      config.number("GENERAL", "MOVE_SPEED", advance))

    def handle(self, message):
        if message.type != Msg.TRANSLATEHTL:
            return None, None
        items = xpddl.read(message.content)
        headings = xpddl.headings_from_xml(items["headings"])
        if "finish" in items:
            groups = lowlevel.finish(sorted(headings))
        elif xpddl.action_plan_is_run(items["action-plan"]):
            # a run (Monitoring checked that each action continues the one before)
            groups = lowlevel.expand_run(xpddl.action_plan_from_xml(items["action-plan"]),
                                         headings, self.speeds)
        else:
            # the actions of one step are different robots' and start together
            groups = lowlevel.merge([lowlevel.expand(step, headings, self.speeds)
                                     for step in xpddl.action_plan_from_xml(items["action-plan"])])
        return Msg.TRANSLATEHTL_RES, xpddl.document(xpddl.low_actions_to_xml(groups))
