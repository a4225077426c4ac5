"""The mission key (pelea/keys.py), the bridge's challenge-response (pelea/bridge.py) and the
hub's CURVE (pelea/transport.py): only who holds the key drives a robot or joins the hub."""
import os
import socket
import stat
import threading
import time

import pytest

from pelea import bridge, keys
from pelea.config import ConfigError, load
from pelea.core import Msg, NodeType
from pelea.transport import Client, Hub, free_port

ROBOT = "player_01"


@pytest.fixture
def key_file(tmp_path):
    path = str(tmp_path / keys.FILE_NAME)
    keys.create(path)
    return path


# --- the key file --------------------------------------------------------------------------
def test_a_new_key_is_private_random_and_loads_back(tmp_path, key_file):
    assert stat.S_IMODE(os.stat(key_file).st_mode) == 0o600
    key = keys.load(key_file)
    assert len(key) == keys.KEY_BYTES
    other = str(tmp_path / "other.key")
    assert keys.create(other) != key                 # fresh randomness each time


def test_a_key_is_never_overwritten(key_file):
    before = keys.load(key_file)
    with pytest.raises(keys.KeyFileError, match="never overwritten"):
        keys.create(key_file)
    assert keys.load(key_file) == before


@pytest.mark.parametrize("mode,content,words", [
    (0o644, None, "can be read by others (mode 644): chmod 600"),
    (0o600, "not a key\n", "64 hex digits"),
    (0o600, "ab" * 16 + "\n", "64 hex digits"),             # 16 bytes, too short
])
def test_a_bad_key_file_is_refused_with_its_name(tmp_path, key_file, mode, content, words):
    if content is not None:
        with open(key_file, "w") as f:
            f.write(content)
    os.chmod(key_file, mode)
    with pytest.raises(keys.KeyFileError) as info:
        keys.load(key_file)
    assert key_file in str(info.value) and words in str(info.value)


def test_a_missing_key_file_is_named(tmp_path):
    with pytest.raises(keys.KeyFileError, match="nothing.key: No such file"):
        keys.load(str(tmp_path / "nothing.key"))


def test_pelea_keys_init_prints_the_path_and_fingerprint_never_the_key(tmp_path, capsys):
    assert keys.main(["init", str(tmp_path / "mission")]) == 0
    out = capsys.readouterr().out
    path = str(tmp_path / "mission" / keys.FILE_NAME)
    key = keys.load(path)
    assert out.startswith(path) and keys.fingerprint(key) in out
    assert key.hex() not in out and key.hex()[:8] not in out
    assert keys.main(["fingerprint", path]) == 0
    assert keys.fingerprint(key) in capsys.readouterr().out
    assert keys.main(["init", str(tmp_path / "mission")]) == 2     # never overwritten
    assert "exists already" in capsys.readouterr().err


def test_the_configuration_names_a_bad_key_file(tmp_path):
    for name in ("d.pddl", "p.pddl"):
        (tmp_path / name).write_text("(define)")
    (tmp_path / "k").write_text("ab" * 32)
    os.chmod(tmp_path / "k", 0o640)
    (tmp_path / "c.xml").write_text(
        '<configuration>\n<term name="IP" value="127.0.0.1"/><term name="PORT" value="1"/>\n'
        '<term name="DOMAIN" value="d.pddl"/><term name="PROBLEM" value="p.pddl"/>\n'
        '<term name="KEY_FILE" value="k"/>\n</configuration>\n')
    with pytest.raises(ConfigError) as info:
        load(str(tmp_path / "c.xml"))
    assert "c.xml:4: GENERAL.KEY_FILE" in str(info.value) and "chmod 600" in str(info.value)
    os.chmod(tmp_path / "k", 0o600)
    assert load(str(tmp_path / "c.xml")).mission_key() == bytes.fromhex("ab" * 32)


# --- the bridge handshake, pure ------------------------------------------------------------
def client_auth(key, challenge, client="PLAYER-01", client_nonce="cd" * 32):
    return {"type": "auth", "nonce": client_nonce,
            "proof": bridge.proof(key, "client", challenge["nonce"], client_nonce, client,
                                  challenge["robot"])}


def test_the_handshake_proves_both_sides():
    key = os.urandom(32)
    shake = bridge.ServerHandshake(key, ROBOT)
    challenge = shake.receive({"type": "hello", "version": 2, "client": "PLAYER-01"})
    assert challenge["type"] == "challenge" and bridge.NONCE.match(challenge["nonce"])
    assert not shake.done
    hello = shake.receive(client_auth(key, challenge))
    assert shake.done and hello["type"] == "hello" and hello["auth"] == bridge.AUTH
    assert hello["proof"] == bridge.proof(key, "server", challenge["nonce"], "cd" * 32,
                                          "PLAYER-01", ROBOT)
    assert hello["proof"] != client_auth(key, challenge)["proof"]   # the roles differ


