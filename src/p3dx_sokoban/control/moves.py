"""The Controller's moves, pure: odometry in, velocity commands out, until done or failed.

As the thesis's Controller: an advance ends at an absolute target snapped to the cell grid
(x = 0.48 told to advance 0.5 stops at x = 1.0, so errors do not add up), a turn ends at the
nearest right angle 90 degrees away; the stop is commanded before the target by the braking
distance (v^2 / 2a plus the distance covered during the braking lag), then the move waits
until the robot is still. Beyond the thesis: while advancing it holds the heading and the
grid line, and when the robot has settled outside the tolerance it creeps to the target.
"""
import collections
import dataclasses
import math
import statistics
from dataclasses import dataclass
from typing import Callable, Optional, Tuple

from pelea import sonar
from pelea.sokoban import cell_at
from pelea.sonar import P3DX_SONAR_MAX_RANGE, P3DX_SONAR_POSES
from p3dx_sokoban.localization import compose, inverse, odometry_step

RUNNING, DONE, FAILED = "running", "done", "failed"
FRONT_SONARS = (3, 4)                          # +-10 degrees, in front of the centre
FRONT_SONAR_X = P3DX_SONAR_POSES[3][0]         # m ahead of the centre of rotation


@dataclass
class Odom:
    x: float
    y: float
    yaw: float
    linear: float
    angular: float
    stamp: float          # s, the odometry's own time
    front: Optional[float] = None     # m: the nearer of the two front sonars' ranges


@dataclass
class MoveSettings:
    cell: float = 0.5                         # m, the grid
    braking_decel: float = 0.3                # m/s^2, the robot's translational deceleration
    braking_lag: float = 0.06                 # s from deciding to stop to the brakes acting
    rot_braking_decel: float = math.radians(100)
    rot_braking_lag: float = 0.06
    accel: float = 0.3                        # m/s^2 and rad/s^2: the robot's accelerations
    rot_accel: float = math.radians(100)      # (reported to Monitoring for the bound)
    position_tolerance: float = 0.005         # m: closer than this needs no correction
    yaw_tolerance: float = math.radians(0.4)
    creep_speed: float = 0.04                 # m/s for corrections
    creep_rot_speed: float = 0.09             # rad/s for corrections
    max_corrections: int = 4
    heading_gain: float = 2.0                 # rad/s per rad of heading error
    cross_gain: float = 1.5                   # rad of heading per m off the grid line
    max_steer: float = 0.35                   # rad/s
    still_linear: float = 0.002               # m/s: slower than this is still
    still_angular: float = 0.005              # rad/s
    still_time: float = 0.08                  # s of stillness that ends a move: two SIPs
                                              # in a row (10 Hz) report no motion; a
                                              # braking robot's wheels do not read zero
    stall_timeout: float = 1.5                # s of commanded motion without any: stalled
    contact_tolerance: float = 0.03           # m: an advance that stalls this close to its
                                              # target has arrived, against a box or a wall
                                              # (the localised target and the truth differ
                                              # by the estimate's error)
    time_factor: float = 3.0                  # time limit = factor x ideal time + slack
    clear_margin: float = 0.08                # m: an echo this much nearer than the far
                                              # side of the target cell is in the way
    time_slack: float = 10.0
    guard_latency: float = 0.3                # s from an obstacle coming into the sonar
                                              # guard's sight to the Controller seeing it (a
                                              # front transducer's turn in its ring, a SIP)
    front_ring: float = 0.42                  # s from a turn's end until both front
                                              # sonars have fired since and a SIP brought
                                              # them (8 transducers x 40 ms, then a SIP):
                                              # before that, a range may be one taken
                                              # mid-turn, facing a side wall
    step_period: float = 0.01                 # s: how finely the control loop times a stop
                                              # (it wakes when the stop is due)
    square_yaw: float = math.radians(5)       # rad: an advance that would start further off
                                              # its grid heading turns onto it first
    square_speed: float = 0.5                 # rad/s of that turn
    refine_position: float = 0.01             # m: a finished move that a fresher estimate
    refine_yaw: float = math.radians(0.8)     # puts this far off its target is corrected


