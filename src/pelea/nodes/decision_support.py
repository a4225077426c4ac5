"""Decision Support: the planner that answers Monitoring's GETPLANINFO / REPAIRORREPLAN."""
import os
import tempfile

from .. import xpddl
from ..config import ConfigError
from ..core import Msg, NodeType
from ..pddl import domain_to_pddl, problem_to_pddl
from ..planners import PlannerError, planner
from .client import ClientNode


class DecisionSupport(ClientNode):
    node_type = NodeType.DECISION_SUPPORT

    def __init__(self, config, name):
        super().__init__(config, name)
        ids = [p.strip() for p in (config.get(name, "PLANNERS") or "").split(",") if p.strip()]
        self.planners = []
        for pid in ids:
            cls = config.get(pid, "PLANNER_CLASS")
            if cls is None:
                raise ConfigError("%s: planner block %r (in %s.PLANNERS) has no PLANNER_CLASS"
                                  % (config.path, pid, name))
            self.planners.append((pid, planner(cls), int(config.get(pid, "PLANNER_MODE", "1")),
                                  config.number(pid, "MAX_PLANNING_TIME", 60.0)))
        if not self.planners:
            self.planners = [("lama-first", planner("lama-first"), 1, 60.0)]
        self.temp = config.path_value("GENERAL", "TEMP_DIR") or tempfile.gettempdir()
        os.makedirs(self.temp, exist_ok=True)

    def pick(self, mode):
        for p in self.planners:
            if p[2] == mode:
                return p
        return self.planners[0]

    def handle(self, message):
        if message.type not in (Msg.GETPLANINFO, Msg.REPAIRORREPLAN):
            return None, None
        items = xpddl.read(message.content, "request from %s" % message.sender)
        domain = xpddl.domain_from_xml(items["domain"])
        problem = xpddl.problem_from_xml(items["state"])
        pid, solve, _, limit = self.pick(1 if message.type == Msg.GETPLANINFO else 2)
        work = tempfile.mkdtemp(prefix="ds-", dir=self.temp)
        domain_file = os.path.join(work, "domain.pddl")
        problem_file = os.path.join(work, "problem.pddl")
        with open(domain_file, "w") as f:
            f.write(domain_to_pddl(domain))
        with open(problem_file, "w") as f:
            f.write(problem_to_pddl(problem))
        reply = Msg.GETPLANINFO_RES if message.type == Msg.GETPLANINFO else Msg.REPAIRORREPLAN_RES
        try:
            result = solve(domain_file, problem_file, limit)
        except PlannerError as e:
            return reply, xpddl.document(xpddl.error_to_xml(12, str(e)))
        if not result.solved:
            self.log("%s: no plan (%s) in %.2f s" % (pid, result.status, result.seconds))
            return reply, xpddl.document(xpddl.error_to_xml(1, "no solution: %s" % result.status))
        self.log("%s: %d actions in %.2f s%s" % (pid, len(result.steps), result.seconds,
                                                 " (%s's plan)" % result.planner
                                                 if result.planner else ""))
        groups = [[s] for s in result.steps]          # the planners return sequential plans
        return reply, xpddl.document(xpddl.plans_to_xml(domain.name, groups, planner=pid,
                                                        time="%.3f" % result.seconds))
