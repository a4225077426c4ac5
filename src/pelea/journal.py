"""Monitoring's journal: an append-only record of a mission, durable at every step.

One JSON object per line, each written whole and fsync'ed before the run goes on, so that
after a crash at any instant the file holds every record but perhaps a torn last line. That
line is not an error: `read` leaves it out and says so, and a Journal opened on the file
again cuts it off. What Monitoring writes (docs/pelea.md): the plans and replans with their
reasons, each dispatch before it is sent, each verified action with where every robot and
box then is and every robot's heading, failures, restarts of nodes, resumes, and the result.
A mission whose journal has no result yet is resumed by a Monitoring started again with the
same configuration (`unfinished`).
"""
import json
import os
import time
from dataclasses import dataclass, field
from typing import Dict, List, Optional


FILE_NAME = "journal.jsonl"       # in the run's OUTPUT_DIR


class JournalError(ValueError):
    """A journal that is not one: a bad record before its last line."""


def positions(state):
    """{object: [cells]} of a high-level state's at / big-at facts (a big box has two)."""
    out = {}
    for atom in sorted(state, key=str):
        if atom.predicate in ("at", "big-at"):
            out.setdefault(atom.args[0], []).append(atom.args[-1])
    return out


class Journal:
    def __init__(self, path):
        self.path = path
        records, torn = read(path) if os.path.exists(path) else ([], False)
        self.seq = records[-1]["seq"] if records else 0
        if torn:
            # cut the torn line off, so that the next record starts a line of its own
            with open(path, "rb+") as f:
                f.truncate(_whole_lines_length(f.read()))
        self.file = open(path, "a", encoding="utf-8")

    def write(self, event, **fields):
        """Append one record and make it durable; returns it."""
        self.seq += 1
        record = dict(fields, seq=self.seq, time=round(time.time(), 3), event=event)
        self.file.write(json.dumps(record, sort_keys=True) + "\n")
        self.file.flush()
        os.fsync(self.file.fileno())
        return record

    def close(self):
        self.file.close()


def _whole_lines_length(data):
    """Bytes of data up to its last whole record (its newline included)."""
    length = 0
    for line in data.split(b"\n")[:-1]:
        try:
            json.loads(line.decode("utf-8"))
        except ValueError:
            break
        length += len(line) + 1
    return length


@dataclass
class Resumption:
    """What a Monitoring started again takes from the journal of a mission that did not
    end: the mission's start, what was verified, the plans, and where everything was."""
    started: float                        # wall clock of the mission's start record
    actions: List[str] = field(default_factory=list)       # verified, in order
    replans: int = 0
    episodes: List[dict] = field(default_factory=list)     # {"type", "time"} per plan
    positions: Optional[Dict[str, List[str]]] = None       # after the last judged action
    headings: Dict[str, str] = field(default_factory=dict)
    resumes: int = 0                      # times the mission was resumed before
    restarts: int = 0                     # nodes restarted and resumes, before
    low_level_moves: int = 0              # sent before the last judged action, in all
    bound: float = 0.0                    # s: the physical limit of what was sent before

    @property
    def pushes(self):
        return sum(a.startswith("(push") for a in self.actions)


def unfinished(records):
    """The Resumption of the journal's last mission when it has no result record (its
    Monitoring died), None when it ended or there is none."""
    starts = [i for i, r in enumerate(records) if r["event"] == "start"]
    if not starts or records[-1]["event"] == "result":
        return None
    mission = records[starts[-1]:]
    out = Resumption(started=mission[0]["time"])
    for r in mission:
        if r["event"] == "done":
            out.actions += r["actions"]
        if r["event"] in ("done", "failed") and r.get("positions"):
            out.positions = r["positions"]
        if r["event"] in ("done", "failed"):
            out.low_level_moves = r.get("low_level_moves", out.low_level_moves)
            out.bound = r.get("bound", out.bound)
        if r.get("headings"):
            out.headings = r["headings"]
        if r["event"] == "plan":
            out.episodes.append({"type": "PLANNING" if r["kind"] == "planning"
                                 else "REPLANNING", "time": r["seconds"]})
        out.replans += r["event"] == "replan"
        out.resumes += r["event"] == "resume"
        out.restarts += r["event"] in ("restart", "resume")
    return out


def read(path):
    """(the records, whether a torn last line was left out). A bad record anywhere before
    the last line raises JournalError naming its line."""
    with open(path, "rb") as f:
        data = f.read()
    lines = data.split(b"\n")
    # a file that ends in "\n" splits into a last empty piece; anything else there is a line
    # the crash cut short
    last = lines.pop()
    torn = bool(last)
    records = []
    for number, line in enumerate(lines, 1):
        try:
            record = json.loads(line.decode("utf-8"))
            if not isinstance(record, dict) or "event" not in record:
                raise ValueError("not a journal record")
        except ValueError as e:
            if number == len(lines) and not torn:
                torn = True         # the last whole-looking line may still be cut inside
                break
            raise JournalError("%s:%d: %s" % (path, number, e)) from None
        records.append(record)
    return records, torn
