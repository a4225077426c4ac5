"""Localisation on the known map, pure: an extended Kalman filter over a robot's pose in the
map frame (x, y, yaw), driven by its odometry and corrected by its sonar echoes against the
map's walls and the boxes that stand still (where Monitoring's model has them: a box is a
landmark as good as a wall, 2 cm smaller than its cell on each side). The ROS shell is
p3dx_sokoban.localizer_node.

Why an EKF and not a particle filter (AMCL): the robot starts on a known cell (the problem
says which), so its pose only has to be tracked, never found; on a grid of straight walls a
sonar's range is a smooth function of the pose, so a Gaussian with analytic Jacobians tracks
it to millimetres for a few dozen operations per echo, while a particle filter needs hundreds
of particles times 16 rays for the same precision in pure Python, and its estimate jitters
(which a Controller that stops on millimetres would chase). The EKF's weak point, which echo
belongs to which wall, is small here: an echo is used only when it agrees with the one the
map predicts (an innovation gate), so echoes from the box being pushed, other robots,
specular misses and the cone's edges are dropped, not believed.

Systematic odometry error: a robot's wheels slip, or their diameters differ from the
calibration, in the same way on every turn (Borenstein and Feng's UMBmark), and on a P3-DX
that error per turn (about a degree) is larger than what the sonar can measure of the
heading in one stop. So the state also holds the odometry's rotation and translation scales (true
motion per motion counted), estimated from how the sonar corrects the heading after turns and
the position along walls it sees, and used where it sees none (a robot pushing a box along a
corridor sees only the box ahead), the way
odometry is calibrated on line (Martinelli et al., "Simultaneous localization and odometry
self calibration for mobile robot", Autonomous Robots 2007).

Which echoes are fresh: the driver reports each sonar's latest reading, and a ring fires all
8 of its discs in about 0.3 s, so a reading may be that old. While the robot turns no echo is
used; while it drives straight, only the side sonars (their range does not change along the
heading) and the others whose reading is new in this SIP (predicted from where the robot was
half a SIP period ago, the rest of its age counted as noise); once it has stopped, those fired
since (their reading changed), and a ring period after the stop, all of them. Each sonar is used at most
once per ring period, so one reading is not counted twice, and once per stop: from one pose a
reading's error repeats (an echo from a box that happens to pass the gate, the cone's bias),
and used again and again it would pull the estimate further each ring.
"""
import dataclasses
import math
from dataclasses import dataclass
from statistics import NormalDist
from typing import List, Optional, Sequence, Tuple

from pelea.sonar import P3DX_SONAR_MIN_RANGE, P3DX_SONAR_POSES, first_echo

Pose = Tuple[float, float, float]
N = 5                  # the state: x, y, yaw, rotation scale, translation scale


