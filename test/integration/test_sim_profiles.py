"""The simulator's named robot profiles: each changes how the robot moves and reports, and an
unknown name is refused with the known ones."""
import math

import pytest

from p3dx_sokoban.p2os import codec
from p3dx_sokoban.p2os.params import ANGLE_CONV
from p3dx_sokoban.sim.build import SimConfig, build
from p3dx_sokoban.sim.profiles import PROFILES, profile


def built(tmp_path, world_file, name):
    server = build(SimConfig(problem=world_file("#####\n#@  #\n#####"),
                             pty_dir=str(tmp_path / "pty"), profile=name), log=lambda m: None)
    return server


def braking_distance(server, speed=0.3, dt=0.01):
    """How far the robot goes from a stop command at speed until still (m)."""
    robot = server.world.robots["player-01"]
    robot.motors_enabled = True
    robot.command_velocity(speed, 0.0, 0.0)
    t = 0.0
    while robot.v < speed - 1e-9:
        server.world.step(dt)
        t += dt
    start = robot.x
    robot.command_velocity(0.0, 0.0, t)
    while robot.v > 0 or robot.latest_command()[0] != robot.v_set:
        server.world.step(dt)
        t += dt
    return robot.x - start


def test_each_profile_brakes_as_it_says(tmp_path, world_file):
    distances = {}
    for name in PROFILES:
        server = built(tmp_path / name, world_file, name)
        try:
            m = server.world.robots["player-01"].motion
            expected = 0.3 * m.latency + 0.3 ** 2 / (2 * m.trans_decel)
            expected *= 1.0 - server.world.faults.wheel_slip      # the floor keeps less
            distances[name] = braking_distance(server)
            assert distances[name] == pytest.approx(expected, abs=0.006), name
        finally:
            server.close()
    assert distances["maker-p3dx"] < distances["ideal"] < distances["slow-brake"]


def test_the_maker_profile_reports_whole_degrees_and_starts_with_motors_on(tmp_path,
                                                                          world_file):
    server = built(tmp_path, world_file, "maker-p3dx")
    try:
        arcos = server.robots["player-01"]
        server.world.robots["player-01"].odom_th = math.radians(12.3)
        for step in (codec.SYNC0, codec.SYNC1, codec.SYNC2, codec.OPEN):
            arcos.receive(codec.command(step), 0.0)
        [packet] = codec.Deframer().feed(arcos.tick(0.0))
        sip = codec.decode_sip(packet)
        assert sip.motors_enabled
        assert sip.thpos * ANGLE_CONV == pytest.approx(math.radians(12.0), abs=ANGLE_CONV)
    finally:
        server.close()


def test_an_unknown_profile_is_refused_naming_the_known_ones():
    with pytest.raises(ValueError, match="unknown simulator profile 'mobilesim': choose from "
                                         "harsh, ideal, maker-p3dx, maker-sim, p3dx, slow-brake"):
        profile("mobilesim")
