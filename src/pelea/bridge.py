"""The bridge between PELEA's Execution and a robot's Controller: the wire format (NDJSON,
version 1, docs/bridge-protocol.md) and the client. Pure Python, no ROS: the Controller
(ROS side) imports the same codec, so both ends share one definition.
"""
import json
import math
import socket
import time
from dataclasses import dataclass
from typing import Optional

VERSION = 1
MAX_LINE = 65536            # bytes per message, newline included
PARTIAL_TIMEOUT = 5.0       # s for the rest of a message once it has begun

REQUESTS = ("hello", "advance", "turn", "stand_still", "finish")
REPLIES = ("hello", "sensors", "error")
FAILURE_REASONS = ("stalled", "blocked", "timeout", "no_sensors", "motors_off")
LIMITS = {"advance": ("distance", 0.0, 5.0, "speed", 0.0, 1.0),
          "turn": (None, None, None, "speed", 0.0, 2.0)}


class BridgeError(Exception):
    """A protocol error; code is one of the codes of docs/bridge-protocol.md."""

    def __init__(self, code, message):
        super().__init__("%s: %s" % (code, message))
        self.code = code
        self.message = message


def encode(message):
    line = json.dumps(message, separators=(",", ":"), allow_nan=False).encode("utf-8") + b"\n"
    if len(line) > MAX_LINE:
        raise BridgeError("oversized", "message of %d bytes (at most %d)" % (len(line), MAX_LINE))
    return line


class LineReader:
    """Splits a byte stream into JSON objects, enforcing the size limit."""

    def __init__(self):
        self.buffer = bytearray()
        self.lines = 0
        self.partial_since = None        # time the current unfinished line began

    def feed(self, data, now=None):
        """Messages completed by data (a list of dicts); raises BridgeError."""
        self.buffer += data
        out = []
        while True:
            end = self.buffer.find(b"\n")
            if end < 0:
                if len(self.buffer) >= MAX_LINE:
                    raise BridgeError("oversized", "line %d is longer than %d bytes"
                                      % (self.lines + 1, MAX_LINE))
                if self.buffer and self.partial_since is None:
                    self.partial_since = time.monotonic() if now is None else now
                if not self.buffer:
                    self.partial_since = None
                return out
            if end + 1 > MAX_LINE:
                raise BridgeError("oversized", "line %d is longer than %d bytes"
                                  % (self.lines + 1, MAX_LINE))
            raw = bytes(self.buffer[:end])
            del self.buffer[:end + 1]
            self.partial_since = None
            self.lines += 1
            if not raw.strip():
                continue
            out.append(decode_line(raw, self.lines))

    def partial_expired(self, now=None, timeout=PARTIAL_TIMEOUT):
        now = time.monotonic() if now is None else now
        return self.partial_since is not None and now - self.partial_since > timeout


def decode_line(raw, number=1):
    try:
        message = json.loads(raw.decode("utf-8"))
    except UnicodeDecodeError as e:
        raise BridgeError("bad_json", "line %d is not UTF-8 (byte %d)" % (number, e.start)) from None
    except ValueError as e:
        raise BridgeError("bad_json", "line %d: %s" % (number, e)) from None
    if not isinstance(message, dict):
        raise BridgeError("bad_json", "line %d is not a JSON object" % number)
    if not isinstance(message.get("type"), str):
        raise BridgeError("bad_request", "line %d has no 'type'" % number)
    return message


def check_request(message):
    """Validate a client request (after the hello); returns it. Raises BridgeError."""
    kind = message["type"]
    if kind not in REQUESTS:
        raise BridgeError("unknown_type", "'%s' is not a request (requests: %s)"
                          % (kind, ", ".join(REQUESTS)))
    if kind == "hello":
        version = message.get("version")
        if version != VERSION:
            raise BridgeError("version", "protocol version %r, this side speaks %d"
                              % (version, VERSION))
        if not isinstance(message.get("client", ""), str):
            raise BridgeError("bad_request", "'client' must be a string")
        return message
    if not isinstance(message.get("id"), int) or isinstance(message.get("id"), bool):
        raise BridgeError("bad_request", "'%s' needs an integer 'id'" % kind)
    if kind in LIMITS:
        field, lo, hi, speed_field, slo, shi = LIMITS[kind]
        if field:
            _number(message, field, lo, hi, kind)
        _number(message, speed_field, slo, shi, kind)
    if kind == "advance" and not isinstance(message.get("clear_ahead", False), bool):
        raise BridgeError("bad_request", "'advance': 'clear_ahead' must be true or false")
    if kind == "turn" and message.get("direction") not in ("left", "right"):
        raise BridgeError("bad_request", "'turn' needs 'direction' \"left\" or \"right\"")
    return message


