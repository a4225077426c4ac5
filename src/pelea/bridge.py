"""The bridge between PELEA's Execution and a robot's Controller: the wire format (NDJSON,
version 2, docs/bridge-protocol.md), its handshake (a challenge-response over the mission
key, pelea/keys.py) and the client. Pure Python, no ROS: the Controller (ROS side) imports
the same codec and handshake, so both ends share one definition.
"""
import hashlib
import hmac
import ipaddress
import json
import math
import re
import secrets
import socket
import time
from dataclasses import dataclass
from typing import Optional

VERSION = 2
VERSIONS = (1, 2)           # 1: no authentication, served only by a Controller without a key
MAX_LINE = 65536            # bytes per message, newline included
PARTIAL_TIMEOUT = 5.0       # s for the rest of a message once it has begun

# Before a client has proved it holds the key, it may cost the Controller little: a few
# connections at a time, each with a short deadline and short lines.
HANDSHAKE_TIMEOUT = 5.0     # s from the connection to a verified proof
HANDSHAKE_MAX_LINE = 1024
MAX_PENDING_HANDSHAKES = 4
AUTH = "hmac-sha256"
NONCE = re.compile(r"^[0-9a-f]{64}$")     # 32 random bytes, hex

HANDSHAKE = ("hello", "auth")
REQUESTS = ("advance", "turn", "stand_still", "finish")
REPLIES = ("hello", "challenge", "sensors", "error")
FAILURE_REASONS = ("stalled", "blocked", "timeout", "no_sensors", "motors_off")
MAX_CELLS = 256             # cells in a request's 'occupied' or 'landmarks' list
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

    def __init__(self, max_line=MAX_LINE):
        self.buffer = bytearray()
        self.lines = 0
        self.max_line = max_line
        self.partial_since = None        # time the current unfinished line began

    def feed(self, data, now=None):
        """Messages completed by data (a list of dicts); raises BridgeError."""
        self.buffer += data
        out = []
        while True:
            end = self.buffer.find(b"\n")
            if end < 0:
                if len(self.buffer) >= self.max_line:
                    raise BridgeError("oversized", "line %d is longer than %d bytes"
                                      % (self.lines + 1, self.max_line))
                if self.buffer and self.partial_since is None:
                    self.partial_since = time.monotonic() if now is None else now
                if not self.buffer:
                    self.partial_since = None
                return out
            if end + 1 > self.max_line:
                raise BridgeError("oversized", "line %d is longer than %d bytes"
                                  % (self.lines + 1, self.max_line))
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
    """Validate a client request (after the handshake); returns it. Raises BridgeError."""
    kind = message["type"]
    if kind in HANDSHAKE:
        raise BridgeError("bad_request", "'%s' after the handshake" % kind)
    if kind not in REQUESTS:
        raise BridgeError("unknown_type", "'%s' is not a request (requests: %s)"
                          % (kind, ", ".join(REQUESTS)))
    if not isinstance(message.get("id"), int) or isinstance(message.get("id"), bool):
        raise BridgeError("bad_request", "'%s' needs an integer 'id'" % kind)
    if kind in LIMITS:
        field, lo, hi, speed_field, slo, shi = LIMITS[kind]
        if field:
            # an advance of 0 m goes onto the nearest grid point (after a halted move)
            _number(message, field, lo, hi, kind, closed=True)
        _number(message, speed_field, slo, shi, kind)
    if kind == "advance" and not isinstance(message.get("clear_ahead", False), bool):
        raise BridgeError("bad_request", "'advance': 'clear_ahead' must be true or false")
    if kind == "advance" and "occupied" in message:
        _check_cells(kind, "occupied", message["occupied"])
    if kind in ("advance", "turn") and "landmarks" in message:
        _check_cells(kind, "landmarks", message["landmarks"])
    if kind == "turn" and message.get("direction") not in ("left", "right"):
        raise BridgeError("bad_request", "'turn' needs 'direction' \"left\" or \"right\"")
    quarters = message.get("quarters", 1)
    if kind == "turn" and (isinstance(quarters, bool) or quarters not in (1, 2)):
        raise BridgeError("bad_request", "'turn': 'quarters' must be 1 or 2 (right angles)")
    return message


def _check_cells(kind, field, cells):
    """A request's list of cells ('occupied', 'landmarks'): [x, y] cell centres (m, map
    frame)."""
    if not isinstance(cells, list) or len(cells) > MAX_CELLS:
        raise BridgeError("bad_request", "'%s': '%s' must be a list of at most %d [x, y] cell "
                          "centres" % (kind, field, MAX_CELLS))
    for k, cell in enumerate(cells):
        if not (isinstance(cell, list) and len(cell) == 2 and all(
                isinstance(v, (int, float)) and not isinstance(v, bool) and math.isfinite(v)
                for v in cell)):
            raise BridgeError("bad_request", "'%s': '%s' item %d is %s, not [x, y] (two "
                              "numbers, m)" % (kind, field, k, json.dumps(cell)[:40]))


