"""Localisation on the known map, pure: the grid ray caster, a sonar's first echo in its cone,
and the EKF (p3dx_sokoban.localization) on a simulated robot in simulated time (world physics,
ARCOS and the driver's logic: sim/loopback.py), under the p3dx and harsh profiles."""
import math
import random
import statistics

import pytest

from pelea.sokoban import read_map
from pelea.sonar import P3DX_SONAR_MIN_RANGE, P3DX_SONAR_POSES, first_echo, ray_to_cells
from p3dx_sokoban.control.moves import Advance, Turn
from p3dx_sokoban.localization import (
    CALIBRATION_SD_MIN, LocalizerSettings, OdometryCalibration, PoseFilter, calibrated,
    calibration_of, compose, inverse, parse_calibration)
from p3dx_sokoban.sim.loopback import LoopbackRobot, random_tour

ROOMS = "\n".join(["##########", "#   ##   #", "# @      #", "#   ##   #", "## #### ##",
                   "#        #", "##########"])
CORRIDOR = "\n".join(["#############", "#####   #####", "#.   @      #", "#### # ######",
                      "#############"])


STONES = "\n".join(["############", "#          #", "#  $   $   #", "# @        #",
                    "#     $  $ #", "#          #", "#   $    $ #", "#          #",
                    "############"])


def walls(text):
    grid = read_map(text)
    return lambda c: c not in grid.floor


def test_a_ray_walks_the_grid_to_the_first_wall():
    blocked = walls(CORRIDOR)             # the robot's cell pos-6-3 is at (2.5, -1.0)
    t, axis = ray_to_cells(blocked, 2.5, -1.0, 1.0, 0.0)
    assert axis == 0 and t == pytest.approx(3.25)          # the wall at column 13
    t, axis = ray_to_cells(blocked, 2.5, -1.0, 0.0, 1.0)    # up: pos-6-2 floor, pos-6-1 wall
    assert axis == 1 and t == pytest.approx(0.75)
    t, axis = ray_to_cells(blocked, 2.5, -1.0, 0.0, -1.0)   # down: pos-6-4 is a wall
    assert axis == 1 and t == pytest.approx(0.25)
    a = math.radians(-60)                  # down and right: through pos-6-4's top face
    t, axis = ray_to_cells(blocked, 2.5, -1.0, math.cos(a), math.sin(a))
    assert axis == 1 and t == pytest.approx(0.25 / math.sin(math.radians(60)))
    assert ray_to_cells(blocked, 0.0, 0.0, 1.0, 0.0) == (0.0, None)     # inside a wall
    assert ray_to_cells(blocked, 2.5, -1.0, 1.0, 0.0, max_range=2.0) == (2.0, None)


def test_the_first_echo_in_a_cone_is_the_perpendicular_when_the_cone_holds_it():
    blocked = walls(ROOMS)                # robot at pos-3-3 = (1.0, -1.0), facing -x
    sonar = P3DX_SONAR_POSES[3]           # 10 degrees left of ahead
    narrow = first_echo(blocked, 1.0, -1.0, math.pi, sonar, half_width=0.0, rays=1,
                        incidence_max=math.pi / 2)
    wide = first_echo(blocked, 1.0, -1.0, math.pi, sonar, half_width=math.radians(12))
    assert not narrow.normal and wide.normal and wide.axis == 0
    assert wide.range < narrow.range == pytest.approx(wide.range / math.cos(math.radians(10)))
    # the perpendicular from the sonar's origin to the face of the wall ahead (x = 0.25)
    assert wide.range == pytest.approx((1.0 - sonar[0]) - 0.25, abs=1e-9)


def test_a_wall_struck_far_from_its_normal_gives_no_echo():
    blocked = walls(CORRIDOR)
    # sonar 1 (50 degrees left) from pos-6-3: the wall above is struck 40 degrees off
    # its normal, beyond the 25 degrees allowed, and the cone does not reach the normal
    assert first_echo(blocked, 2.5, -1.0, 0.0, P3DX_SONAR_POSES[1], half_width=0.0, rays=1,
                      incidence_max=math.radians(25)) is None


def test_pose_algebra():
    a, b = (1.0, 2.0, 0.5), (0.3, -0.2, 1.1)
    c = compose(a, b)
    back = compose(inverse(a), c)
    assert back == pytest.approx(b)
    assert compose(a, inverse(a)) == pytest.approx((0.0, 0.0, 0.0))


