"""A stand-in Execution for tests of PELEA without robots: it keeps its robot's odometry and
does each low-level move exactly (an advance is 0.5 m along the heading, a turn 90 degrees),
as a perfect robot would. FAIL_ADVANCE = k in its block makes its k-th advance not move (a
mismatch Monitoring must notice and replan around); BATTERY (V, default 12.5) and
BATTERY_DROP (V lost per advance, default 0) make a battery that runs down. PHANTOM_RANGE = r
(m) makes the two front sonars (3 and 4, +-10 deg) echo at r in the first PHANTOM_REPORTS
reports (default 1): something the map does not have, seen from where the robot starts; all
other readings hear nothing within range. The robot outlives its Execution, as a real one
does: its pose is kept in TEMP_DIR/stand-in-NAME.json, which a restarted stand-in takes up;
CRASH_ON_ADVANCE = k makes the process die (exit 3) in its k-th advance, after the robot
moved and before the report (once: a restarted stand-in goes on); CRASH_ON_START = 1 makes
it die (exit 3) as it starts, every time. STOP_RUN = 1 makes its first advance of more than
one cell (a run) stop after one cell and fail as blocked, as the Controller's sonar guard
stops a run at something it sees mid-way. CUT_TURN = k makes its k-th turn stop 30 degrees in
and report ok, as the report after a Controller that was restarted mid-turn says where the
robot stands. Like the Controller, a turn starts from the nearest right angle and an advance
first turns onto it. Loaded through the block's CLASS."""
import json
import math
import os
import time

SQUARE = math.pi / 2


def snapped(yaw):
    return round(yaw / SQUARE) * SQUARE

from pelea import xpddl
from pelea.core import Msg, NodeType
from pelea.nodes import ClientNode


class GridExecution(ClientNode):
    node_type = NodeType.EXECUTION

    def __init__(self, config, name):
        super().__init__(config, name)
        self.robot = name.lower()
        self.x = self.y = self.yaw = 0.0
        self.advances = 0
        self.fail_advance = config.integer(name, "FAIL_ADVANCE", 0)
        self.battery = config.number(name, "BATTERY", 12.5)
        self.battery_drop = config.number(name, "BATTERY_DROP", 0.0)
        self.phantom_range = config.number(name, "PHANTOM_RANGE", 0.0)
        self.phantom_reports = config.integer(name, "PHANTOM_REPORTS", 1)
        self.crash_on_advance = config.integer(name, "CRASH_ON_ADVANCE", 0)
        self.stop_run = config.integer(name, "STOP_RUN", 0)
        self.cut_turn = config.integer(name, "CUT_TURN", 0)
        self.turns = 0
        if config.integer(name, "CRASH_ON_START", 0):
            self.log("injected crash at start")
            os._exit(3)
        self.reports = 0
        self.robot_file = os.path.join(config.path_value("GENERAL", "TEMP_DIR"),
                                       "stand-in-%s.json" % self.robot)
        if os.path.exists(self.robot_file):
            with open(self.robot_file) as f:
                kept = json.load(f)
            self.x, self.y, self.yaw = kept["x"], kept["y"], kept["yaw"]
            self.advances, self.battery = kept["advances"], kept["battery"]
            self.log("restarted: the robot is at x %.2f y %.2f yaw %.0f" % (
                self.x, self.y, math.degrees(self.yaw)))

    def keep_robot(self):
        os.makedirs(os.path.dirname(self.robot_file), exist_ok=True)
        with open(self.robot_file, "w") as f:
            json.dump({"x": self.x, "y": self.y, "yaw": self.yaw, "advances": self.advances,
                       "battery": self.battery}, f)

    def state(self, ok=True, reason=None):
        self.reports += 1
        sonar = []
        if self.phantom_range and self.reports <= self.phantom_reports:
            sonar = [5.0] * 16                      # 5 m: nothing heard
            sonar[3] = sonar[4] = self.phantom_range
            self.log("injected echo: front sonars at %.2f m (report %d)" % (
                self.phantom_range, self.reports))
        sensors = {"x": self.x, "y": self.y, "yaw": self.yaw, "linear": 0.0, "angular": 0.0,
                   "motors": 1, "battery": self.battery, "sonar": sonar}
        return Msg.GETSENSORS_RES, xpddl.document(xpddl.low_state_to_xml(
            {self.robot: {"ok": ok, "reason": reason, "sensors": sensors,
                          "ended": time.time()}}))

    def handle(self, message):
        if message.type == Msg.GETSENSORS:
            return self.state()
        if message.type != Msg.EXECUTEPLAN:
            return None, None
        reason = None
        for group in xpddl.low_actions_from_xml(xpddl.item(message.content, "action-plan")):
            for action in group:
                if action["robot"].lower() != self.robot:
                    continue
                if action["kind"] == "turn":
                    sign = 1 if action["direction"] == "left" else -1
                    self.turns += 1
                    angle = action.get("quarters", 1) * SQUARE
                    if self.turns == self.cut_turn:
                        self.log("injected: turn %d stops 30 degrees in" % self.turns)
                        angle = math.radians(30)
                    self.yaw = snapped(self.yaw) + sign * angle
                    self.yaw = math.atan2(math.sin(self.yaw), math.cos(self.yaw))
                elif action["kind"] == "advance" and action["distance"] == 0:
                    pass                       # onto the grid: a perfect robot is on it
                elif action["kind"] == "advance":
                    if action.get("clear_ahead"):       # what the Controller's guard would get
                        self.log("guarded advance; boxes at %s" % " ".join(
                            "%.2f,%.2f" % c for c in action.get("occupied", ())))
                    # and what the localizer would get
                    self.log("%s advance; landmarks %s" % (
                        "guarded" if action.get("clear_ahead") else "pushing",
                        len(action["landmarks"]) if "landmarks" in action else "none"))
                    self.advances += 1
                    if self.advances == self.fail_advance:
                        self.log("injected fault: advance %d does not move" % self.advances)
                        reason = "stalled"
                        continue
                    distance = action["distance"]
                    self.yaw = snapped(self.yaw)
                    if self.stop_run and distance > 0.5 + 1e-6:
                        self.log("injected: the run of %.2f m stops after 0.50 m (blocked)"
                                 % distance)
                        self.stop_run, distance, reason = 0, 0.5, "blocked"
                    self.x += distance * math.cos(self.yaw)
                    self.y += distance * math.sin(self.yaw)
                    self.battery -= self.battery_drop
                self.keep_robot()
                self.log("%s -> x %.2f y %.2f yaw %.0f" % (action["kind"], self.x, self.y,
                                                           math.degrees(self.yaw)))
                if action["kind"] == "advance" and self.advances == self.crash_on_advance:
                    self.log("injected crash in advance %d, before its report" % self.advances)
                    os._exit(3)
        return self.state(reason is None, reason)
