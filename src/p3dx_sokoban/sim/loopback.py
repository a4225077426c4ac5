"""A simulated robot wired straight to the driver's logic, in simulated time and without I/O:
World + ArcosRobot on one side, DriverCore on the other, packets passed by hand. For tests of
the move logic and for benchmarks that need many moves fast; the real thing (ptys, nodes)
is tested in test/ros.

With localize=True a PoseFilter follows the robot as the localizer node does, and localize()
puts odom() in the map frame of its latest estimate, as the Controller does before each move.
As the Controller, perform() runs each move in the odometry scales the filter has learnt by
its start (or in odometry_scales, when set).
With guard_knows set (moves.guard_knows), odom()'s front range leaves out the echoes of the
cells it knows, as the Controller's does for a guarded advance (frame: the map's).

random_tour drives one through seeded random moves and measures the filter against the truth
(test_localization, bench/filter.py)."""
import math
import random

from pelea.sokoban import cell_at
from p3dx_sokoban.control.moves import (Advance, Odom, ReadingOrigins, ScaledOdometry, Turn,
                                        backoff, front_range, guarded_front, in_frame,
                                        refinement)
from p3dx_sokoban.localization import PoseFilter
from p3dx_sokoban.p2os import codec
from p3dx_sokoban.p2os.driver_core import DriverCore, DriverSettings
from p3dx_sokoban.p2os.params import P3DX_SH
from p3dx_sokoban.sim.arcos import ArcosRobot
from p3dx_sokoban.sim.build import make_world
from p3dx_sokoban.sim.profiles import profile as find_profile


class LoopbackRobot:
    def __init__(self, grid, name=None, faults=None, dt=0.01, profile=None, localize=False,
                 filter_settings=None):
        robot_profile = find_profile(profile)
        self.world = make_world(grid, robot_profile, faults=faults)
        name = name or next(iter(self.world.robots))
        self.robot = self.world.robots[name]
        self.arcos = ArcosRobot(self.robot, self.world, heading_step=robot_profile.heading_step,
                                config_reports=robot_profile.config,
                                motors_start_enabled=robot_profile.motors_start_enabled)
        self.frame = (0.0, 0.0, 0.0)         # odom() is in this frame's parent
        self.odometry_scales = None          # (rotation, translation); None: the filter's
        self.scaled = None                   # the move's ScaledOdometry, while perform runs
        self.turn_ended = None               # the reading time the last move ended, if a turn
        self.guard_knows = None
        self.reading_origins = ReadingOrigins()   # the move's, for the guard (as the Controller)
        self.filter = (PoseFilter(self.world.is_wall, (self.robot.x, self.robot.y, self.robot.th),
                                  self.world.cell, filter_settings) if localize else None)
        self.core = DriverCore(P3DX_SH, DriverSettings(cmd_vel_timeout=0))
        self.deframer = codec.Deframer()
        self.dt = dt
        self.now = 0.0
        self.reading = None
        self.reading_time = 0.0
        for cmd in (codec.SYNC0, codec.SYNC1, codec.SYNC2, codec.OPEN):
            self.send(codec.command(cmd))
        self.send(codec.command(codec.ENABLE, 1))
        self.send(codec.command(codec.SONAR, 1))          # as the driver does after OPEN
        self.run(0.3)

    def send(self, packet):
        self.arcos.receive(packet, self.now)

    def drive(self, linear, angular):
        """A cmd_vel, through the driver's logic."""
        self.core.on_cmd_vel(linear, angular, self.now)

    def run(self, seconds):
        for _ in range(max(1, int(round(seconds / self.dt)))):
            self.world.step(self.dt)
            self.now += self.dt
            for packet in self.core.due_commands(self.now):
                self.send(packet)
            for p in self.deframer.feed(self.arcos.tick(self.now)):
                if p.type in codec.SIP_TYPES:
                    reading = self.core.on_sip(codec.decode_sip(p), self.now)
                    if reading is not None:
                        self.reading, self.reading_time = reading, self.now
                        if self.filter is not None:
                            self.filter.update((reading.x, reading.y, reading.yaw),
                                               reading.linear, reading.angular, self.now,
                                               reading.sonar_ranges)

    def localize(self):
        """odom() from now on in the map frame of the filter's latest estimate."""
        self.frame = self.filter.map_to_odom()

    def odom(self, frame=None):
        """The latest reading in self.frame (in the move's odometry scales, while a move
        runs), or in frame if given."""
        r = self.reading
        odom = Odom(r.x, r.y, r.yaw, r.linear, r.angular, self.reading_time,
                    front_range(r.sonar_ranges))
        if frame is None and self.scaled is not None:
            odom = self.scaled(odom)
        odom = in_frame(odom, self.frame if frame is None else frame)
        if self.guard_knows is None:
            return odom
        return guarded_front(odom, r.sonar_ranges, self.guard_knows, self.world.cell,
                             self.reading_origins if frame is None else None)

    def perform(self, move, period=0.02):
        """Run a move to its end, stepping it every period, as the Controller's loop does: with
        a filter, a move that ends done is judged once more in the estimate of a ring of
        sonars at rest and corrected; after a stall the robot backs off. Returns (status, seconds): the first
        move's."""
        start = self.now
        self.reading_origins = ReadingOrigins()
        refined = self.filter is None
        stalled = None
        self.scale_odometry()
        if isinstance(move, Advance) and self.turn_ended is not None:
            # as the Controller: the guard waits for front ranges from after the turn
            move.front_fresh_at = self.turn_ended + move.s.front_ring
        first = move
        while True:
            # as the Controller: steered by the filter's newest estimate
            steer = self.odom(self.filter.map_to_odom()) if self.filter is not None else None
            v, w, status = move.step(self.odom(), self.now, steer)
            if status == "done" and not refined:
                refined = True
                # as the Controller: judged in the estimate of a ring of the sonars at rest
                # (the filter uses them all a ring period after the stop, at the next SIP)
                self.drive(0.0, 0.0)
                rest = self.now if move.still_since is None else move.still_since
                self.run(max(self.dt, rest + self.filter.s.ring_period +
                             self.filter.s.sip_period - self.now))
                self.localize()
                self.scale_odometry()
                follow = refinement(move, self.odom(), move.s)
                if follow is not None:
                    move, status = follow, "running"
            if status == "failed" and move.reason == "stalled" and stalled is None:
                back = backoff(move, self.odom(), move.s)
                if back is not None:
                    stalled, move, status = move, back, "running"
            if stalled is not None and status != "running":
                status = "failed"
            self.drive(v, w)
            if status != "running":
                self.scaled = None
                self.turn_ended = self.reading_time if isinstance(first, Turn) else None
                return status, self.now - start
            # as the Controller: the next step when the stop is due, if sooner
            due = move.stop_due
            self.run(period if due is None else min(period, max(self.dt, due)))

    def scale_odometry(self):
        """The move's odometry from the latest reading on, in the scales as they are now."""
        self.scaled = None
        raw = self.odom((0.0, 0.0, 0.0))
        if self.odometry_scales is not None:
            self.scaled = ScaledOdometry(raw, *self.odometry_scales)
        elif self.filter is not None:
            self.scaled = ScaledOdometry(raw, self.filter.rotation_scale,
                                         self.filter.translation_scale)