def test_a_wrong_initial_pose_converges_over_a_few_stops():
    robot = LoopbackRobot(read_map(ROOMS), profile="p3dx", localize=True)
    f = robot.filter
    truth = robot.robot
    f.pose = [truth.x + 0.03, truth.y - 0.02, math.radians(2.0)]
    f.cov[0][0] = f.cov[1][1] = 0.03 ** 2
    f.cov[2][2] = math.radians(3) ** 2
    robot.run(1.0)
    used_first_stop = f.echoes_used
    robot.run(3.0)
    assert f.echoes_used == used_first_stop      # each sonar once per stop
    for direction in ["left", "right"] * 3:      # turn and back: a new stop each time
        robot.localize()
        robot.perform(Turn(robot.odom(), direction, 0.8))
        robot.run(1.0)
    assert math.hypot(f.pose[0] - truth.x, f.pose[1] - truth.y) < 0.012      # from 0.036
    # the heading is the sonar's weak side (side sonars 0.23 m apart, and each turn adds its
    # own error): it comes back slowly, but it does not run away
    assert abs(math.degrees(f.pose[2] - truth.th)) < 2.0
    assert f.echoes_used > used_first_stop + 20


def tour(profile, localize, seed, moves=40, text=ROOMS, boxes_known=False):
    """random_tour on a map's text (see there)."""
    return random_tour(read_map(text), seed, profile, moves, localize, boxes_known)


def test_on_a_p3dx_the_estimate_follows_the_truth_and_odometry_alone_does_not():
    robot, rows = tour("p3dx", True, seed=4)
    position = [p for _, p, _ in rows]
    heading = [math.degrees(h) for _, _, h in rows]
    assert sum(position) / len(position) < 0.012 and max(position) < 0.03
    assert sum(heading) / len(heading) < 1.0 and max(heading) < 3.0
    assert max(t for t, _, _ in rows) < 0.04
    # the same moves on odometry alone: its error grows, the localised one does not. Over
    # five seeded tours (one tour's ratio depends on its path: 1.6 to 5.7 here), the
    # second half's error is well over twice the localised one
    later = lambda r: sum(t for t, _, _ in r[20:]) / len(r[20:])
    blind = sum(later(tour("p3dx", False, seed=k)[1]) for k in range(1, 6))
    localised = sum(later(tour("p3dx", True, seed=k)[1]) for k in range(1, 6))
    assert blind > 2.5 * localised


def test_a_box_is_a_landmark_whose_face_is_inside_its_cell():
    # a robot on pos-3-3 of STONES (1.0, -1.0), facing east: the stone on pos-4-3 right ahead
    grid = read_map(STONES)
    stones = {c for _, c in grid.stones}
    f = PoseFilter(walls(STONES), (1.0, -1.0, 0.0), boxes=stones)
    f.predict((0.0, 0.0, 0.0))
    h, _, _ = f.expected(3)              # front sonar, 0.166 m ahead of the centre
    # the stone's face: 0.5 - 0.23 m from the robot's centre (the cell's face is at 0.25)
    assert h == pytest.approx(0.27 - 0.166, abs=0.002)
    f.set_boxes(())
    assert f.expected(3) is None or f.expected(3)[0] > 1.0     # without it: the far wall


def test_boxes_that_stand_still_make_the_estimate_better():
    # the same seeded tours among six stones, the filter told where they are or not: in open
    # rooms most walls are out of reach or struck obliquely, and the stones are the
    # landmarks a sonar hears (walls only: 50 mm summed over the six tours' means, boxes
    # known: 40 mm, when this test was written)
    known = [tour("p3dx", True, k, text=STONES, boxes_known=True)[1] for k in range(1, 7)]
    unknown = [tour("p3dx", True, k, text=STONES)[1] for k in range(1, 7)]
    mean = lambda rows: sum(p for _, p, _ in rows) / len(rows)
    assert sum(map(mean, known)) < 0.9 * sum(map(mean, unknown))
    # the position: once the first fifteen moves have shown the odometry's scales, within
    # 18 mm (16.4 mm, tour 6's last advances in the open, since moves run in the learnt
    # scales, 13.5 mm before; 21.2 mm while advances steered by the estimate the move began
    # in, 20.0 mm while readings at the sonar's minimum range that agreed with the estimate
    # still pulled it towards the wall); before that, two metres straight
    # on in the open, 1 % slip not yet known, can leave it 27 mm off (tour 1 has one advance
    # in its first ten moves, and three after)
    assert max(p for rows in known for _, p, _ in rows[15:]) < 0.018
    assert max(p for rows in known for _, p, _ in rows) < 0.03
    # the heading: once the first ten moves have shown the odometry's scales, within 2 deg
    # (1.4 deg when written; 2.9 deg while the scales' random walk was 1e-4 per rad); before
    # that, a few turns one way with the rotation scale not yet known can leave it 5 deg off
    assert max(math.degrees(h) for rows in known for _, _, h in rows[10:]) < 2.0
    assert max(math.degrees(h) for rows in known for _, _, h in rows) < 5.0


