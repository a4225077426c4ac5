"""PELEA's hub transport on ZeroMQ (the role RMI played in LPELEA; pelea.md section 5).

Monitoring is the hub and the only server: a ROUTER socket bound at IP:PORT. Every other node
is a DEALER whose identity is its name; it registers with its type and name, and ZeroMQ keeps
retrying the connection until the hub is up (start-up order does not matter, also across
machines). Clients never talk to each other. Each client also sends a heartbeat every second
from a thread of its own, so that a node that dies (or hangs) is noticed by the hub within
~dead_after seconds, even while it is busy planning or moving a robot. The heartbeat names
the node's type, so a hub that takes over a mission (join_by_heartbeat: a Monitoring started
again) learns the nodes registered with the one before it from their heartbeats.

Every message the hub sends has a request id (a random prefix per hub, then a counter) and a
client's reply carries the id it answers: a reply to an id this hub never sent (one meant
for a hub that died while the client worked on it) is dropped and counted (Hub.stale).

With the mission key (GENERAL.KEY_FILE), every connection is ZeroMQ CURVE (encrypted and
authenticated): the hub's key pair and the one client key pair it admits are derived from the
mission key, and pyzmq's ZAP authenticator (zmq.auth) refuses every other client before any
message of it reaches the hub.
"""
import logging
import random
import socket
import threading
import time

import zmq
import zmq.auth.thread
from zmq.utils import monitor, z85

from . import keys
from .core import Message, Msg, NodeType

# Ports for our servers are picked below Linux's ephemeral range (32768-60999), where the
# system hands out ports to every new connection and listener (each ROS node has several):
# a port found free there can be taken by someone else before we bind it.
SERVER_PORTS = (20000, 32000)

HEARTBEAT_PERIOD = 1.0
DEAD_AFTER = 6.0


_PORTS_GIVEN = set()     # a process never gets the same port twice (e.g. hub and bridges)


def free_port(host="127.0.0.1"):
    """A TCP port that is free now, outside the ephemeral range, and not one this process
    was given before: ports are picked before their servers bind them, so two picked in a row
    must differ."""
    rng = random.Random()
    for _ in range(200):
        port = rng.randrange(*SERVER_PORTS)
        if port in _PORTS_GIVEN:
            continue
        with socket.socket() as s:
            try:
                s.bind((host, port))
            except OSError:
                continue
            _PORTS_GIVEN.add(port)
            return port
    raise OSError("no free port in %d-%d" % SERVER_PORTS)


class NodeDied(Exception):
    """A registered node stopped sending heartbeats."""


class NodeRestarted(Exception):
    """A registered node registered again: its process was restarted (pelea-launch
    supervises the nodes), and whatever it held or was doing for the hub is gone."""

    def __init__(self, name):
        super().__init__("%s registered again (restarted)" % name)
        self.name = name


def curve_keys(key):
    """{"server_public", "server_secret", "client_public", "client_secret"} (Z85 bytes): the
    hub's CURVE key pair and the clients' one, derived from the mission key."""
    out = {}
    for role in ("server", "client"):
        secret = z85.encode(keys.derive(key, "hub curve %s" % role))
        out[role + "_secret"], out[role + "_public"] = secret, zmq.curve_public(secret)
    return out


class _MissionClientsOnly:
    """zmq.auth's credentials provider: admits the mission's client key only."""

    def __init__(self, client_public):
        self.client_public = client_public

    def callback(self, domain, key):
        return key == self.client_public


REFUSED_EVENTS = {zmq.EVENT_HANDSHAKE_FAILED_AUTH: "its key is not the mission's",
                  zmq.EVENT_HANDSHAKE_FAILED_PROTOCOL: "it does not speak CURVE (no key)",
                  zmq.EVENT_HANDSHAKE_FAILED_NO_DETAIL: "the CURVE handshake failed"}
REFUSAL_LOG_PERIOD = 10.0      # s: a refused client retries every 0.2 s; log a count instead