def _number(message, field, lo, hi, kind, closed=False):
    """message[field] must be a number in (lo, hi], or with closed in [lo, hi]."""
    value = message.get(field)
    if isinstance(value, bool) or not isinstance(value, (int, float)) or not math.isfinite(value):
        raise BridgeError("bad_request", "'%s' needs a number '%s'" % (kind, field))
    if not (lo <= value if closed else lo < value) or value > hi:
        raise BridgeError("bad_request", "'%s': %s = %s is outside %s%s, %s]"
                          % (kind, field, value, "[" if closed else "(", lo, hi))


def _cells(cells):
    return [[round(x, 3), round(y, 3)] for x, y in cells]


def is_loopback(address):
    try:
        return address == "localhost" or ipaddress.ip_address(address).is_loopback
    except ValueError:
        return False


def listen_address(keyed, bind_address=""):
    """Where a Controller listens, from ~bind_address ("" = every interface with a key, the
    loopback without). Raises ValueError for another address without a key: anyone who
    reached the port could drive the robot."""
    if not bind_address:
        return "0.0.0.0" if keyed else "127.0.0.1"
    if not keyed and not is_loopback(bind_address):
        raise ValueError("~bind_address %s without ~key_file would let anyone who reaches "
                         "this port drive the robot: give key_file:=FILE (pelea-keys init DIR "
                         "makes one; docs/security.md), or bind to 127.0.0.1" % bind_address)
    return bind_address


def proof(key, role, server_nonce, client_nonce, client, robot):
    """HMAC-SHA256 (hex) by which role ("client" or "server") shows it holds the key, bound
    to this connection's two nonces and to who talks to whom: it proves nothing on another
    connection, for another robot or for another client name."""
    text = "\n".join(("p3dx_sokoban bridge 2", role, server_nonce, client_nonce, client, robot))
    return hmac.new(key, text.encode("utf-8"), hashlib.sha256).hexdigest()


def _nonce_field(message, field):
    value = message.get(field)
    if not isinstance(value, str) or not NONCE.match(value):
        raise BridgeError("bad_request", "'%s' needs '%s': 64 lower-case hex digits"
                          % (message["type"], field))
    return value


class ServerHandshake:
    """The Controller's side of the hello exchange (no I/O): feed it the client's messages
    in order, send what it returns; `done` once the client may send requests.

    With a key: hello (version 2) -> challenge (a fresh nonce) -> auth (the client's nonce
    and proof) -> hello (the server's proof). Without a key: hello -> hello, for version 1
    (the thesis-era exchange) and 2 alike."""

    def __init__(self, key, robot, server="p3dx_sokoban controller"):
        self.key = key
        self.robot = robot
        self.server = server
        self.client = None
        self.version = None
        self.nonce = None
        self.done = False

    def receive(self, message):
        if self.client is None:
            return self._hello(message)
        if message["type"] != "auth":
            raise BridgeError("auth", "'%s' before the challenge was answered" % message["type"])
        client_nonce = _nonce_field(message, "nonce")
        given = message.get("proof")
        expected = proof(self.key, "client", self.nonce, client_nonce, self.client, self.robot)
        if not isinstance(given, str) or not hmac.compare_digest(given, expected):
            raise BridgeError("auth", "wrong proof for client '%s': it does not hold this "
                              "mission's key" % self.client)
        self.done = True
        return self._server_hello(proof=proof(self.key, "server", self.nonce, client_nonce,
                                              self.client, self.robot))

    def _hello(self, message):
        if message["type"] != "hello":
            raise BridgeError("no_hello", "the first message must be a hello, got '%s'"
                              % message["type"])
        version = message.get("version")
        if version not in VERSIONS or isinstance(version, bool):
            raise BridgeError("version", "protocol version %r, this side speaks %s"
                              % (version, " and ".join(map(str, VERSIONS))))
        client = message.get("client", "")
        if not isinstance(client, str) or len(client) > 64:
            raise BridgeError("bad_request", "'client' must be a string of at most 64 "
                              "characters")
        self.client, self.version = client, version
        if self.key is None:
            self.done = True
            return self._server_hello()
        if version == 1:
            raise BridgeError("auth", "this Controller needs the mission key: say hello with "
                              "version 2 and answer its challenge (docs/bridge-protocol.md)")
        self.nonce = secrets.token_hex(32)
        return {"type": "challenge", "version": VERSION, "auth": AUTH, "nonce": self.nonce,
                "robot": self.robot}

    def _server_hello(self, proof=None):
        hello = {"type": "hello", "version": self.version, "server": self.server,
                 "robot": self.robot}
        if self.version >= 2:
            hello["auth"] = AUTH if proof else "none"
        if proof:
            hello["proof"] = proof
        return hello