@dataclass
class LocalizerSettings:
    # odometry's error, as the filter assumes it (deliberately wider than a P3-DX's)
    trans_noise: float = 0.03          # fraction of each translation
    lateral_noise: float = 0.01        # m across the heading per m travelled
    rot_noise: float = 0.03            # fraction of each rotation
    drift_noise: float = 0.01          # rad per m travelled
    scale_sd: float = 0.03             # the odometry's rotation and translation scales:
    scale_walk: float = 1e-5           # initial std-dev, random walk (variance) per rad or m.
                                       # Slow: a floor's or a wheel's effect changes little in
                                       # a run. At 1e-4 the rotation scale forgot what it had
                                       # learnt in ten quarter turns, the heading's std-dev
                                       # grew to 5-10 deg over a few turns one way, and single
                                       # echoes then swung it by degrees (bench/filter.py)
    translation_scale_sd: float = 0.03
    # the scales' initial values: 1 (the driver's own calibration) unless an earlier run on
    # this floor learnt them (OdometryCalibration), which gives them with a narrower sd
    rotation_scale: float = 1.0
    translation_scale: float = 1.0
    # the sonar, as the filter models it
    sonar_noise: float = 0.02          # m
    sonar_noise_rel: float = 0.02      # and per m of range
    half_width: float = math.radians(10)
    rays: int = 5
    incidence_max: float = math.radians(25)
    box_inset: float = 0.02            # m: a box is this much smaller than its cell on each
                                       # side (the simulator's: 0.46 m in a 0.5 m cell)
    box_noise: float = 0.005           # m: and it stands this far (std-dev) from where the
                                       # model has it: where its pusher left it, to that
                                       # robot's own error (1 cm here widened the gate more
                                       # than it helped, in test_localization's stone tours)
    max_range: float = 3.0             # m: farther echoes are not used
    max_beam_spread: float = 0.01      # m: nor those a narrow beam and the cone would read
                                       # this differently (the beam's width is not known, and
                                       # the same error on every reading is a bias)
    gate: float = 3.0                  # std-devs: an echo farther from the prediction is dropped
    gate_max: float = 0.10             # m: and never more than this
    # freshness
    ring_period: float = 0.35          # s for a ring to fire all its discs
    sip_period: float = 0.1            # s between SIPs: a reading new in this one is younger
    slow_linear: float = 0.05          # m/s: slower than this, the front and rear sonars are
                                       # used while driving (faster, their age would count)
    still_linear: float = 0.005        # m/s
    still_angular: float = 0.01        # rad/s
    straight_angular: float = 0.03     # rad/s: slower than this is driving straight
    side_cos: float = 0.2              # |cos| of a side sonar's heading in the robot frame
    initial_sd: Tuple[float, float, float] = (0.01, 0.01, math.radians(1.0))


@dataclass(frozen=True)
class OdometryCalibration:
    """A robot's odometry scales (true motion per motion counted) as a localiser learnt them on
    one floor, with their std-devs: the prior of the robot's next run there. Wheel slip and
    wheel diameters are the robot's and the floor's (UMBmark), so they hold from one run to
    the next, while one run's first turns, before the sonar has measured them, are off by the
    whole error (a degree per quarter turn at 1 % slip)."""
    rotation_scale: float
    rotation_scale_sd: float
    translation_scale: float
    translation_scale_sd: float


# a calibration's std-devs are taken no narrower than this, so that the next run still learns
# (a floor's slip, a tyre's pressure change between runs)
CALIBRATION_SD_MIN = 0.003
# scales outside this are no calibration of a P3-DX's odometry but a mistake (a file of
# another kind, a robot that was carried)
CALIBRATION_SCALES = (0.8, 1.25)


def calibration_of(f: "PoseFilter") -> OdometryCalibration:
    """What a filter has learnt of its robot's odometry so far."""
    return OdometryCalibration(f.rotation_scale, math.sqrt(f.cov[3][3]),
                               f.translation_scale, math.sqrt(f.cov[4][4]))


def parse_calibration(data, source) -> OdometryCalibration:
    """An OdometryCalibration from a mapping (a calibration file's YAML); a ValueError that
    names source and the field otherwise."""
    if not isinstance(data, dict):
        raise ValueError("%s: not a mapping of %s" % (
            source, ", ".join(f.name for f in dataclasses.fields(OdometryCalibration))))
    values = {}
    for f in dataclasses.fields(OdometryCalibration):
        value = data.get(f.name)
        if isinstance(value, bool) or not isinstance(value, (int, float)) or \
                not math.isfinite(value):
            raise ValueError("%s: %s is %r, not a number" % (source, f.name, value))
        if f.name.endswith("_sd"):
            if not 0 < value < 0.1:
                raise ValueError("%s: %s is %g, not a std-dev between 0 and 0.1"
                                 % (source, f.name, value))
        elif not CALIBRATION_SCALES[0] <= value <= CALIBRATION_SCALES[1]:
            raise ValueError("%s: %s is %g, outside %g-%g (an odometry scale: true motion per "
                             "motion counted)" % ((source, f.name, value) + CALIBRATION_SCALES))
        values[f.name] = float(value)
    return OdometryCalibration(**values)


