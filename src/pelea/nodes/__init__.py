"""PELEA's five node types for Sokoban robots, one module each, each run as its own process
(pelea/cli.py).

Every client node (client.py) registers with Monitoring, waits for START, then answers
requests until STOP; Monitoring drives the run (pelea.md 8.2): initial sensors from every
Execution -> LowToHigh -> Decision Support's plan -> per step: Low-level planner ->
Executions -> LowToHigh -> comparison with the expected state -> next step, or a replan from
the observed state.
"""
from ..core import NodeType
from .client import ClientNode
from .decision_support import DecisionSupport
from .execution import Execution
from .low_level_planner import LowLevelPlannerNode
from .low_to_high import LowToHighNode
from .monitoring import Monitoring

NODE_CLASSES = {NodeType.MONITORING: Monitoring, NodeType.DECISION_SUPPORT: DecisionSupport,
                NodeType.EXECUTION: Execution, NodeType.LOW_TO_HIGH: LowToHighNode,
                NodeType.LOW_LEVEL_PLANNER: LowLevelPlannerNode}

__all__ = ["NODE_CLASSES", "ClientNode", "DecisionSupport", "Execution", "LowLevelPlannerNode",
           "LowToHighNode", "Monitoring"]
