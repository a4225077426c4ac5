"""PELEA's hub transport on ZeroMQ (the role RMI played in LPELEA; pelea.md section 5).

Monitoring is the hub and the only server: a ROUTER socket bound at IP:PORT. Every other node
is a DEALER whose identity is its name; it registers with its type and name, and ZeroMQ keeps
retrying the connection until the hub is up (start-up order does not matter, also across
machines). Clients never talk to each other. Each client also sends a heartbeat every
HEARTBEAT_PERIOD from a thread of its own, so that a node that dies (or hangs) is noticed by
the hub within ~dead_after seconds, even while it is busy planning or moving a robot. The
heartbeat names the node's type, so a hub that takes over a mission (join_by_heartbeat: a
Monitoring started again) learns the nodes registered with the one before it from their
heartbeats.

Links between hosts go down (a Wi-Fi gap) and come back. Both ends notice within about half
a second, and neither takes it for a death:
- the hub: a node not heard from for UNREACHABLE_AFTER is unreachable (Hub.unreachable, and
  a LinkChanged event), long before dead_after; heard again, it is back;
- a client: ZeroMQ's own heartbeats (ZMTP PING/PONG, answered by the I/O threads whatever the
  nodes are doing) close a connection silent for LINK_TIMEOUT, and Client.on_link hears of it
  and of the connection made again.
The hub can also halt a client (Hub.halt, on the heartbeat connection, which the client's
own thread reads even while the node is busy with a request): Monitoring stops every robot
under way while another robot's Execution cannot be reached.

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

HEARTBEAT_PERIOD = 0.1      # s between a client's heartbeats
UNREACHABLE_AFTER = 0.5     # s without a heartbeat: the hub takes the node's link to be down
# s without a heartbeat: the node is dead (a process that died is restarted and registers
# again much sooner; this is a hang, or a host that is gone, not a gap in the link)
DEAD_AFTER = 15.0
LINK_PING, LINK_TIMEOUT = 0.1, 0.5      # s: ZeroMQ's heartbeats on every connection
HALT = b"halt"              # the hub to a client's heartbeat connection: stop what you do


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


class LinkChanged(Exception):
    """A node's link went down (not heard from for UNREACHABLE_AFTER) or came back."""

    def __init__(self, name, reachable):
        super().__init__("the link to %s %s" % (name, "is back" if reachable else "is down"))
        self.name = name
        self.reachable = reachable