@dataclass
class Report:
    """A sensors report from the Controller."""
    id: Optional[int]
    ok: bool
    reason: Optional[str]
    sensors: dict
    move_seconds: float = 0.0
    ended: Optional[float] = None     # wall-clock s (epoch) when the move ended, if told
    corrections: int = 0              # how often the robot crept to its target after the stop

    @classmethod
    def from_message(cls, message):
        if message.get("type") != "sensors":
            raise BridgeError("bad_request", "expected a sensors report, got %r" %
                              message.get("type"))
        ended = message.get("ended")
        return cls(message.get("id"), message.get("status") == "ok", message.get("reason"),
                   message.get("sensors") or {}, float(message.get("move_seconds") or 0.0),
                   float(ended) if ended is not None else None,
                   int(message.get("corrections") or 0))


class BridgeClient:
    """Execution's end: connect, hello (answering the challenge with key, the mission key's
    bytes), then one request at a time, each answered by a Report. With a key, the client
    also checks the Controller's proof: a Controller without the key is not the mission's.
    Every wait is bounded; errors raise BridgeError."""

    def __init__(self, host, port, name, key=None, connect_timeout=10.0, reply_timeout=120.0):
        self.name = name
        self.reply_timeout = reply_timeout
        self.reader = LineReader()
        self.next_id = 1
        self.sock = socket.create_connection((host, port), timeout=connect_timeout)
        self.sock.setsockopt(socket.IPPROTO_TCP, socket.TCP_NODELAY, 1)
        self._pending = []
        where = "the Controller at %s:%d" % (host, port)
        try:
            started = time.monotonic()
            self.server = self._handshake(key, where, connect_timeout)
            self.handshake_seconds = time.monotonic() - started
            self.initial = Report.from_message(self.receive(reply_timeout))
        except BridgeError:
            self.close()
            raise

    def _handshake(self, key, where, timeout):
        self.send({"type": "hello", "version": VERSION, "client": self.name})
        reply = self.receive(timeout)
        if reply.get("type") == "challenge":
            if key is None:
                raise BridgeError("auth", "%s asks for the mission key (KEY_FILE in the PELEA "
                                  "configuration)" % where)
            server_nonce = _nonce_field(reply, "nonce")
            robot = str(reply.get("robot", ""))
            client_nonce = secrets.token_hex(32)
            self.send({"type": "auth", "nonce": client_nonce,
                       "proof": proof(key, "client", server_nonce, client_nonce, self.name,
                                      robot)})
            reply = self.receive(timeout)
            expected = proof(key, "server", server_nonce, client_nonce, self.name, robot)
            if reply.get("type") != "hello" or not hmac.compare_digest(
                    str(reply.get("proof", "")), expected):
                raise BridgeError("auth", "%s did not prove that it holds the mission key"
                                  % where)
            return reply
        if reply.get("type") != "hello":
            raise BridgeError("no_hello", "the server answered %r" % reply.get("type"))
        if key is not None:
            raise BridgeError("auth", "%s does not authenticate (started without key_file), so "
                              "it is not this mission's" % where)
        return reply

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

    def advance(self, distance, speed, clear_ahead=False, occupied=(), landmarks=None):
        """clear_ahead: the cell ahead should be empty (a move, not a push): the Controller
        stops with 'blocked' when the sonar sees something in it. occupied: (x, y) centres
        (m, map frame) of cells known to hold something (boxes), whose echoes are not in the
        way. landmarks: those of the boxes that stand still during the move (the robot's
        localiser uses them as it uses the walls; [] says none does; None says nothing, and
        the localiser keeps the boxes it had)."""
        fields = {"clear_ahead": True} if clear_ahead else {}
        if clear_ahead and occupied:
            fields["occupied"] = _cells(occupied)
        if landmarks is not None:
            fields["landmarks"] = _cells(landmarks)
        return self.request("advance", distance=distance, speed=speed, **fields)

    def turn(self, direction, speed, quarters=1, landmarks=None):
        """quarters: 1 (90 degrees) or 2 (a half turn in one piece); landmarks: as advance's."""
        fields = {"quarters": quarters} if quarters != 1 else {}
        if landmarks is not None:
            fields["landmarks"] = _cells(landmarks)
        return self.request("turn", direction=direction, speed=speed, **fields)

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
