"""The simulated robot's ARCOS side, fed the bytes a p2os client sends."""
import math

import pytest

from pelea.sokoban import read_map
from p3dx_sokoban.p2os import codec
from p3dx_sokoban.p2os.driver_core import DriverCore
from p3dx_sokoban.p2os.params import P3DX_SH
from p3dx_sokoban.sim.arcos import OPEN, WAIT, ArcosRobot
from p3dx_sokoban.sim.world import World

DT = 0.01


class Bench:
    """One simulated robot with a clock; collects what it sends."""

    def __init__(self, text="##########\n#@       #\n##########", **kwargs):
        self.world = World(read_map(text))
        self.robot = self.world.robots["player-01"]
        self.arcos = ArcosRobot(self.robot, self.world, name="player_01", **kwargs)
        self.now = 0.0
        self.deframer = codec.Deframer()
        self.received = []

    def send(self, packet):
        self.received += self.deframer.feed(self.arcos.receive(packet, self.now))

    def run(self, seconds):
        for _ in range(int(round(seconds / DT))):
            self.world.step(DT)
            self.now += DT
            self.received += self.deframer.feed(self.arcos.tick(self.now))

    def sips(self):
        return [codec.decode_sip(p) for p in self.received if p.type in codec.SIP_TYPES]

    def connect(self):
        for step in (codec.SYNC0, codec.SYNC1, codec.SYNC2):
            self.send(codec.command(step))
        self.send(codec.command(codec.OPEN))


def test_sync_echoes_and_identification():
    b = Bench()
    b.send(b"WMS2\r")                           # ARIA's radio-modem wake string
    b.send(codec.command(codec.SYNC0))
    b.send(codec.command(codec.SYNC1))
    b.send(codec.command(codec.SYNC2))
    assert [p.type for p in b.received] == [0, 1, 2]
    assert codec.decode_sync2_reply(b.received[2]) == ("player_01", "Pioneer", "p3dx-sh")
    b.run(0.5)
    assert b.sips() == []                       # no SIPs before OPEN


def test_sips_every_100_ms_after_open_with_motors_off():
    b = Bench()
    b.connect()
    assert b.arcos.state == OPEN
    b.run(1.0)
    sips = b.sips()
    assert 10 <= len(sips) <= 11
    assert not any(s.motors_enabled for s in sips)
    b.send(codec.command(codec.VEL, 300))       # ignored: motors disabled
    b.run(1.0)
    assert b.robot.x == 0.5


def test_enable_then_drive_and_sip_reports_odometry():
    b = Bench()
    b.connect()
    b.send(codec.command(codec.ENABLE, 1))
    b.send(codec.command(codec.VEL, 200))
    b.run(1.5)
    sip = b.sips()[-1]
    assert sip.motors_enabled and sip.moving
    assert sip.left_vel == sip.right_vel == 200
    assert sip.xpos == pytest.approx(round(b.robot.odom_x * 1000), abs=1)
    b.send(codec.command(codec.RVEL, 30))
    b.send(codec.command(codec.VEL, 0))
    b.run(1.5)
    sip = b.sips()[-1]
    assert sip.right_vel > 0 > sip.left_vel     # turning left, counter-clockwise
    b.send(codec.command(codec.RVEL, 0))
    b.run(1.0)
    sip = b.sips()[-1]
    assert not sip.moving
    assert sip.thpos * 2 * math.pi / 4096 == pytest.approx(b.robot.odom_th, abs=0.002)


def test_watchdog_stops_the_robot_and_a_command_revives_it():
    b = Bench(text="#" * 40 + "\n#@" + " " * 37 + "#\n" + "#" * 40)
    b.connect()
    b.send(codec.command(codec.ENABLE, 1))
    b.send(codec.command(codec.VEL, 300))
    b.run(2.5)
    assert b.robot.halted and b.robot.v < 0.3
    b.run(1.5)
    assert b.robot.v == 0.0
    x = b.robot.x
    b.send(codec.command(codec.PULSE))          # any command revives it with the old setpoint
    b.run(1.0)
    assert b.robot.x > x and b.robot.v > 0


