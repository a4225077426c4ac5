"""PELEA's one table of node types and message codes (LPELEA Messages.java, pelea.md section 6),
and the message envelope the transport carries."""
import json
from dataclasses import asdict, dataclass
from enum import IntEnum
from typing import Optional


class NodeType(IntEnum):
    DECISION_SUPPORT = 1
    EXECUTION = 2
    GOALS = 3
    HIGH_LEVEL_REPLANNER = 4
    LOW_LEVEL_PLANNER = 5       # PELEA's "HighToLow" translator
    LOW_TO_HIGH = 6
    MONITORING = 7
    LEARNING = 8


class Msg(IntEnum):
    REGISTER = 1
    UNREGISTER = 2
    EXECUTEPLAN = 11
    EXECUTEACTION = 12
    GETSENSORS = 14
    GETSENSORS_RES = 24
    TRANSLATELTH = 31
    TRANSLATELTH_RES = 32
    TRANSLATEHTL = 41
    TRANSLATEHTL_RES = 42
    REPAIRORREPLAN = 61         # LPELEA spells it REPAIRORPEPLAN
    GETPLANINFO = 62
    REPAIRORREPLAN_RES = 63
    GETPLANINFO_RES = 64
    SOLVEPROBLEM = 71
    SOLVEPROBLEM_RES = 72
    FINISH = 97
    STOP = 98
    START = 99
    ERROR = 100
    HEARTBEAT = 101             # this port: liveness, so that a dead node stops the run


# Outcome of a run (LPELEA Experiment.java)
SOLVED, DEADEND, ERROR, OUTOFTIME, BLOCK = 1, 2, 3, 4, 5
OUTCOME_NAMES = {SOLVED: "SOLVED", DEADEND: "DEADEND", ERROR: "ERROR", OUTOFTIME: "OUTOFTIME",
                 BLOCK: "BLOCK"}

# The -m flag of the thesis's command line (CommunicationModel.SERVER / CLIENT)
MODE_SERVER, MODE_CLIENT = 1, 2


@dataclass
class Message:
    type: int
    sender: str
    sender_type: int
    recipient: Optional[str] = None
    recipient_type: Optional[int] = None
    content: Optional[str] = None       # an XPDDL document
    # beyond LPELEA: the hub numbers what it sends (request), and a client's reply names the
    # message it answers (answers), so that a reply meant for an earlier Monitoring (one
    # that died while the client worked) is known for what it is and left out
    request: Optional[str] = None
    answers: Optional[str] = None

    def encode(self):
        """Two frames: the JSON envelope, and the content as UTF-8 (empty if none)."""
        head = asdict(self)
        content = head.pop("content")
        return [json.dumps(head).encode(), (content or "").encode("utf-8")]

    @classmethod
    def decode(cls, frames):
        if len(frames) != 2:
            raise ValueError("a message has 2 frames, got %d" % len(frames))
        head = json.loads(frames[0].decode())
        content = frames[1].decode("utf-8") or None
        return cls(content=content, **head)

    def describe(self):
        try:
            name = Msg(self.type).name
        except ValueError:
            name = str(self.type)
        return "%s from %s" % (name, self.sender)
