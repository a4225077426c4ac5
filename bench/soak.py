#!/usr/bin/env python3
"""Soak benchmark (not a test): generated maps over 1-4 robots, stones and big boxes (and
one 6-robot map), each run end to end by p3dx-experiment in both modes and judged in the
simulator's ground truth. One map in four runs on the `p3dx` simulator profile (a real
P3-DX's odometry and sonar error; each time another robot count), the rest on `ideal`. Prints the success rate per robot
count and mode, mission times, replans, the CPU of a whole run (every process of it), how
late the robots' reports reached Monitoring after their moves ended (the worst run's latest,
and the median run's), and each failure with its class and work folder.

  source env.bash && python bench/soak.py [--maps 40] [--seed 1] [--modes sequential parallel]
      [--no-six] [--out DIR] [--no-record] [--profile ideal|p3dx]

The maps (pelea-pddl generate, reproducible from --seed) are kept in --out (default: a new
temporary folder), so a failing one can be run again by hand. --profile P runs only the maps
that run on profile P (the same maps, numbers and seeds as the whole soak).
"""
import argparse
import collections
import math
import os
import random
import shutil
import statistics
import tempfile

from common import ROOT, children_cpu, run_experiment
from pelea.generator import MapSpec
from pelea.pddl_tool import generated_problem

DOMAIN = os.path.join(ROOT, "domains", "sokoban-twoplayer.pddl")


def soak_specs(count, seed, six=True):
    """`count` map specs cycling through 1-4 robots (and a 6-robot one), with box mixes and
    sizes drawn from the seed: (spec, map seed, simulator profile)."""
    rng = random.Random("soak/%d" % seed)
    specs = []
    for i in range(count):
        robots = 1 + i % 4
        if robots == 1:
            stones, bigs = rng.randint(1, 2), 0
        else:
            bigs = rng.randint(0, 1)
            stones = rng.randint(0 if bigs else 1, 2)
        columns = 7 + robots + rng.randint(0, 2)
        rows = 6 + (robots + 1) // 2 + rng.randint(0, 1)
        specs.append((MapSpec(robots, stones, bigs, columns, rows), rng.randrange(10 ** 6),
                      # one map in four, each time another robot count
                      "p3dx" if i % 4 == (i // 4) % 4 else "ideal"))
    if six:
        specs.append((MapSpec(6, 2, 1, 12, 9), rng.randrange(10 ** 6), "ideal"))
    return specs


def failure_class(summary, record, code):
    """What kind of failure a run was (issue 15's classes)."""
    if summary is None:
        return "crash (no summary, exit %d)" % code
    if summary["solved"]:
        return None
    reason = summary["reason"] or ""
    result = record.get("RESULTNAME", "")
    if "timed out" in reason or result in ("OUTOFTIME", "BLOCK"):
        return "timeout"
    if result == "DEADEND":
        if int(record.get("REPLANING") or 0) == 0 and int(record.get("EXECUTEDACTIONS") or 0) == 0:
            return "no plan from the start"
        return "no plan after a replan: %s" % (record.get("MESSAGE") or "?")
    if "ground truth has boxes off" in reason:
        return "a push that went wrong"
    if "died" in reason or result == "ERROR":
        return "crash: %s" % reason
    return "other: %s" % reason


def main():
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--maps", type=int, default=40)
    parser.add_argument("--seed", type=int, default=1)
    parser.add_argument("--modes", nargs="+", default=["sequential", "parallel"],
                        choices=["sequential", "parallel"])
    parser.add_argument("--no-six", action="store_true", help="leave out the 6-robot map")
    parser.add_argument("--out", help="folder for the maps (default: a new temporary one)")
    parser.add_argument("--no-record", action="store_true")
    parser.add_argument("--timeout", type=float, default=600.0, help="s per run")
    parser.add_argument("--profile", choices=["ideal", "p3dx"],
                        help="only the maps that run on this simulator profile")
    args = parser.parse_args()
    out = args.out or tempfile.mkdtemp(prefix="soak-")
    os.makedirs(out, exist_ok=True)
    shutil.copy(DOMAIN, out)
    runs = []
    for number, (spec, map_seed, profile) in enumerate(
            soak_specs(args.maps, args.seed, not args.no_six), 1):
        path = os.path.join(out, "map-%02d.pddl" % number)
        with open(path, "w") as f:
            f.write(generated_problem(spec, map_seed, DOMAIN))
        if args.profile and profile != args.profile:
            continue
        for mode in args.modes:
            options = ["--sim-profile", profile, "--timeout", str(args.timeout)]
            options += ["--parallel"] if mode == "parallel" else []
            before = children_cpu()
            summary, record, code = run_experiment(path, *options, record=not args.no_record)
            cpu = children_cpu() - before
            failure = failure_class(summary, record, code)
            runs.append({"map": path, "spec": spec, "profile": profile, "mode": mode,
                         "failure": failure, "work": (summary or {}).get("work"),
                         "mission": float(record.get("MISSIONTIME") or "nan"),
                         "replans": int(record.get("REPLANING") or 0), "cpu": cpu,
                         "lag": float(record.get("REPORTLAGMAX") or "nan"),
                         "wall": (summary or {}).get("wall_seconds") or float("nan")})
            print("  map %2d (%s, %s) %-10s %s" % (number, spec.describe(), profile, mode,
                                                   failure or "solved"), flush=True)
    print("== soak: %d maps (%s), seed %d; maps in %s" % (
        len(runs) // len(args.modes), "; ".join(args.modes), args.seed, out))
    print("%-8s %-10s %8s %14s %9s %12s %14s" % ("robots", "mode", "solved", "mission s",
                                                 "replans", "CPU s (wall)", "report lag ms"))
    groups = collections.defaultdict(list)
    for run in runs:
        groups[(run["spec"].robots, run["mode"])].append(run)
    for (robots, mode), group in sorted(groups.items()):
        solved = [r for r in group if r["failure"] is None]
        lags = [r["lag"] for r in group if not math.isnan(r["lag"])]
        print("%-8d %-10s %4d/%-3d %14s %9.1f %12s %14s" % (
            robots, mode, len(solved), len(group),
            "%.1f" % statistics.mean(r["mission"] for r in solved) if solved else "-",
            statistics.mean(r["replans"] for r in group),
            "%.0f (%.0f)" % (statistics.mean(r["cpu"] for r in group),
                             statistics.mean(r["wall"] for r in group)),
            # the worst run's latest report, and the median run's
            "%.0f (%.0f)" % (1000 * max(lags), 1000 * statistics.median(lags)) if lags else "-"))
    for mode in args.modes:
        group = [r for r in runs if r["mode"] == mode]
        print("%s: %d/%d solved" % (mode, sum(r["failure"] is None for r in group), len(group)))
    failures = [r for r in runs if r["failure"]]
    print("failures: %d" % len(failures))
    for r in failures:
        print("  %s %s (%s, %s): %s\n      work folder %s" % (
            os.path.basename(r["map"]), r["mode"], r["spec"].describe(), r["profile"],
            r["failure"], r["work"]))


if __name__ == "__main__":
    main()