def test_close_stops_disables_and_returns_to_wait():
    b = Bench()
    b.connect()
    b.send(codec.command(codec.ENABLE, 1))
    b.send(codec.command(codec.VEL, 300))
    b.run(1.0)
    b.send(codec.command(codec.CLOSE))
    n = len(b.sips())
    b.run(1.0)
    assert b.arcos.state == WAIT and len(b.sips()) == n
    assert b.robot.v == 0.0 and not b.robot.motors_enabled


def test_sonar_readings_stagger_and_match_the_walls():
    b = Bench(text="#######\n#@    #\n#######")
    b.connect()
    b.send(codec.command(codec.SONAR, 1))
    b.run(1.0)
    readings = {}
    for sip in b.sips():
        assert len(sip.sonars) <= 6             # one disc per ring every 40 ms
        readings.update(dict(sip.sonars))
    assert sorted(readings) == list(range(16))
    # sonar 0 points left (+90 deg) from 0.136 m left of centre: the wall face is 0.25 away
    assert readings[0] == pytest.approx((0.25 - 0.136) * 1000, abs=1)
    # sonar 3 (10 deg right of ahead... left) sees the east wall: it is 2.25 m ahead
    expected_3 = (2.25 - 0.166) / math.cos(math.radians(10))
    if expected_3 * math.sin(math.radians(10)) + 0.027 > 0.25:   # hits the top wall first
        expected_3 = (0.25 - 0.027) / math.sin(math.radians(10))
    assert readings[3] == pytest.approx(expected_3 * 1000, abs=2)


def test_vel2_both_encodings_and_stop_commands():
    b = Bench()
    b.connect()
    b.send(codec.command(codec.ENABLE, 1))
    b.send(codec.command(codec.VEL2, codec.vel2_arg(5, 5)))       # 100 mm/s each wheel
    b.run(1.0)
    assert b.robot.v_set == pytest.approx(0.1) and b.robot.w_set == 0
    b.send(codec.frame(bytes([codec.VEL2, codec.ARGINT, 5, 0xFB])))  # Player style: R 5, L -5
    b.run(0.2)
    assert b.robot.v_set == 0 and b.robot.w_set == pytest.approx(100 * 0.0056)
    b.send(codec.command(codec.E_STOP))
    assert b.robot.v_set == 0 and b.robot.w_set == 0
    b.run(0.3)
    assert b.robot.v == 0 and b.robot.w == 0
    for harmless in (codec.TTY2, codec.GETAUX, codec.BUMPSTALL, codec.JOYDRIVE, 99):
        b.send(codec.command(harmless, 1))
    b.run(0.3)
    assert b.arcos.state == OPEN and b.sips()


def test_e_stop_brakes_at_the_top_rate_at_once_and_vel_0_at_the_configured_one():
    """From 0.3 m/s: E_STOP stands the robot still after 0.3 m/s / 1 m/s^2 (CONFIG's
    TransAccelTop) with no command lag; VEL 0 after the lag and 0.3 m/s / 0.3 m/s^2."""
    stopped_after = {}
    for stop in (codec.command(codec.E_STOP), codec.command(codec.VEL, 0)):
        b = Bench(text="#" * 40 + "\n#@" + " " * 37 + "#\n" + "#" * 40)
        b.connect()
        b.send(codec.command(codec.ENABLE, 1))
        b.send(codec.command(codec.VEL, 300))
        b.run(1.5)
        assert b.robot.v == pytest.approx(0.3)
        b.send(stop)
        t = 0.0
        while b.robot.v > 0:
            b.run(DT)
            t += DT
        stopped_after[stop[3]] = t
    assert stopped_after[codec.E_STOP] == pytest.approx(0.3, abs=0.015)
    assert stopped_after[codec.VEL] == pytest.approx(0.05 + 1.0, abs=0.015)
    # a VEL 0 behind it keeps the hard braking; the next non-zero command ends it
    b.send(codec.command(codec.E_STOP))
    b.send(codec.command(codec.VEL, 0))
    assert b.robot.braking_hard
    b.send(codec.command(codec.VEL, 300))
    assert not b.robot.braking_hard


