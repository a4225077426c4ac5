"""The P2OS/ARCOS serial protocol, pure: packet framing and checksum, argument encodings,
command builders, a streaming deframer that resyncs on garbage, SIP encode/decode.

Facts from docs/p2os-protocol.md (the project's fact sheet), sections 1-5:
  FA FB <count> <type/command> <data...> <checksum hi> <checksum lo>
count = bytes after it including the checksum; the checksum adds the bytes from the type
byte on as big-endian 16-bit words (an odd last byte is XORed in). Everything else is
little-endian.
"""
import struct
from dataclasses import dataclass, field
from typing import List, Optional, Tuple

HEADER = b"\xfa\xfb"
MAX_COUNT = 200          # keep what we send within every implementation's limit
MIN_COUNT = 3            # type byte + checksum

# Argument type bytes.
ARGINT, ARGNINT, ARGSTR = 0x3B, 0x1B, 0x2B

# Command numbers (client -> robot), fact sheet section 3.
SYNC0, SYNC1, SYNC2 = 0, 1, 2
PULSE, OPEN, CLOSE = 0, 1, 2
POLLING, ENABLE, SETA, SETV, SETO, MOVE, ROTATE, SETRV, VEL, HEAD, DHEAD = (
    3, 4, 5, 6, 7, 8, 9, 10, 11, 12, 13)
SAY, CONFIG, ENCODER, RVEL, SETRA, SONAR, STOP, DIGOUT, VEL2 = 15, 18, 19, 21, 23, 28, 29, 30, 32
GRIPPER, TTY2, GETAUX, BUMPSTALL, JOYDRIVE, SONAR_CYCLE, HOSTBAUD, E_STOP = (
    33, 42, 43, 44, 47, 48, 50, 55)
ROTKP, ROTKV, ROTKI, TRANSKP, TRANSKV, TRANSKI = 82, 83, 84, 85, 86, 87
SIM_SET_POSE, SIM_RESET, SIM_EXIT = 224, 225, 239
BATTEST, RESET, MAINTENANCE = 250, 253, 255

# Packet types (robot -> client).
SYNC2_REPLY = 0x02
SIP_TYPES = (0x30, 0x31, 0x32, 0x33, 0x34)
SIP_STOPPED, SIP_MOVING = 0x32, 0x33
CONFIG_PAC = 0x20

BAUD_RATES = (9600, 38400, 19200, 115200, 57600)   # the order p2os tries them in


class ProtocolError(ValueError):
    """A packet or field that does not follow the protocol."""


def checksum(body):
    """The checksum of body = the bytes from the type/command byte to before the checksum."""
    total = 0
    n = len(body)
    for i in range(0, n - 1, 2):
        total = (total + (body[i] << 8 | body[i + 1])) & 0xFFFF
    if n % 2:
        total ^= body[-1]
    return total


def frame(body):
    """A whole packet around body (type/command byte + data)."""
    body = bytes(body)
    count = len(body) + 2
    if not MIN_COUNT <= count <= MAX_COUNT:
        raise ProtocolError("packet body of %d bytes does not fit (count %d, max %d)"
                            % (len(body), count, MAX_COUNT))
    return HEADER + bytes([count]) + body + struct.pack(">H", checksum(body))


def int_arg(value):
    """An int argument: type byte (0x3B positive, 0x1B negative) + 2-byte LE magnitude."""
    value = int(value)
    magnitude = abs(value)
    if magnitude > 0xFFFF:
        raise ProtocolError("int argument %d out of range" % value)
    return bytes([ARGINT if value >= 0 else ARGNINT]) + struct.pack("<H", magnitude)


def str_arg(text):
    data = text.encode("latin-1") if isinstance(text, str) else bytes(text)
    if len(data) > 199:
        raise ProtocolError("string argument of %d bytes is too long" % len(data))
    return bytes([ARGSTR, len(data)]) + data


def command(number, arg=None):
    """A command packet; arg is None, an int, or a str/bytes string."""
    body = bytes([number])
    if arg is None:
        pass
    elif isinstance(arg, (str, bytes, bytearray)):
        body += str_arg(arg)
    else:
        body += int_arg(arg)
    return frame(body)


def vel2_arg(left_units, right_units):
    """VEL2's value: high byte = left wheel, low byte = right wheel, each signed 8 bits."""
    for u in (left_units, right_units):
        if not -128 <= u <= 127:
            raise ProtocolError("VEL2 wheel value %d out of range" % u)
    return struct.unpack("<h", bytes([right_units & 0xFF, left_units & 0xFF]))[0]


