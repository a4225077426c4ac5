"""The Pioneer 3-DX sonar ring and what its echoes say about the grid, pure.

The ring's geometry is here, on the planning side, because LowToHigh needs it to place each
echo on the map; the driver and the simulator (p3dx_sokoban.p2os.params) use this same table.

An echo at range r of sonar i puts a reflector at r along that sonar's axis. The cell just
beyond the echo point holds what reflected it (a wall, a box, a robot or something the map
does not know); the cells the ray crossed before it are empty.
"""
import math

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
BEYOND = 0.02           # m past the echo point: inside the reflector
CORNER = 0.08           # m: echoes this close to a cell corner are not placed
SAMPLE = 0.05           # m between the points checked along a ray for the cells it crossed


def echoes(x, y, yaw, ranges, cell=0.5, poses=P3DX_SONAR_POSES, trusted=TRUSTED_RANGE):
    """For each usable reading, (cell of the reflector, cells the ray crossed empty), from the
    robot's pose (x, y, yaw) in the map frame and its sonar ranges (m, in sonar order)."""
    out = []
    c, s = math.cos(yaw), math.sin(yaw)
    for (sx, sy, sth), r in zip(poses, ranges):
        if not (P3DX_SONAR_MIN_RANGE < r <= trusted):
            continue            # nothing within range, or too close to place (min range)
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
        out.append((hit, crossed))
    return out


def _near_corner(x, y, cell):
    """Whether (x, y) is within CORNER of a corner of the grid's cells (borders at half
    cells, since cell centres are at multiples of the cell size)."""
    off = lambda v: abs((v / cell + 0.5) - round(v / cell + 0.5)) * cell
    return math.hypot(off(x), off(y)) < CORNER
