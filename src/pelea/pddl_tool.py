"""pelea-pddl: check, print, map and plan PDDL files from the shell.

  pelea-pddl check FILE...            parse (problems against their domain); one line per file
  pelea-pddl print FILE               the file as the writer prints it (canonical form)
  pelea-pddl map PROBLEM              the problem's Sokoban map
  pelea-pddl from-map MAP --name N --domain D [--action-costs]   a PDDL problem from a map
  pelea-pddl plan PROBLEM             map, Fast Downward plan, and the plan replayed on the model
  pelea-pddl generate --robots N --stones S --big B --size WxH --seed K   a random map that
                                      the planner solves, as a problem file (pelea/generator.py)

A problem's domain is -d DOMAIN, or else found next to the problem as DOMAIN_NAME.pddl or
domain.pddl. Exit status: 0 fine, 1 bad input or no plan, 2 usage.
"""
import argparse
import dataclasses
import os
import re
import sys
import tempfile

from .pddl import (PddlError, PlanError, domain_to_pddl, load_domain, problem_to_pddl,
                   validate)
from .pddl.reader import load_problem_and_domain, read_file
from .pddl.sexpr import parse_sexpr
from .generator import MapSpec, generate
from .planners.fast_downward import PlannerError
from .sokoban import GridError, SokobanGrid, grid_to_problem, map_comment, read_map

# The two-player domain the project ships (it also serves one robot and no big box).
SHIPPED_DOMAIN = os.path.join(os.path.dirname(os.path.dirname(os.path.dirname(
    os.path.abspath(__file__)))), "domains", "sokoban-twoplayer.pddl")


def file_kind(path):
    """'domain' or 'problem', from the file's '(define (KIND ...' header."""
    root = parse_sexpr(read_file(path), path)
    if len(root) > 1 and isinstance(root[1], list) and root[1] and root[1][0] in ("domain",
                                                                                  "problem"):
        return str(root[1][0])
    raise PddlError("expected '(define (domain ...))' or '(define (problem ...))'", path,
                    root.line, root.column)


def cmd_check(args):
    failures = 0
    for path in args.files:
        try:
            if file_kind(path) == "domain":
                domain = load_domain(path)
                print("ok      %s: domain %s, %d actions" % (path, domain.name,
                                                             len(domain.actions)))
            else:
                domain_path, domain, problem = load_problem_and_domain(path, args.domain)
                print("ok      %s: problem %s (domain %s), %d objects, %d facts"
                      % (path, problem.name, os.path.basename(domain_path),
                         len(problem.objects), len(problem.init)))
        except (PddlError, OSError) as e:
            print("error   %s" % e)
            failures += 1
    return 1 if failures else 0


def cmd_print(args):
    if file_kind(args.file) == "domain":
        sys.stdout.write(domain_to_pddl(load_domain(args.file)))
    else:
        _, domain, problem = load_problem_and_domain(args.file, args.domain)
        sys.stdout.write(problem_to_pddl(problem))
    return 0


def cmd_map(args):
    _, domain, problem = load_problem_and_domain(args.file, args.domain)
    grid = SokobanGrid.from_problem(problem, domain)
    print(map_comment(grid, "%s (%d x %d cells)" % (problem.name, grid.columns, grid.rows)))
    return 0


def cmd_from_map(args):
    grid = read_map(read_file(args.map))
    problem = grid_to_problem(grid, args.name, args.domain_name, args.action_costs)
    sys.stdout.write(problem_to_pddl(problem, map_comment(grid, args.title or args.name)))
    return 0


def cmd_plan(args):
    from .planners import fast_downward
    domain_path, domain, problem = load_problem_and_domain(args.file, args.domain)
    grid = SokobanGrid.from_problem(problem, domain)
    print(map_comment(grid, problem.name))
    print()
    result = fast_downward.solve(domain_path, args.file, time_limit=args.time_limit)
    if not result.solved:
        print("no plan: %s after %.2f s" % (result.status, result.seconds))
        return 1
    final = validate(domain, problem, result.steps)
    print("plan (Fast Downward lama-first, %.2f s, %d actions, checked by replaying it on the "
          "PDDL model):" % (result.seconds, len(result.steps)))
    for i, s in enumerate(result.steps, 1):
        print("  %3d %s" % (i, s))
    end = SokobanGrid.from_problem(dataclasses.replace(problem, init=tuple(sorted(
        final, key=str))), domain)
    print("\nafter the plan (every goal holds):\n" + end.to_ascii())
    return 0