@dataclass(frozen=True)
class Packet:
    type: int
    data: bytes

    def int_arg(self):
        """The command's int argument (ARGINT / ARGNINT), or None if it has none."""
        if not self.data:
            return None
        if len(self.data) < 3 or self.data[0] not in (ARGINT, ARGNINT):
            raise ProtocolError("command %d: expected an int argument, got %s"
                                % (self.type, self.data.hex(" ")))
        magnitude = struct.unpack_from("<H", self.data, 1)[0]
        return magnitude if self.data[0] == ARGINT else -magnitude

    def str_arg(self):
        """The command's string argument (length-prefixed; a trailing NUL is tolerated)."""
        if len(self.data) < 2 or self.data[0] != ARGSTR:
            raise ProtocolError("command %d: expected a string argument" % self.type)
        length = self.data[1]
        if len(self.data) < 2 + length:
            raise ProtocolError("command %d: string of %d bytes, only %d present"
                                % (self.type, length, len(self.data) - 2))
        return self.data[2:2 + length]


def _valid_at(buf, i):
    """True if a complete packet with a good checksum starts at buf[i]."""
    if buf[i:i + 2] != HEADER or len(buf) < i + 3:
        return False
    count = buf[i + 2]
    if count < MIN_COUNT or len(buf) < i + 3 + count:
        return False
    body = bytes(buf[i + 3:i + 1 + count])
    return checksum(body) == struct.unpack_from(">H", buf, i + 1 + count)[0]


class Deframer:
    """Turns a byte stream into packets. Garbage before a header, packets with a bad
    checksum and impossible counts are dropped (and counted); the stream resyncs at the
    next FA FB."""

    def __init__(self):
        self.buffer = bytearray()
        self.dropped_bytes = 0
        self.bad_checksums = 0

    @staticmethod
    def _valid_packet_after(buf, start):
        i = buf.find(HEADER, start)
        while i >= 0:
            if _valid_at(buf, i):
                return i
            i = buf.find(HEADER, i + 1)
        return None

    def feed(self, data) -> List[Packet]:
        self.buffer += data
        packets = []
        buf = self.buffer
        while True:
            start = buf.find(HEADER)
            if start < 0:
                # keep a trailing 0xFA: it may be the first half of a header
                keep = 1 if buf.endswith(b"\xfa") else 0
                self.dropped_bytes += len(buf) - keep
                del buf[:len(buf) - keep]
                break
            if start:
                self.dropped_bytes += start
                del buf[:start]
            if len(buf) < 3:
                break
            count = buf[2]
            if count < MIN_COUNT:
                self.dropped_bytes += 2
                del buf[:2]
                continue
            if len(buf) < 3 + count:
                # A corrupted count would make us wait for bytes that belong to later
                # packets: if a complete, valid packet already follows, this one was not real.
                later = self._valid_packet_after(buf, 2)
                if later is None:
                    break
                self.dropped_bytes += later
                del buf[:later]
                continue
            body = bytes(buf[3:1 + count])
            (expected,) = struct.unpack_from(">H", buf, 1 + count)
            if checksum(body) != expected:
                # not a packet after all: skip this header and look for the next one
                self.bad_checksums += 1
                self.dropped_bytes += 2
                del buf[:2]
                continue
            packets.append(Packet(body[0], body[1:]))
            del buf[:3 + count]
        return packets


# ---- robot -> client payloads ---------------------------------------------------------

def encode_sync2_reply(name, robot_class, subclass):
    strings = b"".join(s.encode("latin-1") + b"\0" for s in (name, robot_class, subclass))
    return frame(bytes([SYNC2_REPLY]) + strings)


def decode_sync2_reply(packet):
    """(name, class, subclass) from a SYNC2 reply packet."""
    if packet.type != SYNC2_REPLY:
        raise ProtocolError("expected a SYNC2 reply (type 2), got type 0x%02x" % packet.type)
    parts = packet.data.split(b"\0")
    if len(parts) < 4:
        raise ProtocolError("SYNC2 reply holds %d strings, expected name, class, subclass"
                            % (len(parts) - 1))
    return tuple(p.decode("latin-1") for p in parts[:3])


