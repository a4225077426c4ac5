"""The driver's logic without ROS or I/O: SIPs in, robot readings out; cmd_vel and motor
requests in, command packets out. The ROS node (nodes/p2os_driver) is a shell around it.

Where p2os_driver has defects (fact sheet section 7) this does better:
- odometry: the 15-bit position counters are unwrapped (as ARIA does), so a fast move or a
  missed SIP is kept rather than discarded as "tainted"; yaw keeps the full 4096-per-turn
  resolution instead of whole degrees;
- velocity: any change of cmd_vel is sent (no 0.01 dead band), VEL rounds instead of
  truncating, and a cmd_vel that stops arriving stops the robot after cmd_vel_timeout;
- the current VEL/RVEL (zero too) is re-sent every refresh_interval, so a command lost on a
  noisy line is repaired, and the robot's 2 s watchdog stays fed while the driver lives
  (when the driver dies, the watchdog stops the robot);
- a motor enable/disable request is repeated until the SIPs show it took effect;
- an emergency stop (ARCOS E_STOP: the robot's top deceleration, not its configured one)
  for a commander that must halt the robot at once (p2os has none);
- each SIP is stamped when the robot sent it, as near as the SIP cycle tells (SipClock),
  not when a loaded host got round to reading it (p2os: ros::Time::now() at the read).
"""
import math
from dataclasses import dataclass
from typing import List, Optional

from . import codec
from .params import ANGLE_CONV

SIP_CYCLE = 0.1     # s: ARCOS's default SIP period


class SipClock:
    """When each SIP left the robot, from when the driver read it. ARCOS sends a SIP every
    SIP cycle by its own (hard real-time) clock; a SIP read more than a cycle after the one
    before was held up on the host (a busy CPU, a read that returned two at once), and its
    data is from a cycle after that one: stamped at the read, its odometry would be 70 ms
    late, 3 degrees of a turn at 46 deg/s, in tf and in every estimate built on it. So a
    SIP is stamped at the earlier of its read and one cycle after the SIP before, the cycle
    being the mean interval between reads (it starts at the CONFIG's SIP cycle), plus 5 %
    of slack, so that the stamps catch up with the reads when the robot's cycle is a
    little longer than the mean says. A stamp is never later than its read, and after a gap
    of more than gap_cycles cycles (SIPs lost, a line that dropped) it starts again from
    the read."""

    def __init__(self, cycle=SIP_CYCLE, slack=0.05, gap_cycles=3.0, averaging=0.05):
        """slack: fraction of a cycle; averaging: the weight of each new interval in the
        cycle's running mean."""
        self.nominal = cycle
        self.cycle = cycle
        self.slack = slack
        self.gap_cycles = gap_cycles
        self.averaging = averaging
        self.last_stamp = None
        self.last_read = None

    def reset(self, cycle=None):
        """After a (re)connect, with the robot's SIP cycle if its CONFIG gave one."""
        self.nominal = cycle or self.nominal
        self.cycle = self.nominal
        self.last_stamp = self.last_read = None

    def stamp(self, read):
        """The stamp (s) of a SIP read at `read` (s, the host's clock)."""
        if self.last_read is not None:
            interval = read - self.last_read
            if 0 <= interval <= self.gap_cycles * self.cycle:
                self.cycle += self.averaging * (interval - self.cycle)
        self.last_read = read
        if self.last_stamp is None or read - self.last_stamp > self.gap_cycles * self.cycle:
            self.last_stamp = read
        else:
            self.last_stamp = min(read, self.last_stamp + self.cycle * (1 + self.slack))
        return self.last_stamp


def unwrap15(delta):
    """The shortest signed difference of two 15-bit counters."""
    return ((delta + 0x4000) & 0x7FFF) - 0x4000


def signed15(raw):
    return raw - 0x8000 if raw & 0x4000 else raw


def normalize_angle(a):
    return math.atan2(math.sin(a), math.cos(a))


@dataclass
class Reading:
    """What one SIP says, in SI units (REP 103) in the driver's odom frame."""
    x: float
    y: float
    yaw: float
    linear: float          # m/s
    angular: float         # rad/s
    battery: float         # V
    motors_enabled: bool
    left_stall: bool
    right_stall: bool
    sonar_ranges: List[float]   # m, indexed by sonar number; empty while sonar is off
    sonar_on: bool


