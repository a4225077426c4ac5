"""Named robot profiles for the simulator: how the simulated P3-DX moves and reports, so that
a behaviour can be shown on more than one robot and nothing is tuned to one simulator.
Pure data; build.py applies a profile to every robot of a world.

  ideal       today's model: ARCOS's FLASH defaults (0.3 m/s^2 both ways, 100 deg/s^2),
              a 50 ms command lag, full heading resolution, motors off after OPEN, exact
              odometry
  maker-p3dx  like the robot maker's simulator's p3dx model, as measured side by side: it
              brakes at 0.6 m/s^2 after a longer command lag, reports its heading in whole
              degrees and starts with its motors on
  slow-brake  a robot with a worn or soft brake: 0.2 m/s^2 translational deceleration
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


PROFILES = {p.name: p for p in (
    SimProfile("ideal", "ARCOS's FLASH defaults, 50 ms command lag, exact odometry"),
    SimProfile("maker-p3dx", "the maker's simulator's p3dx: 0.6 m/s^2 braking after 0.15 s, "
               "heading in whole degrees, motors on at start",
               motion={"trans_decel": 0.6, "latency": 0.15}, heading_step=math.radians(1.0),
               motors_start_enabled=True),
    SimProfile("slow-brake", "0.2 m/s^2 translational deceleration",
               motion={"trans_decel": 0.2}),
)}
DEFAULT_PROFILE = "ideal"


def profile(name):
    """The profile of that name; an unknown name is a ValueError that lists the known ones."""
    try:
        return PROFILES[name or DEFAULT_PROFILE]
    except KeyError:
        raise ValueError("unknown simulator profile '%s': choose from %s"
                         % (name, ", ".join(sorted(PROFILES)))) from None