def calibrated(settings: LocalizerSettings, calibration: OdometryCalibration,
               sd_min=CALIBRATION_SD_MIN) -> LocalizerSettings:
    """The settings of a filter that starts from calibration's scales (their std-devs no
    narrower than sd_min)."""
    c = calibration
    return dataclasses.replace(
        settings, rotation_scale=c.rotation_scale, translation_scale=c.translation_scale,
        scale_sd=max(c.rotation_scale_sd, sd_min),
        translation_scale_sd=max(c.translation_scale_sd, sd_min))


def wrap(a):
    return math.atan2(math.sin(a), math.cos(a))


def yaw_of(q):
    """The yaw of a quaternion (anything with x, y, z, w), rad."""
    return math.atan2(2 * (q.w * q.z + q.x * q.y), 1 - 2 * (q.y * q.y + q.z * q.z))


def compose(a: Pose, b: Pose) -> Pose:
    """Pose b (given in frame a) in a's parent frame."""
    c, s = math.cos(a[2]), math.sin(a[2])
    return a[0] + c * b[0] - s * b[1], a[1] + s * b[0] + c * b[1], wrap(a[2] + b[2])


def inverse(a: Pose) -> Pose:
    c, s = math.cos(a[2]), math.sin(a[2])
    return -c * a[0] - s * a[1], s * a[0] - c * a[1], wrap(-a[2])


def odometry_step(pose: Pose, step: Pose, rotation_scale=1.0, translation_scale=1.0) -> Pose:
    """pose moved by a step the odometry counted (compose(inverse(previous), odom): in the
    robot's previous frame), its forward part times translation_scale and its turn times
    rotation_scale: the move the robot made, as its odometry scales say (true motion per
    motion counted)."""
    a, b, dth = step
    x, y, th = pose
    c, s = math.cos(th), math.sin(th)
    a *= translation_scale
    return (x + c * a - s * b, y + s * a + c * b, wrap(th + rotation_scale * dth))


def map_to_odom(estimate: Pose, odom: Pose) -> Pose:
    """The transform map -> odom that puts the odometry pose `odom` on the map pose
    `estimate` of the same instant (REP 105: a localiser publishes this, so odom itself
    stays continuous)."""
    return compose(estimate, inverse(odom))


def _mat_mul(a, b):
    return [[sum(a[i][k] * b[k][j] for k in range(len(b))) for j in range(len(b[0]))]
            for i in range(len(a))]


def _transpose(a):
    return [list(r) for r in zip(*a)]


_STANDARD_NORMAL = NormalDist()       # the censored readings' likelihood


