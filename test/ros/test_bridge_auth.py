"""The bridge's authentication on the real stack (simulator + robot.launch with key_file,
docs/security.md): without the mission key nobody moves the robot or takes it from the
running Execution; every refusal is logged with the peer's address."""
import json
import os
import select
import subprocess
import time

import pytest

from pelea import bridge, keys
from pelea.transport import free_port
from support import robot_truth, wait_until
from test_control import OPEN, raw, read_reply, start_stack


@pytest.fixture
def key(tmp_path):
    path = str(tmp_path / keys.FILE_NAME)
    return path, keys.create(path)


@pytest.fixture
def keyed(ros_node, launch, tmp_path, world_file, listen, key):
    return start_stack(launch, tmp_path, world_file(OPEN), listen,
                       stack_args=["key_file:=%s" % key[0]])


def send_lines(sock, *messages):
    sock.sendall(b"".join(m if isinstance(m, bytes) else bridge.encode(m) for m in messages))


def refused(sock):
    """The error the Controller sent before it closed the connection (within 10 s)."""
    sock.settimeout(10)
    data = b""
    while True:
        try:
            chunk = sock.recv(65536)
        except ConnectionResetError:
            chunk = b""
        if not chunk:
            break
        data += chunk
    sock.close()
    replies = [json.loads(line) for line in data.splitlines() if line.strip()]
    assert replies and replies[-1]["type"] == "error", replies
    return replies[-1]


def pose(stack):
    return robot_truth(wait_until(stack["truth"].get, 10, "ground truth"), "player-01").pose


def controller_log(tmp_path):
    return "".join(open(p).read() for p in tmp_path.glob("launch-*-robot.launch.log"))


def valid_handshake(port, key, name="PLAYER-01"):
    """A raw connection through the whole handshake: (socket, [the client's lines])."""
    sock = raw(port)
    hello = {"type": "hello", "version": 2, "client": name}
    send_lines(sock, hello)
    (challenge,) = read_reply(sock)
    client_nonce = os.urandom(32).hex()
    auth = {"type": "auth", "nonce": client_nonce,
            "proof": bridge.proof(key, "client", challenge["nonce"], client_nonce, name,
                                  challenge["robot"])}
    send_lines(sock, auth)
    replies = read_reply(sock)
    while len(replies) < 2:
        replies += read_reply(sock)
    assert replies[0]["type"] == "hello" and replies[1]["type"] == "sensors", replies
    return sock, [hello, auth]


def test_without_the_key_nothing_moves_the_robot(keyed, key, tmp_path):
    port = keyed["port"]
    start = pose(keyed)
    with pytest.raises(bridge.BridgeError) as info:           # an Execution without KEY_FILE
        bridge.BridgeClient("127.0.0.1", port, "PLAYER-01", connect_timeout=10)
    assert info.value.code == "auth" and "mission key" in info.value.message
    with pytest.raises(bridge.BridgeError) as info:           # another mission's key
        bridge.BridgeClient("127.0.0.1", port, "PLAYER-01", key=os.urandom(32),
                            connect_timeout=10)
    assert info.value.code == "auth" and "wrong proof" in info.value.message
    attempts = {
        "v1": [{"type": "hello", "version": 1, "client": "PLAYER-01"}],
        "skip": [{"type": "hello", "version": 2, "client": "PLAYER-01"},
                 {"type": "advance", "id": 1, "distance": 1.0, "speed": 0.3}],
        "command": [{"type": "advance", "id": 1, "distance": 1.0, "speed": 0.3}],
        "garbage": [b"\x00\xff\x13garbage\n"],
        "long": [b"{" + b" " * 4000],
    }
    codes = {}
    for name, messages in attempts.items():
        sock = raw(port)
        send_lines(sock, *messages)
        codes[name] = refused(sock)["code"]
    assert codes == {"v1": "auth", "skip": "auth", "command": "no_hello",
                     "garbage": "bad_json", "long": "oversized"}
    end = pose(keyed)
    assert abs(end.x - start.x) < 1e-3 and abs(end.y - start.y) < 1e-3
    log = controller_log(tmp_path)
    assert log.count("refused 127.0.0.1:") >= len(attempts) + 1
    assert "wrong proof for client 'PLAYER-01'" in log
    assert keys.load(key[0]).hex() not in log                  # the key is never logged
    # and the mission's Execution is served
    client = bridge.BridgeClient("127.0.0.1", port, "PLAYER-01", key=key[1], connect_timeout=10)
    report = client.advance(0.5, 0.3)
    assert report.ok and report.sensors["x"] == pytest.approx(0.5, abs=0.01)
    client.finish()


