"""The simulated floor, pure: P3-DX robots, walls, stones and big boxes on a Sokoban grid.

World frame ("map"): cell (C, R) has its centre at x = (C-1)*cell, y = -(R-1)*cell, so cell
1,1 is at the origin, columns run along +x and rows (drawn downwards) along -y, z up (REP 103).
Each robot starts at the centre of its start cell facing +x (dir-right), as LowToHigh assumes.

Robots are discs (radius BODY_RADIUS) with a front plate that reaches PUSH_REACH ahead; walls
are the grid's wall cells plus everything outside the map; stones are squares and big boxes
2x1 rectangles, slightly smaller than their cells. A robot that drives into a box pushes it
with its front plate along the axis of its motion when the box has room (so a box pushed from
one cell centre to the next ends on its cell centre); a big box moves only when at least two robots push it the same way at the same time,
from different cells. Blocked robots stall: their wheels stop and the stall flags are set.
Each robot keeps two poses: the true one, and its own odometry (the integral of its wheel
motion, with optional noise and drift); wheel slip makes the two differ.
"""
import math
import random
from dataclasses import dataclass, field
from typing import Dict, List, Set, Tuple

from pelea.sokoban import SokobanGrid, cell_at, cell_centre
from pelea.sonar import ray_to_cells

CELL = 0.5
BODY_RADIUS = 0.22       # m: a P3-DX is 0.425 m wide; its disc must fit a 0.5 m corridor
STONE_HALF = 0.23        # m: boxes are nearly a cell
PUSH_REACH = CELL - STONE_HALF       # m: the robot's front plate, ahead of its centre; a box
                                     # pushed from a cell centre ends on the next cell centre
_EPS = 1e-9
REFUSED_PUSH = 0.5       # s: a refused push shorter than this is a touch, not a push


@dataclass
class Faults:
    odom_noise: float = 0.0       # relative std-dev of each wheel-motion increment
    odom_drift: float = 0.0       # rad of heading drift per metre travelled (systematic)
    wheel_slip: float = 0.0       # fraction of wheel motion lost on the floor (truth < odometry)
    stuck_boxes: Dict[str, int] = field(default_factory=dict)   # box -> pushes it refuses
    seed: int = 1
    box_offsets: Dict[str, Tuple[float, float]] = field(default_factory=dict)  # box -> (dx, dy)
                                  # m off its cell centre at the start (a box placed carelessly)


@dataclass
class SonarModel:
    """How the simulated sonars answer. The default is an exact ray along each sonar's axis;
    a real transducer hears the first echo anywhere in its cone, hears nothing from a surface
    struck far from its normal (the sound is reflected away: a specular miss), is noisy, and
    now and then loses a reading."""
    half_width: float = 0.0       # rad: the cone's half-angle
    rays: int = 1                 # rays traced across the cone
    specular: float = math.pi / 2     # rad: no echo from a surface hit farther from its normal
    noise: float = 0.0            # m: std-dev of a reading
    noise_rel: float = 0.0        # and its part proportional to the range
    dropout: float = 0.0          # probability that a reading is lost (reads the maximum)


@dataclass
class Motion:
    """ARCOS motion limits (FLASH defaults of a P3-DX), SI units."""
    trans_accel: float = 0.3      # m/s^2
    trans_decel: float = 0.3
    rot_accel: float = math.radians(100)
    rot_decel: float = math.radians(100)
    trans_vel_max: float = 0.75   # m/s
    rot_vel_max: float = math.radians(100)
    latency: float = 0.05         # s from a command to the motors acting on it (braking lag)
    # the most the motors can brake (CONFIG's TransAccelTop, RotAccelTop): an E_STOP brakes
    # at these, at once. An assumption of this simulator, not a published P3-DX figure; a
    # real robot reports its own in CONFIG (the driver's robot_config)
    trans_accel_top: float = 1.0
    rot_accel_top: float = math.radians(300)