def test_each_connection_has_a_fresh_nonce():
    key = os.urandom(32)
    nonces = {bridge.ServerHandshake(key, ROBOT).receive(
        {"type": "hello", "version": 2, "client": "E"})["nonce"] for _ in range(20)}
    assert len(nonces) == 20


@pytest.mark.parametrize("auth,words", [
    (lambda key, ch: client_auth(os.urandom(32), ch), "wrong proof"),            # wrong key
    (lambda key, ch: client_auth(key, ch, client="PLAYER-02"), "wrong proof"),   # other name
    (lambda key, ch: client_auth(key, dict(ch, robot="player_02")), "wrong proof"),
    (lambda key, ch: dict(client_auth(key, ch), proof=None), "wrong proof"),
    (lambda key, ch: dict(client_auth(key, ch), nonce="xyz"), "64 lower-case hex"),
    (lambda key, ch: {"type": "advance", "id": 1, "distance": 0.5, "speed": 0.3},
     "before the challenge was answered"),
])
def test_a_wrong_answer_is_refused(auth, words):
    key = os.urandom(32)
    shake = bridge.ServerHandshake(key, ROBOT)
    challenge = shake.receive({"type": "hello", "version": 2, "client": "PLAYER-01"})
    with pytest.raises(bridge.BridgeError) as info:
        shake.receive(auth(key, challenge))
    assert info.value.code in ("auth", "bad_request") and words in info.value.message
    assert not shake.done


def test_a_captured_handshake_replayed_later_fails():
    key = os.urandom(32)
    first = bridge.ServerHandshake(key, ROBOT)
    captured_auth = client_auth(key, first.receive(
        {"type": "hello", "version": 2, "client": "PLAYER-01"}))
    first.receive(captured_auth)
    assert first.done
    replay = bridge.ServerHandshake(key, ROBOT)
    replay.receive({"type": "hello", "version": 2, "client": "PLAYER-01"})
    with pytest.raises(bridge.BridgeError) as info:
        replay.receive(captured_auth)
    assert info.value.code == "auth" and not replay.done


def test_with_a_key_version_1_is_refused_without_one_both_versions_are_served():
    with pytest.raises(bridge.BridgeError) as info:
        bridge.ServerHandshake(os.urandom(32), ROBOT).receive(
            {"type": "hello", "version": 1, "client": "E"})
    assert info.value.code == "auth" and "version 2" in info.value.message
    for version, auth in ((1, None), (2, "none")):
        shake = bridge.ServerHandshake(None, ROBOT)
        hello = shake.receive({"type": "hello", "version": version, "client": "E"})
        assert shake.done and hello["version"] == version and hello.get("auth") == auth


@pytest.mark.parametrize("hello,code", [
    ({"type": "advance", "id": 1}, "no_hello"),
    ({"type": "hello", "version": 7, "client": "E"}, "version"),
    ({"type": "hello", "version": True, "client": "E"}, "version"),
    ({"type": "hello", "version": 2, "client": "E" * 65}, "bad_request"),
    ({"type": "hello", "version": 2, "client": 5}, "bad_request"),
])
def test_a_bad_hello_is_refused(hello, code):
    with pytest.raises(bridge.BridgeError) as info:
        bridge.ServerHandshake(os.urandom(32), ROBOT).receive(hello)
    assert info.value.code == code


@pytest.mark.parametrize("keyed,bind,expected", [
    (True, "", "0.0.0.0"), (False, "", "127.0.0.1"), (False, "127.0.0.1", "127.0.0.1"),
    (False, "localhost", "localhost"), (True, "10.0.0.5", "10.0.0.5")])
def test_where_a_controller_listens(keyed, bind, expected):
    assert bridge.listen_address(keyed, bind) == expected


@pytest.mark.parametrize("bind", ["0.0.0.0", "10.0.0.5", "robot-pc"])
def test_without_a_key_a_controller_refuses_to_listen_beyond_the_loopback(bind):
    with pytest.raises(ValueError, match="key_file"):
        bridge.listen_address(False, bind)