def guarded_speed_limit(settings):
    """The fastest a guarded advance (a move, clear_ahead) may go: from it the robot stops,
    with its own braking, within the guard's sight. The guard sees a cell's obstacle at the
    latest when the robot reaches the grid point before it, half a cell from its near face:
    a cell between the robot's front and the obstacle, less the guard's margin."""
    sight = settings.cell - settings.clear_margin
    react = settings.braking_lag + settings.guard_latency
    a = settings.braking_decel
    # v^2 / 2a + v react = sight
    return a * (-react + math.sqrt(react * react + 2 * sight / a))


def in_frame(odom, transform):
    """The odometry reading odom in the parent of its frame, given the transform parent ->
    odom frame (x, y, yaw): e.g. in the map frame of the localiser's map -> odom. The
    velocities are the robot's own (body frame) and do not change."""
    x, y, yaw = compose(transform, (odom.x, odom.y, odom.yaw))
    return dataclasses.replace(odom, x=x, y=y, yaw=yaw)


class ScaledOdometry:
    """A move's odometry in the robot's odometry scales (the localiser's, learnt against the
    sonar: true motion per motion counted): from the reading a move starts at, each step
    the wheels count since is scaled, so that a move of a metre on wheels that slip 1 %
    runs a metre, not 0.99. With scales of 1 it is the odometry itself."""

    def __init__(self, start: Odom, rotation_scale=1.0, translation_scale=1.0):
        self.rotation_scale, self.translation_scale = rotation_scale, translation_scale
        self.raw = (start.x, start.y, start.yaw)
        self.pose = self.raw
        self.stamp = start.stamp

    def __call__(self, odom: Odom) -> Odom:
        """odom (in the odometry's frame) as the scales say the robot moved since the start.
        Steps are taken in the readings' order: a reading older than the last one taken is
        given where the last one was."""
        if odom.stamp > self.stamp:
            raw = (odom.x, odom.y, odom.yaw)
            self.pose = odometry_step(self.pose, compose(inverse(self.raw), raw),
                                      self.rotation_scale, self.translation_scale)
            self.raw, self.stamp = raw, odom.stamp
        x, y, yaw = self.pose
        return dataclasses.replace(odom, x=x, y=y, yaw=yaw,
                                   linear=odom.linear * self.translation_scale,
                                   angular=odom.angular * self.rotation_scale)


def refinement(move, odom, settings):
    """A move that has ended done, judged again from odom in a fresher frame (the localiser's
    estimate once the robot has stood still): a correction to the same target if that frame
    puts the robot more than refine_position or refine_yaw off it, else None."""
    if isinstance(move, Advance):
        if abs(move.error(odom)) <= settings.refine_position and \
                abs(move.cross_error(odom)) <= settings.refine_position:
            return None
        return Advance(odom, 0.0, settings.creep_speed, settings)
    if abs(move.error(odom)) <= settings.refine_yaw:
        return None
    return Turn(odom, None, settings.creep_rot_speed, settings)


def backoff(move, odom, settings):
    """After an advance that stalled (a box that does not move, a wall): back to the grid
    point behind the robot, so that it no longer pushes, its sonar sees what stopped it and
    the localiser has a stop. After one that the sonar guard stopped (blocked) mid-cell: back
    to the grid point behind too (the way there was clear), so that the next moves start on
    the grid; from 20 cm off it, a turn and an advance clip the corner of a box beside the
    cell before they have steered back onto its line. None when the robot is already within
    contact_tolerance of that grid point (stalled: against what stopped it), or within
    refine_position (blocked: as a move that ended there would be judged)."""
    if not isinstance(move, Advance) or move.reason not in ("stalled", "blocked"):
        return None
    back = Advance(odom, -(settings.cell / 2 - 0.01), settings.creep_speed, settings)
    near = settings.contact_tolerance if move.reason == "stalled" else settings.refine_position
    if abs(back.error(odom)) <= near:
        return None
    return back


def front_range(ranges, explained=None):
    """The nearer of the two front sonars' ranges (m), or None without sonar readings.
    explained(index, range) -> True for a reading a known wall or box accounts for (see
    guarded_front): such a reading is left out (and with both left out, the front is clear:
    5 m)."""
    if len(ranges) <= max(FRONT_SONARS):
        return None
    return min([ranges[i] for i in FRONT_SONARS
                if explained is None or not explained(i, ranges[i])] or [P3DX_SONAR_MAX_RANGE])