def test_the_filter_learns_that_the_wheels_slip_on_turns():
    robot = LoopbackRobot(read_map(CORRIDOR), profile="p3dx", localize=True)   # 1 % slip
    for _ in range(12):
        robot.localize()
        robot.perform(Turn(robot.odom(), "left", 0.8))
        robot.run(0.8)
    assert 0.97 < robot.filter.rotation_scale < 0.998


def test_scales_learnt_on_one_run_make_the_next_runs_first_moves_better():
    # a first run on this floor (1 % slip) learns the odometry's scales; the next runs start
    # from them (calibrated) and their first turns are no longer a degree off each
    first, _ = tour("p3dx", True, seed=100, text=STONES, boxes_known=True)
    learnt = calibration_of(first.filter)
    assert 0.98 < learnt.rotation_scale < 0.998 and 0.98 < learnt.translation_scale < 0.998
    assert learnt.rotation_scale_sd < 0.5 * LocalizerSettings().scale_sd
    settings = calibrated(LocalizerSettings(), learnt)
    first_moves = lambda s: [math.degrees(h) for k in range(1, 7) for _, _, h in random_tour(
        read_map(STONES), k, "p3dx", 10, True, True, filter_settings=s)[1]]
    plain, primed = first_moves(None), first_moves(settings)
    # mean heading error over the first ten moves of six tours: 0.31 deg against 0.48 when
    # this test was written; the worst 0.97 against 2.56 deg
    assert sum(primed) < 0.8 * sum(plain)
    assert max(primed) < max(plain)


def test_a_calibration_is_checked_field_by_field_and_keeps_learning():
    good = {"rotation_scale": 0.99, "rotation_scale_sd": 0.001, "translation_scale": 1.01,
            "translation_scale_sd": 0.004}
    assert parse_calibration(good, "f.yaml") == OdometryCalibration(0.99, 0.001, 1.01, 0.004)
    for bad, named in ((dict(good, rotation_scale="fast"), "rotation_scale is 'fast'"),
                       ({k: v for k, v in good.items() if k != "translation_scale"},
                        "translation_scale is None"),
                       (dict(good, translation_scale=1.6), "translation_scale is 1.6, outside"),
                       (dict(good, rotation_scale_sd=0.0), "rotation_scale_sd is 0, not a"),
                       (dict(good, rotation_scale=True), "rotation_scale is True"),
                       ([0.99], "not a mapping")):
        with pytest.raises(ValueError, match="^f.yaml: " + named):
            parse_calibration(bad, "f.yaml")
    # the prior's std-dev is no narrower than CALIBRATION_SD_MIN: the next run still learns
    s = calibrated(LocalizerSettings(), parse_calibration(good, "f.yaml"))
    assert (s.rotation_scale, s.translation_scale) == (0.99, 1.01)
    assert (s.scale_sd, s.translation_scale_sd) == (CALIBRATION_SD_MIN, 0.004)
    f = PoseFilter(walls(ROOMS), (1.0, -1.0, 0.0), settings=s)
    assert calibration_of(f) == OdometryCalibration(0.99, CALIBRATION_SD_MIN, 1.01, 0.004)


def test_an_echo_from_something_off_the_map_is_dropped():
    # the filter's map has walls only: a box right ahead echoes far shorter than the wall
    f = PoseFilter(walls(ROOMS), (1.0, -1.0, math.pi))     # facing the wall at x = 0.25
    f.predict((0.0, 0.0, 0.0))
    before = list(f.pose)
    assert f.correct(3, 0.2) is False and f.echoes_dropped == 1
    assert f.pose == before
    # the echo the wall should give is used
    h, _, _ = f.expected(3)
    assert f.correct(3, h + 0.005) is True and f.echoes_used == 1


