"""The Pioneer 3-DX sonar ring and what its echoes say about the grid, pure.

The ring's geometry is here, on the planning side, because LowToHigh needs it to place each
echo on the map; the driver and the simulator (p3dx_sokoban.p2os.params) use this same table.

An echo at range r of sonar i puts a reflector at r along that sonar's axis. The cell just
beyond the echo point holds what reflected it (a wall, a box, a robot or something the map
does not know); the cells the ray crossed before it are empty. A real sonar hears the first
echo anywhere in its cone, so an echo that something known (a wall, a box, a robot) could
have returned from within the cone places nothing: only echoes shorter than everything known
in the cone are reflectors of their own.
"""
import math
from dataclasses import dataclass

from .sokoban import cell_at

# (x forward m, y left m, heading rad) in the robot frame, ARIA/MobileSim values: the front
# ring 0-7 from the left side clockwise to the right, the rear ring 8-15 from right-rear to
# left-rear.
P3DX_SONAR_POSES = tuple(
    (x / 1000.0, y / 1000.0, math.radians(th)) for x, y, th in (
        (69, 136, 90), (114, 119, 50), (148, 78, 30), (166, 27, 10),
        (166, -27, -10), (148, -78, -30), (114, -119, -50), (69, -136, -90),
        (-157, -136, -90), (-203, -119, -130), (-237, -78, -150), (-255, -27, -170),
        (-255, 27, 170), (-237, 78, 150), (-203, 119, 130), (-157, 136, 90)))
P3DX_SONAR_MAX_RANGE = 5.0      # m
P3DX_SONAR_MIN_RANGE = 0.1      # m

TRUSTED_RANGE = 2.0     # m: farther echoes are not used (a real sonar's cone grows with range)
EXPLAIN_HALF_WIDTH = math.radians(15)   # a cone at least as wide as a real transducer's
EXPLAIN_INCIDENCE = math.radians(60)    # surfaces struck this obliquely may still echo
EXPLAIN_CORNER = 0.05   # m: a ray this near a corner may have struck either face (the pose's
                        # error moves it across): the face that echoes counts
EXPLAIN_MARGIN = 0.05   # m, and EXPLAIN_MARGIN_REL of the range: an echo this much shorter
EXPLAIN_MARGIN_REL = 0.05   # than the known things is still theirs (noise, the pose's error)
BEYOND = 0.02           # m past the echo point: inside the reflector
CORNER = 0.08           # m: echoes this close to a cell corner are not placed
SAMPLE = 0.05           # m between the points checked along a ray for the cells it crossed


def echoes(x, y, yaw, ranges, cell=0.5, poses=P3DX_SONAR_POSES, trusted=TRUSTED_RANGE,
           known=None, things=None):
    """For each usable reading, (cell of the reflector, cells the ray crossed empty, sonar
    index, range), from the robot's pose (x, y, yaw) in the map frame and its sonar ranges
    (m, in sonar order).
    known(cell) -> whether something is known to be in that cell: a reading that what is known
    explains gives None for the reflector (the crossed cells are still empty); things(cell)
    -> True for the known cells that hold a box or a robot (see explained)."""
    out = []
    c, s = math.cos(yaw), math.sin(yaw)
    for index, ((sx, sy, sth), r) in enumerate(zip(poses, ranges)):
        if not (P3DX_SONAR_MIN_RANGE < r <= trusted):
            continue            # nothing within range, or too close to place (min range)
        is_known = known is not None and explained(known, x, y, yaw, (sx, sy, sth), r, cell,
                                                   things)
        ox, oy = x + c * sx - s * sy, y + s * sx + c * sy
        dx, dy = math.cos(yaw + sth), math.sin(yaw + sth)
        px, py = ox + dx * r, oy + dy * r
        if _near_corner(px, py, cell):
            continue            # which of the cells meeting there echoed is not known
        hit = cell_at(px + dx * BEYOND, py + dy * BEYOND, cell)
        crossed = set()
        t = 0.0
        while t < r - BEYOND:
            crossed.add(cell_at(ox + dx * t, oy + dy * t, cell))
            t += SAMPLE
        crossed.discard(hit)
        out.append((None if is_known else hit, crossed, index, r))
    return out