class Hub:
    def __init__(self, host, port, name="Monitoring", dead_after=DEAD_AFTER, key=None,
                 log=lambda text: None):
        self.context = zmq.Context()
        self.socket = self.context.socket(zmq.ROUTER)
        self.socket.setsockopt(zmq.LINGER, 1000)
        self.socket.setsockopt(zmq.ROUTER_HANDOVER, 1)    # a restarted node may register again
        self.authenticator = self.monitor = None
        self.log = log
        self.refused = 0                                  # handshakes refused so far
        self._refusals_logged = (0, 0.0)                  # (count, time) when last logged
        self._last_refusal = None
        if key is not None:
            curve = curve_keys(key)
            self.authenticator = zmq.auth.thread.ThreadAuthenticator(
                self.context, log=logging.getLogger("pelea.hub.auth"))
            self.authenticator.start()
            self.authenticator.configure_curve_callback(
                "*", credentials_provider=_MissionClientsOnly(curve["client_public"]))
            self.socket.curve_secretkey = curve["server_secret"]
            self.socket.curve_publickey = curve["server_public"]
            self.socket.curve_server = True
            self.monitor = self.socket.get_monitor_socket(sum(REFUSED_EVENTS))
        try:
            self.socket.bind("tcp://%s:%d" % (host, port))
        except zmq.ZMQError as e:
            self.close()        # the authenticator's thread would keep the process alive
            raise OSError("the hub cannot listen on %s:%d: %s" % (host, port, e)) from None
        self.name = name
        self.dead_after = dead_after
        self.nodes = {}          # name -> NodeType
        self.last_seen = {}      # name -> monotonic time
        self.inbox = []
        self.restarted = []      # names that registered again, for wait_for to raise
        self.session = "%08x" % random.SystemRandom().getrandbits(32)
        self.sent = 0
        self.outstanding = set()     # request ids sent and not answered yet
        self.stale = 0               # replies dropped: they answer no request of this hub
        # a hub that takes over a mission (Monitoring resuming) takes in the nodes it hears
        # heartbeats from: they registered with the hub before it
        self.join_by_heartbeat = False

    def _note_refusals(self):
        """Count (and log, at most every REFUSAL_LOG_PERIOD) the clients CURVE refused."""
        if self.monitor is None:
            return
        while self.monitor.poll(0):
            event = monitor.recv_monitor_message(self.monitor)
            if event["event"] in REFUSED_EVENTS:
                self.refused += 1
                self._last_refusal = REFUSED_EVENTS[event["event"]]
        logged, when = self._refusals_logged
        if self.refused > logged and (logged == 0 or
                                      time.monotonic() - when > REFUSAL_LOG_PERIOD):
            count = self.refused - logged
            self.log("hub: refused %d connection%s without the mission key (last: %s)"
                     % (count, "s" if count > 1 else "", self._last_refusal))
            self._refusals_logged = (self.refused, time.monotonic())

    def _receive_raw(self, timeout):
        if not self.socket.poll(int(timeout * 1000)):
            return None
        frames = self.socket.recv_multipart()
        identity, payload = frames[0], frames[1:]
        name = identity.decode()
        if name.endswith("#heartbeat"):
            name = name[:-len("#heartbeat")]
            if self.join_by_heartbeat and name not in self.nodes and payload and payload[0]:
                kind = self._node_type(payload[0])
                if kind is not None:
                    # registered with a Monitoring before this one: known from now on
                    self.nodes[name] = kind
                    self.log("hub: %s (%s) joined by its heartbeat (it registered with an "
                             "earlier hub)" % (name, kind.name))
            if name in self.nodes:
                self.last_seen[name] = time.monotonic()
            return None
        message = Message.decode(payload)
        if message.answers is not None:
            if message.answers not in self.outstanding:
                self.stale += 1
                self.log("hub: left out %s: it answers %s, which this hub never asked (it "
                         "was meant for an earlier hub)" % (message.describe(), message.answers))
                return None
            self.outstanding.discard(message.answers)
        self.last_seen[message.sender] = time.monotonic()
        if message.type == Msg.REGISTER:
            if message.sender in self.nodes:
                self.restarted.append(message.sender)
            self.nodes[message.sender] = NodeType(message.sender_type)
            return message
        if message.type == Msg.UNREGISTER:
            self.nodes.pop(message.sender, None)
            self.last_seen.pop(message.sender, None)
        return message

    def check_alive(self):
        self._note_refusals()
        now = time.monotonic()
        for name, seen in self.last_seen.items():
            if name in self.nodes and now - seen > self.dead_after:
                raise NodeDied("node %s (%s) has not been heard from for %.0f s"
                               % (name, self.nodes[name].name, now - seen))

    def receive(self, timeout):
        """The next message (None after timeout); raises NodeDied."""
        if self.inbox:
            return self.inbox.pop(0)
        deadline = time.monotonic() + timeout
        while True:
            # what arrived while we were not listening comes first (heartbeats included), so
            # that a hub that was busy does not take a queue of heartbeats for silence
            message = self._receive_raw(0)
            while message is None and self.socket.poll(0):
                message = self._receive_raw(0)
            if message is not None:
                return message
            self.check_alive()
            remaining = deadline - time.monotonic()
            if remaining <= 0:
                return None
            message = self._receive_raw(min(remaining, 0.5))
            if message is not None:
                return message

    def wait_for(self, wanted, timeout, log=lambda m: None):
        """Messages until wanted(message) is true for one, which is returned; others wait in
        the inbox. Raises TimeoutError, NodeDied, and NodeRestarted for a node that registered
        again (once per restart: the caller sends again what that node lost)."""
        deadline = time.monotonic() + timeout
        kept = []
        try:
            while True:
                if self.restarted:
                    raise NodeRestarted(self.restarted.pop(0))
                remaining = deadline - time.monotonic()
                if remaining <= 0:
                    raise TimeoutError("no reply within %.0f s" % timeout)
                if self.inbox:
                    message = self.inbox.pop(0)
                else:
                    message = self.receive(remaining)
                if message is None:
                    continue
                if message.type == Msg.ERROR:
                    raise RuntimeError("%s reported an error: %s" % (message.sender,
                                                                     message.content))
                if wanted(message):
                    return message
                kept.append(message)
        finally:
            self.inbox = kept + self.inbox

    @staticmethod
    def _node_type(text):
        try:
            return NodeType(int(text.decode()))
        except (ValueError, UnicodeDecodeError):
            return None

    def send(self, name, message):
        self.sent += 1
        message.request = "%s-%d" % (self.session, self.sent)
        self.outstanding.add(message.request)
        self.socket.send_multipart([name.encode()] + message.encode())

    def names_of(self, node_type):
        return sorted(n for n, t in self.nodes.items() if t == node_type)

    def broadcast(self, message):
        for name in list(self.nodes):
            message.recipient = name
            message.recipient_type = int(self.nodes[name])
            self.send(name, message)

    def close(self):
        if self.monitor is not None:
            self.socket.disable_monitor()
            self.monitor.close()
        self.socket.close()
        if self.authenticator is not None:
            self.authenticator.stop()
        self.context.term()