def _number(message, field, lo, hi, kind):
    value = message.get(field)
    if isinstance(value, bool) or not isinstance(value, (int, float)) or not math.isfinite(value):
        raise BridgeError("bad_request", "'%s' needs a number '%s'" % (kind, field))
    if not lo < value <= hi:
        raise BridgeError("bad_request", "'%s': %s = %s is outside (%s, %s]"
                          % (kind, field, value, lo, hi))


@dataclass
class Report:
    """A sensors report from the Controller."""
    id: Optional[int]
    ok: bool
    reason: Optional[str]
    sensors: dict
    move_seconds: float = 0.0

    @classmethod
    def from_message(cls, message):
        if message.get("type") != "sensors":
            raise BridgeError("bad_request", "expected a sensors report, got %r" %
                              message.get("type"))
        return cls(message.get("id"), message.get("status") == "ok", message.get("reason"),
                   message.get("sensors") or {}, float(message.get("move_seconds") or 0.0))


class BridgeClient:
    """Execution's end: connect, hello, then one request at a time, each answered by a
    Report. Every wait is bounded; errors raise BridgeError."""

    def __init__(self, host, port, name, connect_timeout=10.0, reply_timeout=120.0):
        self.name = name
        self.reply_timeout = reply_timeout
        self.reader = LineReader()
        self.next_id = 1
        self.sock = socket.create_connection((host, port), timeout=connect_timeout)
        self.sock.setsockopt(socket.IPPROTO_TCP, socket.TCP_NODELAY, 1)
        self._pending = []
        self.send({"type": "hello", "version": VERSION, "client": name})
        hello = self.receive(connect_timeout)
        if hello.get("type") != "hello":
            raise BridgeError("no_hello", "the server answered %r" % hello.get("type"))
        self.server = hello
        self.initial = Report.from_message(self.receive(reply_timeout))

    def send(self, message):
        try:
            self.sock.sendall(encode(message))
        except OSError as e:
            raise BridgeError("closed", "send failed: %s" % e) from e

    def receive(self, timeout):
        deadline = time.monotonic() + timeout
        while not self._pending:
            remaining = deadline - time.monotonic()
            if remaining <= 0:
                raise BridgeError("timeout", "no reply within %.1f s" % timeout)
            self.sock.settimeout(remaining)
            try:
                data = self.sock.recv(65536)
            except socket.timeout:
                continue
            except OSError as e:
                raise BridgeError("closed", "receive failed: %s" % e) from e
            if not data:
                raise BridgeError("closed", "the Controller closed the connection")
            self._pending += self.reader.feed(data)
        message = self._pending.pop(0)
        if message.get("type") == "error":
            raise BridgeError(message.get("code", "error"), message.get("message", ""))
        return message

    def request(self, kind, timeout=None, **fields):
        message = dict(type=kind, id=self.next_id, **fields)
        self.next_id += 1
        self.send(message)
        report = Report.from_message(self.receive(timeout or self.reply_timeout))
        if report.id != message["id"]:
            raise BridgeError("bad_request", "reply for request %r, expected %d"
                              % (report.id, message["id"]))
        return report

    def advance(self, distance, speed, clear_ahead=False):
        """clear_ahead: the cell ahead should be empty (a move, not a push): the Controller
        stops with 'blocked' when the sonar sees something in it."""
        if clear_ahead:
            return self.request("advance", distance=distance, speed=speed, clear_ahead=True)
        return self.request("advance", distance=distance, speed=speed)

    def turn(self, direction, speed):
        return self.request("turn", direction=direction, speed=speed)

    def stand_still(self):
        return self.request("stand_still")

    def finish(self):
        report = self.request("finish")
        self.close()
        return report

    def close(self):
        try:
            self.sock.close()
        except OSError:
            pass
