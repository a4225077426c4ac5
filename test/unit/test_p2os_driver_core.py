"""The driver's logic: odometry unwrapping, cmd_vel handling, timeouts, pulses."""
import math

import pytest

from p3dx_sokoban.p2os import codec
from p3dx_sokoban.p2os.driver_core import DriverCore, DriverSettings, unwrap15, SipClock
from p3dx_sokoban.p2os.params import P3DX, P3DX_SH, lookup


def decoded(packets):
    out = []
    for p in packets:
        (packet,) = codec.Deframer().feed(p)
        out.append((packet.type, packet.int_arg()))
    return out


def test_unwrap15():
    assert unwrap15(5 - 0x7FFE) == 7
    assert unwrap15(0x7FFE - 5) == -7
    assert unwrap15(3000) == 3000 and unwrap15(-3000) == -3000


def test_odometry_unwraps_past_the_15_bit_wrap_and_keeps_fast_moves():
    core = DriverCore(P3DX_SH)
    x = 32000
    r = core.on_sip(codec.Sip(xpos=x))
    assert r.x == pytest.approx(-0.768)              # 32000 is -768 in 15 bits
    for _ in range(20):                               # 0.3 m per SIP: p2os would drop these
        x = (x + 300) & 0x7FFF
        r = core.on_sip(codec.Sip(xpos=x))
    assert r.x == pytest.approx(-0.768 + 6.0)


def test_p3dx_distance_factor():
    core = DriverCore(P3DX)
    core.on_sip(codec.Sip(xpos=0))
    assert core.on_sip(codec.Sip(xpos=1000)).x == pytest.approx(0.485)


def test_full_resolution_yaw_and_velocities():
    core = DriverCore(P3DX_SH)
    r = core.on_sip(codec.Sip(thpos=1, left_vel=100, right_vel=300, battery=127))
    assert r.yaw == pytest.approx(2 * math.pi / 4096)        # p2os would say 0 degrees
    assert r.linear == pytest.approx(0.2)
    assert r.angular == pytest.approx(200 * 0.0056 / 2)
    assert r.battery == pytest.approx(12.7)
    assert core.on_sip(codec.Sip(thpos=2048)).yaw == pytest.approx(math.pi)


def test_sonar_ranges_only_while_sonar_is_on():
    core = DriverCore(P3DX_SH)
    assert core.on_sip(codec.Sip(sonars=[(3, 1200)])).sonar_ranges == []
    r = core.on_sip(codec.Sip(flags=0b111, sonars=[(3, 1200), (15, 400)]))
    assert len(r.sonar_ranges) == 16
    assert r.sonar_ranges[3] == 1.2 and r.sonar_ranges[15] == 0.4 and r.sonar_ranges[0] == 5.0


def test_cmd_vel_is_sent_rounded_and_clamped():
    core = DriverCore(P3DX_SH, DriverSettings(max_xspeed=0.5, max_yawspeed=math.radians(100)))
    assert decoded(core.due_commands(0.0)) == [(codec.VEL, 0), (codec.RVEL, 0)]
    core.on_cmd_vel(0.2996, math.radians(-15.4), 0.1)
    assert decoded(core.due_commands(0.1)) == [(codec.VEL, 300), (codec.RVEL, -15)]
    core.on_cmd_vel(0.9, 3.0, 0.2)
    assert decoded(core.due_commands(0.2)) == [(codec.VEL, 500), (codec.RVEL, 100)]
    assert len(core.take_warnings()) == 2
    core.on_cmd_vel(0.501, 3.0, 0.25)                 # same after clamping: nothing new
    assert core.due_commands(0.25) == []


def test_cmd_vel_timeout_stops_the_robot():
    core = DriverCore(P3DX_SH, DriverSettings(cmd_vel_timeout=0.5))
    core.on_cmd_vel(0.3, 0.0, 0.0)
    assert decoded(core.due_commands(0.0)) == [(codec.VEL, 300), (codec.RVEL, 0)]
    assert decoded(core.due_commands(0.45)) == []
    assert decoded(core.due_commands(0.6)) == [(codec.VEL, 0), (codec.RVEL, 0)]
    assert "stopping the robot" in core.take_warnings()[0]


def test_commands_are_refreshed_so_lost_ones_are_repaired_and_the_watchdog_is_fed():
    core = DriverCore(P3DX_SH, DriverSettings(cmd_vel_timeout=0, refresh_interval=0.5))
    core.on_cmd_vel(0.3, 0.0, 0.0)
    core.due_commands(0.0)
    assert core.due_commands(0.3) == []
    assert decoded(core.due_commands(0.6)) == [(codec.VEL, 300), (codec.RVEL, 0)]
    core.on_cmd_vel(0.0, 0.0, 0.7)
    assert decoded(core.due_commands(0.7)) == [(codec.VEL, 0), (codec.RVEL, 0)]
    assert decoded(core.due_commands(1.3)) == [(codec.VEL, 0), (codec.RVEL, 0)]  # a stop too