@dataclass
class SimRobot:
    name: str
    x: float
    y: float
    th: float = 0.0
    odom_x: float = 0.0
    odom_y: float = 0.0
    odom_th: float = 0.0
    v: float = 0.0                # actual wheel-motion velocities
    w: float = 0.0
    v_set: float = 0.0            # setpoints after latency
    w_set: float = 0.0
    motion: Motion = field(default_factory=Motion)
    motors_enabled: bool = False
    halted: bool = False          # watchdog or closed connection: no motion, setpoints kept
    braking_hard: bool = False    # an E_STOP: braking at the top rates until still
    left_stall: bool = False
    right_stall: bool = False
    battery: float = 13.0         # V
    travelled: float = 0.0        # m (truth)
    advance_commanded_at: float = None    # s: when the newest advance from standstill came
    _pending: List[Tuple[float, float, float]] = field(default_factory=list)

    def command_velocity(self, v, w, now):
        """New setpoints, effective after the motion latency."""
        if v != 0.0 and self.latest_command()[0] == 0.0:
            self.advance_commanded_at = now
        if v or w:
            self.braking_hard = False
        self._pending.append((now + self.motion.latency, v, w))

    def latest_command(self):
        """(v, w) of the newest setpoint, pending or in force."""
        if self._pending:
            return self._pending[-1][1], self._pending[-1][2]
        return self.v_set, self.w_set

    def emergency_stop(self):
        """Motors off (ENABLE 0, CLOSE): the wheels stop at once."""
        self._pending.clear()
        self.v_set = self.w_set = 0.0
        self.v = self.w = 0.0

    def emergency_brake(self):
        """ARCOS's E_STOP: setpoints zero at once (no command lag), braking at the top rates;
        the next non-zero motion command ends it."""
        self._pending.clear()
        self.v_set = self.w_set = 0.0
        self.braking_hard = True

    def reset_odometry(self):
        self.odom_x = self.odom_y = self.odom_th = 0.0


@dataclass
class Box:
    name: str
    kind: str                     # "stone" or "big"
    x: float
    y: float
    half_x: float
    half_y: float
    refuse: int = 0               # fault: pushes still to refuse
    refusing: float = None        # since when a push is being refused (world time)

    def rect(self, dx=0.0, dy=0.0):
        return (self.x + dx - self.half_x, self.y + dy - self.half_y,
                self.x + dx + self.half_x, self.y + dy + self.half_y)


def _disc_hits_rect(cx, cy, r, rect):
    x0, y0, x1, y1 = rect
    nx = min(max(cx, x0), x1)
    ny = min(max(cy, y0), y1)
    return (cx - nx) ** 2 + (cy - ny) ** 2 < r * r - _EPS


def _rects_overlap(a, b):
    return a[0] < b[2] - _EPS and b[0] < a[2] - _EPS and a[1] < b[3] - _EPS and b[1] < a[3] - _EPS


