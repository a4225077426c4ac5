#!/usr/bin/env python3
"""Benchmark of parallel execution (not a test): mission time on the simulator, the thesis's
one action at a time against the plan's partial order in parallel steps, for experiments 2
and 3 and the three-robot map.

  source env.bash && python bench/parallel.py [PROBLEM ...]
"""
import argparse
import json
import os
import subprocess
import tempfile

from lxml import etree

from common import ROOT


def mission(problem, parallel):
    summary = os.path.join(tempfile.mkdtemp(prefix="bench-par-"), "summary.json")
    run = subprocess.run(["p3dx-experiment", problem, "--summary", summary]
                         + (["--parallel"] if parallel else []), stdout=subprocess.PIPE,
                         stderr=subprocess.STDOUT, text=True)
    if not os.path.exists(summary):
        return False, float("nan"), "? (%s)" % run.stdout.strip().splitlines()[-1:]
    with open(summary) as f:
        s = json.load(f)
    if not s["results"]:
        return False, float("nan"), "? (%s)" % s["reason"]
    record = etree.parse(s["results"][0]).getroot().find("EXPERIMENT")
    return s["solved"], float(record.find("TOTALTIME").text), record.find("LOWLEVELMOVES").text


def main():
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("problems", nargs="*", default=[
        os.path.join(ROOT, "domains", p) for p in ("experiment-2.pddl", "experiment-3.pddl",
                                                   "three-robots.pddl")])
    args = parser.parse_args()
    print("== mission time on the simulator: sequential vs parallel")
    for problem in args.problems:
        seq = mission(problem, False)
        par = mission(problem, True)
        print("  %-14s sequential %6.1f s (%s, %s moves)  parallel %6.1f s (%s, %s moves)  "
              "ratio %.2f" % (os.path.basename(problem)[:-5], seq[1], "solved" if seq[0] else
                              "NOT SOLVED", seq[2], par[1], "solved" if par[0] else
                              "NOT SOLVED", par[2], par[1] / seq[1]))


if __name__ == "__main__":
    main()
