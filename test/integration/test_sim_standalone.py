"""The simulator without ROS (python3 -m p3dx_sokoban.sim): a P2OS client gets the same robot
on its pty and on its TCP port, as a MobileSim/ARIA client would."""
import os
import signal
import subprocess
import sys
import time

import pytest
import serial

from pelea.transport import free_port
from support import DOMAINS, wait_until
from p3dx_sokoban.p2os import codec
from p3dx_sokoban.p2os.driver_core import signed15
from p3dx_sokoban.p2os.link import Link


@pytest.fixture
def simulator(tmp_path):
    port = free_port()
    proc = subprocess.Popen([sys.executable, "-m", "p3dx_sokoban.sim", "--problem",
                             os.path.join(DOMAINS, "experiment-2.pddl"), "--pty-dir",
                             str(tmp_path), "--tcp-base-port", str(port)],
                            stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
    wait_until(lambda: os.path.islink(tmp_path / "player_02") or proc.poll() is not None, 20,
               "the simulator's ptys")
    assert proc.poll() is None, proc.stdout.read()
    yield tmp_path, port
    proc.send_signal(signal.SIGTERM)
    proc.wait(10)
    assert not os.path.exists(tmp_path / "player_01")       # it removes its links


def read_sips(link, seconds):
    end = time.monotonic() + seconds
    sips = []
    while time.monotonic() < end:
        sips += link.decode_sips(link.read_packets())
    return sips


def test_pty_and_tcp_serve_the_robots(simulator):
    pty_dir, port = simulator
    # player-02 starts facing the east wall: it backs away from it
    for url, name, vel in ((str(pty_dir / "player_01"), "player_01", 200),
                           ("socket://127.0.0.1:%d" % (port + 1), "player_02", -200)):
        link = Link(serial.serial_for_url(url, baudrate=9600, timeout=0.05))
        assert link.synchronise() == (name, "Pioneer", "p3dx-sh")
        link.send(codec.command(codec.ENABLE, 1))
        link.send(codec.command(codec.VEL, vel))
        sips = read_sips(link, 1.5)
        assert 12 <= len(sips) <= 17                        # 10 Hz
        assert sips[-1].motors_enabled and not sips[-1].left_stall
        assert signed15(sips[-1].xpos) * vel > 50 * 200    # 5 cm in the commanded direction
        link.close()


def test_a_new_client_finds_the_robot_still_open_and_closes_it(simulator):
    pty_dir, _ = simulator
    first = Link(serial.serial_for_url(str(pty_dir / "player_01"), baudrate=9600, timeout=0.05))
    first.synchronise()
    first.port.close()                        # vanished without CLOSE: the robot stays open
    second = Link(serial.serial_for_url(str(pty_dir / "player_01"), baudrate=9600, timeout=0.05))
    assert second.synchronise()[0] == "player_01"
    assert read_sips(second, 0.5)
    second.close()


def test_aria_config_request_is_answered(simulator):
    _, port = simulator
    link = Link(serial.serial_for_url("socket://127.0.0.1:%d" % port, timeout=0.05))
    link.synchronise()
    link.send(codec.command(codec.CONFIG, 1))
    end = time.monotonic() + 2
    config = None
    while config is None and time.monotonic() < end:
        config = next((p for p in link.read_packets() if p.type == codec.CONFIG_PAC), None)
    assert config is not None
    assert config.data.split(b"\0")[:2] == [b"Pioneer", b"p3dx-sh"]
    link.close()


def test_the_link_drops_and_counts_malformed_packets_at_sync_and_in_the_first_sips(tmp_path):
    """The simulator's malformed-packet faults (a garbled SYNC2 reply, a short first SIP, the
    SIP after SONAR 1 that the robot maker's simulator sends): the client synchronises and
    reads on, each bad packet dropped and counted."""
    pty_dir = tmp_path / "pty"
    proc = subprocess.Popen([sys.executable, "-m", "p3dx_sokoban.sim", "--problem",
                             os.path.join(DOMAINS, "experiment-2.pddl"), "--pty-dir",
                             str(pty_dir), "--robots", "player-01",
                             "--malformed", "sync,first_sip,sonar"],
                            stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
    try:
        wait_until(lambda: (pty_dir / "player_01").exists(), 20, "the simulator's pty")
        warnings = []               # the link's warnings, in order
        link = Link(serial.serial_for_url(str(pty_dir / "player_01"), baudrate=9600,
                                          timeout=0.05), warn=warnings.append)
        assert link.synchronise() == ("player_01", "Pioneer", "p3dx-sh")
        assert link.malformed == 1 and "SYNC2 reply dropped (1 malformed" in warnings[0]
        assert read_sips(link, 0.5)
        assert link.malformed == 2 and "too short" in warnings[1]
        link.send(codec.command(codec.SONAR, 1))
        sips = read_sips(link, 0.5)
        assert link.malformed == 3 and "16 sonar readings but holds 35 bytes" in warnings[2]
        assert sips[-1].sonars
        link.close()
    finally:
        proc.send_signal(signal.SIGTERM)      # (SIGINT may be ignored, inherited so)
        proc.wait(10)