def test_strangers_cannot_take_over_or_disturb_a_running_execution(keyed, key):
    port, secret = keyed["port"], key[1]
    # a handshake captured on the wire (here: made by the test, which holds the key)
    sock, captured = valid_handshake(port, secret)
    send_lines(sock, {"type": "finish", "id": 1})
    read_reply(sock)
    sock.close()
    wait_until(lambda: keyed["state"].get().data == "closed", 10, "the first to close")

    execution = bridge.BridgeClient("127.0.0.1", port, "PLAYER-01", key=secret,
                                    connect_timeout=10, reply_timeout=60)
    start = pose(keyed)
    execution.send({"type": "advance", "id": 50, "distance": 1.5, "speed": 0.3})
    wait_until(lambda: keyed["truth_odom"].get().twist.twist.linear.x > 0.25, 10, "full speed")
    codes = []
    with pytest.raises(bridge.BridgeError) as info:           # same name, no key: no takeover
        bridge.BridgeClient("127.0.0.1", port, "PLAYER-01", connect_timeout=10)
    codes.append(info.value.code)
    for messages in (captured,                                # the captured handshake again
                     [b"\xde\xad\xbe\xef\n"],                   # garbage
                     [captured[0], {"type": "auth", "nonce": "ab" * 32, "proof": "0" * 64}]):
        sock = raw(port)
        send_lines(sock, *messages)
        codes.append(refused(sock)["code"])
    assert codes == ["auth", "auth", "bad_json", "auth"]
    # the strangers never stopped the robot: the advance ends where it was to end
    report = bridge.Report.from_message(execution.receive(60))
    assert report.ok and report.id == 50, report
    end = pose(keyed)
    assert end.x - start.x == pytest.approx(1.5, abs=0.01)
    assert keyed["state"].get().data.startswith("connected PLAYER-01")
    assert execution.stand_still().ok
    # a takeover needs the same proof: the Execution itself reconnecting
    again = bridge.BridgeClient("127.0.0.1", port, "PLAYER-01", key=secret, connect_timeout=10)
    assert again.stand_still().ok
    with pytest.raises(bridge.BridgeError):
        execution.stand_still()
    again.finish()


def test_pending_handshakes_are_few_and_short(keyed, key):
    port = keyed["port"]
    silent = [raw(port) for _ in range(bridge.MAX_PENDING_HANDSHAKES + 1)]
    opened = time.monotonic()
    outcomes = []                   # (seconds after opening, what arrived before the close)
    waiting = list(silent)
    while waiting and time.monotonic() - opened < bridge.HANDSHAKE_TIMEOUT + 5:
        readable, _, _ = select.select(waiting, [], [], 0.5)
        for sock in readable:
            try:
                data = sock.recv(4096)
            except ConnectionResetError:
                data = b""
            outcomes.append((time.monotonic() - opened, data))
            waiting.remove(sock)
            sock.close()
    assert not waiting, outcomes
    closed_at_once = [t for t, data in outcomes if data == b"" and t < 1.0]
    timed_out = [t for t, data in outcomes
                 if data and json.loads(data.splitlines()[0])["code"] == "handshake_timeout"]
    assert len(closed_at_once) == 1, outcomes              # one over the limit
    assert len(timed_out) == bridge.MAX_PENDING_HANDSHAKES, outcomes
    assert all(bridge.HANDSHAKE_TIMEOUT - 0.5 < t < bridge.HANDSHAKE_TIMEOUT + 2
               for t in timed_out), outcomes
    # nothing of them is kept: the Execution is served at once
    client = bridge.BridgeClient("127.0.0.1", port, "PLAYER-01", key=key[1], connect_timeout=5)
    assert client.stand_still().ok
    client.finish()


def test_without_a_key_the_controller_will_not_listen_beyond_the_loopback(ros_node, tmp_path):
    run = subprocess.run(["rosrun", "p3dx_sokoban", "controller", "__ns:=player_09",
                          "_bind_address:=0.0.0.0", "_bridge_port:=%d" % free_port()],
                         capture_output=True, text=True, timeout=60)
    out = run.stdout + run.stderr
    assert run.returncode == 2, out
    assert "~bind_address 0.0.0.0 without ~key_file" in out and "pelea-keys init" in out
    bad = tmp_path / "open.key"
    bad.write_text("ab" * 32 + "\n")
    bad.chmod(0o644)
    run = subprocess.run(["rosrun", "p3dx_sokoban", "controller", "__ns:=player_09",
                          "_key_file:=%s" % bad, "_bridge_port:=%d" % free_port()],
                         capture_output=True, text=True, timeout=60)
    assert run.returncode == 2 and "chmod 600 %s" % bad in run.stdout + run.stderr