# --- BridgeClient against a one-connection server speaking the handshake -----------------
def serve_once(server_key, robot=ROBOT, forged_proof=False):
    """A listening socket and a thread that runs one handshake with ServerHandshake (and a
    first sensors report); the thread's outcome goes to result."""
    listener = socket.create_server(("127.0.0.1", 0))
    result = {}

    def run():
        conn, _ = listener.accept()
        reader = bridge.LineReader(bridge.HANDSHAKE_MAX_LINE)
        shake = bridge.ServerHandshake(server_key, robot)
        try:
            while not shake.done:
                data = conn.recv(4096)
                if not data:
                    result["outcome"] = "client left"
                    return
                for message in reader.feed(data):
                    reply = shake.receive(message)
                    if forged_proof and reply.get("proof"):
                        reply["proof"] = "0" * 64
                    conn.sendall(bridge.encode(reply))
            conn.sendall(bridge.encode({"type": "sensors", "id": None, "status": "ok",
                                        "sensors": {}}))
            result["outcome"] = "served"
        except bridge.BridgeError as e:
            result["outcome"] = e.code
            conn.sendall(bridge.encode({"type": "error", "code": e.code, "message": e.message}))
        finally:
            conn.close()
            listener.close()

    thread = threading.Thread(target=run, daemon=True)
    thread.start()
    return listener.getsockname()[1], thread, result


@pytest.mark.parametrize("server_key,client_key,forged,outcome,client_code", [
    ("K", "K", False, "served", None),
    (None, None, False, "served", None),
    ("K", None, False, "client left", "auth"),          # no key: it cannot answer
    ("K", "other", False, "auth", "auth"),              # wrong key: refused by the server
    (None, "K", False, "served", "auth"),               # a Controller that cannot prove itself
    ("K", "K", True, "served", "auth"),                 # a forged server proof
])
def test_bridge_client_handshakes(server_key, client_key, forged, outcome, client_code):
    key = os.urandom(32)
    as_key = {"K": key, "other": os.urandom(32), None: None}
    port, thread, result = serve_once(as_key[server_key], forged_proof=forged)
    if client_code is None:
        client = bridge.BridgeClient("127.0.0.1", port, "PLAYER-01", key=as_key[client_key],
                                     connect_timeout=5)
        assert client.initial.ok and client.handshake_seconds < 1.0
        client.close()
    else:
        with pytest.raises(bridge.BridgeError) as info:
            bridge.BridgeClient("127.0.0.1", port, "PLAYER-01", key=as_key[client_key],
                                connect_timeout=5)
        assert info.value.code == client_code
    thread.join(5)
    assert result["outcome"] == outcome


# --- the hub's CURVE ---------------------------------------------------------------------
def test_only_nodes_with_the_mission_key_reach_the_hub():
    key = os.urandom(32)
    port = free_port()
    logged = []
    hub = Hub("127.0.0.1", port, "M1", key=key, log=logged.append)
    nodes = [Client("127.0.0.1", port, "DS1", NodeType.DECISION_SUPPORT, key=key),
             Client("127.0.0.1", port, "PLAYER-01", NodeType.EXECUTION),           # no key
             Client("127.0.0.1", port, "PLAYER-02", NodeType.EXECUTION, key=os.urandom(32))]
    try:
        for node in nodes:
            node.register()
        heard = []
        deadline = time.monotonic() + 3.0
        while time.monotonic() < deadline:
            message = hub.receive(0.2)
            if message is not None:
                heard.append(message.sender)
        assert heard == ["DS1"] and list(hub.nodes) == ["DS1"]
        assert hub.refused >= 2                     # both strangers' attempts, each retrying
        assert any("refused" in line and "mission key" in line for line in logged)
        # the mission's own node is served as before
        hub.send("DS1", nodes[0].message(Msg.START))
        assert nodes[0].receive(2.0).type == Msg.START
    finally:
        for node in nodes:
            node.close()
        hub.close()


@pytest.mark.parametrize("keyed", [True, False])
def test_a_hub_whose_port_is_taken_says_so_and_leaves_nothing_running(keyed):
    before = threading.active_count()
    with socket.socket() as taken:
        taken.bind(("127.0.0.1", 0))
        taken.listen()
        port = taken.getsockname()[1]
        with pytest.raises(OSError, match=r"the hub cannot listen on 127.0.0.1:%d: Address "
                                          r"already in use" % port):
            Hub("127.0.0.1", port, "M1", key=os.urandom(32) if keyed else None)
    # no authenticator thread left to keep the process from exiting
    assert threading.active_count() == before


def test_free_port_never_gives_a_process_the_same_port_twice():
    ports = [free_port() for _ in range(300)]
    assert len(set(ports)) == 300
