"""Run the simulator without ROS: python3 -m p3dx_sokoban.sim --problem FILE [options]."""
import argparse
import signal
import sys

from p3dx_sokoban.sim.build import SimConfig, build
from p3dx_sokoban.sim.profiles import PROFILES
from p3dx_sokoban.sim.server import DEFAULT_PTY_DIR, MALFORMED, SerialFaults
from p3dx_sokoban.sim.world import Faults


def main(argv=None):
    p = argparse.ArgumentParser(prog="python3 -m p3dx_sokoban.sim",
                                description="P3-DX simulator speaking P2OS on ptys / TCP")
    p.add_argument("--problem", required=True, help="Sokoban PDDL problem (the world)")
    p.add_argument("--domain", help="its domain (default: found next to the problem)")
    p.add_argument("--robots", default="", help="comma-separated players (default: all)")
    p.add_argument("--pty-dir", default=DEFAULT_PTY_DIR)
    p.add_argument("--tcp-base-port", type=int, default=0, help="e.g. 8101 (0: no TCP)")
    p.add_argument("--tcp-host", default="127.0.0.1")
    p.add_argument("--motors-enabled", action="store_true", help="start with motors on")
    p.add_argument("--odom-noise", type=float, default=0.0)
    p.add_argument("--odom-drift", type=float, default=0.0)
    p.add_argument("--wheel-slip", type=float, default=0.0)
    p.add_argument("--profile", default="ideal", choices=sorted(PROFILES),
                   help="how the robots move and report (sim/profiles.py)")
    p.add_argument("--serial-corrupt", type=float, default=0.0)
    p.add_argument("--serial-drop", type=float, default=0.0)
    p.add_argument("--malformed", default="", metavar="FAULTS",
                   help="comma-separated protocol-breaking packets, once each: "
                   + "; ".join("%s: %s" % kv for kv in sorted(MALFORMED.items())))
    args = p.parse_args(argv)
    try:        # SerialFaults checks the fault names
        serial_faults = SerialFaults(args.serial_corrupt, args.serial_drop,
                                     malformed=tuple(m for m in args.malformed.split(",") if m))
    except ValueError as e:
        p.error("--malformed: %s" % e)
    config = SimConfig(problem=args.problem, domain=args.domain,
                       robots=[r for r in args.robots.split(",") if r],
                       pty_dir=args.pty_dir, tcp_base_port=args.tcp_base_port,
                       tcp_host=args.tcp_host, motors_start_enabled=args.motors_enabled,
                       profile=args.profile,
                       world_faults=Faults(args.odom_noise, args.odom_drift, args.wheel_slip),
                       serial_faults=serial_faults)
    server = build(config)
    stop = []
    signal.signal(signal.SIGTERM, lambda *_: stop.append(1))
    try:
        server.run(should_stop=lambda: bool(stop))
    except KeyboardInterrupt:
        pass
    finally:
        server.close()
    return 0


if __name__ == "__main__":
    sys.exit(main())
