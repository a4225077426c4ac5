#!/usr/bin/env python3
"""Benchmark of parallel execution (not a test): mission time on the simulator, the thesis's
one action at a time against the plan's partial order (each action started as soon as the
actions it must follow have finished), for experiments 2 and 3 and the three-robot map.

Three times per run, from Monitoring's results file: MISSIONTIME, from START (every PELEA
node up) to the goals reached, TOTALTIME, from Monitoring's start (the nodes' start-up too) to
the end, and MISSIONBOUND, the executed schedule's physical limit (pelea/bound.py). The ratio
is parallel / sequential, of the means over --runs runs; "x bound" is mission / bound. The
mission time holds the planner's time (SEQUENCE: each planning episode's), which the bound,
the motion's limit, does not: "x bound moving" is (mission - planning) / bound.

"final max" is the worst distance of a box or robot from its cell centre at the end, in the
ground truth, over the runs.

  source env.bash && python bench/parallel.py [--runs 3] [--sim-profile P] [--mode parallel]
      [--move-speed M/S] [--turn-speed RAD/S] [--accel M/S2] [--rot-accel RAD/S2]
      [PROBLEM ...]
"""
import argparse
import os
import statistics

from common import ROOT, run_experiment


def mission(problem, parallel, options):
    """(solved, mission s, total s, low-level moves, bound s, planning s, final error m: the
    worst box's or robot's distance from its cell centre) of one run."""
    s, record, _ = run_experiment(problem, *(["--parallel"] if parallel else []), *options)
    if not record:
        return False, float("nan"), float("nan"), "?", float("nan"), float("nan"), float("nan")
    planning = sum(float(t) for t in (record.get("SEQUENCE") or "").split(";") if t)
    final = max((o["position_error"] for o in s["objects"] if o["position_error"] is not None),
                default=float("nan"))
    return (s["solved"], float(record["MISSIONTIME"] or "nan"),
            float(record["TOTALTIME"] or "nan"), record["LOWLEVELMOVES"],
            float(record.get("MISSIONBOUND") or "nan"), planning, final)


def describe(runs):
    solved = sum(r[0] for r in runs)
    mission, bound = (statistics.mean(r[k] for r in runs) for k in (1, 4))
    return ("mission %5.1f s, total %5.1f s, bound %5.1f s, x%.2f bound, planning %.1f s, "
            "x%.2f bound moving, final max %.1f mm (%d/%d solved, %s moves)"
            % (mission, statistics.mean(r[2] for r in runs), bound,
               statistics.mean(r[1] / r[4] for r in runs),
               statistics.mean(r[5] for r in runs),
               statistics.mean((r[1] - r[5]) / r[4] for r in runs),
               1000 * max(r[6] for r in runs), solved, len(runs),
               "/".join(sorted({r[3] for r in runs}))))


def main():
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("problems", nargs="*", default=[
        os.path.join(ROOT, "domains", p) for p in ("experiment-2.pddl", "experiment-3.pddl",
                                                   "three-robots.pddl")])
    parser.add_argument("--runs", type=int, default=3, help="runs per problem and mode")
    parser.add_argument("--sim-profile", help="the simulator's robot profile (default: ideal)")
    parser.add_argument("--mode", action="append", dest="modes",
                        choices=("sequential", "parallel"),
                        help="only this mode (again for both; default: both)")
    for speed in ("--advance-speed", "--move-speed", "--turn-speed", "--accel", "--rot-accel"):
        parser.add_argument(speed, help="passed to p3dx-experiment")
    args = parser.parse_args()
    args.modes = args.modes or ["sequential", "parallel"]
    speeds = [item for name in ("advance_speed", "move_speed", "turn_speed", "accel",
                                "rot_accel")
              if getattr(args, name) for item in ("--" + name.replace("_", "-"),
                                                  getattr(args, name))]
    options = (["--sim-profile", args.sim_profile] if args.sim_profile else []) + speeds
    print("== mission time on the simulator (%s profile%s): %s (means of %d runs)"
          % (args.sim_profile or "ideal", "".join(" " + o for o in speeds),
             " vs ".join(args.modes), args.runs))
    for problem in args.problems:
        runs = {mode: [mission(problem, mode == "parallel", options) for _ in range(args.runs)]
                for mode in args.modes}
        print("  %s" % os.path.basename(problem)[:-5])
        for mode, done in runs.items():
            print("    %-11s %s" % (mode + ":", describe(done)))
        if len(runs) == 2:
            seq, par = runs["sequential"], runs["parallel"]
            ratio = lambda k: (statistics.mean(r[k] for r in par) /
                               statistics.mean(r[k] for r in seq))
            print("    ratio parallel/sequential: mission %.2f, total %.2f" % (ratio(1),
                                                                              ratio(2)))


if __name__ == "__main__":
    main()
