"""The robot side of the P2OS protocol for one simulated P3-DX, pure (no I/O): bytes from the
client in, bytes to the client out; a SIP every cycle while the connection is open.

ARCOS behaviour (fact sheet sections 2-4): WAIT echoes SYNC0/SYNC1 and answers SYNC2 with
name, class, subclass; OPEN starts the SIP stream with the motors disabled; CLOSE stops it,
stops the robot and disables the motors; 2 s without a command stops the robot until the next
command (the watchdog). Motion commands are ignored while the motors are disabled.
"""
import dataclasses
import math
import struct

from p3dx_sokoban.p2os import codec
from p3dx_sokoban.p2os.params import ANGLE_CONV, P3DX_SH

WAIT, CONNECTED, OPEN = "wait", "connected", "open"


class ArcosRobot:
    def __init__(self, robot, world, params=P3DX_SH, name=None, sip_cycle=0.1, watchdog=2.0,
                 motors_start_enabled=False, sonar_cycle=0.04, log=None, malformed=(),
                 heading_step=0.0, config_reports=None):
        self.robot = robot            # the world's SimRobot
        self.world = world
        self.params = params
        self.name = name or robot.name
        self.sip_cycle = sip_cycle
        self.watchdog = watchdog      # s; 0 disables
        self.motors_start_enabled = motors_start_enabled
        self.sonar_cycle = sonar_cycle
        self.log = log or (lambda message: None)
        self.state = WAIT
        self.deframer = codec.Deframer()
        self.sonar_on = False
        self._last_command = 0.0
        self._next_sip = 0.0
        self._next_sonar = 0.0
        self._sonar_index = [0, 0]    # next disc to fire in the front (0-7) and rear (8-15) ring
        self._sonar_new = []          # readings since the last SIP
        self.unknown_commands = 0
        self.heading_step = heading_step   # rad: the SIP's heading rounded to this (0: none)
        # Motion fields that CONFIG reports otherwise than they are (a profile's config)
        self.config_reports = dict(config_reports or {})
        self.opened_at = None         # time of the last OPEN
        # malformed packets still to send (server.MALFORMED), and the SIP fault due next
        self._malformed = set(malformed)
        self._bad_sips = []           # SIP faults due next, in order
        self._bad_checksums = None    # (from, to): SIPs sent with a wrong checksum

    # --- input --------------------------------------------------------------------------
    def receive(self, data, now):
        """Bytes from the client; returns the bytes to answer with at once."""
        out = b""
        for packet in self.deframer.feed(data):
            out += self._handle(packet, now)
        return out

    def _handle(self, packet, now):
        cmd = packet.type
        if self.state == CONNECTED and cmd == codec.OPEN:   # 1 is OPEN once synchronised
            self._open(now)
            return b""
        if self.state != OPEN:
            if cmd in (codec.SYNC0, codec.SYNC1):
                self.state = WAIT
                return codec.frame(bytes([cmd]))
            if cmd == codec.SYNC2:
                self.state = CONNECTED
                if self._take_fault("sync"):
                    return codec.frame(bytes([codec.SYNC2_REPLY]) + b"garbled")
                return codec.encode_sync2_reply(self.name, self.params.robot_class,
                                                self.params.subclass)
            return b""
        self._last_command = now
        if self.robot.halted:          # the watchdog stopped us: any command revives
            self.robot.halted = False
        try:
            return self._command(cmd, packet, now)
        except codec.ProtocolError as e:
            self.log("ignoring malformed command: %s" % e)
            return b""

    def _take_fault(self, name):
        if name in self._malformed:
            self._malformed.discard(name)
            self.log("%s: sending a malformed packet (fault %s)" % (self.name, name))
            return True
        return False

    def _open(self, now):
        self.state = OPEN
        self.opened_at = now
        if self._take_fault("first_sip"):
            self._bad_sips.append("first_sip")
        if self._take_fault("bad_checksums"):
            self._bad_checksums = (now + 1.0, now + 3.0)
        self.robot.motors_enabled = self.motors_start_enabled
        self.robot.halted = False
        self._last_command = now
        self._next_sip = now
        self._sonar_new = []

    def close(self):
        """CLOSE (or the link dropping): stop, disable the motors and sonar, back to WAIT."""
        self.state = WAIT
        self.robot.emergency_stop()
        self.robot.motors_enabled = False
        self.sonar_on = False

    def _command(self, cmd, packet, now):
        r = self.robot
        m = r.motion
        if cmd == codec.PULSE:
            return b""
        if cmd == codec.CLOSE:
            self.close()
            return b""
        if cmd == codec.ENABLE:
            r.motors_enabled = bool(packet.int_arg())
            if not r.motors_enabled:
                r.emergency_stop()
            return b""
        motion = (codec.VEL, codec.RVEL, codec.ROTATE, codec.VEL2, codec.MOVE, codec.HEAD,
                  codec.DHEAD)
        if cmd in motion and not r.motors_enabled:
            return b""
        if cmd == codec.VEL:
            r.command_velocity(packet.int_arg() / 1000.0, r.latest_command()[1], now)
        elif cmd in (codec.RVEL, codec.ROTATE):
            r.command_velocity(r.latest_command()[0], math.radians(packet.int_arg()), now)
        elif cmd == codec.VEL2:
            value = packet.int_arg() & 0xFFFF
            right = struct.unpack("b", bytes([value & 0xFF]))[0] * self.params.vel2_divisor
            left = struct.unpack("b", bytes([value >> 8]))[0] * self.params.vel2_divisor
            r.command_velocity((left + right) / 2000.0,
                               (right - left) * self.params.diff_conv / 2.0, now)
        elif cmd == codec.STOP:
            r.command_velocity(0.0, 0.0, now)
        elif cmd == codec.E_STOP or cmd == 57:
            r.emergency_brake()
        elif cmd == codec.SETO:
            r.reset_odometry()
        elif cmd == codec.SETA:
            # as ARCOS: never above the CONFIG's TransAccelTop
            value = packet.int_arg() / 1000.0
            if value > 0:
                m.trans_accel = min(value, m.trans_accel_top)
            elif value < 0:
                m.trans_decel = min(-value, m.trans_accel_top)
        elif cmd == codec.SETRA:
            value = math.radians(packet.int_arg())
            if value > 0:
                m.rot_accel = min(value, m.rot_accel_top)
            elif value < 0:
                m.rot_decel = min(-value, m.rot_accel_top)
        elif cmd == codec.SETV:
            m.trans_vel_max = max(0.0, packet.int_arg() / 1000.0)
        elif cmd == codec.SETRV:
            m.rot_vel_max = max(0.0, math.radians(packet.int_arg()))
        elif cmd == codec.SONAR:
            self.sonar_on = bool(packet.int_arg())
            self._sonar_new = []
            if self.sonar_on and self._take_fault("sonar"):
                self._bad_sips.append("sonar")
        elif cmd == codec.CONFIG:
            return self.config_packet()
        elif cmd == codec.BATTEST:
            value = packet.int_arg()
            if value:
                r.battery = value / 10.0
        else:
            # accepted and ignored, as MobileSim does: TTY2, GETAUX, GRIPPER, BUMPSTALL,
            # PID gains, JOYDRIVE, HOSTBAUD, MOVE/HEAD (not modelled), anything unknown
            self.unknown_commands += 1
        return b""

    # --- output -------------------------------------------------------------------------
    def tick(self, now):
        """Called often (every physics step): fire sonars, run the watchdog, emit SIPs."""
        if self.state != OPEN:
            return b""
        if self.watchdog and now - self._last_command > self.watchdog and not self.robot.halted:
            self.log("%s: no command for %.1f s: watchdog stops the robot"
                     % (self.name, self.watchdog))
            self.robot.halted = True
        if self.sonar_on:
            while now >= self._next_sonar:
                self._fire_sonars()
                self._next_sonar = max(self._next_sonar + self.sonar_cycle, now - self.sonar_cycle)
        out = b""
        if now >= self._next_sip:
            out = self._malformed_sip() if self._bad_sips else codec.encode_sip(self.sip())
            if self._bad_checksums and self._bad_checksums[0] <= now < self._bad_checksums[1]:
                out = out[:-1] + bytes([out[-1] ^ 0xFF])
            self._sonar_new = []
            self._next_sip = max(self._next_sip + self.sip_cycle, now - self.sip_cycle)
        return out

    def _malformed_sip(self):
        """A SIP with a good checksum whose length does not fit its contents."""
        if self._bad_sips.pop(0) == "first_sip":
            return codec.frame(codec.encode_sip(self.sip())[3:14])     # type + 10 data bytes
        # 16 sonar readings announced; the type byte and 35 data bytes follow
        full = codec.encode_sip(codec.Sip(sonars=[(i, 1000) for i in range(16)]))[3:-2]
        return codec.frame(full[:36])

    def _fire_sonars(self):
        poses = self.params.sonar_poses
        for ring in (0, 1):
            index = ring * 8 + self._sonar_index[ring]
            self._sonar_index[ring] = (self._sonar_index[ring] + 1) % 8
            rng = self.world.sonar_range(self.robot, poses[index], self.params.sonar_max_range,
                                         self.params.sonar_min_range)
            self._sonar_new.append((index, int(round(rng * 1000 / self.params.range_conv))))

    def sip(self):
        r = self.robot
        conv = self.params.dist_conv
        half = 1.0 / self.params.diff_conv       # mm: wheel speed = v -+ w * half
        v_mm = 0.0 if r.left_stall else r.v * 1000.0     # stalled wheels do not turn
        left = v_mm - r.w * half
        right = v_mm + r.w * half
        moving = abs(r.v) > 1e-6 or abs(r.w) > 1e-6
        flags = (1 if r.motors_enabled else 0) | (0b110 if self.sonar_on else 0)
        heading = r.odom_th
        if self.heading_step:
            heading = round(heading / self.heading_step) * self.heading_step
        return codec.Sip(moving=moving,
                         xpos=int(round(r.odom_x * 1000.0 / conv)) & 0x7FFF,
                         ypos=int(round(r.odom_y * 1000.0 / conv)) & 0x7FFF,
                         thpos=int(round(heading / ANGLE_CONV)),
                         left_vel=int(round(left / self.params.vel_conv)),
                         right_vel=int(round(right / self.params.vel_conv)),
                         battery=int(round(r.battery * 10)), left_stall=r.left_stall,
                         right_stall=r.right_stall, flags=flags,
                         sonars=list(self._sonar_new[-32:]),
                         battery_x10=int(round(r.battery * 10)),
                         rotvel_x10=int(round(math.degrees(r.w) * 10)))

    def config_packet(self):
        """CONFIGpac (0x20) for ARIA clients, which ask for it after connecting."""
        m = dataclasses.replace(self.robot.motion, **self.config_reports)
        u16 = lambda v: struct.pack("<H", max(0, min(0xFFFF, int(round(v)))))
        s = lambda t: t.encode("latin-1") + b"\0"
        body = bytes([codec.CONFIG_PAC]) + s(self.params.robot_class) + s(self.params.subclass)
        body += s("SIM" + self.name[-4:]) + b"\x00"
        body += u16(math.degrees(m.rot_vel_max)) + u16(m.trans_vel_max * 1000)
        body += u16(math.degrees(m.rot_accel_top)) + u16(m.trans_accel_top * 1000) + u16(1000)
        body += s(self.name) + bytes([int(self.sip_cycle * 1000), 0, 0])
        body += u16(0) + u16(1) + b"\x01" + u16(110) + u16(16570)
        body += u16(self.watchdog * 1000) + b"\x00" + u16(0) + u16(0) + u16(0) + u16(0)
        body += u16(math.degrees(m.rot_vel_max)) + u16(m.trans_vel_max * 1000)
        body += u16(math.degrees(m.rot_accel)) + u16(math.degrees(m.rot_decel))
        body += u16(0) * 3 + u16(m.trans_accel * 1000) + u16(m.trans_decel * 1000) + u16(0) * 3
        body += bytes([5, 5, 0, int(self.sonar_cycle * 1000), 0, 0]) + struct.pack("<h", 0)
        body += b"\x00\x00" + u16(128) + u16(0) + s("sim-1.0")
        return codec.frame(body)
