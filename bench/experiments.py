#!/usr/bin/env python3
"""Benchmark of the thesis's experiments end to end on the simulator (not a test): for each,
mission time, number of low-level moves, and the final position error of every box and robot
against its cell centre (from the simulator's ground truth).

  source env.bash && python bench/experiments.py [--planner lama-first] [PROBLEM ...]
"""
import argparse
import os

from common import ROOT, run_experiment


def main():
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("problems", nargs="*", default=[
        os.path.join(ROOT, "domains", "experiment-%d.pddl" % i) for i in (1, 2, 3)])
    parser.add_argument("--planner", default="lama-first")
    args = parser.parse_args()
    rows = []
    for problem in args.problems:
        s, record, code = run_experiment(problem, "--planner", args.planner)
        if s is None:
            print("  %s: p3dx-experiment wrote no summary (exit %d)" % (problem, code))
            continue
        field = lambda k: record.get(k, "?")
        rows.append((s, field("TOTALTIME"), field("LOWLEVELMOVES"), field("EXECUTEDACTIONS"),
                     field("PUSHES"), field("REPLANING"), code))
    print("== experiments on the simulator (planner %s)" % args.planner)
    for s, mission, moves, actions, pushes, replans, code in rows:
        print("  %s: %s; mission %.1f s (PELEA's run; the whole command %.1f s); %s actions, "
              "%s pushes, %s low-level moves, %s replans" % (
                  s["problem"], "solved" if s["solved"] else "NOT SOLVED (%s)" % s["reason"],
                  float(mission), s["wall_seconds"], actions, pushes, moves, replans))
        for o in s["objects"]:
            print("      %-5s %-10s %-18s %s" % (o["kind"], o["name"], "+".join(
                "pos-%d-%d" % tuple(c) for c in o["cells"]),
                "%.1f mm from its cell centre" % (1000 * o["position_error"])
                if o["position_error"] is not None else ""))


if __name__ == "__main__":
    main()