def test_seto_resets_odometry_and_setv_limits_speed():
    b = Bench(text="#" * 40 + "\n#@" + " " * 37 + "#\n" + "#" * 40)
    b.connect()
    b.send(codec.command(codec.ENABLE, 1))
    b.send(codec.command(codec.SETV, 200))
    b.send(codec.command(codec.VEL, 500))
    b.run(1.5)
    b.send(codec.command(codec.PULSE))
    b.run(1.0)
    assert b.robot.v == pytest.approx(0.2)
    b.send(codec.command(codec.SETO))
    b.run(0.15)
    sip = b.sips()[-1]
    assert sip.xpos < 40


def test_driver_core_and_simulated_robot_agree_on_the_pose():
    """The driver's conversions invert the robot's: odometry through SIPs is the robot's own."""
    b = Bench(text="#" * 12 + "\n#@" + " " * 9 + "#\n" + ("#" + " " * 10 + "#\n") * 9 + "#" * 12)
    b.robot.x, b.robot.y = 2.5, -2.5
    core = DriverCore(P3DX_SH)
    b.connect()
    b.send(codec.command(codec.ENABLE, 1))
    b.send(codec.command(codec.VEL, 250))
    b.send(codec.command(codec.RVEL, 20))
    b.run(6.0)
    reading = None
    for sip in b.sips():
        reading = core.on_sip(sip)
    assert reading.x == pytest.approx(b.robot.odom_x, abs=0.002)
    assert reading.y == pytest.approx(b.robot.odom_y, abs=0.002)
    assert reading.yaw == pytest.approx(b.robot.odom_th, abs=0.002)
    assert reading.linear == pytest.approx(b.robot.v, abs=0.002)
    assert reading.angular == pytest.approx(b.robot.w, abs=0.003)


def test_malformed_packet_faults_each_come_once_with_a_good_checksum():
    b = Bench(malformed=("sync", "first_sip", "sonar"))
    b.send(codec.command(codec.SYNC2))
    with pytest.raises(codec.ProtocolError, match="holds 0 strings"):
        codec.decode_sync2_reply(b.received.pop())
    b.connect()                                   # the second SYNC2 reply is good
    assert codec.decode_sync2_reply(b.received[-1])[0] == "player_01"
    b.received = []
    b.run(0.25)
    with pytest.raises(codec.ProtocolError, match="too short"):
        codec.decode_sip(b.received[0])
    assert all(codec.decode_sip(p) for p in b.received[1:])
    b.send(codec.command(codec.SONAR, 1))
    b.received = []
    b.run(0.25)
    with pytest.raises(codec.ProtocolError, match="says 16 sonar readings but holds 35 bytes"):
        codec.decode_sip(b.received[0])
    assert all(codec.decode_sip(p).sonars for p in b.received[1:])


def test_an_unknown_malformed_packet_fault_is_refused_by_name():
    from p3dx_sokoban.sim.server import SerialFaults
    with pytest.raises(ValueError, match="unknown malformed packet fault.*garbage.*choose from"):
        SerialFaults(malformed=("sonar", "garbage"))


def test_the_bad_checksums_fault_garbles_every_sip_for_two_seconds_after_open():
    b = Bench(malformed=("bad_checksums",))
    b.connect()
    b.received = []
    b.run(0.95)
    assert len(b.sips()) == 10                   # the first second: intact
    b.received = []
    b.run(2.0)
    assert b.received == [] and b.deframer.bad_checksums == 20
    b.run(1.0)
    assert len(b.sips()) == 10                   # intact again
