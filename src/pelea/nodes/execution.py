"""Execution: one robot, a client of its Controller (the bridge: pelea/bridge.py)."""
import dataclasses
import socket
import threading
import time

from .. import lowlevel, xpddl
from ..bridge import BridgeClient, BridgeError
from ..core import Msg, NodeType
from .client import ClientNode


class Execution(ClientNode):
    """One robot, named after its PDDL player; a client of that robot's Controller at the
    block's IP:PORT (RF-014: on another PC, GENERAL.IP is the main PC's)."""
    node_type = NodeType.EXECUTION

    def __init__(self, config, name):
        # what a halt needs, before the client's heartbeat thread (which halts) starts
        self.lock = threading.Lock()
        self.bridge = None
        self.moving = False          # a move request is with the Controller
        self.halted = None           # why this request's moves were halted
        super().__init__(config, name)
        self.robot = name.lower()
        self.host = config.require(name, "IP")
        self.port = config.integer(name, "PORT")
        self.last = None

    # --- halts: the robot stops while Monitoring cannot be reached, or when it says so ---
    def on_link(self, reachable):
        if not reachable:
            self.halt("the link to Monitoring is down")

    def on_halt(self):
        self.halt("Monitoring says halt (another robot's link is down)")

    def halt(self, why):
        """Stop the robot now if it is moving: closing the bridge connection makes the
        Controller stop it at once (docs/bridge-protocol.md); the move reports "halted"."""
        with self.lock:
            self.halted = self.halted or why
            if not self.moving:
                return
            bridge = self.bridge
        if bridge is None:
            return
        self.log("halting the robot: %s" % why)
        try:
            bridge.sock.shutdown(socket.SHUT_RDWR)
        except OSError:
            pass

    def connect(self):
        deadline = time.monotonic() + 60
        while True:
            try:
                self.bridge = BridgeClient(self.host, self.port, self.name, key=self.key)
                self.log("connected to the Controller at %s:%d%s" % (
                    self.host, self.port, " (authenticated)" if self.key else ""))
                return self.bridge.initial
            except (OSError, BridgeError) as e:
                if isinstance(e, BridgeError) and e.code == "auth":
                    raise RuntimeError("the Controller at %s:%d: %s (a retry cannot mend a "
                                       "key)" % (self.host, self.port, e.message)) from None
                if time.monotonic() > deadline:
                    raise RuntimeError("no Controller at %s:%d: %s" % (self.host, self.port, e))
                time.sleep(0.5)

    def request(self, send):
        """send(bridge) -> its Report. When the connection breaks (the Controller was
        restarted, or the link dropped), connect again and report where the robot is now
        (the Controller stops the robot when its client goes away): Monitoring judges the
        move from that report."""
        if self.bridge is None:
            self.connect()
        try:
            return send(self.bridge)
        except BridgeError as e:
            if e.code != "closed":
                raise
            if self.halted is None:
                self.log("the connection to the Controller broke (%s): connecting again"
                         % e.message)
            self.bridge.close()
            self.bridge = None
            return self.connect()

    def move(self, send):
        """request(send) for a move, which a halt stops: then the report says where the
        robot stopped, failed "halted". No move starts while Monitoring cannot be reached."""
        with self.lock:
            if self.halted is None and not self.client.hub_reachable:
                self.halted = "the link to Monitoring is down"
            self.moving = self.halted is None
        if not self.moving:
            report = self.request(lambda b: b.stand_still())
        else:
            try:
                report = self.request(send)
            finally:
                with self.lock:
                    self.moving = False
        if self.halted is None:
            return report
        return dataclasses.replace(report, ok=False, reason="halted")

    def do(self, action):
        """One low-level action of this robot -> the bridge report."""
        kind = action["kind"]
        if kind == "advance":
            return self.move(lambda b: b.advance(action["distance"], action["speed"],
                                                    action.get("clear_ahead", False),
                                                    action.get("occupied", ()),
                                                    action.get("landmarks")))
        if kind == "turn":
            return self.move(lambda b: b.turn(action["direction"], action["speed"],
                                                 action.get("quarters", 1),
                                                 action.get("landmarks")))
        if kind == "stand_still":
            return self.request(lambda b: b.stand_still())
        if kind == "finish":
            return self.request(lambda b: b.finish())
        raise ValueError("unknown low-level action %r" % kind)

    def report(self, report):
        self.last = report
        return Msg.GETSENSORS_RES, xpddl.document(xpddl.low_state_to_xml({self.robot: {
            "ok": report.ok, "reason": report.reason, "sensors": report.sensors,
            "ended": report.ended}}))

    def handle(self, message):
        if message.type == Msg.GETSENSORS:
            return self.report(self.connect() if self.bridge is None else
                               self.request(lambda b: b.stand_still()))
        if message.type != Msg.EXECUTEPLAN:
            return None, None
        mine = [a for group in xpddl.low_actions_from_xml(xpddl.item(message.content,
                                                                      "action-plan"))
                for a in group if a["robot"].lower() == self.robot]
        if not mine:                                          # "not you: do nothing"
            return self.report(self.request(lambda b: b.stand_still()))
        report = None
        with self.lock:
            self.halted = None
        for action in mine:
            self.log(lowlevel.describe(action))
            report = self.do(action)
            if self.halted is not None:                       # the rest waits for a replan
                self.log("halted: %s; reporting where the robot stopped" % self.halted)
                break
        return self.report(report)
