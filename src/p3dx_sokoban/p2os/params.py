"""Pioneer 3-DX robot parameters (fact sheet 4.4; P2OS robot_params.cpp, ARIA p3dx.p)."""
import math
from dataclasses import dataclass
from typing import Tuple

ANGLE_CONV = 2 * math.pi / 4096      # rad per THPOS unit


@dataclass(frozen=True)
class RobotParams:
    robot_class: str
    subclass: str
    dist_conv: float          # mm per XPOS/YPOS unit
    vel_conv: float = 1.0     # mm/s per wheel-velocity unit
    range_conv: float = 1.0   # mm per sonar unit
    diff_conv: float = 0.0056 # rad/s per mm/s of wheel-speed difference
    vel2_divisor: int = 20    # mm/s per VEL2 unit
    max_velocity: float = 2.2     # m/s (absolute)
    max_rot_velocity: float = math.radians(500)
    radius: float = 0.25      # m
    width: float = 0.425      # m
    length: float = 0.511     # m
    length_front: float = 0.210   # m, from the centre of rotation to the front bumper
    # Sonar poses (x forward m, y left m, heading rad), ARIA/MobileSim values: front ring 0-7
    # from the left side clockwise to the right, rear ring 8-15 from right-rear to left-rear.
    sonar_poses: Tuple[Tuple[float, float, float], ...] = tuple(
        (x / 1000.0, y / 1000.0, math.radians(th)) for x, y, th in (
            (69, 136, 90), (114, 119, 50), (148, 78, 30), (166, 27, 10),
            (166, -27, -10), (148, -78, -30), (114, -119, -50), (69, -136, -90),
            (-157, -136, -90), (-203, -119, -130), (-237, -78, -150), (-255, -27, -170),
            (-255, 27, 170), (-237, 78, 150), (-203, 119, 130), (-157, 136, 90)))
    sonar_max_range: float = 5.0   # m
    sonar_min_range: float = 0.1   # m


P3DX = RobotParams("Pioneer", "p3dx", dist_conv=0.485)
P3DX_SH = RobotParams("Pioneer", "p3dx-sh", dist_conv=1.0)
KNOWN_ROBOTS = (P3DX, P3DX_SH)


def lookup(robot_class, subclass):
    """Parameters for a SYNC2 class/subclass (case-insensitive), or None if unknown.
    (p2os silently falls back to AmigoBot factors, which scales odometry wrongly.)"""
    for p in KNOWN_ROBOTS:
        if p.robot_class.lower() == robot_class.lower() and p.subclass.lower() == subclass.lower():
            return p
    return None
