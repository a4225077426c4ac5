"""Monitoring's journal: an append-only record of a mission, durable at every step.

One JSON object per line, each written whole and fsync'ed before the run goes on, so that
after a crash at any instant the file holds every record but perhaps a torn last line. That
line is not an error: `read` leaves it out and says so. What Monitoring writes (docs/pelea.md):
the plans and replans with their reasons, each dispatch before it is sent, each verified
action with where every robot and box then is and every robot's heading, failures, and the
result.
"""
import json
import os
import time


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
        records, _ = read(path) if os.path.exists(path) else ([], False)
        self.seq = records[-1]["seq"] if records else 0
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
