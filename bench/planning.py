#!/usr/bin/env python3
"""Benchmark of PELEA's planning side (not a test): prints
  1. the planning time of each thesis problem, the three-robot map and the IPC instances
     through Decision Support (a real DS node, asked over the hub as Monitoring asks it:
     XPDDL state + domain in, XPDDL plans out) against the same planner run directly on the
     PDDL files, and how much of the direct run was Fast Downward's translator (grounding);
  2. the hub's round-trip time per message (Monitoring -> Low-level planner -> Monitoring).

  source env.bash && python bench/planning.py [--planner lama-first] [--ipc 1-20] [--limit 60]
"""
import argparse
import os
import re
import statistics
import subprocess
import sys
import tempfile
import time

from common import ROOT, free_port

from pelea import xpddl
from pelea.core import Message, Msg, NodeType
from pelea.pddl import Step, load_domain, load_problem
from pelea.planners import planner
from pelea.transport import Hub

IPC = os.path.join(ROOT, "test", "data", "sokoban-ipc")  # public IPC 2008 data (SOURCE.md)
# the translator's last line: "Done! [1.840s CPU, 1.879s wall-clock]"
TRANSLATOR_DONE = re.compile(r"^Done! \[[0-9.]+s CPU, ([0-9.]+)s wall-clock\]", re.MULTILINE)


def translator_seconds(output):
    """Wall-clock s of Fast Downward's translator in a driver's output ('-': not there, as
    with planners that are not Fast Downward's)."""
    m = TRANSLATOR_DONE.search(output or "")
    return "%.2f" % float(m.group(1)) if m else "-"


def config(path, port, nodes, planner_name, limit, domain, problem):
    blocks = {"DS1": '<term name="TYPE" value="1"/><term name="PLANNERS" value="PL"/>',
              "LLP": '<term name="TYPE" value="5"/>'}
    network = ["0"] * 8
    network[6] = "1"
    for n in nodes:
        network[{"DS1": 0, "LLP": 4}[n]] = "1"
    text = ('<configuration><term name="IP" value="127.0.0.1"/><term name="PORT" value="%d"/>'
            '<term name="DOMAIN" value="%s"/><term name="PROBLEM" value="%s"/>'
            '<term name="TEMP_DIR" value="%s"/>'
            '<node id="M1"><term name="TYPE" value="7"/><term name="NETWORK" value="%s"/></node>'
            '<node id="PL"><term name="PLANNER_CLASS" value="%s"/><term name="MAX_PLANNING_TIME" '
            'value="%s"/></node>%s</configuration>'
            % (port, domain, problem, tempfile.mkdtemp(prefix="bench-ds-"), ",".join(network),
               planner_name, limit, "".join('<node id="%s">%s</node>' % (n, blocks[n])
                                            for n in nodes)))
    with open(path, "w") as f:
        f.write(text)


def start_nodes(nodes, planner_name, limit):
    port = free_port()
    path = os.path.join(tempfile.mkdtemp(prefix="bench-pelea-"), "configuration.xml")
    config(path, port, nodes, planner_name, limit, os.path.join(ROOT, "domains",
                                                                "sokoban-twoplayer.pddl"),
           os.path.join(ROOT, "domains", "experiment-2.pddl"))
    hub = Hub("127.0.0.1", port, "M1")
    procs = [subprocess.Popen([sys.executable, "-m", "pelea.cli", "-c", path, "-n", n],
                              stdout=subprocess.DEVNULL, stderr=subprocess.STDOUT) for n in nodes]
    while len(hub.nodes) < len(nodes):
        hub.receive(0.5)
    hub.broadcast(Message(int(Msg.START), "M1", int(NodeType.MONITORING)))
    return hub, procs


def ask(hub, name, kind, content, reply):
    hub.send(name, Message(int(kind), "M1", int(NodeType.MONITORING), name, None, content))
    return hub.wait_for(lambda m: m.type == reply, 600)


