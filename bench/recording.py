#!/usr/bin/env python3
"""Benchmark of what recording costs (not a test): p3dx-experiment runs of one problem, in
turn with and without --record, and the CPU time of each whole run (every process of it:
p3dx-experiment's children, the simulator, the robot stacks, PELEA, and rosbag record when
recording), from the kernel's accounting of reaped children. Prints the CPU seconds per run
(mean), mission times, the bag's size, recording's share, and the recorder's own CPU (exact:
p3dx-experiment's summary has the kernel's figure for that process).

  source env.bash && python bench/recording.py [--runs 3] [--parallel] [PROBLEM]
"""
import argparse
import os
import statistics

from common import ROOT, children_cpu, run_experiment


def main():
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("problem", nargs="?",
                        default=os.path.join(ROOT, "domains", "experiment-2.pddl"))
    parser.add_argument("--runs", type=int, default=3, help="runs of each kind")
    parser.add_argument("--parallel", action="store_true")
    args = parser.parse_args()
    options = ["--parallel"] if args.parallel else []
    figures = {True: [], False: []}
    for _ in range(args.runs):
        for record in (False, True):
            before = children_cpu()
            summary, results, code = run_experiment(args.problem, *options, record=record)
            cpu = children_cpu() - before
            bag = summary.get("bag") if summary else None
            figures[record].append({
                "cpu": cpu, "solved": bool(summary and summary["solved"]),
                "mission": float(results.get("MISSIONTIME") or "nan"),
                "wall": summary["wall_seconds"] if summary else float("nan"),
                "recorder": (summary or {}).get("recorder_cpu_seconds") or 0.0,
                "bag_mb": os.path.getsize(bag) / 1e6 if bag and os.path.exists(bag) else 0.0})
    print("== %s, %s, %d runs each (CPU: every process of the run, user + system)"
          % (os.path.basename(args.problem), "parallel" if args.parallel else "sequential",
             args.runs))
    print("%-16s %7s %12s %12s %12s %9s" % ("", "solved", "CPU s/run", "mission s", "wall s",
                                           "bag MB"))
    for record, name in ((False, "not recorded"), (True, "--record")):
        rows = figures[record]
        print("%-16s %4d/%-2d %12.1f %12.1f %12.1f %9.1f" % (
            name, sum(r["solved"] for r in rows), len(rows),
            statistics.mean(r["cpu"] for r in rows), statistics.mean(r["mission"] for r in rows),
            statistics.mean(r["wall"] for r in rows), statistics.mean(r["bag_mb"] for r in rows)))
    plain = statistics.mean(r["cpu"] for r in figures[False])
    recorded = statistics.mean(r["cpu"] for r in figures[True])
    # per second of run: a recorded run that happens to last longer is not charged for it
    per_second = {k: statistics.mean(r["cpu"] / r["wall"] for r in v) for k, v in figures.items()}
    spread = statistics.stdev(r["cpu"] for r in figures[False]) if args.runs > 1 else 0.0
    print("recording adds %.1f %% CPU per run (%.1f %% per second of run); runs not recorded "
          "vary by %.1f s (stdev)" % (100 * (recorded - plain) / plain,
                                      100 * (per_second[True] - per_second[False])
                                      / per_second[False], spread))
    # the recorder's own CPU is exact (the kernel's figure for that one process); the rest of
    # the difference, the publishers' extra connection to it, is within the runs' spread
    own = statistics.mean(r["recorder"] for r in figures[True])
    print("the recorder itself: %.2f s CPU per run, %.1f %% of a run not recorded"
          % (own, 100 * own / plain))


if __name__ == "__main__":
    main()