@dataclass
class Sip:
    """A standard SIP in robot units (fact sheet 4.2): positions raw (15 bits), heading in
    4096ths of a turn, wheel speeds mm/s, battery in decivolts."""
    moving: bool = False
    xpos: int = 0
    ypos: int = 0
    thpos: int = 0
    left_vel: int = 0
    right_vel: int = 0
    battery: int = 130
    left_stall: bool = False
    right_stall: bool = False
    rear_bumpers: int = 0
    front_bumpers: int = 0
    control: int = 0
    flags: int = 0
    compass: int = 0
    sonars: List[Tuple[int, int]] = field(default_factory=list)   # (index, range mm)
    grip_state: int = 0
    anport: int = 0
    analog: int = 0
    digin: int = 0xFF
    digout: int = 0xFF
    battery_x10: Optional[int] = None   # BATTERYX10, also decivolts (16 bits); None: = battery
    charge_state: int = 0
    rotvel_x10: int = 0
    fault_flags: int = 0

    @property
    def motors_enabled(self):
        return bool(self.flags & 1)


def encode_sip(sip: Sip):
    stall_lo = (1 if sip.left_stall else 0) | ((sip.rear_bumpers & 0x7F) << 1)
    stall_hi = (1 if sip.right_stall else 0) | ((sip.front_bumpers & 0x7F) << 1)
    body = struct.pack("<BHHhhhBBBhHBB", SIP_MOVING if sip.moving else SIP_STOPPED,
                       sip.xpos & 0x7FFF, sip.ypos & 0x7FFF, _int16(sip.thpos),
                       _int16(sip.left_vel), _int16(sip.right_vel), _byte(sip.battery),
                       stall_lo, stall_hi, _int16(sip.control), sip.flags & 0xFFFF,
                       _byte(sip.compass), len(sip.sonars))
    for index, rng in sip.sonars:
        body += struct.pack("<BH", index, max(0, min(0xFFFF, int(rng))))
    battery_x10 = sip.battery if sip.battery_x10 is None else sip.battery_x10
    body += struct.pack("<BBBBBHbhH", _byte(sip.grip_state), _byte(sip.anport),
                        _byte(sip.analog), _byte(sip.digin), _byte(sip.digout),
                        battery_x10 & 0xFFFF, sip.charge_state, _int16(sip.rotvel_x10),
                        sip.fault_flags & 0xFFFF)
    return frame(body)


def decode_sip(packet) -> Sip:
    """A Sip from a standard SIP packet (types 0x30-0x34). Fields after DIGOUT are optional."""
    if packet.type not in SIP_TYPES:
        raise ProtocolError("expected a standard SIP (0x30-0x34), got type 0x%02x" % packet.type)
    d = packet.data
    head = struct.calcsize("<HHhhhBBBhHBB")
    if len(d) < head:
        raise ProtocolError("SIP of %d data bytes is too short (at least %d)" % (len(d), head))
    (xpos, ypos, thpos, lvel, rvel, battery, stall_lo, stall_hi, control, flags, compass,
     n) = struct.unpack_from("<HHhhhBBBhHBB", d)
    pos = head
    if len(d) < pos + 3 * n + 5:
        raise ProtocolError("SIP says %d sonar readings but holds %d bytes" % (n, len(d)))
    sonars = [struct.unpack_from("<BH", d, pos + 3 * i) for i in range(n)]
    pos += 3 * n
    grip, anport, analog, digin, digout = d[pos:pos + 5]
    pos += 5
    sip = Sip(moving=packet.type == SIP_MOVING, xpos=xpos & 0x7FFF, ypos=ypos & 0x7FFF,
              thpos=thpos, left_vel=lvel, right_vel=rvel, battery=battery,
              left_stall=bool(stall_lo & 1), right_stall=bool(stall_hi & 1),
              rear_bumpers=stall_lo >> 1, front_bumpers=stall_hi >> 1, control=control,
              flags=flags, compass=compass, sonars=[tuple(s) for s in sonars], grip_state=grip,
              anport=anport, analog=analog, digin=digin, digout=digout)
    if len(d) >= pos + 2:
        sip.battery_x10 = struct.unpack_from("<H", d, pos)[0]
    if len(d) >= pos + 3:
        sip.charge_state = struct.unpack_from("<b", d, pos + 2)[0]
    if len(d) >= pos + 5:
        sip.rotvel_x10 = struct.unpack_from("<h", d, pos + 3)[0]
    if len(d) >= pos + 7:
        sip.fault_flags = struct.unpack_from("<H", d, pos + 5)[0]
    return sip