@dataclass(frozen=True)
class KnownCells:
    """What an advance's sonar guard knows: blocked(cell) -> True for the map's walls and
    the boxes, things(cell) -> True for the boxes alone (smaller than their cells: a ray
    that grazes one passes it by)."""
    blocked: Callable[[Tuple[int, int]], bool]
    things: Callable[[Tuple[int, int]], bool]


def guard_knows(walls, occupied, cell):
    """The KnownCells of an advance's sonar guard: the known map's walls (walls(cell) ->
    True; None without a map) and the cells whose centres (m, map frame) occupied lists (the
    boxes the advance names); None when nothing is known."""
    cells = frozenset(cell_at(x, y, cell) for x, y in occupied)
    if walls is None and not cells:
        return None
    return KnownCells(lambda c: c in cells or (walls is not None and walls(c)),
                      lambda c: c in cells)


class ReadingOrigins:
    """Where the robot was (x, y, yaw in its move's frame) when each front sonar's current
    reading came in. The driver reports a sonar's latest reading until its disc fires again
    (a ring takes about 0.3 s), so while the robot drives a reading may have been taken up
    to 9 cm back, where the cone heard things (the corner of a wall beside the way) that it
    no longer hears from here."""

    def __init__(self):
        self.seen = {}                    # sonar index -> (range, pose when it came in)

    def note(self, odom, ranges):
        for i in FRONT_SONARS:
            if i < len(ranges) and (i not in self.seen or self.seen[i][0] != ranges[i]):
                self.seen[i] = (ranges[i], (odom.x, odom.y, odom.yaw))

    def pose_of(self, i, r):
        """The pose sonar i's reading r came in at, or None if it is not the one noted."""
        seen = self.seen.get(i)
        return seen[1] if seen is not None and seen[0] == r else None


def guarded_front(odom, ranges, known, cell, origins=None):
    """odom (map frame) with its front range leaving out the readings of the sonar ranges
    that the KnownCells explain: a real sonar's cone hears the corner of a wall or a box
    beside the way ahead, which is no obstacle in it. With origins (ReadingOrigins, noted
    up to this odom), a reading is also explained from where it was taken."""
    if origins is not None:
        origins.note(odom, ranges)
    here = (odom.x, odom.y, odom.yaw)

    def explained(i, r):
        taken = origins.pose_of(i, r) if origins is not None else None
        poses = (here,) if taken is None or taken == here else (here, taken)
        return any(sonar.explained(known.blocked, *pose, P3DX_SONAR_POSES[i], r, cell,
                                   known.things) for pose in poses)
    return dataclasses.replace(odom, front=front_range(ranges, explained))


def wrap(a):
    return math.atan2(math.sin(a), math.cos(a))


def snap_angle(yaw):
    """The right angle (0, pi/2, pi, -pi/2) nearest to yaw."""
    return wrap(round(yaw / (math.pi / 2)) * (math.pi / 2))


def snap(value, cell):
    return round(value / cell) * cell


# a stop called at this fraction of the commanded speed or more was called at speed: only
# such a stop shows the braking lag (one called while speeding up rolls further)
AT_SPEED = 0.97
# the stops of each kind whose trimmed mean is the braking estimate: one stop's measure is
# now and then off by a heading quantum (robots that report whole degrees) or a late SIP (a
# busy host). A running average takes a share of every such error into the next stop; the
# mean of the middle three of five takes none of one outlier, and unlike a median it does
# not lock onto one side of a quantum (a lag of 0.15 s shown as 0.129 or 0.156 s). A real
# change (load, floor, battery) is reached within four stops.
BRAKING_HISTORY = 5
MAX_LAG = 0.4           # s: a stop that shows more (a robot held, a wheel caught) is clipped
# how far a move's start must have gone, still speeding up, to show the command lag: far
# enough that the odometry's resolution (1 mm; a heading in whole degrees on some robots)
# matters little, near enough that the robot is still on its ramp
START_SHOWS = {"braking_lag": 0.005, "rot_braking_lag": math.radians(5)}