class World:
    def __init__(self, grid: SokobanGrid, robots=None, faults=None, battery=13.0,
                 battery_drain=(1e-4, 0.002), extra_walls=(), cell=CELL, sonar=None):
        """robots: the PDDL player names to simulate (default: all the grid's players).
        battery_drain: (V per second, V per metre). extra_walls: cells that are walls here
        although the problem says floor (undeclared obstacles)."""
        self.grid = grid
        self.cell = cell
        self.faults = faults or Faults()
        self.rng = random.Random(self.faults.seed)
        self.sonar = sonar or SonarModel()
        self.sonar_rng = random.Random(self.faults.seed + 1000)
        self.battery_drain = battery_drain
        self.walls: Set[Tuple[int, int]] = set(grid.walls) | set(extra_walls)
        players = grid.player_cells()
        names = list(robots) if robots else [n for n, _ in grid.players]
        self.robots: Dict[str, SimRobot] = {}
        for name in names:
            if name not in players:
                raise ValueError("robot '%s' is not a player of the problem (players: %s)"
                                 % (name, ", ".join(players)))
            x, y = cell_centre(players[name], cell)
            self.robots[name] = SimRobot(name, x, y, battery=battery)
        self.boxes: Dict[str, Box] = {}
        for name, c in grid.stones:
            x, y = cell_centre(c, cell)
            self.boxes[name] = Box(name, "stone", x, y, STONE_HALF, STONE_HALF,
                                   self.faults.stuck_boxes.get(name, 0))
        for name, (a, b) in grid.bigs:
            (ax, ay), (bx, by) = cell_centre(a, cell), cell_centre(b, cell)
            horizontal = a[1] == b[1]
            hx = cell / 2 + STONE_HALF if horizontal else STONE_HALF
            hy = STONE_HALF if horizontal else cell / 2 + STONE_HALF
            self.boxes[name] = Box(name, "big", (ax + bx) / 2, (ay + by) / 2, hx, hy,
                                   self.faults.stuck_boxes.get(name, 0))
        for name, (dx, dy) in self.faults.box_offsets.items():
            if name not in self.boxes:
                raise ValueError("box_offsets: '%s' is not a box of the problem (boxes: %s)"
                                 % (name, ", ".join(sorted(self.boxes))))
            self.boxes[name].x += dx
            self.boxes[name].y += dy
        self.time = 0.0
        self.joint_pushes: List[dict] = []     # pushes of big boxes, in order
        self._pushes: Dict[str, dict] = {}      # box -> its latest push

    # --- geometry -----------------------------------------------------------------------
    def wall_rect(self, c):
        x, y = cell_centre(c, self.cell)
        h = self.cell / 2
        return x - h, y - h, x + h, y + h

    def is_wall(self, c):
        return (c in self.walls or not (1 <= c[0] <= self.grid.columns)
                or not (1 <= c[1] <= self.grid.rows))

    def _walls_near(self, x, y, reach):
        c0, r0 = cell_at(x, y, self.cell)
        n = int(math.ceil(reach / self.cell)) + 1
        for c in range(c0 - n, c0 + n + 1):
            for r in range(r0 - n, r0 + n + 1):
                if self.is_wall((c, r)):
                    yield (c, r)

    def _disc_hits_wall(self, x, y, r):
        return any(_disc_hits_rect(x, y, r, self.wall_rect(c)) for c in self._walls_near(x, y, r))

    def _rect_hits_wall(self, rect):
        cx, cy = (rect[0] + rect[2]) / 2, (rect[1] + rect[3]) / 2
        reach = max(rect[2] - rect[0], rect[3] - rect[1])
        return any(_rects_overlap(rect, self.wall_rect(c)) for c in self._walls_near(cx, cy, reach))

    # --- simulation ---------------------------------------------------------------------
    def step(self, dt):
        """Advance the world by dt seconds."""
        now = self.time + dt
        proposals = {}
        for robot in self.robots.values():
            self._apply_pending(robot, now)
            self._ramp(robot, dt)
            proposals[robot.name] = self._propose(robot, dt)
        pushes = self._resolve_boxes(proposals)
        for robot in self.robots.values():
            self._move(robot, proposals[robot.name], pushes, dt)
        for box in self.boxes.values():
            # a refused push ends when nobody pushes the box any more; it counts as one of
            # the pushes to refuse only if it lasted (a robot braking a few mm into the box at
            # the end of a move is no push)
            if box.refusing is not None and box.name not in pushes["contacts"].values():
                if now - box.refusing >= REFUSED_PUSH:
                    box.refuse -= 1
                box.refusing = None
        self.time = now

    def _apply_pending(self, robot, now):
        keep = []
        for when, v, w in robot._pending:
            if when <= now + _EPS:
                robot.v_set, robot.w_set = v, w
            else:
                keep.append((when, v, w))
        robot._pending = keep

    @staticmethod
    def _approach(current, target, up, down, dt):
        if abs(target) > abs(current) and target * current >= 0:
            rate = up
        else:
            rate = down
        delta = target - current
        limit = rate * dt
        return target if abs(delta) <= limit else current + math.copysign(limit, delta)

    def _ramp(self, robot, dt):
        m = robot.motion
        v_target = robot.v_set if robot.motors_enabled and not robot.halted else 0.0
        w_target = robot.w_set if robot.motors_enabled and not robot.halted else 0.0
        v_target = max(-m.trans_vel_max, min(m.trans_vel_max, v_target))
        w_target = max(-m.rot_vel_max, min(m.rot_vel_max, w_target))
        trans_decel, rot_decel = ((m.trans_accel_top, m.rot_accel_top) if robot.braking_hard
                                  else (m.trans_decel, m.rot_decel))
        robot.v = self._approach(robot.v, v_target, m.trans_accel, trans_decel, dt)
        robot.w = self._approach(robot.w, w_target, m.rot_accel, rot_decel, dt)

    def _propose(self, robot, dt):
        """Where the robot's wheels would take it (truth), before collisions."""
        keep = 1.0 - self.faults.wheel_slip
        th = robot.th + robot.w * dt * keep
        mid = robot.th + robot.w * dt * keep / 2
        d = robot.v * dt * keep
        return robot.x + d * math.cos(mid), robot.y + d * math.sin(mid), th

    def _resolve_boxes(self, proposals):
        """Which boxes move, and by how much; which robots are blocked by a box."""
        contacts = {}                 # robot -> (box, axis, sign, needed displacement)
        for name, (nx, ny, _) in proposals.items():
            robot = self.robots[name]
            for box in self.boxes.values():
                contact = self._push_contact(robot, nx, ny, box)
                if contact is not None:
                    contacts[name] = (box.name,) + contact
        moves = {}
        blocked = set()
        by_box = {}
        for robot_name, (box_name, axis, sign, needed) in contacts.items():
            by_box.setdefault(box_name, []).append((robot_name, axis, sign, needed))
        for box_name, pushers in by_box.items():
            box = self.boxes[box_name]
            directions = {(a, s) for _, a, s, _ in pushers}
            ok = len(directions) == 1
            axis, sign = next(iter(directions))
            if ok and box.kind == "big":
                cells = {cell_at(self.robots[r].x, self.robots[r].y, self.cell)
                         for r, _, _, _ in pushers}
                ok = len(pushers) >= 2 and len(cells) >= 2
            if ok and box.refuse > 0:
                if box.refusing is None:
                    box.refusing = self.time
                ok = False
            if ok:
                amount = max(n for _, _, _, n in pushers)
                dx, dy = (sign * amount, 0.0) if axis == 0 else (0.0, sign * amount)
                ok = self._box_can_move(box, dx, dy, {r for r, _, _, _ in pushers}, proposals)
            if ok:
                moves[box_name] = (dx, dy)
            else:
                blocked.update(r for r, _, _, _ in pushers)
        for box_name, (dx, dy) in moves.items():
            box = self.boxes[box_name]
            box.x += dx
            box.y += dy
            if box.kind == "big":
                self._note_joint_push(box_name, sorted(r for r, _, _, _ in by_box[box_name]),
                                      dx, dy)
        return {"blocked": blocked, "contacts": {r: c[0] for r, c in contacts.items()}}

    def _note_joint_push(self, box, robots, dx, dy):
        """A big box moved by (dx, dy) under robots. A push begins when new advance commands
        of all its robots move the box (one robot creeping on to correct its stop is the same
        push), and is recorded once the box has gone half a cell (both robots creeping to
        correct their stops is not a push)."""
        times = [self.robots[r].advance_commanded_at for r in robots]
        b = self.boxes[box]
        push = self._pushes.get(box)
        if (push is None or push["robots"] != robots or
                all(a != t for a, t in zip(push["times"], times))):
            push = self._pushes[box] = {"robots": robots, "times": times, "recorded": False,
                                        "from": (b.x - dx, b.y - dy)}
        if not push["recorded"] and math.hypot(b.x - push["from"][0],
                                               b.y - push["from"][1]) >= self.cell / 2:
            push["recorded"] = True
            self.joint_pushes.append({"box": box, "robots": robots, "times": push["times"],
                                      "skew": max(push["times"]) - min(push["times"])
                                      if None not in push["times"] else None})

    def _push_contact(self, robot, nx, ny, box):
        """(axis, sign, needed) if moving the robot to (nx, ny) pushes the box with its front:
        the box lies ahead along the motion's main axis, and the front plate (PUSH_REACH
        ahead of the centre) would pass the box's near face by needed metres."""
        dx, dy = nx - robot.x, ny - robot.y
        if abs(dx) < _EPS and abs(dy) < _EPS:
            return None
        axis = 0 if abs(dx) >= abs(dy) else 1
        sign = 1 if (dx if axis == 0 else dy) > 0 else -1
        along, cross = (nx, ny) if axis == 0 else (ny, nx)
        box_along, box_cross = (box.x, box.y) if axis == 0 else (box.y, box.x)
        half_along, half_cross = (box.half_x, box.half_y) if axis == 0 else (box.half_y,
                                                                                box.half_x)
        if sign * (box_along - along) <= 0 or abs(box_cross - cross) >= half_cross:
            return None                          # not in front of the robot
        needed = sign * (along + sign * PUSH_REACH - (box_along - sign * half_along))
        return (axis, sign, needed) if needed > _EPS else None

    def _box_can_move(self, box, dx, dy, pushers, proposals):
        rect = box.rect(dx, dy)
        if self._rect_hits_wall(rect):
            return False
        for other in self.boxes.values():
            if other is not box and _rects_overlap(rect, other.rect()):
                return False
        for name, robot in self.robots.items():
            if name in pushers:
                continue
            if _disc_hits_rect(robot.x, robot.y, BODY_RADIUS, rect):
                return False
        return True

    def _collides(self, robot, x, y):
        if self._disc_hits_wall(x, y, BODY_RADIUS):
            return True
        if any(math.hypot(x - o.x, y - o.y) < 2 * BODY_RADIUS - _EPS
               for o in self.robots.values() if o is not robot):
            return True
        return any(_disc_hits_rect(x, y, BODY_RADIUS, b.rect()) or
                   self._push_contact(robot, x, y, b) is not None for b in self.boxes.values())

    def _move(self, robot, proposal, pushes, dt):
        nx, ny, nth = proposal
        fraction = 1.0
        translating = abs(robot.v) > _EPS
        if translating and (robot.name in pushes["blocked"] or self._collides(robot, nx, ny)):
            # go as far as there is room, then the wheels stall (the motors keep pushing,
            # so a box that a partner starts to move comes along at once)
            lo, hi = 0.0, 1.0
            for _ in range(12):
                mid = (lo + hi) / 2
                if self._collides(robot, robot.x + mid * (nx - robot.x),
                                  robot.y + mid * (ny - robot.y)):
                    hi = mid
                else:
                    lo = mid
            fraction = lo
            nx, ny = robot.x + lo * (nx - robot.x), robot.y + lo * (ny - robot.y)
        robot.left_stall = robot.right_stall = fraction < 1.0
        step = math.hypot(nx - robot.x, ny - robot.y)
        robot.x, robot.y, robot.th = nx, ny, _wrap(nth)
        robot.travelled += step
        self._integrate_odometry(robot, dt, fraction)
        drain_t, drain_m = self.battery_drain
        robot.battery = max(10.0, robot.battery - drain_t * dt - drain_m * step)

    def _integrate_odometry(self, robot, dt, fraction):
        """The robot's own dead reckoning from its wheel motion (which slip does not reduce;
        fraction is the part of the step the wheels could roll before stalling)."""
        v = robot.v * fraction
        w = robot.w
        f = self.faults
        if f.odom_noise:
            v *= 1.0 + self.rng.gauss(0.0, f.odom_noise)
            w *= 1.0 + self.rng.gauss(0.0, f.odom_noise)
        w += f.odom_drift * abs(v)
        mid = robot.odom_th + w * dt / 2
        robot.odom_x += v * dt * math.cos(mid)
        robot.odom_y += v * dt * math.sin(mid)
        robot.odom_th = _wrap(robot.odom_th + w * dt)

    # --- sensing ------------------------------------------------------------------------
    def sonar_range(self, robot, pose, max_range=5.0, min_range=0.1):
        """One sonar's reading (m): the first echo in its cone from walls, boxes and other
        robots, under the world's sonar model (exact rays by default)."""
        model = self.sonar
        sx, sy, sth = pose
        c, s = math.cos(robot.th), math.sin(robot.th)
        ox, oy = robot.x + c * sx - s * sy, robot.y + s * sx + c * sy
        best = max_range
        for k in range(model.rays):
            offset = (model.half_width * (2.0 * k / (model.rays - 1) - 1.0)
                      if model.rays > 1 else 0.0)
            t, incidence = self._ray(robot, ox, oy, robot.th + sth + offset, max_range)
            if incidence <= model.specular and t < best:
                best = t
        if model.dropout and self.sonar_rng.random() < model.dropout:
            return max_range
        if best < max_range and (model.noise or model.noise_rel):
            best += self.sonar_rng.gauss(0.0, model.noise + model.noise_rel * best)
        return min(max_range, max(min_range, best))

    def _ray(self, robot, ox, oy, angle, max_range):
        """(distance, incidence from the surface normal) of one ray to the nearest wall, box
        or other robot; (max_range, 0) when it hits nothing."""
        dx, dy = math.cos(angle), math.sin(angle)
        best, normal = ray_to_cells(self.is_wall, ox, oy, dx, dy, self.cell, max_range)
        incidence = 0.0 if normal is None else math.acos(min(1.0, abs(dx if normal == 0 else dy)))
        for box in self.boxes.values():
            hit = _ray_rect(ox, oy, dx, dy, box.rect())
            if hit is not None and hit[0] < best:
                best = hit[0]
                incidence = math.acos(min(1.0, abs(dx if hit[1] == 0 else dy)))
        for other in self.robots.values():
            if other is not robot:
                t = _ray_disc(ox, oy, dx, dy, other.x, other.y, BODY_RADIUS)
                if t is not None and t < best:
                    best = t
                    px, py = ox + dx * t, oy + dy * t
                    incidence = math.acos(min(1.0, abs(dx * (px - other.x) + dy * (py - other.y))
                                              / BODY_RADIUS))
        return best, incidence

    # --- state for tests and rviz -------------------------------------------------------
    def box_cells(self):
        """Box name -> the cell(s) its centre(s) lie in."""
        out = {}
        for box in self.boxes.values():
            if box.kind == "stone":
                out[box.name] = (cell_at(box.x, box.y, self.cell),)
            else:
                if box.half_x > box.half_y:
                    ends = ((box.x - self.cell / 2, box.y), (box.x + self.cell / 2, box.y))
                else:
                    ends = ((box.x, box.y + self.cell / 2), (box.x, box.y - self.cell / 2))
                out[box.name] = tuple(sorted(cell_at(x, y, self.cell) for x, y in ends))
        return out

    def robot_cells(self):
        return {n: cell_at(r.x, r.y, self.cell) for n, r in self.robots.items()}


def _wrap(a):
    return math.atan2(math.sin(a), math.cos(a))


def _ray_rect(ox, oy, dx, dy, rect):
    """(distance along the ray, axis of the face it enters: 0 normal to x, 1 to y) to an
    axis-aligned rectangle (slab method), or None."""
    tmin, tmax, axis = 0.0, math.inf, 0
    for k, (o, d, lo, hi) in enumerate(((ox, dx, rect[0], rect[2]), (oy, dy, rect[1], rect[3]))):
        if abs(d) < 1e-12:
            if o < lo or o > hi:
                return None
        else:
            t1, t2 = (lo - o) / d, (hi - o) / d
            if t1 > t2:
                t1, t2 = t2, t1
            if t1 > tmin:
                tmin, axis = t1, k
            tmax = min(tmax, t2)
            if tmin > tmax:
                return None
    return tmin, axis


def _ray_disc(ox, oy, dx, dy, cx, cy, r):
    fx, fy = ox - cx, oy - cy
    b = fx * dx + fy * dy
    c = fx * fx + fy * fy - r * r
    disc = b * b - c
    if disc < 0:
        return None
    t = -b - math.sqrt(disc)
    return t if t >= 0 else None
