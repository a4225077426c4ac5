"""Build a whole simulation (world, ARCOS robots, ports) from a Sokoban PDDL problem, so one
file drives both planning and simulation."""
import dataclasses
import os
from dataclasses import dataclass, field
from typing import List, Optional

from pelea.pddl.reader import load_problem_and_domain
from pelea.sokoban import SokobanGrid, parse_location
from p3dx_sokoban.names import pddl_name, ros_name
from p3dx_sokoban.sim.arcos import ArcosRobot
from p3dx_sokoban.sim.profiles import DEFAULT_PROFILE, profile as find_profile
from p3dx_sokoban.sim.server import DEFAULT_PTY_DIR, RobotPort, SerialFaults, SimServer
from p3dx_sokoban.sim.world import Faults, Motion, SonarModel, World


@dataclass
class SimConfig:
    problem: str
    domain: Optional[str] = None
    robots: List[str] = field(default_factory=list)        # PDDL or ROS names; [] = all
    pty_dir: str = DEFAULT_PTY_DIR
    tcp_base_port: int = 0                                  # 0: no TCP; 8101: MobileSim's
    tcp_host: str = "127.0.0.1"
    motors_start_enabled: bool = False                     # a real P3-DX starts disabled
    watchdog: float = 2.0
    battery: float = 13.0
    battery_drain: tuple = (1e-4, 0.002)                   # V/s, V/m
    world_faults: Faults = field(default_factory=Faults)
    serial_faults: SerialFaults = field(default_factory=SerialFaults)
    extra_walls: List[str] = field(default_factory=list)   # pos-C-R cells not in the problem
    profile: str = DEFAULT_PROFILE                          # sim/profiles.py


def load_grid(problem, domain=None):
    _, domain_model, problem_model = load_problem_and_domain(problem, domain)
    return SokobanGrid.from_problem(problem_model, domain_model)


def make_world(grid, robot_profile, names=None, faults=None, **world_args):
    """The world of a grid under a profile (sim/profiles.py): the profile's odometry error
    added to the faults given, its sonar model and every robot's motion limits."""
    faults = faults or Faults()
    faults = dataclasses.replace(faults, **{k: getattr(faults, k) + v
                                            for k, v in robot_profile.odometry.items()})
    world = World(grid, robots=names, faults=faults, sonar=SonarModel(**robot_profile.sonar),
                  **world_args)
    for robot in world.robots.values():
        robot.motion = Motion(**robot_profile.motion)
    return world


def build(config: SimConfig, log=print):
    robot_profile = find_profile(config.profile)
    grid = load_grid(config.problem, config.domain)
    names = [pddl_name(r) for r in config.robots] or [n for n, _ in grid.players]
    world = make_world(grid, robot_profile, names, config.world_faults, battery=config.battery,
                       battery_drain=config.battery_drain,
                       extra_walls=[parse_location(c) for c in config.extra_walls])
    robots, ports = {}, {}
    for i, name in enumerate(names):
        ros = ros_name(name)
        robots[name] = ArcosRobot(world.robots[name], world, name=ros, watchdog=config.watchdog,
                                  motors_start_enabled=(config.motors_start_enabled
                                                        or robot_profile.motors_start_enabled),
                                  log=log, malformed=config.serial_faults.malformed,
                                  heading_step=robot_profile.heading_step,
                                  config_reports=robot_profile.config)
        tcp = config.tcp_base_port + i if config.tcp_base_port else None
        ports[name] = RobotPort(os.path.join(config.pty_dir, ros), tcp, config.tcp_host)
        log("robot %s: serial %s -> %s%s" % (name, ports[name].link_path, ports[name].slave_path,
                                             ", tcp %s:%d" % (config.tcp_host, tcp) if tcp else ""))
    log("robot profile %s: %s" % (robot_profile.name, robot_profile.description))
    return SimServer(world, robots, ports, serial_faults=config.serial_faults, log=log)


# --- the simulator's list parameters (sim/ros_node.py), pure -----------------------------

def param_list(value):
    """A list parameter: "a,b c" or a list -> [a, b, c]."""
    if isinstance(value, str):
        return [v.strip() for v in value.replace(" ", ",").split(",") if v.strip()]
    return list(value or [])


def box_offsets(text):
    """'stone-01:0.05:0,big-01:0:-0.03' -> {box: (dx, dy)} (m); a malformed entry is a
    ValueError that names it."""
    out = {}
    for entry in param_list(text):
        parts = entry.split(":")
        try:
            name, dx, dy = parts[0], float(parts[1]), float(parts[2])
            if len(parts) != 3:
                raise ValueError
        except (ValueError, IndexError):
            raise ValueError("~box_offsets: '%s' is not BOX:DX:DY (metres), e.g. "
                             "stone-01:0.05:0" % entry) from None
        out[name] = (dx, dy)
    return out


def stuck_boxes(text):
    """'stone-01,big-01:3' -> {box: pushes it refuses} (1 unless :COUNT is given)."""
    out = {}
    for entry in param_list(text):
        name, _, count = entry.partition(":")
        try:
            out[name] = int(count) if count else 1
        except ValueError:
            raise ValueError("~stuck_boxes: '%s' is not BOX or BOX:COUNT, e.g. stone-01:3"
                             % entry) from None
    return out