class _Move:
    """Common machinery: phases drive -> settle (-> correct -> settle)* -> done."""

    def __init__(self, settings, start, ideal_seconds):
        self.s = settings
        self.phase = "drive"
        self.corrections = 0
        self.started = start.stamp
        self.deadline = start.stamp + settings.time_factor * ideal_seconds + settings.time_slack
        self.still_since = None
        self.no_motion_since = None
        self.reason = None
        self.direction = 1.0
        self.contact_tolerance = 0.0
        self.stop_called = None         # (distance still to go, speed) when the drive stopped
        self.rest_due = None            # odometry time by which the drive's braking is over
        self.correction_speed = 0.0
        self.stop_due = None            # s from now until the drive's stop is due, if known
        self.stop_due_at = None         # when that was, on the clock of step's now
        self.stop_late = None           # s the drive's stop was called after it was due
        self.lag_shown = None           # s: the braking lag this move's stop showed
        # lag_from_start: the braking lag in settings is only a guess (no stop has shown it
        # yet): this move takes the command lag its own start shows instead (start_lag)
        self.lag_from_start = False
        self.commanded_at = None        # when the drive first commanded motion, from rest
        self.start_error = None
        self.start_lag = None           # s: the command lag the start showed, if it did
        self.start_watched = False      # whether the start has shown what it can
        self.braking = []               # (stamp, rate) of each odometry while it brakes
        self.stop_judged = False        # the drive's stop has been judged (robot still)
        self.decel_shown = None         # m/s^2 or rad/s^2: how hard this move's stop braked

    def _at_rest(self, odom):
        return abs(odom.linear) < self.s.still_linear and abs(odom.angular) < self.s.still_angular

    def _still(self, odom):
        """Whether the robot has come to rest: two SIPs in a row show no motion (still_time),
        or, once its braking should be over (rest_due), one does; a SIP during the braking
        may read no motion (a heading in whole degrees, a wheel's last tick), one after it
        is the robot at rest, and waiting for a second would cost a SIP period per move."""
        if self._at_rest(odom):
            if self.still_since is None:
                self.still_since = odom.stamp
            return (odom.stamp - self.still_since >= self.s.still_time or
                    (self.rest_due is not None and odom.stamp >= self.rest_due))
        self.still_since = None
        return False

    def _watch_progress(self, odom, commanding):
        """Stalled: motion commanded, none measured, for stall_timeout."""
        moving = abs(odom.linear) >= self.s.still_linear or abs(odom.angular) >= self.s.still_angular
        if commanding and not moving:
            if self.no_motion_since is None:
                self.no_motion_since = odom.stamp
            elif odom.stamp - self.no_motion_since > self.s.stall_timeout:
                return "stalled"
        else:
            self.no_motion_since = None
        if odom.stamp > self.deadline:
            return "timeout"
        return None

    def _blocked(self, odom, error):
        return None

    def lag(self):
        return getattr(self.s, self.lag_field)

    def decel(self):
        return getattr(self.s, self.decel_field)

    def sped_up(self, rate, speed, seconds):
        """The robot's rate after seconds more of commanded speed: still speeding up
        towards it if below it (a move too short for its speed)."""
        return min(speed, rate + self.accel() * seconds) if rate < speed else rate

    def rolls(self, rate, speed):
        """How far the robot goes after a stop called now, at rate, commanded speed: through
        the braking lag it may still speed up, then it brakes from there."""
        reached = self.sped_up(rate, speed, self.lag())
        return (rate + reached) / 2 * self.lag() + reached * reached / (2 * self.decel())

    def watch_start(self, odom, error):
        """The command lag that the start of the drive shows: the robot, at rest when the
        motion was commanded, speeds up at its acceleration a once the command acts, so that
        having gone d (still speeding up) at the odometry's stamp t, it began moving at
        t - sqrt(2 d / a). The same lag delays a stop: with lag_from_start the move's stop
        uses it."""
        if self.start_watched:
            return
        gone = abs(self.start_error - error)
        if gone < START_SHOWS[self.lag_field]:
            return
        self.start_watched = True
        if abs(self.rate(odom)) >= AT_SPEED * self.speed:
            return                          # at speed already: off the ramp, nothing shown
        began = odom.stamp - math.sqrt(2 * gone / self.accel())
        self.start_lag = min(max(began - self.commanded_at, 0.0), MAX_LAG)
        if self.lag_from_start:
            self.s = dataclasses.replace(self.s, **{self.lag_field: self.start_lag})

    def braking_lag_shown(self, error):
        """The braking lag (s) that the drive's stop showed, now that the robot is still
        `error` from its target: it rolled d from where the stop was called at speed v, and
        d = v^2 / 2a + v lag with the robot's deceleration a. None for a stop too slow to
        tell (a creep) or called before the robot reached its speed."""
        remaining, v = self.stop_called
        # a stop called while the robot still sped up (a move too short for its speed)
        # rolled further than the lag alone explains: it tells nothing of the lag
        if v < 2 * self.creep or v < AT_SPEED * self.speed:
            return None
        rolled = remaining - error * self.direction
        return (rolled - v * v / (2 * (self.decel_shown or self.decel()))) / v

    def braking_decel_shown(self):
        """How hard the drive's stop braked: the slope of the robot's rate over the SIPs
        between 85 % and 15 % of the speed it braked from (past the braking lag, before the
        stop), least squares; None from fewer than three such SIPs or a creep's stop. A
        robot's CONFIG need not say how it brakes (the maker's simulator says 0.3 m/s^2 and
        brakes at 0.6)."""
        v = self.stop_called[1]
        if v < 2 * self.creep:
            return None
        mid = [(t, r) for t, r in self.braking if 0.15 * v < r < 0.85 * v]
        if len(mid) < 3:
            return None
        slope = statistics.linear_regression(*zip(*mid)).slope
        return -slope if slope < 0 else None

    def _fail(self, reason):
        self.phase = FAILED
        self.reason = reason
        return 0.0, 0.0, FAILED

    def step(self, odom, now=None, steer=None) -> Tuple[float, float, str]:
        """(linear, angular, status) for the latest odometry, at time now (default: the
        odometry's stamp). Called more often than odometry arrives (10 Hz), the move predicts
        where the robot is by now, so that the stop is not late by up to a SIP period.
        steer: the same odometry in the localiser's newest estimate (default: odom), which
        an advance steers by (its heading and grid line), while its distance to go and its
        stop stay in odom's frame, the one the move began in: an estimate corrected mid-move
        (a heading the sonars now see 2 degrees off) turns the robot back onto its grid line
        before it meets the wall beside its way, and does not shift the stop or its braking lag."""
        steer = odom if steer is None else steer
        if self.phase in (DONE, FAILED):
            return 0.0, 0.0, self.phase
        error = self.error(odom)
        if self.phase in ("drive", "correct"):
            speed = self.speed if self.phase == "drive" else self.correction_speed
            age = 0.0 if now is None else max(0.0, now - odom.stamp)
            # where the robot is by now, and how fast: still speeding up, if it was below
            # its speed when the odometry was taken
            measured = abs(self.rate(odom))
            rate = self.sped_up(measured, speed, age)
            remaining = error * self.direction - (measured + rate) / 2 * age
            # the stop is called at the control step nearest to the right moment, not the
            # first one after it; the loop wakes when the stop is due (stop_due), so a step
            # is only as long as its timing's resolution
            early = rate * self.s.step_period / 2 if self.phase == "drive" else 0
            self.stop_due = None
            rolls = self.rolls(rate, speed)
            if remaining <= rolls + early:
                if self.phase == "drive":
                    self.stop_called = (remaining, rate)
                    # a step that came late (a busy host) stops late: the robot rolls on at
                    # its speed for that long
                    if self.stop_due_at is not None:
                        clock = odom.stamp if now is None else now
                        self.stop_late = max(0.0, clock - self.stop_due_at)
                    # the brakes act after the lag and stop it from at most its speed
                    self.rest_due = odom.stamp + age + self.lag() + speed / self.decel()
                self.phase = "settle"
                self.still_since = None
                self.no_motion_since = None
                return self.hold(odom, 0.0) + (RUNNING,)
            failure = self._watch_progress(odom, True) or self._blocked(odom, error)
            if failure == "stalled" and abs(error) <= self.contact_tolerance:
                self.phase = DONE
                self.reason = "contact"
                return 0.0, 0.0, DONE
            if failure:
                return self._fail(failure)
            if self.phase == "drive":
                if self.commanded_at is None and not self.start_watched:
                    self.start_watched = not self._at_rest(odom)   # a start in motion
                    self.commanded_at = odom.stamp if now is None else now
                    self.start_error = error
                self.watch_start(odom, error)
            if self.phase == "drive" and rate > 0:
                # the gap closes at the robot's speed, and faster while it speeds up: its
                # roll after a stop grows too
                closing = rate + (self.accel() * (rate / self.decel() + self.lag())
                                  if rate < speed else 0.0)
                self.stop_due = (remaining - rolls) / closing
                self.stop_due_at = (odom.stamp if now is None else now) + self.stop_due
            return self.command(steer, self.direction * speed) + (RUNNING,)
        # settle: stopped on purpose; wait until still, then judge
        if self.stop_called is not None and not self.stop_judged and (
                not self.braking or odom.stamp > self.braking[-1][0]):
            self.braking.append((odom.stamp, abs(self.rate(odom))))
        failure = self._watch_progress(odom, False)
        if failure:
            return self._fail(failure)
        if not self._still(odom):
            return self.hold(odom, 0.0) + (RUNNING,)
        if self.stop_called is not None and not self.stop_judged:
            self.stop_judged = True
            self.decel_shown = self.braking_decel_shown()
            self.lag_shown = self.braking_lag_shown(error)
        if abs(error) <= self.tolerance:
            self.phase = DONE
            return 0.0, 0.0, DONE
        if self.corrections >= self.s.max_corrections:
            self.phase = DONE                   # as close as it gets; the report says where
            return 0.0, 0.0, DONE
        self.corrections += 1
        self.phase = "correct"
        self.rest_due = None                  # a correction's stop: two SIPs at rest
        self.direction = 1.0 if error > 0 else -1.0
        self.correction_speed = self.creep_for(abs(error))
        self.no_motion_since = None
        return self.command(steer, self.direction * self.correction_speed) + (RUNNING,)

    def creep_for(self, distance):
        """The speed of a correction of distance: the creep, or slower when the robot's
        braking lag would roll it more than half the distance after the stop (a robot that
        reacts late would otherwise overshoot back and forth), but not below a quarter of
        the creep."""
        lag, decel = self.lag(), self.decel()
        # v lag + v^2 / 2 decel = distance / 2
        v = decel * (math.sqrt(lag * lag + distance / decel) - lag)
        return max(self.creep / 4, min(self.creep, v))