class PoseFilter:
    """The pose of one robot in the map frame, from its odometry and sonar."""

    def __init__(self, blocked, start: Pose, cell=0.5, settings=None,
                 sonar_poses=P3DX_SONAR_POSES, boxes=()):
        """blocked(cell) -> whether that (column, row) cell is a wall; boxes: the (column,
        row) cells of the boxes that stand still (set_boxes changes them); start: the pose in the
        map frame of the odometry's origin (the start cell: the driver's odometry begins there
        at (0, 0, 0)). A filter started later (a respawned localizer) is given the map -> odom
        its predecessor kept as start, and takes the robot to be where that and its odometry
        put it at its first reading."""
        self.walls = blocked
        self.boxes = frozenset(boxes)
        self.cell = cell
        self.s = settings or LocalizerSettings()
        self.sonar_poses = sonar_poses
        self.odom_origin = tuple(start)
        self.pose = list(start)
        self.rotation_scale = self.s.rotation_scale
        self.translation_scale = self.s.translation_scale
        sd = self.s.initial_sd
        # covariance of (x, y, yaw, rotation scale, translation scale)
        self.cov = [[0.0] * N for _ in range(N)]
        for i, v in enumerate((sd[0], sd[1], sd[2], self.s.scale_sd,
                               self.s.translation_scale_sd)):
            self.cov[i][i] = v * v
        self.last_odom: Optional[Pose] = None
        self.still_since = None
        self.used_while_still = set()
        self.previous_ranges: List[float] = []
        self.ranges_at_stop: List[float] = []
        self.used_at = [-math.inf] * len(sonar_poses)
        self.echoes_used = 0
        self.echoes_dropped = 0

    def set_boxes(self, cells):
        """The cells of the boxes that stand still while the robot moves next (Monitoring's
        model, without the boxes that moves under way push): landmarks like the walls."""
        self.boxes = frozenset(cells)

    # --- the two steps --------------------------------------------------------------------
    def update(self, odom: Pose, linear, angular, stamp, ranges: Sequence[float]) -> int:
        """One odometry reading (pose in the odom frame, velocities, time) and the sonar
        ranges that came with it: predict, then correct with the fresh echoes. Returns how
        many echoes were used."""
        self.predict(odom)
        used = 0
        moving = abs(linear) >= self.s.still_linear
        for i in self.fresh_sonars(linear, angular, stamp, ranges):
            along = math.cos(self.sonar_poses[i][2])
            if moving and abs(along) >= self.s.side_cos:
                # fired some time within the last SIP period, on average half of it ago: its
                # range is predicted from where the robot was then, and its age counts as noise
                back = linear * self.s.sip_period / 2
                x, y, th = self.pose
                then = (x - back * math.cos(th), y - back * math.sin(th), th)
                extra = (linear * along * self.s.sip_period) ** 2 / 12
                ok = self.correct(i, ranges[i], then, extra)
            else:
                ok = self.correct(i, ranges[i])
            used += ok
            self.used_at[i] = stamp
        self.previous_ranges = list(ranges)
        return used

    def predict(self, odom: Pose):
        if self.last_odom is None:
            self.last_odom = odom
            self.pose = list(compose(self.odom_origin, odom))
            return
        step = compose(inverse(self.last_odom), odom)       # in the robot's previous frame
        a, b, dth = step
        th = self.pose[2]
        kr, kt = self.rotation_scale, self.translation_scale
        c, s = math.cos(th), math.sin(th)
        self.pose = list(odometry_step(self.pose, step, kr, kt))
        self.last_odom = odom
        f = [[1.0, 0.0, -s * kt * a - c * b, 0.0, c * a],
             [0.0, 1.0, c * kt * a - s * b, 0.0, s * a],
             [0.0, 0.0, 1.0, dth, 0.0], [0.0, 0.0, 0.0, 1.0, 0.0], [0.0, 0.0, 0.0, 0.0, 1.0]]
        d = math.hypot(a, b)
        var_a = (self.s.trans_noise * d) ** 2
        var_b = (self.s.lateral_noise * d) ** 2
        var_th = (self.s.rot_noise * dth) ** 2 + (self.s.drift_noise * d) ** 2
        q = [[0.0] * N for _ in range(N)]
        q[0][0], q[0][1] = c * c * var_a + s * s * var_b, c * s * (var_a - var_b)
        q[1][0], q[1][1] = q[0][1], s * s * var_a + c * c * var_b
        q[2][2] = var_th
        q[3][3] = self.s.scale_walk * abs(dth)
        q[4][4] = self.s.scale_walk * abs(a)
        p = _mat_mul(_mat_mul(f, self.cov), _transpose(f))
        self.cov = [[p[i][j] + q[i][j] for j in range(N)] for i in range(N)]

    def fresh_sonars(self, linear, angular, stamp, ranges) -> List[int]:
        """The sonars whose readings may be used now (see the module's docstring)."""
        s = self.s
        still = abs(linear) < s.still_linear and abs(angular) < s.still_angular
        if not still:
            self.still_since = None
            self.used_while_still = set()
        elif self.still_since is None:
            self.still_since = stamp
            self.ranges_at_stop = list(ranges)
        if still:
            # once per stop: from one pose, a reading's error (an echo from a box that happens
            # to pass the gate, the cone's bias) repeats, and used again it would pull the
            # estimate further each ring. Fresh: fired since the stop (its reading changed),
            # or, a ring period after the stop, any
            settled = stamp - self.still_since >= s.ring_period
            stop = self.ranges_at_stop
            candidates = [i for i in range(min(len(ranges), len(self.sonar_poses)))
                          if i not in self.used_while_still and
                          (settled or (i < len(stop) and ranges[i] != stop[i]))]
            self.used_while_still.update(candidates)
        elif abs(angular) < s.straight_angular:
            # driving straight: the side sonars (their range does not change along the
            # heading), and the others whose reading is new in this SIP (it changed)
            previous = self.previous_ranges
            candidates = [i for i, p in enumerate(self.sonar_poses)
                          if abs(math.cos(p[2])) < s.side_cos or
                          (abs(linear) <= s.slow_linear and i < len(previous) and
                           i < len(ranges) and ranges[i] != previous[i])]
        else:
            return []
        return [i for i in candidates if i < len(ranges)
                and stamp - self.used_at[i] >= s.ring_period]

    def expected(self, i, pose=None) -> Optional[Tuple[float, List[float], float]]:
        """(range, its gradient over x, y, yaw, the variance of not knowing the beam and, for
        a box, where it stands) that
        sonar i should read from pose (default: the estimate), or None when the map predicts
        no echo that is safe to use.

        A sonar whose axis strikes a wall close to its normal is used (within incidence_max
        of it); the range it reads lies between the first echo in the cone (a real
        transducer) and the echo along its axis (a narrow beam): the prediction is their
        middle, and half their difference counts as noise, so that the filter is right for
        any beam width up to half_width."""
        x, y, th = pose or self.pose
        s = self.s
        sx, sy, sth = self.sonar_poses[i]
        # a box's face is box_inset inside its cell's; whether a ray that meets it obliquely
        # grazed it or struck it is not known here: such a ray is no echo (graze=False)
        boxes_now = self.boxes           # set_boxes may replace it from another thread
        is_box = boxes_now.__contains__
        blocked = lambda c: c in boxes_now or self.walls(c)
        boxes = dict(things=is_box, inset=s.box_inset, graze=False)
        along_axis = first_echo(blocked, x, y, th, self.sonar_poses[i], self.cell, 0.0, 1,
                                s.incidence_max, s.max_range, **boxes)
        if along_axis is None:
            return None
        echo = first_echo(blocked, x, y, th, self.sonar_poses[i], self.cell,
                          s.half_width, s.rays, math.pi / 2, s.max_range, **boxes)
        if echo is None or echo.axis != along_axis.axis:
            return None                 # the cone's first echo is another face: a corner
        c, sn = math.cos(th), math.sin(th)
        # the sonar's origin and its derivative over yaw
        dox, doy = -sn * sx - c * sy, c * sx - sn * sy
        if echo.normal:
            # the perpendicular from the origin to the face: moves with the origin only
            sign = 1.0 if (math.cos(echo.angle) if echo.axis == 0 else math.sin(echo.angle)) > 0 else -1.0
            grad = ([-sign, 0.0, -sign * dox] if echo.axis == 0 else [0.0, -sign, -sign * doy])
        else:
            # a ray at a fixed angle to the robot: r = (plane - origin) / direction component
            ca, sa = math.cos(echo.angle), math.sin(echo.angle)
            grad = ([-1.0 / ca, 0.0, -dox / ca + echo.range * sa / ca] if echo.axis == 0 else
                    [0.0, -1.0 / sa, -doy / sa - echo.range * ca / sa])
        spread = along_axis.range - echo.range
        if spread > s.max_beam_spread:
            return None
        return (echo.range + spread / 2, grad,
                (spread / 2) ** 2 + (s.box_noise ** 2 if echo.thing else 0.0))

    def correct(self, i, measured, pose=None, extra_var=0.0) -> bool:
        """One echo of sonar i: a Kalman update if it agrees with the map's prediction from
        pose (default: the estimate; extra_var: the variance of not knowing it better).

        A reading at the sonar's minimum range is censored, not a range: the echo came back
        before the transducer could listen, so all it says is that the range, noise
        included, was at most the minimum. Dropping such readings would keep, beside a wall
        at about the minimum (a one-cell corridor), only those whose noise made them long,
        and pull the estimate away from the wall; taking them as ranges pulls it onto the
        wall. So they update the estimate by their likelihood, the probability that the
        reading fell below the minimum (a Tobit Kalman filter: Allik et al., "The Tobit
        Kalman filter", IEEE Trans. Signal Processing 64(2), 2016), where the estimate has the
        range beyond the minimum; where it has it at or below, a censored reading agrees and
        is not used."""
        s = self.s
        if not measured < s.max_range:
            return False
        censored = measured <= P3DX_SONAR_MIN_RANGE + 0.0005     # the driver's mm
        prediction = self.expected(i, pose)
        if prediction is None:
            self.echoes_dropped += 1
            return False
        h, grad, beam_var = prediction
        grad = grad + [0.0, 0.0]                 # the range does not depend on the scales
        p = self.cov
        ph = [sum(p[r][k] * grad[k] for k in range(N)) for r in range(N)]
        noise = (s.sonar_noise + s.sonar_noise_rel * measured) ** 2 + beam_var + extra_var
        innovation_var = sum(grad[k] * ph[k] for k in range(N)) + noise
        innovation = measured - h
        gate = min(s.gate * math.sqrt(innovation_var), s.gate_max)
        if censored:
            if innovation >= 0:
                # the estimate has the range at or below the minimum already: the reading
                # agrees and says nothing more. Taken by its likelihood it would still pull a
                # little towards the wall, by as much as the noise assumed is wide, and a robot
                # at rest there reads the same again and again (a lap's end, the rear sonars
                # on the cell's border): on a sonar less noisy than assumed that walked the
                # estimate a centimetre into the wall
                self.echoes_used += 1
                return True
            if -innovation > gate:
                # the map has the wall well beyond the minimum: something off the map
                self.echoes_dropped += 1
                return False
            # moments of the estimate times P(range + noise <= minimum), along the gradient
            sd = math.sqrt(innovation_var)
            alpha = innovation / sd                    # (minimum - prediction) / sd
            ratio = _STANDARD_NORMAL.pdf(alpha) / _STANDARD_NORMAL.cdf(alpha)
            self._move_estimate(ph, -ratio / sd)
            shrink = ratio * (ratio + alpha) / innovation_var    # in (0, 1 / innovation_var)
            self.cov = [[(p[r][c] + p[c][r]) / 2 - shrink * ph[r] * ph[c] for c in range(N)]
                        for r in range(N)]
        else:
            if abs(innovation) > gate:
                self.echoes_dropped += 1
                return False
            gain = [v / innovation_var for v in ph]
            self._move_estimate(gain, innovation)
            # Joseph form: (I - K H) P (I - K H)^T + K R K^T stays symmetric and positive
            a = [[(1.0 if r == c else 0.0) - gain[r] * grad[c] for c in range(N)]
                 for r in range(N)]
            p = _mat_mul(_mat_mul(a, p), _transpose(a))
            self.cov = [[p[r][c] + gain[r] * gain[c] * noise for c in range(N)]
                        for r in range(N)]
        self.echoes_used += 1
        return True

    def _move_estimate(self, direction, amount):
        self.pose = [self.pose[0] + direction[0] * amount, self.pose[1] + direction[1] * amount,
                     wrap(self.pose[2] + direction[2] * amount)]
        self.rotation_scale += direction[3] * amount
        self.translation_scale += direction[4] * amount

    # --- results ----------------------------------------------------------------------------
    def map_to_odom(self) -> Pose:
        """The transform map -> odom that puts the latest odometry on the estimate."""
        return map_to_odom(tuple(self.pose), self.last_odom or (0.0, 0.0, 0.0))
