"""The bridge wire format (docs/bridge-protocol.md): framing, limits, validation."""
import pytest

from pelea import bridge


def test_round_trip_and_line_splitting():
    messages = [{"type": "hello", "version": 1, "client": "PLAYER-01"},
                {"type": "advance", "id": 1, "distance": 0.5, "speed": 0.2}]
    stream = b"".join(bridge.encode(m) for m in messages)
    reader = bridge.LineReader()
    got = []
    for i in range(len(stream)):                 # one byte at a time
        got += reader.feed(stream[i:i + 1], now=0.0)
    assert got == messages
    assert not reader.partial_expired(now=100.0)


@pytest.mark.parametrize("data,code", [
    (b"\x00\xffgarbage\n", "bad_json"),
    (b"[1, 2]\n", "bad_json"),
    (b'{"id": 3}\n', "bad_request"),
    (b"{not json\n", "bad_json"),
    (b"x" * (bridge.MAX_LINE + 10), "oversized"),
    (b'{"type": "x", "pad": "' + b"y" * bridge.MAX_LINE + b'"}\n', "oversized"),
])
def test_bad_frames(data, code):
    with pytest.raises(bridge.BridgeError) as info:
        bridge.LineReader().feed(data)
    assert info.value.code == code


def test_half_a_frame_expires():
    reader = bridge.LineReader()
    assert reader.feed(b'{"type": "adv', now=10.0) == []
    assert not reader.partial_expired(now=14.0)
    assert reader.partial_expired(now=15.5)
    reader.feed(b'ance"}\n', now=15.6)
    assert not reader.partial_expired(now=30.0)


@pytest.mark.parametrize("message,code,words", [
    ({"type": "hello", "version": 2}, "bad_request", "'hello' after the handshake"),
    ({"type": "auth", "nonce": "00"}, "bad_request", "'auth' after the handshake"),
    ({"type": "jump", "id": 1}, "unknown_type", "'jump' is not a request"),
    ({"type": "advance", "distance": 0.5, "speed": 0.2}, "bad_request", "integer 'id'"),
    ({"type": "advance", "id": 1, "distance": -0.5, "speed": 0.2}, "bad_request", "distance"),
    ({"type": "advance", "id": 1, "distance": 0.5, "speed": 3}, "bad_request", "speed"),
    ({"type": "advance", "id": 1, "distance": "far", "speed": 0.2}, "bad_request", "number"),
    ({"type": "advance", "id": 1, "distance": 0.5, "speed": 0.2, "clear_ahead": "yes"},
     "bad_request", "clear_ahead"),
    ({"type": "advance", "id": 1, "distance": 0.5, "speed": 0.2, "occupied": {"x": 1}},
     "bad_request", "'occupied' must be a list"),
    ({"type": "advance", "id": 1, "distance": 0.5, "speed": 0.2, "occupied": [[0.0, 0.5]] * 257},
     "bad_request", "at most 256"),
    ({"type": "advance", "id": 1, "distance": 0.5, "speed": 0.2,
      "occupied": [[1.0, -0.5], [1.0, "north"]]}, "bad_request", "'occupied' item 1"),
    ({"type": "advance", "id": 1, "distance": 0.5, "speed": 0.2, "occupied": [[1.0]]},
     "bad_request", "not [x, y]"),
    ({"type": "advance", "id": 1, "distance": 0.5, "speed": 0.2, "landmarks": [[1.0, None]]},
     "bad_request", "'advance': 'landmarks' item 0"),
    ({"type": "turn", "id": 1, "direction": "left", "speed": 0.5, "landmarks": "all"},
     "bad_request", "'turn': 'landmarks' must be a list"),
    ({"type": "turn", "id": 1, "direction": "up", "speed": 0.5}, "bad_request", "direction"),
    ({"type": "turn", "id": True, "direction": "left", "speed": 0.5}, "bad_request", "'id'"),
    ({"type": "turn", "id": 1, "direction": "left", "speed": 0.5, "quarters": 3},
     "bad_request", "quarters"),
    ({"type": "turn", "id": 1, "direction": "left", "speed": 0.5, "quarters": True},
     "bad_request", "quarters"),
])
def test_request_validation(message, code, words):
    with pytest.raises(bridge.BridgeError) as info:
        bridge.check_request(message)
    assert info.value.code == code and words in info.value.message


def test_valid_requests_pass():
    for m in ({"type": "advance", "id": 4, "distance": 0.5, "speed": 0.3},
              {"type": "advance", "id": 4, "distance": 0.5, "speed": 0.3, "clear_ahead": True,
               "occupied": [[3.0, -1.0], [3.5, -1.0]]},
              {"type": "advance", "id": 4, "distance": 0.5, "speed": 0.3,
               "landmarks": [[3.0, -1.0]]},
              {"type": "turn", "id": 5, "direction": "left", "speed": 0.8},
              {"type": "turn", "id": 5, "direction": "left", "speed": 0.8,
               "landmarks": [[3.0, -1.0], [3.5, -1.0]]},
              {"type": "turn", "id": 5, "direction": "right", "speed": 0.8, "quarters": 2},
              {"type": "stand_still", "id": 6}, {"type": "finish", "id": 7}):
        assert bridge.check_request(m) is m


def test_nan_cannot_be_sent():
    with pytest.raises(ValueError):
        bridge.encode({"type": "advance", "id": 1, "distance": float("nan"), "speed": 0.2})


def test_a_report_says_how_often_the_robot_crept_and_an_older_one_says_nothing():
    report = bridge.Report.from_message({"type": "sensors", "id": 3, "status": "ok",
                                         "move_seconds": 2.9, "corrections": 2, "sensors": {}})
    assert report.ok and report.corrections == 2 and report.move_seconds == 2.9
    older = bridge.Report.from_message({"type": "sensors", "id": 3, "status": "ok"})
    assert older.corrections == 0 and older.ended is None