def random_tour(grid, seed, profile="p3dx", moves=40, localize=True, boxes_known=False,
                filter_settings=None):
    """The first robot of grid on seeded random moves (an advance into the free cell ahead
    six times in ten, a turn otherwise), each followed by half a second at rest. Returns
    (the LoopbackRobot, [(truth's distance from its cell centre, the estimate's position
    error m, its heading error rad) after each move]); without localize the last two are
    None. boxes_known: the filter has the boxes' cells as landmarks."""
    robot = LoopbackRobot(grid, profile=profile, localize=localize,
                          filter_settings=filter_settings)
    cell = robot.world.cell
    boxes = {cell_at(b.x, b.y, cell) for b in robot.world.boxes.values()}
    if boxes_known:
        robot.filter.set_boxes(boxes)
    robot.world.rng.seed(seed)
    robot.world.sonar_rng.seed(seed + 1)
    robot.frame = (robot.robot.x, robot.robot.y, 0.0)      # odometry from the start cell
    rng = random.Random(seed)
    out = []
    for _ in range(moves):
        if localize:
            robot.localize()
        o = robot.odom()
        quarter = round(o.yaw / (math.pi / 2)) % 4
        dx, dy = [(1, 0), (0, -1), (-1, 0), (0, 1)][quarter]
        c = cell_at(o.x, o.y, cell)
        ahead = (c[0] + dx, c[1] + dy)
        if rng.random() < 0.6 and not robot.world.is_wall(ahead) and ahead not in boxes:
            robot.perform(Advance(o, cell, 0.3))
        else:
            robot.perform(Turn(o, rng.choice(["left", "right"]), 0.8))
        robot.run(0.5)
        r = robot.robot
        centre = cell_at(r.x, r.y, cell)
        truth_error = math.hypot(r.x - (centre[0] - 1) * cell, r.y + (centre[1] - 1) * cell)
        if localize:
            p = robot.filter.pose
            out.append((truth_error, math.hypot(p[0] - r.x, p[1] - r.y),
                        abs(math.atan2(math.sin(p[2] - r.th), math.cos(p[2] - r.th)))))
        else:
            out.append((truth_error, None, None))
    return robot, out