def explained(known, x, y, yaw, pose, r, cell=0.5, things=None):
    """Whether what is known (known(cell) -> True) could have returned the reading r of the
    sonar at pose (robot frame) of a robot at (x, y, yaw) in the map frame: its first echo
    within a real transducer's cone is not farther than r (with a margin for noise and the
    pose's error). things(cell) -> True for the known cells that hold a box or a robot: they
    are smaller than their cells, so a ray that grazes one (no echo) passes it by."""
    echo = first_echo(known, x, y, yaw, pose, cell, EXPLAIN_HALF_WIDTH, 9, EXPLAIN_INCIDENCE,
                      r + 1.0, corner=EXPLAIN_CORNER, things=things)
    return echo is not None and r >= echo.range - EXPLAIN_MARGIN - EXPLAIN_MARGIN_REL * r


def _corner_face(blocked, x, y, dx, dy, axis, cell, distance):
    """Whether a ray along (dx, dy) that struck a face of a blocked cell at (x, y) (axis 0: a
    face normal to x, 1: to y) did so within distance of a corner of that cell where the
    cell's other face is open to the ray (the cell beyond that face is free, and the ray
    comes from its side)."""
    # the coordinate along the face, in grid units of the cell's frame (columns along +x,
    # rows along -y) and the ray's direction along it
    along, d_along = (-y / cell, -dy) if axis == 0 else (x / cell, dx)
    nearest = math.floor(along + 0.5)                       # the nearest cell centre
    boundary = nearest + 0.5 if along > nearest else nearest - 0.5
    if abs(boundary - along) * cell >= distance:
        return False
    # the struck cell: just past the hit point along the ray
    hit = cell_at(x + dx * 1e-6, y + dy * 1e-6, cell)
    centre = hit[1] - 1 if axis == 0 else hit[0] - 1        # the cell's centre, grid units
    side = 1 if boundary > centre else -1                   # the other face's normal
    if d_along * side >= 0:
        return False                                        # the ray comes from behind it
    beyond = (hit[0], hit[1] + side) if axis == 0 else (hit[0] + side, hit[1])
    return not blocked(beyond)


def _near_corner(x, y, cell):
    """Whether (x, y) is within CORNER of a corner of the grid's cells (borders at half
    cells, since cell centres are at multiples of the cell size)."""
    off = lambda v: abs((v / cell + 0.5) - round(v / cell + 0.5)) * cell
    return math.hypot(off(x), off(y)) < CORNER


# --- ray casting on the grid (shared by the simulator, the localiser and LowToHigh) ---------

def ray_to_cells(blocked, ox, oy, dx, dy, cell=0.5, max_range=P3DX_SONAR_MAX_RANGE):
    """(distance, axis) from (ox, oy) along the unit direction (dx, dy) of the map frame to the
    first cell c for which blocked(c) is true (a grid walk, cell by cell); axis is 0 when the
    ray enters that cell through a face normal to x, 1 through one normal to y. Nothing within
    max_range: (max_range, None). A ray that starts inside a blocked cell hits it at 0."""
    u, w = ox / cell + 0.5, -oy / cell + 0.5        # grid units: column index, row index
    du, dw = dx / cell, -dy / cell
    i, j = int(math.floor(u)), int(math.floor(w))
    if blocked((i + 1, j + 1)):
        return 0.0, None
    step_i = 1 if du > 0 else -1
    step_j = 1 if dw > 0 else -1
    # distance (m) along the ray to the next column border and the next row border
    next_u = ((i + 1 - u) if du > 0 else (u - i)) / abs(du) if du else math.inf
    next_w = ((j + 1 - w) if dw > 0 else (w - j)) / abs(dw) if dw else math.inf
    delta_u = 1.0 / abs(du) if du else math.inf
    delta_w = 1.0 / abs(dw) if dw else math.inf
    while True:
        if next_u <= next_w:
            t, axis = next_u, 0
            i += step_i
            next_u += delta_u
        else:
            t, axis = next_w, 1
            j += step_j
            next_w += delta_w
        if t > max_range:
            return max_range, None
        if blocked((i + 1, j + 1)):
            return t, axis