class Client:
    def __init__(self, host, port, name, node_type, key=None):
        self.context = zmq.Context.instance()
        self.name = name
        self.node_type = NodeType(node_type)
        self.address = "tcp://%s:%d" % (host, port)
        self.curve = curve_keys(key) if key is not None else None
        self.socket = self._dealer(name)
        self._stop = threading.Event()
        self._beat = threading.Thread(target=self._heartbeat, daemon=True)
        self._beat.start()

    def _dealer(self, identity):
        s = self.context.socket(zmq.DEALER)
        s.setsockopt(zmq.IDENTITY, identity.encode())
        s.setsockopt(zmq.LINGER, 1000)
        s.setsockopt(zmq.RECONNECT_IVL, 200)
        if self.curve is not None:
            s.curve_serverkey = self.curve["server_public"]
            s.curve_publickey = self.curve["client_public"]
            s.curve_secretkey = self.curve["client_secret"]
        s.connect(self.address)
        return s

    def _heartbeat(self):
        s = self._dealer(self.name + "#heartbeat")
        beat = str(int(self.node_type)).encode()
        while not self._stop.wait(HEARTBEAT_PERIOD):
            try:
                s.send(beat, zmq.NOBLOCK)
            except zmq.Again:
                pass
        s.close()

    def message(self, kind, content=None, recipient_type=NodeType.MONITORING, answers=None):
        return Message(int(kind), self.name, int(self.node_type), None, int(recipient_type),
                       content, answers=answers)

    def send(self, kind, content=None, answers=None):
        """answers: the request id of the hub's message this replies to."""
        self.socket.send_multipart(self.message(kind, content, answers=answers).encode())

    def register(self):
        self.send(Msg.REGISTER)

    def receive(self, timeout):
        if not self.socket.poll(int(timeout * 1000)):
            return None
        return Message.decode(self.socket.recv_multipart())

    def close(self):
        self._stop.set()
        self._beat.join(2)
        self.socket.close()
