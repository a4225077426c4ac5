#!/usr/bin/env python3
"""Benchmark of joint pushes (not a test): how far apart the two robots pushing a big box
start, measured by the simulator as the arrival times of their advance commands
(/sim/joint_pushes), for experiment 2 on one host and with robot 2 on a second host (two
network namespaces; needs root).

  source env.bash && python bench/skew.py [--runs 3]
"""
import argparse
import os
import statistics
import tempfile

from common import ROOT, run_experiment
from p3dx_sokoban.two_hosts import Host, namespaces, run_two_robots

PROBLEM = os.path.join(ROOT, "domains", "experiment-2.pddl")
DOMAIN = os.path.join(ROOT, "domains", "sokoban-twoplayer.pddl")


def one_host(parallel):
    s, _, _ = run_experiment(PROBLEM, *(["--parallel"] if parallel else []))
    if s is None:
        return False, []
    return s["solved"], [p["start_skew"] for p in s.get("joint_pushes", [])]


def two_hosts(parallel):
    folder = tempfile.mkdtemp(prefix="bench-skew-2h-")
    with namespaces() as (ns_a, ns_b):
        a, b = Host(ns_a, folder), Host(ns_b, folder)
        try:
            run = run_two_robots(a, b, PROBLEM, DOMAIN, folder, parallel=parallel)
        finally:
            b.stop()
            a.stop()
    return run["main"].returncode == 0, run["joint_pushes"]


def report(label, runs):
    skews = [1000 * s for _, got in runs for s in got]
    solved = sum(ok for ok, _ in runs)
    if not skews:
        print("  %-34s no joint push recorded (%d of %d runs solved)" % (label, solved,
                                                                         len(runs)))
        return
    print("  %-34s %2d pushes in %d runs (%d solved): mean %5.1f ms, median %5.1f ms, "
          "max %5.1f ms" % (label, len(skews), len(runs), solved, statistics.mean(skews),
                            statistics.median(skews), max(skews)))


def main():
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--runs", type=int, default=3, help="runs per setup")
    args = parser.parse_args()
    print("== joint-push start skew, experiment 2 (2 joint pushes per run)")
    for parallel in (False, True):
        mode = "parallel" if parallel else "sequential"
        report("one host, %s" % mode, [one_host(parallel) for _ in range(args.runs)])
        report("two hosts, %s" % mode, [two_hosts(parallel) for _ in range(args.runs)])


if __name__ == "__main__":
    main()
