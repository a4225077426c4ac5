"""Pioneer 3-DX robot parameters (fact sheet 4.4; P2OS robot_params.cpp, ARIA p3dx.p)."""
import math
from dataclasses import dataclass
from typing import Tuple

from pelea import sonar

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
    # the sonar ring: one table, shared with LowToHigh (pelea.sonar)
    sonar_poses: Tuple[Tuple[float, float, float], ...] = sonar.P3DX_SONAR_POSES
    sonar_max_range: float = sonar.P3DX_SONAR_MAX_RANGE   # m
    sonar_min_range: float = sonar.P3DX_SONAR_MIN_RANGE   # m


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