def main():
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--planner", default="lama-first")
    parser.add_argument("--ipc", default="1-20", help="IPC instances, e.g. 1-20 or 1,3,5")
    parser.add_argument("--limit", type=float, default=60.0, help="s per planner call")
    parser.add_argument("--messages", type=int, default=300)
    args = parser.parse_args()
    solve = planner(args.planner)

    problems = [(os.path.join(ROOT, "domains", d + ".pddl"),
                 os.path.join(ROOT, "domains", "experiment-%d.pddl" % i))
                for i, d in ((1, "sokoban-sequential"), (2, "sokoban-twoplayer"),
                             (3, "sokoban-twoplayer"))]
    problems.append((os.path.join(ROOT, "domains", "sokoban-twoplayer.pddl"),
                     os.path.join(ROOT, "domains", "three-robots.pddl")))
    if "-" in args.ipc:
        lo, hi = (int(x) for x in args.ipc.split("-"))
        numbers = range(lo, hi + 1)
    else:
        numbers = [int(x) for x in args.ipc.split(",") if x]
    problems += [(os.path.join(IPC, "domain.pddl"), os.path.join(IPC, "instance-%d.pddl" % n))
                 for n in numbers]

    hub, procs = start_nodes(["DS1", "LLP"], args.planner, args.limit)
    try:
        print("== planning time, %s, limit %.0f s: direct (fast-downward.py on the files) vs "
              "through Decision Support (XPDDL over the hub)" % (args.planner, args.limit))
        print("  %-22s %10s %11s %10s %8s %8s" % ("problem", "direct s", "translate s",
                                                  "via DS s", "overhead", "actions"))
        overheads = []
        for domain_file, problem_file in problems:
            domain = load_domain(domain_file)
            problem = load_problem(problem_file, domain)
            direct = solve(domain_file, problem_file, args.limit)
            content = xpddl.document(xpddl.state_to_xml(problem, problem.init),
                                     xpddl.domain_to_xml(domain))
            t0 = time.monotonic()
            reply = ask(hub, "DS1", Msg.GETPLANINFO, content, Msg.GETPLANINFO_RES)
            via = time.monotonic() - t0
            items = xpddl.read(reply.content)
            steps = len(xpddl.plans_from_xml(items["plans"])) if "plans" in items else None
            name = os.path.basename(problem_file)[:-5]
            if direct.solved and steps is not None:
                overheads.append(via - direct.seconds)
            print("  %-22s %10s %11s %10.2f %8s %8s" % (
                name, "%.2f" % direct.seconds if direct.solved else direct.status,
                translator_seconds(direct.output), via,
                "%+.2f" % (via - direct.seconds) if direct.solved and steps is not None else "-",
                steps if steps is not None else "none"))
        if overheads:
            print("  Decision Support's overhead over the direct call: median %+.3f s, max "
                  "%+.3f s (%d problems solved both ways)" % (
                      statistics.median(overheads), max(overheads), len(overheads)))

        request = xpddl.document(xpddl.action_plan_to_xml(
            [Step("move", ("player-01", "pos-2-2", "pos-3-2", "dir-right"))]),
            xpddl.headings_to_xml({"player-01": "dir-right"}))
        times = []
        for _ in range(args.messages):
            t0 = time.monotonic()
            ask(hub, "LLP", Msg.TRANSLATEHTL, request, Msg.TRANSLATEHTL_RES)
            times.append(time.monotonic() - t0)
        ms = sorted(1000 * t for t in times)
        print("== hub round trip Monitoring -> Low-level planner -> Monitoring (%d requests, "
              "XPDDL both ways): mean %.2f ms, median %.2f ms, p95 %.2f ms"
              % (len(ms), statistics.mean(ms), statistics.median(ms), ms[int(0.95 * (len(ms) - 1))]))
    finally:
        hub.broadcast(Message(int(Msg.STOP), "M1", int(NodeType.MONITORING)))
        for p in procs:
            p.wait(10)
        hub.close()


if __name__ == "__main__":
    main()