@dataclass
class DriverSettings:
    max_xspeed: float = 0.5              # m/s (p2os ~max_xspeed)
    max_yawspeed: float = math.radians(100)   # rad/s (p2os ~max_yawspeed)
    cmd_vel_timeout: float = 0.5         # s without cmd_vel -> stop (0 disables)
    refresh_interval: float = 0.5        # s between re-sends of the current VEL/RVEL
    motor_retry: float = 0.5             # s before an ENABLE that has not shown is repeated
    motor_attempts: int = 6
    sonar_count: int = 16


@dataclass
class _Command:
    vel: int = 0          # mm/s
    rvel: int = 0         # deg/s


class DriverCore:
    def __init__(self, params, settings=None):
        self.params = params
        self.settings = settings or DriverSettings()
        self._prev_raw = None
        self._prev_time = None
        self._rejected = []
        self._x_mm = 0.0
        self._y_mm = 0.0
        self.sonar_ranges = [params.sonar_max_range] * self.settings.sonar_count
        self._wanted = _Command()
        self._sent: Optional[_Command] = None
        self._last_cmd_vel = None       # time of the last cmd_vel
        self._last_send = -math.inf     # time anything was last sent
        self._timed_out = False
        self._motor_request = None      # 0/1 until a SIP shows it
        self._motor_wanted = None       # the last state asked for (restored on reconnects)
        self._motor_sent = -math.inf
        self._motor_attempts = 0
        self._e_stop_due = False
        # after an emergency stop, a non-zero cmd_vel (perhaps sent before it, still on its
        # way) does not start the robot again until a zero one shows the commander knows
        self._e_stopped = False
        self.warnings: List[str] = []

    # --- inputs -------------------------------------------------------------------------
    def on_cmd_vel(self, linear_x, angular_z, now):
        """A geometry_msgs/Twist: only linear.x and angular.z matter to a P3-DX."""
        vel = int(round(linear_x * 1000.0))
        limit = int(round(self.settings.max_xspeed * 1000.0))
        if abs(vel) > limit:
            self.warnings.append("speed demand %.3f m/s thresholded to %.3f" %
                                 (linear_x, math.copysign(limit / 1000.0, linear_x)))
            vel = int(math.copysign(limit, vel))
        rvel = int(round(math.degrees(angular_z)))
        rlimit = int(round(math.degrees(self.settings.max_yawspeed)))
        if abs(rvel) > rlimit:
            self.warnings.append("turn rate demand %.3f rad/s thresholded" % angular_z)
            rvel = int(math.copysign(rlimit, rvel))
        self._last_cmd_vel = now
        self._timed_out = False
        if self._e_stopped:
            if vel or rvel:
                return
            self._e_stopped = False
        self._wanted = _Command(vel, rvel)

    def on_emergency_stop(self):
        """Stop as fast as the robot can: E_STOP on the next due_commands; later cmd_vel is
        ignored until a zero one."""
        self._wanted = _Command()
        self._e_stop_due = self._e_stopped = True

    def on_motor_state(self, state):
        """cmd_motor_state: 1 enable, 0 disable (sent on the next due_commands, and again
        until the robot reports it)."""
        self._motor_request = self._motor_wanted = 1 if state else 0
        self._motor_sent = -math.inf
        self._motor_attempts = 0

    def reset_link(self, params=None):
        """After a (re)connect: the robot knows nothing of earlier commands or odometry."""
        if params is not None:
            self.params = params
        if self._motor_wanted is not None:
            # the robot disables its motors on OPEN: ask again for what was asked before
            self.on_motor_state(self._motor_wanted)
        self._sent = None
        self._prev_raw = None
        self._prev_time = None

    def on_sip(self, sip, now=None) -> Optional[Reading]:
        """The reading of a SIP, or None for a SIP whose position jump is physically
        impossible since the last one (a corrupted packet that passed the checksum)."""
        raw = (sip.xpos, sip.ypos)
        conv = self.params.dist_conv
        if self._prev_raw is None:
            self._x_mm = signed15(raw[0]) * conv
            self._y_mm = signed15(raw[1]) * conv
        else:
            dx = unwrap15(raw[0] - self._prev_raw[0]) * conv
            dy = unwrap15(raw[1] - self._prev_raw[1]) * conv
            if now is not None and self._prev_time is not None:
                # SIPs held up on the line arrive in bursts: allow two SIP cycles on top
                elapsed = now - self._prev_time + 2 * SIP_CYCLE
                reach = self.params.max_velocity * 1000.0 * elapsed + 50.0
                if math.hypot(dx, dy) > reach:
                    return self._implausible(raw, now, math.hypot(dx, dy))
            self._x_mm += dx
            self._y_mm += dy
        self._rejected = []
        self._prev_raw = raw
        self._prev_time = now
        if self._motor_request is not None and sip.motors_enabled == bool(self._motor_request):
            self._motor_request = None
        for index, rng in sip.sonars:
            if 0 <= index < len(self.sonar_ranges):
                self.sonar_ranges[index] = rng * self.params.range_conv / 1000.0
        sonar_on = bool(sip.flags & 0x1E)
        lvel = sip.left_vel * self.params.vel_conv
        rvel = sip.right_vel * self.params.vel_conv
        return Reading(
            x=self._x_mm / 1000.0, y=self._y_mm / 1000.0,
            yaw=normalize_angle(sip.thpos * ANGLE_CONV),
            linear=(lvel + rvel) / 2000.0,
            angular=(rvel - lvel) * self.params.diff_conv / 2.0,
            battery=sip.battery / 10.0, motors_enabled=sip.motors_enabled,
            left_stall=sip.left_stall, right_stall=sip.right_stall,
            sonar_ranges=list(self.sonar_ranges) if sonar_on else [], sonar_on=sonar_on)

    def _implausible(self, raw, now, jump):
        """A corrupted SIP that passed the checksum is dropped. But if the robot's odometry
        really jumped (someone sent SETO), the next SIPs agree with each other: after three
        of them continue from there."""
        self._rejected.append(raw)
        if len(self._rejected) >= 3 and all(
                math.hypot(unwrap15(a[0] - b[0]), unwrap15(a[1] - b[1])) * self.params.dist_conv
                < 500 for a, b in zip(self._rejected, self._rejected[1:])):
            self.warnings.append("the robot's odometry jumped by %.0f mm: continuing from its "
                                 "new position" % jump)
            self._prev_raw, self._prev_time, self._rejected = raw, now, []
        else:
            self.warnings.append("implausible SIP ignored: a jump of %.0f mm" % jump)
        return None

    # --- outputs ------------------------------------------------------------------------
    def due_commands(self, now) -> List[bytes]:
        """The packets to send now."""
        out = []
        if self._motor_request is not None and now - self._motor_sent >= self.settings.motor_retry:
            if self._motor_attempts >= self.settings.motor_attempts:
                self.warnings.append("the robot did not %s its motors after %d ENABLE commands "
                                     "(is its STOP button latched?)" % (
                                         "enable" if self._motor_request else "disable",
                                         self._motor_attempts))
                self._motor_request = None
            else:
                out.append(codec.command(codec.ENABLE, self._motor_request))
                self._motor_sent = now
                self._motor_attempts += 1
        if self._e_stop_due:
            # no VEL 0 / RVEL 0 behind it: in ARCOS a new setpoint brakes at the configured
            # rate again. The refresh sends them once the robot has stopped.
            self._e_stop_due = False
            out.append(codec.command(codec.E_STOP))
            self._sent = _Command()
            self._last_send = now
        timeout = self.settings.cmd_vel_timeout
        if (timeout > 0 and self._last_cmd_vel is not None and not self._timed_out
                and now - self._last_cmd_vel > timeout):
            self._timed_out = True
            if self._wanted.vel or self._wanted.rvel:
                self.warnings.append("no cmd_vel for %.2f s: stopping the robot" % timeout)
            self._wanted = _Command()
        wanted = self._wanted
        changed = self._sent is None or wanted != self._sent
        if changed or now - self._last_send >= self.settings.refresh_interval:
            out.append(codec.command(codec.VEL, wanted.vel))
            out.append(codec.command(codec.RVEL, wanted.rvel))
            self._sent = wanted
            self._last_send = now
        return out

    def take_warnings(self):
        w, self.warnings = self.warnings, []
        return w
