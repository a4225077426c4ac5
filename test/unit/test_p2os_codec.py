"""The P2OS codec against the fact sheet's worked byte examples, and round trips."""
import random

import pytest

from p3dx_sokoban.p2os import codec

WORKED = [  # p2os-protocol.md section 1.2
    (codec.command(codec.SYNC0), "FA FB 03 00 00 00"),
    (codec.command(codec.SYNC1), "FA FB 03 01 00 01"),
    (codec.command(codec.SYNC2), "FA FB 03 02 00 02"),
    (codec.command(codec.ENABLE, 1), "FA FB 06 04 3B 01 00 05 3B"),
    (codec.command(codec.STOP), "FA FB 03 1D 00 1D"),
    (codec.command(codec.SONAR, 0), "FA FB 06 1C 3B 00 00 1C 3B"),
    (codec.command(codec.VEL, 300), "FA FB 06 0B 3B 2C 01 37 3C"),
    (codec.command(codec.VEL, -300), "FA FB 06 0B 1B 2C 01 37 1C"),
    (codec.command(codec.RVEL, -15), "FA FB 06 15 1B 0F 00 24 1B"),
    (codec.frame(bytes([codec.SETO, codec.ARGINT])), "FA FB 04 07 3B 07 3B"),
    (codec.encode_sync2_reply("MyRobot", "Pioneer", "p3dx-sh"),
     "FA FB 1B 02 4D 79 52 6F 62 6F 74 00 50 69 6F 6E 65 65 72 00 70 33 64 78 2D 73 68 00 B7 74"),
    # ARIA-style VEL2 left -5, right +5 (section 3)
    (codec.command(codec.VEL2, codec.vel2_arg(-5, 5)), "FA FB 06 20 1B FB 04 1B 1F"),
]


@pytest.mark.parametrize("packet,expected", WORKED)
def test_worked_examples(packet, expected):
    assert packet.hex(" ").upper() == expected


WORKED_SIP = bytes.fromhex(
    "FA FB 28 33 E8 03 06 7F 00 04 C8 00 C8 00 82 00 00 00 00 1F 00 00 02 00 DC 05 01 87 13 00"
    " 00 00 FF FF 82 00 00 00 00 00 00 68 73")


def test_worked_sip_decodes():
    (packet,) = codec.Deframer().feed(WORKED_SIP)
    sip = codec.decode_sip(packet)
    assert sip.moving and sip.xpos == 1000 and sip.ypos == 0x7F06 and sip.thpos == 1024
    assert (sip.left_vel, sip.right_vel, sip.battery) == (200, 200, 130)
    assert sip.flags == 0x1F and sip.motors_enabled
    assert sip.sonars == [(0, 1500), (1, 4999)]
    assert (sip.digin, sip.digout, sip.battery_x10) == (0xFF, 0xFF, 130)


def test_worked_sip_encodes():
    sip = codec.Sip(moving=True, xpos=1000, ypos=(-250) & 0x7FFF, thpos=1024, left_vel=200,
                    right_vel=200, battery=130, flags=0x1F, sonars=[(0, 1500), (1, 4999)])
    assert codec.encode_sip(sip) == WORKED_SIP


def test_int_and_string_arguments_round_trip():
    for value in (0, 1, -1, 300, -300, 32767, -32767, 65535):
        (p,) = codec.Deframer().feed(codec.command(codec.VEL, value))
        assert p.type == codec.VEL and p.int_arg() == value
    (p,) = codec.Deframer().feed(codec.command(codec.TTY2, "hello"))
    assert p.str_arg() == b"hello"
    # ARIA appends a NUL after the counted characters: tolerated
    (p,) = codec.Deframer().feed(codec.frame(bytes([codec.TTY2, codec.ARGSTR, 2]) + b"hi\0"))
    assert p.str_arg() == b"hi"
    with pytest.raises(codec.ProtocolError):
        codec.command(codec.VEL, 70000)


def test_every_command_type_round_trips():
    numbers = [v for k, v in vars(codec).items() if k.isupper() and isinstance(v, int)
               and 0 <= v <= 255 and k not in ("ARGINT", "ARGNINT", "ARGSTR", "MAX_COUNT",
                                               "MIN_COUNT")]
    for n in sorted(set(numbers)):
        for arg in (None, 7, -7):
            (p,) = codec.Deframer().feed(codec.command(n, arg))
            assert p.type == n and p.int_arg() == arg