def test_a_filter_started_late_finds_the_robot_where_its_odometry_says():
    # a respawned localizer: the robot left its start cell (2.5, -1.0) and turned; the
    # odometry, which began there at (0, 0, 0), now reads 1 m on and a quarter turn left
    blocked = walls(CORRIDOR)
    start = (2.5, -1.0, 0.0)
    late = PoseFilter(blocked, start)
    late.update((1.0, 0.0, math.pi / 2), 0.0, 0.0, 10.0, [])
    assert late.pose == pytest.approx([3.5, -1.0, math.pi / 2])
    # started with the odometry, it is the start pose itself
    fresh = PoseFilter(blocked, start)
    fresh.update((0.0, 0.0, 0.0), 0.0, 0.0, 0.0, [])
    assert fresh.pose == pytest.approx(list(start))


def test_a_reading_at_the_minimum_range_says_the_wall_is_that_close_or_closer():
    # one-cell corridor, facing along it: the side sonars (0 left, 7 right) are 0.114 m from
    # its walls, just over the sonar's 0.1 m minimum; the robot is truly 12 mm nearer the
    # left wall (0.102 m), so its left sonar reads at the minimum over a third of the time
    # (the sonar's noise, 1 cm, is the filter's model here). Every reading is used:
    # dropping those at the minimum would keep only the left readings whose noise made them
    # long, and put the estimate on the far side of the truth. Ten seeded runs
    s = LocalizerSettings(sonar_noise=0.01, sonar_noise_rel=0.0)
    blocked = walls(CORRIDOR)
    truth_y = -1.0 + 0.012
    errors, errors_dropping = [], []
    for seed in range(10):
        rng = random.Random(seed)
        f = PoseFilter(blocked, (5.0, -1.0, 0.0), settings=s)
        f.predict((0.0, 0.0, 0.0))
        kept = PoseFilter(blocked, (5.0, -1.0, 0.0), settings=s)     # censored ones dropped
        kept.predict((0.0, 0.0, 0.0))
        for _ in range(100):
            for i, side in ((0, 1.0), (7, -1.0)):
                true_range = 0.25 - side * (truth_y + 1.0) - 0.136
                reading = max(P3DX_SONAR_MIN_RANGE, true_range + rng.gauss(0.0, 0.01))
                used = f.correct(i, reading)
                assert used or reading > P3DX_SONAR_MIN_RANGE   # (a long one may be gated)
                if reading > P3DX_SONAR_MIN_RANGE:
                    kept.correct(i, reading)
        errors.append(f.pose[1] - truth_y)
        errors_dropping.append(kept.pose[1] - truth_y)
        assert math.sqrt(f.cov[1][1]) < 0.002
    assert abs(statistics.mean(errors)) < 0.001 and max(map(abs, errors)) < 0.002, errors
    assert statistics.mean(errors_dropping) < -0.002         # what dropping them did


def test_a_reading_at_the_minimum_range_moves_the_estimate_only_as_far_as_it_says():
    s = LocalizerSettings(sonar_noise=0.01, sonar_noise_rel=0.0)
    blocked = walls(CORRIDOR)
    # the map puts the left wall 0.114 m from sonar 0: a reading at the minimum pulls the
    # estimate towards it, and narrows its std-dev across the corridor
    f = PoseFilter(blocked, (5.0, -1.0, 0.0), settings=s)
    f.predict((0.0, 0.0, 0.0))
    sd_before = math.sqrt(f.cov[1][1])
    assert f.correct(0, P3DX_SONAR_MIN_RANGE)
    assert 0.002 < f.pose[1] + 1.0 < 0.014 and math.sqrt(f.cov[1][1]) < sd_before
    # the estimate 3 cm nearer that wall (0.084 m, a lap's end facing the wall): the reading
    # agrees and moves nothing, however often it comes (it would walk the estimate into the
    # wall by as much as the noise assumed is wide, and the sonar may be less noisy)
    near = PoseFilter(blocked, (5.0, -1.0 + 0.03, 0.0), settings=s)
    near.predict((0.0, 0.0, 0.0))
    before, cov_before = list(near.pose), [list(r) for r in near.cov]
    for _ in range(20):
        assert near.correct(0, P3DX_SONAR_MIN_RANGE)
    assert near.pose == before and near.cov == cov_before
    # facing the corridor's far end (3.3 m and more) the reading is something off the map
    # (another robot, a box not in the model): dropped
    ahead = PoseFilter(blocked, (5.0, -1.0, math.pi), settings=s)
    ahead.predict((0.0, 0.0, 0.0))
    before = list(ahead.pose)
    assert ahead.correct(3, P3DX_SONAR_MIN_RANGE) is False and ahead.pose == before