def size(text):
    m = re.match(r"^(\d+)x(\d+)$", text)
    if not m:
        raise argparse.ArgumentTypeError("size %r is not COLUMNSxROWS, e.g. 9x7" % text)
    return int(m.group(1)), int(m.group(2))


def generated_problem(spec, seed, domain_path, time_limit=30.0):
    """The first map of the seed's candidates that Fast Downward (LAMA-first) solves within
    time_limit, as PDDL text with its map comment."""
    from .planners import fast_downward
    domain = load_domain(domain_path)
    name = "gen-r%d-s%d-b%d-%dx%d-%d" % (spec.robots, spec.stones, spec.bigs, spec.columns,
                                         spec.rows, seed)

    def solvable(grid):
        problem = grid_to_problem(grid, name, domain.name)
        with tempfile.TemporaryDirectory(prefix="pelea-generate-") as tmp:
            path = os.path.join(tmp, "problem.pddl")
            with open(path, "w") as f:
                f.write(problem_to_pddl(problem))
            result = fast_downward.solve(domain_path, path, time_limit=time_limit)
        if not result.solved:
            return False, "no plan: %s" % result.status
        validate(domain, problem, result.steps)
        return True, "LAMA-first plan of %d actions" % len(result.steps)

    grid, draw, note = generate(spec, seed, solvable)
    title = ("Generated: %s, seed %d (pelea-pddl generate, draw %d; %s)"
             % (spec.describe(), seed, draw, note))
    return problem_to_pddl(grid_to_problem(grid, name, domain.name), map_comment(grid, title))


def cmd_generate(args):
    columns, rows = args.size
    spec = MapSpec(args.robots, args.stones, args.big, columns, rows, args.walls)
    spec.check()
    if not os.path.exists(args.domain):
        raise GridError("domain %s not found (give one with -d)" % args.domain)
    sys.stdout.write(generated_problem(spec, args.seed, args.domain, args.time_limit))
    return 0


def main(argv=None):
    parser = argparse.ArgumentParser(prog="pelea-pddl", description=__doc__.split("\n")[0])
    sub = parser.add_subparsers(dest="command", required=True)
    p = sub.add_parser("check", help="parse files; problems are checked against their domain")
    p.add_argument("files", nargs="+")
    p.add_argument("-d", "--domain")
    p.set_defaults(run=cmd_check)
    for name, run, helptext in (("print", cmd_print, "print a file in canonical form"),
                                ("map", cmd_map, "print a problem's Sokoban map")):
        p = sub.add_parser(name, help=helptext)
        p.add_argument("file")
        p.add_argument("-d", "--domain")
        p.set_defaults(run=run)
    p = sub.add_parser("from-map", help="write a PDDL problem for an ASCII map")
    p.add_argument("map")
    p.add_argument("--name", required=True)
    p.add_argument("--domain", dest="domain_name", default="sokoban-twoplayer")
    p.add_argument("--title")
    p.add_argument("--action-costs", action="store_true")
    p.set_defaults(run=cmd_from_map)
    p = sub.add_parser("plan", help="plan a problem with Fast Downward and check the plan")
    p.add_argument("file")
    p.add_argument("-d", "--domain")
    p.add_argument("--time-limit", type=float, default=60.0)
    p.set_defaults(run=cmd_plan)
    p = sub.add_parser("generate", help="a random map the planner solves, as a PDDL problem")
    p.add_argument("--robots", type=int, default=1)
    p.add_argument("--stones", type=int, default=1)
    p.add_argument("--big", type=int, default=0, help="big boxes (two robots push one)")
    p.add_argument("--size", type=size, default=(8, 7), help="COLUMNSxROWS, walls included")
    p.add_argument("--seed", type=int, default=1)
    p.add_argument("--walls", type=float, default=MapSpec.walls,
                   help="share of inner cells that are walls")
    p.add_argument("-d", "--domain", default=SHIPPED_DOMAIN)
    p.add_argument("--time-limit", type=float, default=30.0,
                   help="s the planner has for each candidate")
    p.set_defaults(run=cmd_generate)
    args = parser.parse_args(argv)
    try:
        return args.run(args)
    except (PddlError, PlanError, GridError, PlannerError, OSError) as e:
        print("error: %s" % e, file=sys.stderr)
        return 1


if __name__ == "__main__":
    sys.exit(main())
