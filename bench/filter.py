#!/usr/bin/env python3
"""Benchmark of the localiser's filter alone (not a test): the EKF of
p3dx_sokoban.localization on a simulated robot in simulated time (sim/loopback.py: world
physics, ARCOS and the driver's logic, no ROS), on seeded random tours of each problem's map,
the boxes known as landmarks. A few seconds per problem and profile, so filter settings can be
tried before the real runs of bench/localization.py. For each problem and profile it prints
the estimate's error against the truth after each move at rest (position and heading, mean
and max over the seeds' tours), how far the robot itself ended from its cell centre at most,
and where the worst heading came from (seed, move).

  source env.bash && python bench/filter.py [--profiles ideal,p3dx,harsh] [--seeds 10]
      [--moves 40] [--set rot_noise=0.02 ...] [PROBLEM ...]
"""
import argparse
import dataclasses
import math
import os
import statistics
import time

from common import ROOT

from pelea.pddl.reader import load_problem_and_domain
from pelea.sokoban import SokobanGrid
from p3dx_sokoban.localization import LocalizerSettings
from p3dx_sokoban.sim.loopback import random_tour


def settings_from(assignments):
    """LocalizerSettings with NAME=VALUE overrides (numbers)."""
    defaults = LocalizerSettings()
    numbers = {f.name: type(getattr(defaults, f.name)) for f in dataclasses.fields(defaults)
               if type(getattr(defaults, f.name)) in (int, float)}
    values = {}
    for item in assignments:
        name, _, value = item.partition("=")
        try:
            values[name] = numbers[name](value)
        except (KeyError, ValueError):
            raise SystemExit("--set %s: not NAME=VALUE of a numeric LocalizerSettings field "
                             "(%s)" % (item, ", ".join(sorted(numbers)))) from None
    return LocalizerSettings(**values)


def one_problem(path, profile, seeds, moves, settings):
    _, domain, world = load_problem_and_domain(path)
    grid = SokobanGrid.from_problem(world, domain)
    rows = []
    worst = (0.0, None, None)
    for seed in seeds:
        _, tour = random_tour(grid, seed, profile, moves, boxes_known=True,
                              filter_settings=settings)
        for move, (_, _, heading) in enumerate(tour):
            if heading > worst[0]:
                worst = (heading, seed, move)
        rows += tour
    position = [p for _, p, _ in rows]
    heading = [math.degrees(h) for _, _, h in rows]
    return ("position mean %4.1f max %5.1f mm, heading mean %.2f max %5.2f deg (seed %d, move "
            "%d), robot off its cell centre max %5.1f mm"
            % (1000 * statistics.mean(position), 1000 * max(position), statistics.mean(heading),
               max(heading), worst[1], worst[2], 1000 * max(t for t, _, _ in rows)))


def main():
    parser = argparse.ArgumentParser(description=__doc__,
                                     formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("problems", nargs="*", default=[
        os.path.join(ROOT, "domains", p) for p in ("experiment-1.pddl", "experiment-2.pddl",
                                                    "experiment-3.pddl", "three-robots.pddl")])
    parser.add_argument("--profiles", default="ideal,p3dx,harsh")
    parser.add_argument("--seeds", type=int, default=10)
    parser.add_argument("--moves", type=int, default=40, help="moves per tour")
    parser.add_argument("--set", action="append", default=[], metavar="NAME=VALUE",
                        help="a LocalizerSettings field (localization.py), e.g. rot_noise=0.02")
    args = parser.parse_args()
    settings = settings_from(args.set)
    print("== filter benchmark: %d seeded tours of %d moves per problem and profile%s"
          % (args.seeds, args.moves, "; " + ", ".join(args.set) if args.set else ""))
    for path in args.problems:
        print("  %s" % os.path.basename(path))
        for profile in args.profiles.split(","):
            start = time.monotonic()
            text = one_problem(path, profile, range(1, args.seeds + 1), args.moves, settings)
            print("    %-6s %s  [%.0f s]" % (profile, text, time.monotonic() - start), flush=True)


if __name__ == "__main__":
    main()