class Advance(_Move):
    def __init__(self, start: Odom, distance, speed, settings=None, clear_ahead=False):
        """clear_ahead: the way to the target cell should be empty (a move, not a push):
        while driving, an echo of the front sonars nearer than the target cell's far side
        (less a margin) stops the robot and fails the move with 'blocked'."""
        settings = settings or MoveSettings()
        self.clear_ahead = clear_ahead
        # when the front sonars' ranges are all from after the turn this advance follows (its
        # end + front_ring; the Controller sets it); until then the guard does not judge
        self.front_fresh_at = None
        if clear_ahead:
            speed = min(speed, guarded_speed_limit(settings))
        super().__init__(settings, start, abs(distance) / speed + speed / settings.braking_decel)
        self.speed = speed
        self.creep = min(settings.creep_speed, speed)
        self.tolerance = settings.position_tolerance
        self.contact_tolerance = settings.contact_tolerance
        self.heading = snap_angle(start.yaw)
        ux, uy = math.cos(self.heading), math.sin(self.heading)
        along = start.x * ux + start.y * uy
        cross = -start.x * uy + start.y * ux
        along_target = snap(along + distance, settings.cell)
        cross_target = snap(cross, settings.cell)
        self.target = (along_target * ux - cross_target * uy, along_target * uy + cross_target * ux)

    def _blocked(self, odom, error):
        if not self.clear_ahead or odom.front is None or self.phase != "drive":
            return None
        if self.front_fresh_at is not None and odom.stamp < self.front_fresh_at:
            return None           # the front ranges may still be from the turn before
        return "blocked" if odom.front < self.free_ahead(error) else None

    def free_ahead(self, error):
        """How far (m, sonar range) the front sonars must see nothing: to the far side of
        the target cell, but on a run of several cells at most to the far side of the cell
        after the next grid point, so that every cell is checked as the robot comes to it
        and a long run in a corridor is not stopped by its side walls (the front sonars'
        rays, 10 degrees out, meet the walls of a one-cell corridor about 1.3 m ahead)."""
        cell = self.s.cell
        to_next = error - cell * math.ceil(error / cell - 1)     # next grid point, (0, cell]
        look = min(error, to_next + cell)
        return look + cell / 2 - FRONT_SONAR_X - self.s.clear_margin

    def error(self, odom):
        """Signed distance still to go along the heading."""
        ux, uy = math.cos(self.heading), math.sin(self.heading)
        return (self.target[0] - odom.x) * ux + (self.target[1] - odom.y) * uy

    def cross_error(self, odom):
        ux, uy = math.cos(self.heading), math.sin(self.heading)
        return -(odom.x - self.target[0]) * uy + (odom.y - self.target[1]) * ux

    lag_field = "braking_lag"
    decel_field = "braking_decel"

    def accel(self):
        return self.s.accel

    @staticmethod
    def rate(odom):
        return odom.linear

    def command(self, odom, v):
        # steer back onto the grid line: aim at a heading that closes the cross error
        offset = -math.atan(self.s.cross_gain * self.cross_error(odom)) * (1 if v >= 0 else -1)
        offset = max(-0.25, min(0.25, offset))
        w = self.s.heading_gain * wrap(self.heading + offset - odom.yaw)
        return v, max(-self.s.max_steer, min(self.s.max_steer, w))

    def hold(self, odom, v):
        return v, 0.0


