"""Execution's bridge client when its Controller goes away mid-move (the Controller was
restarted, or the link dropped): it connects again and reports where the robot is now,
against a fake Controller that speaks the bridge protocol (docs/bridge-protocol.md)."""
import socket
import threading
import time
import types

from pelea import bridge
from pelea.nodes.execution import Execution


def fake_controller(poses, first_dies=True):
    """A listening socket and a thread serving one connection per pose in poses: the
    handshake (no key), the first report with that pose, then the first connection closes
    as soon as a move is asked for (first_dies: the Controller died mid-move; otherwise it
    never answers the move, a robot still on its way, until the client closes) and the
    others answer every request. Returns (port, thread, requests seen per connection)."""
    listener = socket.create_server(("127.0.0.1", 0))
    seen = []

    def session(conn, x, dies, dying=None):
        reader = bridge.LineReader(bridge.HANDSHAKE_MAX_LINE)
        shake = bridge.ServerHandshake(None, "player_01")
        requests = []
        seen.append(requests)
        while not shake.done:
            for message in reader.feed(conn.recv(4096)):
                conn.sendall(bridge.encode(shake.receive(message)))
        conn.sendall(bridge.encode({"type": "sensors", "id": None, "status": "ok",
                                    "sensors": {"x": x, "y": 0.0, "yaw": 0.0}}))
        while True:
            data = conn.recv(4096)
            if not data:
                return
            for message in reader.feed(data):
                requests.append(message["type"])
                if dies:
                    return
                if dying is False:
                    continue
                conn.sendall(bridge.encode({"type": "sensors", "id": message["id"],
                                            "status": "ok", "sensors": {"x": x}}))

    def run():
        for i, x in enumerate(poses):
            conn, _ = listener.accept()
            try:
                session(conn, x, dies=i == 0 and first_dies,
                        dying=False if i == 0 and not first_dies else None)
            finally:
                conn.close()
        listener.close()

    thread = threading.Thread(target=run, daemon=True)
    thread.start()
    return listener.getsockname()[1], thread, seen


def execution_for(port):
    """An Execution without its hub client: only its bridge side is under test."""
    node = Execution.__new__(Execution)
    node.name, node.robot, node.key = "PLAYER-01", "player-01", None
    node.host, node.port, node.bridge, node.last = "127.0.0.1", port, None, None
    node.lock, node.moving, node.halted = threading.Lock(), False, None
    node.client = types.SimpleNamespace(hub_reachable=True)      # the hub, as far as seen
    node.logged = []
    node.log = node.logged.append
    return node


def test_a_controller_lost_mid_advance_is_reconnected_and_reports_where_the_robot_is():
    port, thread, seen = fake_controller([0.0, 0.31])
    node = execution_for(port)
    report = node.do({"kind": "advance", "robot": "player-01", "distance": 0.5,
                      "speed": 0.3})
    # the report is the new connection's first: the robot where it stopped, 0.31 m on
    assert report.ok and report.sensors["x"] == 0.31
    assert any("the connection to the Controller broke" in line for line in node.logged)
    # the advance was asked for once; the next request goes over the new connection
    assert node.do({"kind": "turn", "robot": "player-01", "direction": "left",
                    "speed": 0.8}).ok
    # a stand_still in a plan (before a joint push) is asked for as it is
    assert node.do({"kind": "stand_still", "robot": "player-01"}).ok
    assert seen == [["advance"], ["turn", "stand_still"]]
    node.bridge.close()
    thread.join(5)


def test_a_halt_mid_advance_stops_the_robot_and_reports_it_halted_where_it_stands():
    port, thread, seen = fake_controller([0.0, 0.22], first_dies=False)
    node = execution_for(port)
    halted = threading.Thread(target=lambda: (time.sleep(0.5), node.on_link(False)))
    halted.start()
    started = time.monotonic()
    report = node.do({"kind": "advance", "robot": "player-01", "distance": 0.5,
                      "speed": 0.3})
    # the connection closed (the Controller stops the robot then), and the new one's first
    # report says where the robot stopped; the move failed "halted"
    assert time.monotonic() - started < 2.0
    assert not report.ok and report.reason == "halted" and report.sensors["x"] == 0.22
    assert "halting the robot: the link to Monitoring is down" in node.logged
    halted.join()
    # while Monitoring cannot be reached, no move starts: the robot only stands still
    node.client.hub_reachable, node.halted = False, None
    report = node.do({"kind": "turn", "robot": "player-01", "direction": "left",
                      "speed": 0.8})
    assert not report.ok and report.reason == "halted"
    assert seen == [["advance"], ["stand_still"]]
    node.bridge.close()
    thread.join(5)
