"""PELEA's hub transport on ZeroMQ (the role RMI played in LPELEA; pelea.md section 5).

Monitoring is the hub and the only server: a ROUTER socket bound at IP:PORT. Every other node
is a DEALER whose identity is its name; it registers with its type and name, and ZeroMQ keeps
retrying the connection until the hub is up (start-up order does not matter, also across
machines). Clients never talk to each other. Each client also sends a heartbeat every second
from a thread of its own, so that a node that dies (or hangs) is noticed by the hub within
~dead_after seconds, even while it is busy planning or moving a robot.
"""
import random
import socket
import threading
import time

import zmq

from .core import Message, Msg, NodeType

# Ports for our servers are picked below Linux's ephemeral range (32768-60999), where the
# system hands out ports to every new connection and listener (each ROS node has several):
# a port found free there can be taken by someone else before we bind it.
SERVER_PORTS = (20000, 32000)

HEARTBEAT_PERIOD = 1.0
DEAD_AFTER = 6.0


def free_port(host="127.0.0.1"):
    """A TCP port that is free now, outside the ephemeral range."""
    rng = random.Random()
    for _ in range(200):
        port = rng.randrange(*SERVER_PORTS)
        with socket.socket() as s:
            try:
                s.bind((host, port))
            except OSError:
                continue
            return port
    raise OSError("no free port in %d-%d" % SERVER_PORTS)


class NodeDied(Exception):
    """A registered node stopped sending heartbeats."""


class Hub:
    def __init__(self, host, port, name="Monitoring", dead_after=DEAD_AFTER):
        self.context = zmq.Context.instance()
        self.socket = self.context.socket(zmq.ROUTER)
        self.socket.setsockopt(zmq.LINGER, 1000)
        self.socket.setsockopt(zmq.ROUTER_HANDOVER, 1)    # a restarted node may register again
        self.socket.bind("tcp://%s:%d" % (host, port))
        self.name = name
        self.dead_after = dead_after
        self.nodes = {}          # name -> NodeType
        self.last_seen = {}      # name -> monotonic time
        self.inbox = []

    def _receive_raw(self, timeout):
        if not self.socket.poll(int(timeout * 1000)):
            return None
        frames = self.socket.recv_multipart()
        identity, payload = frames[0], frames[1:]
        name = identity.decode()
        if name.endswith("#heartbeat"):
            name = name[:-len("#heartbeat")]
            if name in self.nodes:
                self.last_seen[name] = time.monotonic()
            return None
        message = Message.decode(payload)
        self.last_seen[message.sender] = time.monotonic()
        if message.type == Msg.REGISTER:
            self.nodes[message.sender] = NodeType(message.sender_type)
            return message
        if message.type == Msg.UNREGISTER:
            self.nodes.pop(message.sender, None)
            self.last_seen.pop(message.sender, None)
        return message

    def check_alive(self):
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
        the inbox. Raises TimeoutError, NodeDied."""
        deadline = time.monotonic() + timeout
        kept = []
        try:
            while True:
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

    def send(self, name, message):
        self.socket.send_multipart([name.encode()] + message.encode())

    def names_of(self, node_type):
        return sorted(n for n, t in self.nodes.items() if t == node_type)

    def broadcast(self, message):
        for name in list(self.nodes):
            message.recipient = name
            message.recipient_type = int(self.nodes[name])
            self.send(name, message)

    def close(self):
        self.socket.close()


class Client:
    def __init__(self, host, port, name, node_type):
        self.context = zmq.Context.instance()
        self.name = name
        self.node_type = NodeType(node_type)
        self.address = "tcp://%s:%d" % (host, port)
        self.socket = self._dealer(name)
        self._stop = threading.Event()
        self._beat = threading.Thread(target=self._heartbeat, daemon=True)
        self._beat.start()

    def _dealer(self, identity):
        s = self.context.socket(zmq.DEALER)
        s.setsockopt(zmq.IDENTITY, identity.encode())
        s.setsockopt(zmq.LINGER, 1000)
        s.setsockopt(zmq.RECONNECT_IVL, 200)
        s.connect(self.address)
        return s

    def _heartbeat(self):
        s = self._dealer(self.name + "#heartbeat")
        while not self._stop.wait(HEARTBEAT_PERIOD):
            try:
                s.send(b"", zmq.NOBLOCK)
            except zmq.Again:
                pass
        s.close()

    def message(self, kind, content=None, recipient_type=NodeType.MONITORING):
        return Message(int(kind), self.name, int(self.node_type), None, int(recipient_type),
                       content)

    def send(self, kind, content=None):
        self.socket.send_multipart(self.message(kind, content).encode())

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