class Turn(_Move):
    def __init__(self, start: Odom, direction, speed, settings=None, quarters=1):
        """direction: left, right, or None: to the nearest right angle (a correction);
        quarters: 1 (90 degrees) or 2 (a half turn in one piece)."""
        settings = settings or MoveSettings()
        angle = quarters * math.pi / 2
        super().__init__(settings, start, angle / speed + speed / settings.rot_braking_decel)
        sign = {"left": 1.0, "right": -1.0, None: 0.0}[direction]
        self.target = wrap(snap_angle(start.yaw) + sign * angle)
        # the yaw turned so far, unwrapped: a half turn's error starts at +-pi, where the
        # wrapped difference would jump sides
        self.yaw = start.yaw
        self.to_go = wrap(snap_angle(start.yaw) - start.yaw) + sign * angle
        self.direction = sign or (1.0 if self.to_go >= 0 else -1.0)
        self.speed = speed
        self.creep = min(settings.creep_rot_speed, speed)
        self.tolerance = settings.yaw_tolerance

    def error(self, odom):
        """The angle still to turn, rad: counted from the start (odometry's yaw is wrapped)."""
        self.to_go -= wrap(odom.yaw - self.yaw)
        self.yaw = odom.yaw
        return self.to_go

    lag_field = "rot_braking_lag"
    decel_field = "rot_braking_decel"

    def accel(self):
        return self.s.rot_accel

    @staticmethod
    def rate(odom):
        return odom.angular

    def command(self, odom, w):
        return 0.0, w

    def hold(self, odom, v):
        return 0.0, 0.0


