#!/usr/bin/env python3
"""Benchmark of the planner portfolio (not a test): LAMA-first alone against lama-first+symk
(both at once, one core each) on the thesis's problems, generated maps and the IPC 2008
Sokoban instances. Prints, per problem, each one's time and plan length and which planner's
plan the portfolio returned; then how many each solved, whether the portfolio missed any that
LAMA-first solved, its time against LAMA-first's (total, median and worst ratio), and how
often its plan was shorter.

  source env.bash && python bench/portfolio.py [--ipc 1-20] [--generated 8] [--limit 60]
      [--repeat 3]

--repeat N runs each planner N times per problem, in turns, and keeps the run of median
time: single problems take under a second, where one run's figure is mostly noise.
"""
import argparse
import os
import statistics
import tempfile

from common import ROOT
from pelea.generator import MapSpec
from pelea.pddl_tool import generated_problem
from pelea.planners import planner

DOMAINS = os.path.join(ROOT, "domains")
IPC = os.path.join(ROOT, "test", "data", "sokoban-ipc")
TWO_PLAYER = os.path.join(DOMAINS, "sokoban-twoplayer.pddl")


def problems(ipc_range, generated):
    out = [(name, TWO_PLAYER, os.path.join(DOMAINS, name + ".pddl"))
           for name in ("experiment-2", "experiment-3", "three-robots")]
    out.append(("experiment-1", os.path.join(DOMAINS, "sokoban-sequential.pddl"),
                os.path.join(DOMAINS, "experiment-1.pddl")))
    folder = tempfile.mkdtemp(prefix="bench-portfolio-")
    for i in range(generated):        # 2-4 robots, a big box on every other map
        spec = MapSpec(2 + i % 3, 1 + i % 2, i % 2, 9 + i % 3, 8)
        path = os.path.join(folder, "gen-%d.pddl" % i)
        with open(path, "w") as f:
            f.write(generated_problem(spec, 100 + i, TWO_PLAYER))
        out.append(("gen-%d (%s)" % (i, spec.describe()), TWO_PLAYER, path))
    first, last = (int(v) for v in ipc_range.split("-"))
    for i in range(first, last + 1):
        path = os.path.join(IPC, "instance-%d.pddl" % i)
        if not os.path.exists(path):
            raise SystemExit("no IPC instance %d in %s (the repository has 1-20)" % (i, IPC))
        out.append(("ipc-%d" % i, os.path.join(IPC, "domain.pddl"), path))
    return out


def median_run(results):
    """The result of median time among runs of one planner on one problem."""
    return sorted(results, key=lambda r: r.seconds)[len(results) // 2]


def main():
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--ipc", default="1-20", help="IPC instances, FIRST-LAST")
    parser.add_argument("--generated", type=int, default=8, help="generated maps")
    parser.add_argument("--limit", type=float, default=60.0, help="s per planner call")
    parser.add_argument("--repeat", type=int, default=1, help="runs per planner and problem")
    args = parser.parse_args()
    lama, both = planner("lama-first"), planner("lama-first+symk")
    rows = []
    print("%-34s %16s %16s %s" % ("problem", "lama-first s/len", "portfolio s/len", "plan of"))
    for name, domain, problem in problems(args.ipc, args.generated):
        runs = [(lama(domain, problem, args.limit), both(domain, problem, args.limit))
                for _ in range(args.repeat)]
        alone, raced = (median_run([r[k] for r in runs]) for k in (0, 1))
        rows.append((name, alone, raced))
        show = lambda r: "%7.2f / %-5s" % (r.seconds, len(r.steps) if r.solved else r.status)
        print("%-34s %16s %16s %s" % (name, show(alone), show(raced), raced.planner or "-"),
              flush=True)
    solved_alone = [r for r in rows if r[1].solved]
    print("== lama-first+symk against lama-first alone (limit %.0f s, %d problems, median of "
          "%d run(s) each)" % (args.limit, len(rows), args.repeat))
    print("solved: lama-first %d, portfolio %d; solved by lama-first but not by the portfolio: "
          "%s" % (len(solved_alone), sum(r[2].solved for r in rows),
                  ", ".join(r[0] for r in solved_alone if not r[2].solved) or "none"))
    both_solved = [r for r in solved_alone if r[2].solved]
    ratios = [r[2].seconds / r[1].seconds for r in both_solved]
    print("time on the problems lama-first solved: %.1f s alone, %.1f s portfolio (x%.3f); "
          "per problem median x%.2f, worst x%.2f (%s)" % (
              sum(r[1].seconds for r in both_solved), sum(r[2].seconds for r in both_solved),
              sum(r[2].seconds for r in both_solved) / sum(r[1].seconds for r in both_solved),
              statistics.median(ratios), max(ratios),
              both_solved[ratios.index(max(ratios))][0]))
    shorter = [r for r in both_solved if len(r[2].steps) < len(r[1].steps)]
    print("shorter plans from the portfolio: %d (%s)" % (len(shorter), ", ".join(
        "%s %d->%d" % (r[0], len(r[1].steps), len(r[2].steps)) for r in shorter) or "none"))


if __name__ == "__main__":
    main()