def _link_heartbeats(socket):
    """ZeroMQ's own heartbeats on socket's connections: a connection silent for LINK_TIMEOUT
    is closed (and a client's is made again as soon as its peer answers)."""
    socket.setsockopt(zmq.HEARTBEAT_IVL, int(LINK_PING * 1000))
    socket.setsockopt(zmq.HEARTBEAT_TIMEOUT, int(LINK_TIMEOUT * 1000))
    socket.setsockopt(zmq.HEARTBEAT_TTL, int(LINK_TIMEOUT * 1000))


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
        # a message to a node whose connection is not there is an error, not dropped
        # silently: see send
        self.socket.setsockopt(zmq.ROUTER_MANDATORY, 1)
        _link_heartbeats(self.socket)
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
        self.incarnations = {}   # name -> the registered process's incarnation (Client)
        self.last_seen = {}      # name -> monotonic time
        self.inbox = []
        self.restarted = []      # names that registered again, for wait_for to raise
        self.unreachable = set()     # nodes whose link is down (not heard from lately)
        self.link_events = []        # LinkChanged events, for wait_for(links=True) to raise
        self.session = "%08x" % random.SystemRandom().getrandbits(32)
        self.sent = 0
        self.outstanding = set()     # request ids sent and not answered yet
        self.stale = 0               # replies dropped: they answer no request of this hub
        # a hub that takes over a mission (Monitoring resuming) takes in the nodes it hears
        # heartbeats from: they registered with the hub before it
        self.join_by_heartbeat = False
        self.spoken = set()          # nodes heard on their own connection (not heartbeats)
        self.unsent = {}             # name -> messages for a node known by its heartbeat only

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
                kind, incarnation = self._node_type(payload[0])
                if kind is not None:
                    # registered with a Monitoring before this one: known from now on
                    self.nodes[name] = kind
                    self.incarnations[name] = incarnation
                    self.log("hub: %s (%s) joined by its heartbeat (it registered with an "
                             "earlier hub)" % (name, kind.name))
            if name in self.nodes:
                self._heard(name)
            return None
        self._spoke(name)
        message = Message.decode(payload)
        if message.answers is not None:
            if message.answers not in self.outstanding:
                self.stale += 1
                self.log("hub: left out %s: it answers %s, which this hub never asked (it "
                         "was meant for an earlier hub)" % (message.describe(), message.answers))
                return None
            self.outstanding.discard(message.answers)
        self._heard(message.sender)
        if message.type == Msg.REGISTER:
            # registered again by another process: restarted (the same process, heard by its
            # heartbeat first, is not)
            known = self.incarnations.get(message.sender)
            if message.sender in self.nodes and (not known or known != message.content):
                self.restarted.append(message.sender)
            self.nodes[message.sender] = NodeType(message.sender_type)
            self.incarnations[message.sender] = message.content
            return message
        if message.type == Msg.UNREGISTER:
            self.nodes.pop(message.sender, None)
            self.last_seen.pop(message.sender, None)
        return message

    def _heard(self, name):
        self.last_seen[name] = time.monotonic()
        if name in self.unreachable:
            self.unreachable.discard(name)
            self.link_events.append(LinkChanged(name, True))

    def check_alive(self):
        """Raises NodeDied for a node silent for dead_after; marks one silent for
        UNREACHABLE_AFTER unreachable."""
        self._note_refusals()
        now = time.monotonic()
        for name, seen in self.last_seen.items():
            if name not in self.nodes:
                continue
            if now - seen > self.dead_after:
                raise NodeDied("node %s (%s) has not been heard from for %.0f s"
                               % (name, self.nodes[name].name, now - seen))
            if now - seen > UNREACHABLE_AFTER and name not in self.unreachable:
                self.unreachable.add(name)
                self.link_events.append(LinkChanged(name, False))

    def wait_until_reachable(self, names):
        """Read (what arrives waits in the inbox) until none of names is unreachable; raises
        NodeDied when one stays silent for dead_after."""
        while self.unreachable & set(names):
            message = self._receive_raw(0.1)
            if message is not None:
                self.inbox.append(message)
            self.check_alive()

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

    def wait_for(self, wanted, timeout, links=False):
        """Messages until wanted(message) is true for one, which is returned; others wait in
        the inbox. Raises TimeoutError, NodeDied, NodeRestarted for a node that registered
        again (once per restart: the caller sends again what that node lost), and with
        links, LinkChanged (once per change)."""
        deadline = time.monotonic() + timeout
        kept = []
        try:
            while True:
                if self.restarted:
                    raise NodeRestarted(self.restarted.pop(0))
                if links and self.link_events:
                    raise self.link_events.pop(0)
                remaining = deadline - time.monotonic()
                if remaining <= 0:
                    raise TimeoutError("no reply within %.0f s" % timeout)
                if self.inbox:
                    message = self.inbox.pop(0)
                else:
                    # in short steps: a link that changes meanwhile is raised at once
                    message = self.receive(min(remaining, 0.1))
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
        """A heartbeat's (node type, incarnation), or (None, None)."""
        try:
            words = text.decode().split()
            return NodeType(int(words[0])), words[1] if len(words) > 1 else None
        except (ValueError, UnicodeDecodeError, IndexError):
            return None, None

    def send(self, name, message):
        """Returns the request id the reply is to answer."""
        self.sent += 1
        message.request = "%s-%d" % (self.session, self.sent)
        self.outstanding.add(message.request)
        frames = [name.encode()] + message.encode()
        try:
            self.socket.send_multipart(frames)
        except zmq.ZMQError as e:
            if e.errno != zmq.EHOSTUNREACH:
                raise
            if name in self.spoken:
                # its connection dropped (a link down): lost, as ZeroMQ would lose it; the
                # hub asks again once the node is heard again
                self.log("hub: %s cannot be reached: %s not sent" % (name, message.describe()))
            else:
                # a node known by its heartbeat (a resuming hub) whose own connection is
                # still being made: the message goes as soon as the node is heard on it
                self.unsent.setdefault(name, []).append(frames)
        return message.request

    def _spoke(self, name):
        """name was heard on its own connection: it can be sent to; what waited goes."""
        self.spoken.add(name)
        for frames in self.unsent.pop(name, []):
            self.socket.send_multipart(frames)

    def forget(self, request):
        """A request no longer waited for (asked again): a late reply to it is dropped."""
        self.outstanding.discard(request)

    def halt(self, name):
        """Tells client name to stop what it is doing (Client.on_halt); a client that cannot
        be reached halts itself (it cannot reach the hub either)."""
        try:
            self.socket.send_multipart([(name + "#heartbeat").encode(), HALT])
        except zmq.ZMQError as e:
            if e.errno != zmq.EHOSTUNREACH:
                raise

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
    """on_link(reachable): called (from the heartbeat thread) when the connection to the hub
    is lost and when it is made again; on_halt(): when the hub says halt."""

    def __init__(self, host, port, name, node_type, key=None, on_link=None, on_halt=None):
        self.context = zmq.Context.instance()
        self.name = name
        self.node_type = NodeType(node_type)
        self.address = "tcp://%s:%d" % (host, port)
        self.curve = curve_keys(key) if key is not None else None
        self.on_link = on_link or (lambda reachable: None)
        self.on_halt = on_halt or (lambda: None)
        self.hub_reachable = False
        # this process's registration: a hub that took the node in from a heartbeat before
        # its REGISTER (a resuming hub) tells a new process from the one it heard
        self.incarnation = "%016x" % random.SystemRandom().getrandbits(64)
        self.socket = self._dealer(name)
        self._stop = threading.Event()
        self._beat = threading.Thread(target=self._heartbeat, daemon=True)
        self._beat.start()

    def _dealer(self, identity, connect=True):
        s = self.context.socket(zmq.DEALER)
        s.setsockopt(zmq.IDENTITY, identity.encode())
        s.setsockopt(zmq.LINGER, 1000)
        s.setsockopt(zmq.RECONNECT_IVL, 100)
        # a connection attempt into a link that is down gets no answer: try again soon
        s.setsockopt(zmq.CONNECT_TIMEOUT, 1000)
        _link_heartbeats(s)
        if self.curve is not None:
            s.curve_serverkey = self.curve["server_public"]
            s.curve_publickey = self.curve["client_public"]
            s.curve_secretkey = self.curve["client_secret"]
        if connect:
            s.connect(self.address)
        return s

    def _heartbeat(self):
        """Beats every HEARTBEAT_PERIOD; meanwhile hears the hub's halts and, from the
        connection's events, whether the hub can be reached."""
        # the monitor before the connection, so that its first handshake is not missed
        s = self._dealer(self.name + "#heartbeat", connect=False)
        link = s.get_monitor_socket(zmq.EVENT_DISCONNECTED | zmq.EVENT_HANDSHAKE_SUCCEEDED)
        s.connect(self.address)
        poller = zmq.Poller()
        poller.register(s, zmq.POLLIN)
        poller.register(link, zmq.POLLIN)
        beat = ("%d %s" % (int(self.node_type), self.incarnation)).encode()
        due = time.monotonic()
        while not self._stop.is_set():
            if time.monotonic() >= due:
                try:
                    s.send(beat, zmq.NOBLOCK)
                except zmq.Again:
                    pass
                due = time.monotonic() + HEARTBEAT_PERIOD
            for ready, _ in poller.poll(max(0.0, due - time.monotonic()) * 1000):
                if ready is link:
                    event = monitor.recv_monitor_message(link)["event"]
                    reachable = event == zmq.EVENT_HANDSHAKE_SUCCEEDED
                    if reachable != self.hub_reachable:
                        self.hub_reachable = reachable
                        self.on_link(reachable)
                elif s.recv() == HALT:
                    self.on_halt()
        s.disable_monitor()
        link.close()
        s.close()

    def message(self, kind, content=None, recipient_type=NodeType.MONITORING, answers=None):
        return Message(int(kind), self.name, int(self.node_type), None, int(recipient_type),
                       content, answers=answers)

    def send(self, kind, content=None, answers=None):
        """answers: the request id of the hub's message this replies to."""
        self.socket.send_multipart(self.message(kind, content, answers=answers).encode())

    def register(self):
        self.send(Msg.REGISTER, self.incarnation)

    def receive(self, timeout):
        if not self.socket.poll(int(timeout * 1000)):
            return None
        return Message.decode(self.socket.recv_multipart())

    def close(self):
        self._stop.set()
        self._beat.join(2)
        self.socket.close()