def _int16(v):
    v = int(round(v))
    return max(-32768, min(32767, v))


def _byte(v):
    return max(0, min(255, int(v)))


# ---- CONFIGpac (0x20), the robot's answer to CONFIG ------------------------------------
@dataclass
class RobotConfig:
    """The motion limits and timings a robot reports in its CONFIGpac, in robot units
    (mm/s, mm/s^2, deg/s, deg/s^2, ms). *_top: the firmware's ceilings; the others: what it
    uses now (what SETA/SETV change)."""
    robot_class: str
    subclass: str
    serial: str
    name: str
    rot_vel_top: int
    trans_vel_top: int
    rot_accel_top: int
    trans_accel_top: int
    sip_cycle: int
    watchdog: int
    rot_vel_max: int
    trans_vel_max: int
    rot_accel: int
    rot_decel: int
    trans_accel: int
    trans_decel: int
    firmware: str = ""


class _Reader:
    """Reads a packet's fields in order; running out of bytes is a ProtocolError."""

    def __init__(self, data, what):
        self.data, self.pos, self.what = data, 0, what

    def _need(self, n, field_name):
        if self.pos + n > len(self.data):
            raise ProtocolError("%s of %d data bytes ends before %s" % (
                self.what, len(self.data), field_name))

    def string(self, field_name):
        end = self.data.find(b"\0", self.pos)
        if end < 0:
            raise ProtocolError("%s: %s is not NUL-terminated" % (self.what, field_name))
        text = self.data[self.pos:end].decode("latin-1")
        self.pos = end + 1
        return text

    def byte(self, field_name):
        self._need(1, field_name)
        self.pos += 1
        return self.data[self.pos - 1]

    def u16(self, field_name):
        self._need(2, field_name)
        self.pos += 2
        return struct.unpack_from("<H", self.data, self.pos - 2)[0]


def decode_config(packet) -> RobotConfig:
    """A RobotConfig from a CONFIGpac, read in ARIA's order (ArRobotConfigPacketReader) up to
    TransDecel; what follows is optional (the firmware version only if present)."""
    if packet.type != CONFIG_PAC:
        raise ProtocolError("expected a CONFIGpac (type 0x20), got type 0x%02x" % packet.type)
    r = _Reader(packet.data, "CONFIGpac")
    robot_class, subclass, serial = r.string("class"), r.string("subclass"), r.string("serial")
    r.byte("legacy byte")
    tops = [r.u16(n) for n in ("RotVelTop", "TransVelTop", "RotAccelTop", "TransAccelTop",
                               "PwmMax")]
    name = r.string("name")
    sip_cycle = r.byte("SIP cycle")
    for n in ("HostBaud", "Aux1Baud"):
        r.byte(n)
    for n in ("HasGripper", "FrontSonar"):
        r.u16(n)
    r.byte("RearSonar")
    for n in ("LowBattery", "RevCount"):
        r.u16(n)
    watchdog = r.u16("Watchdog")
    r.byte("NormalMPacs")
    for n in ("StallVal", "StallCount", "JoyVel", "JoyRotVel"):
        r.u16(n)
    rot = [r.u16(n) for n in ("RotVelMax", "TransVelMax", "RotAccel", "RotDecel")]
    for n in ("RotKP", "RotKV", "RotKI"):
        r.u16(n)
    trans = [r.u16(n) for n in ("TransAccel", "TransDecel")]
    firmware = ""
    try:
        for n in ("TransKP", "TransKV", "TransKI"):
            r.u16(n)
        for n in ("FrontBumps", "RearBumps", "HasCharger", "SonarCycle", "ResetBaud",
                  "GyroType"):
            r.byte(n)
        r.u16("DriftFactor")
        for n in ("Aux2Baud", "Aux3Baud"):
            r.byte(n)
        for n in ("TicksMM", "ShutdownVoltage"):
            r.u16(n)
        firmware = r.string("firmware version")
    except ProtocolError:
        pass                     # older firmware stops earlier: the limits are all read
    return RobotConfig(robot_class, subclass, serial, name, tops[0], tops[1], tops[2], tops[3],
                       sip_cycle, watchdog, rot[0], rot[1], rot[2], rot[3], trans[0], trans[1],
                       firmware)