class BrakingEstimates:
    """The robot's braking lags (s from the stop command to the brakes acting) and
    decelerations, for translation and for rotation, as its own stops showed them: the
    mean of each kind's last BRAKING_HISTORY stops without the highest and the lowest. No
    robot says its command lag, and its CONFIG need not say how it really brakes; both
    change with load, floor and battery.
    fixed: the deceleration fields that are not learnt (the launch set them)."""

    def __init__(self, fixed=()):
        self.fixed = frozenset(fixed)
        self.shown = {}                  # field -> the values its latest stops showed

    def knows(self, field):
        """Whether a stop has shown this field (until then the starting value is a guess, or
        the CONFIG's)."""
        return field in self.shown

    def learned(self, settings, move):
        """settings with the move's lag and deceleration fields at the trimmed mean of what
        the latest stops of its kind showed, this one's included. Until a stop shows the lag,
        the lag the move's start showed (if it did) replaces the starting guess. A
        deceleration under a quarter or over four times the value it had is not believed."""
        values = {}
        if move.lag_shown is not None:
            values[move.lag_field] = self._add(move.lag_field,
                                               min(max(move.lag_shown, 0.0), MAX_LAG))
        elif move.start_lag is not None and not self.knows(move.lag_field):
            values[move.lag_field] = move.start_lag
        field, decel = move.decel_field, move.decel_shown
        if decel is not None and field not in self.fixed and \
                0.25 * getattr(settings, field) <= decel <= 4 * getattr(settings, field):
            values[field] = self._add(field, decel)
        return dataclasses.replace(settings, **values)

    def _add(self, field, value):
        history = self.shown.setdefault(field, collections.deque(maxlen=BRAKING_HISTORY))
        history.append(value)
        ordered = sorted(history)
        middle = ordered[1:-1] if len(ordered) >= 3 else ordered
        return statistics.fmean(middle)
