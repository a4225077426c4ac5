"""Named robot profiles for the simulator: how the simulated P3-DX moves and reports, so that
a behaviour can be shown on more than one robot and nothing is tuned to one simulator.
Pure data; build.py applies a profile to every robot of a world.

  ideal       today's model: ARCOS's FLASH defaults (0.3 m/s^2 both ways, 100 deg/s^2),
              a 50 ms command lag, full heading resolution, motors off after OPEN, exact
              odometry
  maker-p3dx  like the robot maker's simulator's p3dx model, as measured side by side: it
              brakes at 0.6 m/s^2 after a longer command lag, reports its heading in whole
              degrees and starts with its motors on
  maker-sim   maker-p3dx whose CONFIG packet says ARCOS's default 0.3 m/s^2 deceleration
              while it brakes at 0.6, as the maker's simulator (AMRISim/MobileSim) does: a
              robot's CONFIG need not say how it really brakes
  slow-brake  a robot with a worn or soft brake: 0.2 m/s^2 translational deceleration
  p3dx        ideal's dynamics with the odometry and sonar error of a real P3-DX (below)
  harsh       twice p3dx's error levels

The error levels of p3dx. Odometry: Borenstein and Feng's UMBmark (Univ. of Michigan report
UM-MEAM-94-22, 1994, and SPIE 1995) measured systematic dead-reckoning errors of differential
drive robots of this class at a few mm per metre and a fraction of a degree per metre, with
non-systematic slip of about a percent on ordinary floors; the Pioneer 3 Operations Manual
(MobileRobots, 2006) has ARIA calibrate the P3-DX's wheels (TicksMM, DriftFactor, RevCount)
because of errors of that size. So: 1 % wheel slip (the floor keeps less motion than the
encoders count, turns included), 0.005 rad (0.3 deg) of heading drift per metre, 2 % noise
on each increment. Sonar: the P3-DX's SensComp (Polaroid) 600-series transducers have a beam
of about 30 degrees (ranges are the first echo within about +-12 degrees), return nothing
from a wall struck more than about 35 degrees from its normal, resolve about 1 % of the range
(the manual: 15 cm to 5 m), and lose a reading now and then (2 % here).
"""
import math
from dataclasses import dataclass, field
from typing import Dict


@dataclass(frozen=True)
class SimProfile:
    name: str
    description: str
    motion: Dict[str, float] = field(default_factory=dict)   # world.Motion fields
    heading_step: float = 0.0         # rad: the SIP's heading is rounded to this (0: 4096ths)
    motors_start_enabled: bool = False
    odometry: Dict[str, float] = field(default_factory=dict)  # world.Faults' odometry fields,
                                                              # added to any fault given
    sonar: Dict[str, float] = field(default_factory=dict)     # world.SonarModel fields
    config: Dict[str, float] = field(default_factory=dict)    # world.Motion fields that the
                                                              # CONFIG packet reports
                                                              # otherwise than they are


PROFILES = {p.name: p for p in (
    SimProfile("ideal", "ARCOS's FLASH defaults, 50 ms command lag, exact odometry"),
    SimProfile("maker-p3dx", "the maker's simulator's p3dx: 0.6 m/s^2 braking after 0.15 s, "
               "heading in whole degrees, motors on at start",
               motion={"trans_decel": 0.6, "latency": 0.15}, heading_step=math.radians(1.0),
               motors_start_enabled=True),
    SimProfile("maker-sim", "maker-p3dx, its CONFIG saying 0.3 m/s^2 while it brakes at 0.6 "
               "(as the maker's simulator does)",
               motion={"trans_decel": 0.6, "latency": 0.15}, heading_step=math.radians(1.0),
               motors_start_enabled=True, config={"trans_decel": 0.3}),
    SimProfile("slow-brake", "0.2 m/s^2 translational deceleration",
               motion={"trans_decel": 0.2}),
    SimProfile("p3dx", "a real P3-DX's odometry error (1 % slip, 0.3 deg/m drift, 2 % noise) "
               "and sonar (+-12 deg cone, specular misses past 35 deg, 1 cm + 1 % noise, 2 % lost)",
               odometry={"wheel_slip": 0.01, "odom_drift": 0.005, "odom_noise": 0.02},
               sonar={"half_width": math.radians(12), "rays": 7, "specular": math.radians(35),
                      "noise": 0.01, "noise_rel": 0.01, "dropout": 0.02}),
    SimProfile("harsh", "twice p3dx's errors (2 % slip, 0.6 deg/m drift, 4 % noise; sonar "
               "+-15 deg cone, misses past 30 deg, 2 cm + 2 % noise, 4 % lost)",
               odometry={"wheel_slip": 0.02, "odom_drift": 0.01, "odom_noise": 0.04},
               sonar={"half_width": math.radians(15), "rays": 9, "specular": math.radians(30),
                      "noise": 0.02, "noise_rel": 0.02, "dropout": 0.04}),
)}
DEFAULT_PROFILE = "ideal"


def profile(name):
    """The profile of that name; an unknown name is a ValueError that lists the known ones."""
    try:
        return PROFILES[name or DEFAULT_PROFILE]
    except KeyError:
        raise ValueError("unknown simulator profile '%s': choose from %s"
                         % (name, ", ".join(sorted(PROFILES)))) from None
