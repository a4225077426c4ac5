#!/usr/bin/env python3
"""Benchmark of the experiments under realistic odometry and sonar error (not a test): each
problem, in each execution mode, once per seed, on a simulator profile (sim/profiles.py:
p3dx is a real P3-DX's error, harsh twice that). For each problem and mode it prints how many
runs were solved in the ground truth, the final distance of every box and robot from its
cell centre (worst over the runs), each robot's localisation error against the ground truth
(mean of the runs' means, worst of their maxima; position and heading), with the seed of
each worst, the mean mission time and replans, how far apart the two pushers of a big box
started (worst); and every failed run with its reason and work folder.

With --calibrate, the robots are calibrated first, as a user calibrates a robot on a new floor:
--rounds rounds (default 1) of one run of each problem (seeds 1001..., the first mode), each
starting from what the runs before it learnt of each robot's odometry and saving what it learns
(p3dx-experiment --calibration DIR --save-calibration); the measured runs then all start from
that calibration and save nothing, so that each is independent of the others. --calibration DIR
uses one made before instead; with --calibrate too, the calibration goes on from a copy of it.

  source env.bash && python bench/localization.py [--profile p3dx] [--seeds 10]
      [--modes sequential,parallel] [--calibrate [--rounds N]] [--calibration DIR] [PROBLEM ...]
"""
import argparse
import glob
import math
import os
import shutil
import statistics
import tempfile

from common import ROOT, run_experiment
from p3dx_sokoban.localizer_node import read_calibration


def one_run(problem, profile, seed, parallel, calibration=()):
    """calibration: p3dx-experiment's calibration options."""
    s, record, code = run_experiment(problem, "--sim-profile", profile, "--sim", "seed=%d" % seed,
                                     *(["--parallel"] if parallel else []), *calibration)
    if s is None:
        return {"solved": False, "reason": "no summary (exit %d)" % code, "work": "?"}
    boxes = [o["position_error"] for o in s["objects"] if o["kind"] == "box"]
    robots = [o["position_error"] for o in s["objects"] if o["kind"] == "robot"]
    loc = list(s.get("localization", {}).values())
    return {"solved": s["solved"], "reason": s.get("reason"),
            "work": os.path.dirname(os.path.dirname(s["results"][0])) if s["results"] else "?",
            "box_error": max((e for e in boxes if e is not None), default=float("nan")),
            "robot_error": max((e for e in robots if e is not None), default=float("nan")),
            "loc_mean_m": statistics.mean(e["mean_m"] for e in loc) if loc else float("nan"),
            "loc_max_m": max((e["max_m"] for e in loc), default=float("nan")),
            "loc_mean_rad": statistics.mean(e["mean_rad"] for e in loc) if loc else float("nan"),
            "loc_max_rad": max((e["max_rad"] for e in loc), default=float("nan")),
            "mission": float(record.get("MISSIONTIME") or "nan"),
            "replans": int(record.get("REPLANING", 0) or 0),
            # how far apart the two pushers of a big box started (the simulator's figure)
            "skew": max((p["start_skew"] for p in s.get("joint_pushes", [])),
                        default=float("nan"))}


def main():
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("problems", nargs="*", default=[
        os.path.join(ROOT, "domains", p) for p in ("experiment-1.pddl", "experiment-2.pddl",
                                                   "experiment-3.pddl", "three-robots.pddl")])
    parser.add_argument("--profile", default="p3dx", help="simulator profile (sim/profiles.py)")
    parser.add_argument("--seeds", type=int, default=10,
                        help="runs per problem and mode (0 with --calibrate: only calibrate)")
    parser.add_argument("--first-seed", type=int, default=1)
    parser.add_argument("--modes", default="sequential,parallel")
    parser.add_argument("--calibrate", action="store_true",
                        help="calibrate the robots first: one run of each problem per round")
    parser.add_argument("--rounds", type=int, default=1, help="calibration rounds")
    parser.add_argument("--calibration", metavar="DIR", help="a calibration made before")
    args = parser.parse_args()
    modes = [m.strip() for m in args.modes.split(",") if m.strip()]
    print("== localisation benchmark: profile %s, seeds %d..%d" % (
        args.profile, args.first_seed, args.first_seed + args.seeds - 1), flush=True)
    calibration = ()
    if args.calibrate:
        folder = tempfile.mkdtemp(prefix="bench-calibration-")
        if args.calibration:
            for path in glob.glob(os.path.join(args.calibration, "*.yaml")):
                shutil.copy(path, folder)
        runs = [p for _ in range(args.rounds) for p in args.problems]
        for k, problem in enumerate(runs):
            r = one_run(problem, args.profile, 1001 + k, modes[0] == "parallel",
                        ("--calibration", folder, "--save-calibration"))
            print("  calibration run %s (seed %d): %s" % (
                os.path.basename(problem), 1001 + k,
                "solved" if r["solved"] else "NOT SOLVED: %s" % r["reason"]), flush=True)
        args.calibration = folder
        print("  calibration folder: %s (--calibration for more runs)" % folder, flush=True)
        if args.seeds == 0:
            return                           # only calibrate
    if args.calibration:
        calibration = ("--calibration", args.calibration)
        for path in sorted(glob.glob(os.path.join(args.calibration, "*.yaml"))):
            robot = os.path.basename(path)[:-len(".yaml")]
            c = read_calibration(path, robot)
            print("  calibration %s: rotation scale %.4f (sd %.4f), translation scale %.4f "
                  "(sd %.4f)" % (robot, c.rotation_scale, c.rotation_scale_sd,
                                 c.translation_scale, c.translation_scale_sd), flush=True)
    for problem in args.problems:
        for mode in modes:
            runs = []
            for seed in range(args.first_seed, args.first_seed + args.seeds):
                r = one_run(problem, args.profile, seed, mode == "parallel", calibration)
                r["seed"] = seed
                runs.append(r)
            done = [r for r in runs if "box_error" in r]
            worst = lambda key: max((r[key] for r in done if not math.isnan(r[key])),
                                    default=float("nan"))
            worst_seed = lambda key: max((r for r in done if not math.isnan(r[key])),
                                         key=lambda r: r[key], default={"seed": 0})["seed"]
            mean = lambda key: statistics.mean(r[key] for r in done if not math.isnan(r[key])) \
                if any(not math.isnan(r[key]) for r in done) else float("nan")
            print("  %-18s %-10s solved %2d/%d; final error max: boxes %.1f mm (seed %d), "
                  "robots %.1f mm (seed %d); localisation: mean %.1f mm / %.2f deg, max %.1f mm "
                  "/ %.2f deg (the heading: seed %d); mission %.1f s, replans %.1f" % (
                      os.path.basename(problem), mode, sum(r["solved"] for r in runs), len(runs),
                      1000 * worst("box_error"), worst_seed("box_error"),
                      1000 * worst("robot_error"), worst_seed("robot_error"),
                      1000 * mean("loc_mean_m"), math.degrees(mean("loc_mean_rad")),
                      1000 * worst("loc_max_m"), math.degrees(worst("loc_max_rad")),
                      worst_seed("loc_max_rad"), mean("mission"), mean("replans")) +
                  ("" if math.isnan(worst("skew")) else
                   "; joint pushes started at most %.0f ms apart" % (1000 * worst("skew"))),
                  flush=True)
            for r in runs:
                if not r["solved"]:
                    print("      seed %d NOT SOLVED: %s (%s)" % (r["seed"], r["reason"], r["work"]),
                          flush=True)


if __name__ == "__main__":
    main()