@dataclass(frozen=True)
class Echo:
    """The first echo in a sonar's cone: its range (m), the axis of the face that returned it
    (0: normal to x, 1: to y), and the direction (rad, map frame) of the ray that found it;
    normal=True when that ray is the face's normal (the cone holds the perpendicular);
    thing=True when that face is a thing's (first_echo's things), not a wall's."""
    range: float
    axis: int
    angle: float
    normal: bool
    thing: bool = False


def first_echo(blocked, x, y, yaw, pose, cell=0.5, half_width=math.radians(10), rays=5,
               incidence_max=math.radians(25), max_range=P3DX_SONAR_MAX_RANGE, corner=0.0,
               things=None, inset=0.0, graze=True):
    """What a sonar at pose (x, y, heading in the robot frame) of a robot at (x, y, yaw) in
    the map frame should hear from the grid's blocked cells: the nearest echo among rays
    across its cone (and the faces' normals, where the cone holds them) from a face hit within
    incidence_max of its normal; None if no such echo within max_range (a specular miss).
    corner (m): a ray that strikes a face this near its corner echoes as from the other face
    there too, when that one is within incidence_max (where the pose is uncertain by that
    much, which face a ray meets first is not known). things(cell) -> True for blocked cells
    whose contents are smaller than the cell (boxes, robots): a ray that grazes one passes on
    to what lies beyond (graze=False: it does not; whether it grazed or struck is not known),
    and one that strikes one echoes from its face, inset (m) inside the cell's."""
    sx, sy, sth = pose
    c, s = math.cos(yaw), math.sin(yaw)
    ox, oy = x + c * sx - s * sy, y + s * sx + c * sy
    axis_angle = yaw + sth
    candidates = [(axis_angle + half_width * (2.0 * k / (rays - 1) - 1.0) if rays > 1
                   else axis_angle, False) for k in range(rays)]
    for normal in (0.0, math.pi / 2, math.pi, -math.pi / 2):
        if abs(math.atan2(math.sin(normal - axis_angle), math.cos(normal - axis_angle))) \
                < half_width:
            candidates.append((normal, True))
    best = None
    for angle, is_normal in candidates:
        dx, dy = math.cos(angle), math.sin(angle)
        passed = set()                  # the things this ray grazed and went past
        while True:
            t, axis = ray_to_cells(lambda c: c not in passed and blocked(c), ox, oy, dx, dy,
                                   cell, max_range)
            if axis is None:
                break
            incidence = math.acos(min(1.0, abs(dx if axis == 0 else dy)))
            if incidence > incidence_max and corner > 0 and _corner_face(
                    blocked, ox + dx * t, oy + dy * t, dx, dy, axis, cell, corner):
                axis, incidence = 1 - axis, math.acos(min(1.0, abs(dy if axis == 0 else dx)))
            hit = cell_at(ox + dx * (t + 1e-6), oy + dy * (t + 1e-6), cell)
            # past a grazed thing, the face it shares with the next cell of the same box (or
            # a box beside it) is hidden: the ray goes on along them
            hidden = any(abs(hit[0] - c[0]) + abs(hit[1] - c[1]) == 1 for c in passed)
            if things is None or not things(hit) or not graze or len(passed) >= 4 or not (
                    incidence > incidence_max or hidden):
                break
            passed.add(hit)
        if axis is None or incidence > incidence_max:
            continue
        thing = things is not None and things(hit)
        if thing and inset:
            t += inset / max(abs(dx if axis == 0 else dy), 1e-6)
        # the perpendicular must land on the face the axis is normal to
        if is_normal and (axis != (0 if abs(dx) > 0.5 else 1)):
            continue
        if best is None or t < best.range:
            best = Echo(t, axis, angle, is_normal, thing)
    return best