def test_sip_round_trip_with_random_fields():
    rng = random.Random(7)
    for _ in range(200):
        sip = codec.Sip(moving=rng.random() < 0.5, xpos=rng.randrange(0x8000),
                        ypos=rng.randrange(0x8000), thpos=rng.randrange(-2048, 2048),
                        left_vel=rng.randrange(-1500, 1500), right_vel=rng.randrange(-1500, 1500),
                        battery=rng.randrange(100, 140), left_stall=rng.random() < 0.5,
                        right_stall=rng.random() < 0.5, flags=rng.randrange(0x800),
                        sonars=[(rng.randrange(16), rng.randrange(5001))
                                for _ in range(rng.randrange(9))],
                        battery_x10=rng.randrange(100, 140), rotvel_x10=rng.randrange(-3000, 3000))
        (p,) = codec.Deframer().feed(codec.encode_sip(sip))
        assert codec.decode_sip(p) == sip


def test_sync2_reply_round_trip():
    (p,) = codec.Deframer().feed(codec.encode_sync2_reply("player_01", "Pioneer", "p3dx-sh"))
    assert codec.decode_sync2_reply(p) == ("player_01", "Pioneer", "p3dx-sh")


def test_deframer_resyncs_on_garbage_and_bad_checksums():
    good = [codec.command(codec.VEL, 100), codec.command(codec.RVEL, -5), WORKED_SIP]
    broken = bytearray(codec.command(codec.VEL, 200))
    broken[-1] ^= 0x55                       # bad checksum: dropped
    stream = b"WMS2\r" + good[0] + b"\xfa\xfa\x00junk" + bytes(broken) + good[1] + b"\xfa" + good[2]
    d = codec.Deframer()
    packets = []
    for i in range(0, len(stream), 3):       # arbitrary chunking
        packets += d.feed(stream[i:i + 3])
    assert [p.type for p in packets] == [codec.VEL, codec.RVEL, 0x33]
    assert d.bad_checksums == 1 and d.dropped_bytes > 0


def test_random_noise_never_yields_a_packet_that_was_not_sent():
    rng = random.Random(3)
    noise = bytes(rng.randrange(256) for _ in range(20000)).replace(b"\xfa\xfb", b"\xfa\x00")
    assert codec.Deframer().feed(noise) == []


def test_truncated_sip_is_a_protocol_error():
    with pytest.raises(codec.ProtocolError, match="too short"):
        codec.decode_sip(codec.Packet(0x32, b"\x00" * 5))
    with pytest.raises(codec.ProtocolError, match="SYNC2"):
        codec.decode_sync2_reply(codec.Packet(0x32, b""))


def test_a_corrupted_count_does_not_hold_up_the_packets_behind_it():
    fake = codec.HEADER + bytes([200]) + b"\x0b\x3b"          # claims 200 more bytes
    good = codec.command(codec.VEL, 100) + codec.command(codec.STOP)
    d = codec.Deframer()
    assert [p.type for p in d.feed(fake + good)] == [codec.VEL, codec.STOP]
    assert d.dropped_bytes == len(fake)


def test_config_packet_decodes_the_limits_and_a_truncated_one_names_where_it_ends():
    from pelea.sokoban import read_map
    from p3dx_sokoban.sim.arcos import ArcosRobot
    from p3dx_sokoban.sim.world import World
    world = World(read_map("#####\n#@  #\n#####"))
    robot = ArcosRobot(world.robots["player-01"], world, name="player_01")
    robot.robot.motion.trans_decel = 0.6                  # as SETA -600 would set it
    [packet] = codec.Deframer().feed(robot.config_packet())
    config = codec.decode_config(packet)
    assert (config.robot_class, config.subclass, config.name) == ("Pioneer", "p3dx-sh",
                                                                  "player_01")
    assert (config.trans_accel, config.trans_decel, config.trans_vel_max) == (300, 600, 750)
    assert (config.rot_accel, config.rot_decel, config.rot_vel_max) == (100, 100, 100)
    assert (config.trans_accel_top, config.rot_accel_top) == (1000, 300)   # E_STOP's rates
    assert (config.sip_cycle, config.watchdog, config.firmware) == (100, 2000, "sim-1.0")
    # a firmware that stops after TransDecel still gives every limit
    short = codec.Packet(packet.type, packet.data[:packet.data.index(b"sim-1.0") - 20])
    assert codec.decode_config(short).trans_decel == 600
    with pytest.raises(codec.ProtocolError, match="ends before RotDecel"):
        codec.decode_config(codec.Packet(packet.type, packet.data[:74]))
    with pytest.raises(codec.ProtocolError, match="expected a CONFIGpac"):
        codec.decode_config(codec.Packet(0x32, packet.data))