def test_an_emergency_stop_sends_e_stop_alone_and_holds_until_a_zero_cmd_vel():
    core = DriverCore(P3DX_SH, DriverSettings(cmd_vel_timeout=0, refresh_interval=0.5))
    core.on_cmd_vel(0.3, 0.2, 0.0)
    core.due_commands(0.0)
    core.on_emergency_stop()
    # no VEL 0 behind it, which the robot would brake at its configured rate again
    assert decoded(core.due_commands(0.1)) == [(codec.E_STOP, None)]
    assert core.due_commands(0.2) == []
    core.on_cmd_vel(0.3, 0.2, 0.25)     # sent before the stop, arriving after it: ignored
    assert core.due_commands(0.3) == []
    assert decoded(core.due_commands(0.6)) == [(codec.VEL, 0), (codec.RVEL, 0)]
    core.on_cmd_vel(0.0, 0.0, 0.7)      # the commander has stopped too
    core.on_cmd_vel(0.2, 0.0, 0.8)      # and may start the robot again
    assert decoded(core.due_commands(0.8)) == [(codec.VEL, 200), (codec.RVEL, 0)]


def test_motor_request_is_repeated_until_the_robot_shows_it():
    core = DriverCore(P3DX_SH, DriverSettings(motor_retry=0.5, motor_attempts=3))
    core.due_commands(0.0)
    core.on_motor_state(1)
    assert decoded(core.due_commands(0.1)) == [(codec.ENABLE, 1)]
    core.on_sip(codec.Sip(flags=0), 0.2)             # not yet (or the packet was lost)
    assert decoded(core.due_commands(0.4)) == []
    assert decoded(core.due_commands(0.65)) == [(codec.ENABLE, 1), (codec.VEL, 0), (codec.RVEL, 0)]
    core.on_sip(codec.Sip(flags=1), 0.7)
    assert decoded(core.due_commands(1.3)) == [(codec.VEL, 0), (codec.RVEL, 0)]  # no ENABLE
    core.on_motor_state(1)
    for t in (2.0, 2.6, 3.2):
        assert (codec.ENABLE, 1) in decoded(core.due_commands(t))
    core.on_sip(codec.Sip(flags=0), 3.3)
    core.due_commands(3.8)
    assert "did not enable its motors after 3 ENABLE" in core.take_warnings()[0]


def test_reset_link_resends_the_command():
    core = DriverCore(P3DX_SH)
    core.due_commands(0.0)
    core.reset_link()                                 # after a reconnect: send VEL/RVEL again
    assert decoded(core.due_commands(0.2)) == [(codec.VEL, 0), (codec.RVEL, 0)]


def test_lookup():
    assert lookup("PIONEER", "P3DX-SH") is P3DX_SH and lookup("Pioneer", "p3dx") is P3DX
    assert lookup("Pioneer", "amigo") is None


def test_implausible_jump_is_ignored():
    core = DriverCore(P3DX_SH)
    core.on_sip(codec.Sip(xpos=0), now=0.0)
    assert core.on_sip(codec.Sip(xpos=150), now=0.1).x == pytest.approx(0.15)
    assert core.on_sip(codec.Sip(xpos=9000), now=0.2) is None     # 8.85 m in 0.1 s
    assert "implausible" in core.take_warnings()[0]
    # after a long gap a long way is possible
    assert core.on_sip(codec.Sip(xpos=2000), now=2.0).x == pytest.approx(2.0)


def test_a_reconnect_asks_again_for_the_motor_state_asked_before():
    core = DriverCore(P3DX_SH)
    core.due_commands(0.0)
    core.reset_link()                               # never asked: nothing to restore
    assert (codec.ENABLE, 1) not in decoded(core.due_commands(0.1))
    core.on_motor_state(1)
    core.due_commands(0.2)
    core.on_sip(codec.Sip(flags=1), 0.3)            # shown: the request is done
    core.reset_link()                               # the new OPEN disabled the motors
    assert (codec.ENABLE, 1) in decoded(core.due_commands(0.4))


def test_a_sip_read_late_is_stamped_when_the_robot_sent_it():
    # SIPs leave the robot every 100 ms (t = 0, 0.1, ...); the host reads them 2-4 ms later,
    # but the one sent at 0.5 only at 0.57 (a busy CPU), and the one sent at 1.2 together
    # with the next, at 1.304
    sent = [round(0.1 * k, 3) for k in range(20)]
    reads = [t + 0.002 + 0.002 * (k % 2) for k, t in enumerate(sent)]
    reads[5] = 0.57
    reads[12] = reads[13] = 1.304
    clock = SipClock()
    stamps = [clock.stamp(r) for r in reads]
    assert all(s <= r for s, r in zip(stamps, reads))                # never after the read
    assert all(b > a for a, b in zip(stamps, stamps[1:]))            # increasing
    late = [abs(s - t) for s, t in zip(stamps, sent)]
    assert max(late) < 0.02, late          # at the read: 70 ms and 104 ms late (14 ms here)
    assert abs(clock.cycle - 0.1) < 0.005


def test_the_sip_clock_follows_a_robot_whose_cycle_is_not_the_nominal_one():
    # a simulator whose SIPs come every 104 ms, not the 100 ms its CONFIG says; then a gap of
    # a second (the line dropped): the stamps stay on the reads, and start again after it
    clock = SipClock(cycle=0.1)
    reads = [0.104 * k + 0.001 for k in range(200)] + [21.9 + 0.104 * k for k in range(5)]
    stamps = [clock.stamp(r) for r in reads]
    assert max(r - s for r, s in zip(reads, stamps)) < 0.02
    assert stamps[-5] == reads[-5]
    assert abs(clock.cycle - 0.104) < 0.002
