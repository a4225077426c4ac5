"""The TCPROS handshake guard's checks, on real socket pairs (no ROS)."""
import socket
import struct
import threading
import time

from p3dx_sokoban import tcpros_guard
from p3dx_sokoban.tcpros_guard import header_problem

HEADER = b"topic=/player_01/pose"
FRAMED = struct.pack("<I", len(HEADER)) + HEADER


def test_a_whole_header_is_recognised_and_a_part_asks_for_more():
    assert header_problem(FRAMED) is None
    assert header_problem(FRAMED + b"first message") is None
    assert header_problem(FRAMED[:3]) == ""
    assert header_problem(FRAMED[:-1]) == ""


def test_an_http_request_is_not_tcpros():
    problem = header_problem(b"POST /RPC2 HTTP/1.1\r\n")
    assert problem.startswith("it is not TCPROS (a header of 1414745936 bytes")


def test_a_header_that_comes_in_pieces_is_waited_for_and_left_unread():
    server, client = socket.socketpair()
    with server, client:
        def send_in_pieces():
            for i in range(0, len(FRAMED), 5):
                client.sendall(FRAMED[i:i + 5])
                time.sleep(0.02)
        sender = threading.Thread(target=send_in_pieces)
        sender.start()
        assert tcpros_guard._await_header(server) is None
        sender.join()
        assert server.gettimeout() is None                 # blocking again, for rospy
        assert server.recv(len(FRAMED)) == FRAMED          # rospy reads it all itself


def test_a_silent_connection_and_one_that_closes_are_reported(monkeypatch):
    monkeypatch.setattr(tcpros_guard, "HANDSHAKE_TIMEOUT", 0.2)
    server, client = socket.socketpair()
    with server, client:
        client.sendall(FRAMED[:6])
        started = time.monotonic()
        assert tcpros_guard._await_header(server) == "it sent no whole header within 0.2 s"
        assert 0.2 <= time.monotonic() - started < 1.0
        client.close()
        assert server.recv(16) == FRAMED[:6]
        assert tcpros_guard._await_header(server) == "it closed before sending a header"
