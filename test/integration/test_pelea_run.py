"""All five PELEA node types as separate processes over the real transport (pelea-launch),
with stand-in Executions that do the low-level moves exactly (test/pelea_stand_in.py)."""
import math
import os
import random
import re
import signal
import subprocess
import time

import pytest
from lxml import etree

from pelea.pddl import load_domain, load_problem
from pelea.sokoban import SokobanGrid
from pelea.transport import free_port
from support import DOMAINS, ROOT

TEST_DIR = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))


def terms(values):
    return "".join('<term name="%s" value="%s"/>' % kv for kv in values.items())


def write_config(tmp_path, problem, players, extra=None, planner="lama-first", network=None,
                 monitoring=None, general=None):
    """extra: {player: {term: value}} for Execution blocks; monitoring: terms for M1's;
    general: more GENERAL terms."""
    port = free_port()
    extra = extra or {}
    network = network or "1,%d,0,0,1,1,1,0" % len(players)
    blocks = ['<node id="M1"><term name="TYPE" value="7"/><term name="NETWORK" value="%s"/>'
              '<term name="COMPARISON_CLASS" value="org.pelea.languages.pddl.comparison.'
              'StandardPDDLComparison"/>%s</node>' % (network, terms(monitoring or {})),
              '<node id="DS1"><term name="TYPE" value="1"/><term name="PLANNERS" value="PL"/></node>',
              '<node id="PL"><term name="PLANNER_CLASS" value="%s"/><term name="PLANNER_MODE" '
              'value="1"/><term name="MAX_PLANNING_TIME" value="60"/></node>' % planner,
              '<node id="LLP"><term name="TYPE" value="5"/></node>',
              '<node id="L2H"><term name="TYPE" value="6"/></node>']
    for p in players:
        blocks.append('<node id="%s"><term name="TYPE" value="2"/><term name="CLASS" '
                      'value="pelea_stand_in.GridExecution"/>%s</node>'
                      % (p, terms(extra.get(p, {}))))
    problem_path = os.path.join(DOMAINS, problem)
    text = ('<configuration>\n  <term name="IP" value="127.0.0.1"/>\n  <term name="PORT" '
            'value="%d"/>\n  <term name="DOMAIN" value="%s"/>\n  <term name="PROBLEM" '
            'value="%s"/>\n  <term name="TEMP_DIR" value="%s"/>\n  <term name="OUTPUT_DIR" '
            'value="%s"/>\n  %s\n  %s\n</configuration>\n'
            % (port, os.path.join(DOMAINS, _domain_of(problem_path)), problem_path,
               tmp_path / "tmp", tmp_path / "out", terms(general or {}), "\n  ".join(blocks)))
    path = tmp_path / "configuration.xml"
    path.write_text(text)
    return str(path)


def _domain_of(problem_path):
    text = open(problem_path).read()
    return re.search(r"\(:domain\s+([\w-]+)\)", text).group(1) + ".pddl"


def launch(config, *args, command="pelea-launch", **kwargs):
    env = dict(os.environ, PYTHONPATH=os.pathsep.join(
        [TEST_DIR, os.path.join(ROOT, "src"), os.environ.get("PYTHONPATH", "")]))
    return subprocess.Popen([os.path.join(ROOT, "scripts", command), "-c", config] + list(args),
                            stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True, env=env,
                            **kwargs)


def run_to_end(config, exit_code=0):
    """pelea-launch on config until it ends: its output, once its exit code is exit_code."""
    proc = launch(config)
    out, _ = proc.communicate(timeout=240)
    assert proc.returncode == exit_code, out[-3000:]
    return out


def results(tmp_path):
    (path,) = list((tmp_path / "out").glob("results_*.xml"))
    e = etree.parse(str(path)).getroot().find("EXPERIMENT")
    return {child.tag: child.text for child in e}


@pytest.mark.parametrize("problem,players", [("experiment-2.pddl", ["PLAYER-01", "PLAYER-02"]),
                                             ("experiment-3.pddl", ["PLAYER-01", "PLAYER-02"])])
def test_a_full_run_reaches_the_goals(tmp_path, problem, players):
    out = run_to_end(write_config(tmp_path, problem, players))
    assert "[M1] result: SOLVED" in out
    r = results(tmp_path)
    assert r["RESULT"] == "1" and r["REPLANING"] == "0"
    assert int(r["EXECUTEDACTIONS"]) > 0 and int(r["LOWLEVELMOVES"]) > int(r["EXECUTEDACTIONS"])
    assert 0 < float(r["MISSIONTIME"]) < float(r["TOTALTIME"])    # START to goals, in the run
    # the stand-ins say when each move ended: Monitoring keeps the latest report's lag
    assert 0 <= float(r["REPORTLAGMAX"]) < float(r["MISSIONTIME"])
    # every node was registered, started, and stopped
    for name in players + ["DS1", "LLP", "L2H"]:
        assert "[%s] START" % name in out and "[%s] STOP" % name in out
    assert re.search(r"low level: .*player-01 advance.*player-02 advance", out)   # push-big
    # which both pushers start together, their last moves judged first
    assert re.search(r"low level: player-01 stand_still, player-02 stand_still", out)
    # every move's advance names the cells of every box (its sonar guard leaves them out)
    domain = load_domain(os.path.join(DOMAINS, "sokoban-twoplayer.pddl"))
    grid = SokobanGrid.from_problem(load_problem(os.path.join(DOMAINS, problem), domain), domain)
    box_cells = len(grid.stones) + 2 * len(grid.bigs)
    guarded = re.findall(r"guarded advance; boxes at (.*)", out)
    assert guarded and all(len(g.split()) == box_cells for g in guarded), (box_cells, guarded)
    # and every advance names the boxes that stand still meanwhile, for the localizer: in
    # this sequential run all of them, but for the box a push moves (a stone's cell, or a
    # big box's two)
    landmarks = re.findall(r"(guarded|pushing) advance; landmarks (\d+)", out)
    assert "landmarks none" not in out          # an empty list is a list: "none stands still"
    assert {int(n) for kind, n in landmarks if kind == "guarded"} == {box_cells}
    pushes = {int(n) for kind, n in landmarks if kind == "pushing"}
    assert pushes and pushes <= {box_cells - 1, box_cells - 2}, (box_cells, pushes)
    # the physical limit of this sequential run: every low-level group one after another,
    # as long as its slowest move; an advance of d >= 0.3 m at 0.3 m/s takes d / 0.3 s and
    # 1 s more for the ramps at 0.3 m/s^2, a turn of a (90 or 180 deg) at 0.8 rad/s a / 0.8 s
    # and 0.8 / 1.745 s more for the ramps at 100 deg/s^2 (the stand-ins report no limits of
    # their own: ARCOS's defaults). (The stand-ins move at once, so this run's mission is
    # shorter than its bound; test_recording compares the two on the simulator.)
    groups = re.findall(r"low level: (.*) \(action \d+\)", out)
    expected = 0.0
    for g in groups:
        advances = [float(d) for d in re.findall(r"advance (\d+\.\d+) m", g)]
        turns = [math.radians(int(a or 90)) for a in re.findall(r"turn (?:left|right) ?(\d*)", g)]
        # (a group that only stands still, before a joint push, takes no time)
        expected += max([d / 0.3 + 1.0 for d in advances] +
                        [a / 0.8 + 0.8 / math.radians(100) for a in turns], default=0.0)
    assert len(groups) > int(r["EXECUTEDACTIONS"]) / 2
    assert float(r["MISSIONBOUND"]) == pytest.approx(expected, abs=0.002)


def test_with_the_mission_key_strangers_cannot_join_and_the_run_is_undisturbed(tmp_path):
    import zmq
    from pelea import keys
    from pelea.config import load
    from pelea.core import Msg, NodeType
    from pelea.transport import Client
    key_file = str(tmp_path / keys.FILE_NAME)
    keys.create(key_file)
    config = write_config(tmp_path, "experiment-2.pddl", ["PLAYER-01", "PLAYER-02"],
                          general={"KEY_FILE": key_file})
    hub = load(config)
    address = (hub.get("GENERAL", "IP"), hub.integer("GENERAL", "PORT"))
    proc = launch(config)
    # strangers that know the address, as an Execution of the run and as a node of its own:
    # one without a key, one with another key; they register and offer a plan, again and again
    strangers = [Client(*address, "PLAYER-01", NodeType.EXECUTION),
                 Client(*address, "DS9", NodeType.DECISION_SUPPORT, key=os.urandom(32))]
    lines = []
    try:
        for line in proc.stdout:
            lines.append(line)
            for stranger in strangers:
                for kind, content in ((Msg.REGISTER, None), (Msg.GETPLANINFO_RES, "<plan/>")):
                    try:                 # never connected: its queue fills, and then it waits
                        stranger.socket.send_multipart(
                            stranger.message(kind, content).encode(), zmq.NOBLOCK)
                    except zmq.Again:
                        pass
        proc.wait(60)
    finally:
        for stranger in strangers:
            stranger.close()
    out = "".join(lines)
    assert proc.returncode == 0, out[-3000:]
    assert "[M1] hub: CURVE, mission key %s" % keys.fingerprint(keys.load(key_file)) in out
    assert re.search(r"\[M1\] hub: refused \d+ connections? without the mission key", out)
    assert "DS9" not in out and "[M1] result: SOLVED" in out
    r = results(tmp_path)
    assert r["RESULT"] == "1" and r["REPLANING"] == "0"
    assert keys.load(key_file).hex() not in out                 # never printed


def test_an_injected_mismatch_triggers_a_replan_and_the_goals_are_still_reached(tmp_path):
    config = write_config(tmp_path, "experiment-2.pddl", ["PLAYER-01", "PLAYER-02"],
                          extra={"PLAYER-02": {"FAIL_ADVANCE": 2}})
    out = run_to_end(config)
    assert "injected fault" in out and "the world is not as expected" in out
    assert "replan 1 from the observed state" in out and "[M1] result: SOLVED" in out
    r = results(tmp_path)
    assert int(r["REPLANING"]) >= 1
    # the journal tells the same story, durable record by record
    from pelea.journal import read
    records, torn = read(str(tmp_path / "out" / "journal.jsonl"))
    events = [x["event"] for x in records]
    assert not torn and events[0] == "start" and events[-1] == "result"
    assert records[-1]["outcome"] == "SOLVED"
    assert events.count("plan") == int(r["REPLANING"]) + 1
    assert events.count("replan") == int(r["REPLANING"]) and "failed" in events
    done = [a for x in records if x["event"] == "done" for a in x["actions"]]
    assert len(done) == int(r["EXECUTEDACTIONS"])
    # every verified action was dispatched first, and the last state has both players
    dispatched = [a for x in records if x["event"] == "dispatch" for a in x["actions"]]
    assert set(done) <= set(dispatched)
    last = [x for x in records if x["event"] == "done"][-1]
    assert {"player-01", "player-02"} <= set(last["positions"]) and last["headings"]
    # each record says in which of the run's named phases it was written
    phases = {(x["event"], x.get("phase")) for x in records}
    assert {("plan", "planning"), ("dispatch", "dispatching"), ("done", "judging"),
            ("failed", "judging"), ("replan", "replanning"), ("result", "finishing")} <= phases


def test_a_turn_cut_off_is_not_taken_for_done_the_advance_waits_for_the_replan(tmp_path):
    # player-01's first turn stops 30 degrees in and reports ok (a Controller restarted
    # mid-turn): it still faces the old way, so its advance must not go; the action fails,
    # holds no cell (not about the way), and the replan turns the robot again
    config = write_config(tmp_path, "experiment-2.pddl", ["PLAYER-01", "PLAYER-02"],
                          extra={"PLAYER-01": {"CUT_TURN": 1}})
    out = run_to_end(config)
    cut = out.index("[PLAYER-01] injected: turn 1 stops 30 degrees in")
    after = out[cut:]
    failed = re.search(r"\[M1\]     action (\d+): the world is not as expected \(player-01 "
                       r"turn_unfinished\)", after)
    assert failed, out[-4000:]
    # no advance of player-01 between the cut turn and the failure
    assert "[PLAYER-01] advance" not in after[:failed.start()]
    assert "held blocked" not in out
    assert "[M1] result: SOLVED" in out
    r = results(tmp_path)
    assert int(r["REPLANING"]) == 1


def test_a_run_stopped_mid_way_counts_its_first_cell_and_replans_from_where_it_stopped(
        tmp_path):
    # a robot's first run (one advance across several cells) is stopped after one cell, as
    # the sonar guard stops at something mid-way: the run's first action is verified from
    # the report, once, and the replan starts from the cell where the robot stopped
    config = write_config(tmp_path, "experiment-3.pddl", ["PLAYER-01", "PLAYER-02"],
                          extra={p: {"STOP_RUN": 1} for p in ("PLAYER-01", "PLAYER-02")})
    out = run_to_end(config)
    stops = re.findall(r"\[(PLAYER-0\d)\] injected: the run of", out)
    assert stops, out[-3000:]
    for player in stops:
        # the run's actions as dispatched, the first one verified, the next one failed
        run = re.search(r"\[M1\] action (\d+) of \d+: (\([\w-]+ %s [^)]*\))\n\[M1\] action (\d+) "
                        r"of \d+: (\([^)]*\)) \(in one run with action \1\)"
                        % player.lower(), out)
        assert run, out[-4000:]
        first, second = run.group(1), run.group(3)
        after = out[run.end():]
        assert "[M1]     action %s done" % first in after.split("replan")[0]
        assert re.search(r"\[M1\]     action %s: the world is not as expected \(%s blocked\)"
                         % (second, player.lower()), after)
    assert "[M1] result: SOLVED" in out
    r = results(tmp_path)
    assert 1 <= int(r["REPLANING"]) <= len(stops) + 1
    from pelea.journal import read
    records, _ = read(str(tmp_path / "out" / "journal.jsonl"))
    done = [a for x in records if x["event"] == "done" for a in x["actions"]]
    assert len(done) == int(r["EXECUTEDACTIONS"])


def test_a_run_that_runs_out_of_replans_says_why_in_its_results(tmp_path):
    config = write_config(tmp_path, "experiment-2.pddl", ["PLAYER-01", "PLAYER-02"],
                          extra={"PLAYER-02": {"FAIL_ADVANCE": 2}},
                          monitoring={"MAX_REPLANS": 0})
    proc = launch(config)
    out, _ = proc.communicate(timeout=240)
    assert "[M1] result: DEADEND" in out, out[-3000:]
    r = results(tmp_path)
    assert r["MESSAGE"].startswith("giving up after 0 replans (MAX_REPLANS); the last reason "
                                   "to replan: ") and "did not go as expected" in r["MESSAGE"]


# The goal two cells ahead of the robot, in open floor: a false obstacle there leaves the
# stone nowhere to go.
GOAL_AHEAD = """#########
#       #
#       #
#@ .    #
#       #
#   $   #
#       #
#########"""


def goal_ahead_problem(tmp_path):
    from pelea.pddl import problem_to_pddl
    from pelea.sokoban import grid_to_problem, read_map
    path = tmp_path / "goal-ahead.pddl"
    path.write_text(problem_to_pddl(grid_to_problem(read_map(GOAL_AHEAD), "goal-ahead",
                                                    "sokoban-twoplayer")))
    return str(path)


def test_a_false_echo_that_leaves_no_plan_is_looked_at_again_and_the_goals_are_reached(
        tmp_path):
    # the front sonars echo from the goal cell pos-4-4 in the first report only
    config = write_config(tmp_path, goal_ahead_problem(tmp_path), ["PLAYER-01"],
                          extra={"PLAYER-01": {"PHANTOM_RANGE": 0.725}})
    out = run_to_end(config)
    assert "sonar of player-01: an obstacle in pos-4-4" in out
    assert "no plan with the obstacles only the sonar saw (pos-4-4): forgetting them" in out
    assert "not seen again: pos-4-4; planning without it" in out
    assert "[M1] result: SOLVED" in out
    assert results(tmp_path)["REPLANING"] == "1"         # the plan after the second look


def test_an_obstacle_seen_again_is_a_dead_end_that_names_it(tmp_path):
    config = write_config(tmp_path, goal_ahead_problem(tmp_path), ["PLAYER-01"],
                          extra={"PLAYER-01": {"PHANTOM_RANGE": 0.725, "PHANTOM_REPORTS": 99}})
    out = run_to_end(config, exit_code=1)
    assert "forgetting them and looking again" in out and "not seen again" not in out
    r = results(tmp_path)
    assert r["RESULTNAME"] == "DEADEND" and r["EXECUTEDACTIONS"] == "0"
    assert r["MESSAGE"] == ("no plan from the observed state: obstacles the sonar saw and saw "
                            "again in pos-4-4")


def test_a_low_battery_brings_the_robot_home_and_stops_the_run(tmp_path):
    # player-01's battery loses 0.1 V per advance: below 12.3 V after its third (its fourth
    # is the last, in one run with the big box's last push)
    config = write_config(tmp_path, "experiment-2.pddl", ["PLAYER-01", "PLAYER-02"],
                          extra={"PLAYER-01": {"BATTERY_DROP": 0.1, "HOME": "pos-2-3"}},
                          monitoring={"BATTERY_MIN": 12.3})
    out = run_to_end(config, exit_code=1)              # stopped, not solved
    assert re.search(r"the battery of player-01 is at 12\.20 V, below 12\.30 V: it goes home "
                     r"to pos-2-3", out)
    assert "replan 1 from the observed state (low battery)" in out
    assert ("the battery of player-01 is at 12.20 V, below 12.30 V: it went back to its home "
            "cell pos-2-3 and the run stopped") in out
    # the stand-in's last position: pos-2-3 is 0.5 m below its start cell pos-2-2
    last = re.findall(r"\[PLAYER-01\] advance -> x (\S+) y (\S+)", out)[-1]
    assert (float(last[0]), float(last[1])) == (pytest.approx(0.0, abs=1e-6), -0.5)
    r = results(tmp_path)
    assert r["RESULT"] == "5" and r["RESULTNAME"] == "BLOCK" and "pos-2-3" in r["MESSAGE"]
    from pelea.journal import read
    replans = [x for x in read(str(tmp_path / "out" / "journal.jsonl"))[0]
               if x["event"] == "replan"]
    assert [(x["why"], x["phase"]) for x in replans[:1]] == [("low battery", "homing")]


def test_a_node_killed_mid_run_stops_the_run_cleanly_without_supervision(tmp_path):
    proc = launch(write_config(tmp_path, "experiment-3.pddl", ["PLAYER-01", "PLAYER-02"],
                               general={"RESTARTS": 0}))
    lines = []
    for line in proc.stdout:
        lines.append(line)
        if "action 3 of" in line:
            break
    pid = int(subprocess.check_output(["pgrep", "-f", "-n", "pelea.cli -c .* -n LLP"]).split()[0])
    os.kill(pid, signal.SIGKILL)
    killed = time.monotonic()
    rest, _ = proc.communicate(timeout=60)
    out = "".join(lines) + rest
    assert proc.returncode != 0
    assert "node LLP (LOW_LEVEL_PLANNER) has not been heard from" in out
    assert "[M1] result: ERROR" in out
    assert time.monotonic() - killed < 30
    for name in ("DS1", "L2H", "PLAYER-01", "PLAYER-02"):
        assert "[%s] STOP" % name in out                 # the others were told to stop
    assert results(tmp_path)["RESULT"] == "3"
    assert "restarting" not in out


def run_to_the_end(proc, victim=None, when=None):
    """A launched run's whole output; with victim, that node is killed (SIGKILL) as soon as
    a line holds `when`."""
    lines, pids = [], {}
    for line in proc.stdout:
        lines.append(line)
        started = re.match(r"\[launch\] started (\S+) \(pid (\d+)\)", line)
        if started:
            pids[started.group(1)] = int(started.group(2))
        if victim and when in line:
            os.kill(pids[victim], signal.SIGKILL)
            victim = None
    proc.wait(timeout=240)
    return "".join(lines)


def final_journal(tmp_path):
    """(the verified actions, the last verified positions) of a run's journal."""
    from pelea.journal import read
    records, torn = read(str(tmp_path / "out" / "journal.jsonl"))
    assert not torn and records[-1]["event"] == "result"
    done = [x for x in records if x["event"] == "done"]
    return [a for x in done for a in x["actions"]], done[-1]["positions"]


PLAYERS = ["PLAYER-01", "PLAYER-02"]


@pytest.fixture(scope="module")
def undisturbed(tmp_path_factory):
    """Experiment 3, run without a fault: (results, verified actions, final positions)."""
    tmp_path = tmp_path_factory.mktemp("undisturbed")
    out = run_to_the_end(launch(write_config(tmp_path, "experiment-3.pddl", PLAYERS)))
    assert "[M1] result: SOLVED" in out, out[-3000:]
    return (results(tmp_path),) + final_journal(tmp_path)


def assert_as_undisturbed(tmp_path, undisturbed):
    """One restart, no replan, and the same actions, low-level moves and final positions
    as the undisturbed run."""
    r = results(tmp_path)
    expected, actions, positions = undisturbed
    assert r["RESTARTS"] == "1" and r["REPLANING"] == "0"
    for key in ("EXECUTEDACTIONS", "LOWLEVELMOVES"):
        assert r[key] == expected[key], key
    assert final_journal(tmp_path) == (actions, positions)


@pytest.mark.parametrize("victim,kind", [("L2H", "LOW_TO_HIGH"),
                                         ("LLP", "LOW_LEVEL_PLANNER")])
def test_a_killed_node_is_restarted_and_the_mission_ends_as_undisturbed(tmp_path, undisturbed,
                                                                         victim, kind):
    # killed as the joint push of the big box starts, after stone-01's pushes: LowToHigh's
    # model then holds stone-01 away from its start cell, which a restarted LowToHigh could
    # not tell from the robots' poses, and it is to judge the big box's push
    out = run_to_the_end(launch(write_config(tmp_path, "experiment-3.pddl", PLAYERS)),
                         victim, ": (push-big-to-goal player-01")
    assert "[M1] result: SOLVED" in out, out[-3000:]
    assert "[launch] %s was killed by SIGKILL; restarting it (1 of 3)" % victim in out
    assert "[M1] %s (%s) was restarted and registered again" % (victim, kind) in out
    if victim == "L2H":
        assert "[L2H] model taken from Monitoring (a restart)" in out
    assert_as_undisturbed(tmp_path, undisturbed)


def test_an_execution_that_dies_mid_advance_is_judged_from_its_robot_not_repeated(
        tmp_path, undisturbed):
    out = run_to_the_end(launch(write_config(tmp_path, "experiment-3.pddl", PLAYERS, extra={
        "PLAYER-01": {"CRASH_ON_ADVANCE": 3}})))
    assert "[M1] result: SOLVED" in out, out[-3000:]
    assert "injected crash in advance 3" in out
    assert "[launch] PLAYER-01 died (exit 3); restarting it (1 of 3)" in out
    assert "[PLAYER-01] restarted: the robot is at" in out
    assert "asking PLAYER-01 where its robot is now" in out
    # the advance the crash interrupted counts once: nothing was sent again
    assert_as_undisturbed(tmp_path, undisturbed)


def test_a_node_that_keeps_dying_is_restarted_a_bounded_number_of_times(tmp_path):
    proc = launch(write_config(tmp_path, "experiment-2.pddl", PLAYERS, general={"RESTARTS": 2},
                               extra={"PLAYER-02": {"CRASH_ON_START": 1}}))
    lines = []
    for line in proc.stdout:
        lines.append(line)
        if "PLAYER-02 died" in line and "not again" in line:
            break
    # the network cannot complete: Monitoring waits for PLAYER-02, as for a PC not yet up
    proc.terminate()
    proc.communicate(timeout=30)
    out = "".join(lines)
    assert out.count("injected crash at start") == 3
    assert "[launch] PLAYER-02 died (exit 3); restarting it (1 of 2)" in out
    assert "[launch] PLAYER-02 died (exit 3); restarting it (2 of 2)" in out
    assert "[launch] PLAYER-02 died (exit 3); it was restarted 2 times already: not again" in out


def boxes(positions):
    return {thing: cells for thing, cells in positions.items() if not thing.startswith("player")}


@pytest.mark.parametrize("killed,torn", [("M1", False), ("M1", True), ("every node", False)])
def test_monitoring_killed_and_started_again_resumes_the_mission(tmp_path, undisturbed, killed,
                                                                  torn):
    """Monitoring (or the whole PELEA side: then LowToHigh's model, where the boxes are, comes
    from the journal alone) killed mid-mission and started again with the same
    configuration. The stand-ins' robots outlive their processes, as real ones do."""
    config = write_config(tmp_path, "experiment-3.pddl", PLAYERS)
    clients = launch(config, "--only", "DS1,LLP,L2H,PLAYER-01,PLAYER-02",
                     start_new_session=True)
    monitoring = launch(config, "-n", "M1", "-t", "7", "-m", "1", command="pelea")
    for line in monitoring.stdout:
        if "action 7 of" in line:       # after the first pushes, during a dispatch
            monitoring.kill()
            if killed == "every node":
                os.killpg(clients.pid, signal.SIGKILL)
            break
    monitoring.communicate(timeout=30)
    if killed == "every node":
        clients.communicate(timeout=30)
        clients = launch(config, "--only", "DS1,LLP,L2H,PLAYER-01,PLAYER-02")
    journal_file = tmp_path / "out" / "journal.jsonl"
    if torn:
        # the crash cut the journal's last record at a random byte
        data = journal_file.read_bytes()
        last = data.rindex(b"\n", 0, len(data) - 1) + 1
        journal_file.write_bytes(data[:random.Random(7).randrange(last + 1, len(data))])
    from pelea.journal import read
    records, was_torn = read(str(journal_file))
    assert was_torn == torn and records[-1]["event"] != "result"
    verified = sum(len(x["actions"]) for x in records if x["event"] == "done")
    assert verified > 0
    again = launch(config, "-n", "M1", "-t", "7", "-m", "1", command="pelea")
    out, _ = again.communicate(timeout=240)
    assert again.returncode == 0, out[-3000:]
    assert "resuming the mission of %s: %d actions verified before" % (journal_file,
                                                                        verified) in out
    assert "[M1] result: SOLVED" in out
    clients_out, _ = clients.communicate(timeout=60)
    assert clients.returncode == 0
    if killed == "every node":
        assert "[L2H] model taken from Monitoring (a restart)" in clients_out
    # the results count the whole mission; its boxes end where the undisturbed run's do
    r = results(tmp_path)
    actions, positions = final_journal(tmp_path)
    assert int(r["EXECUTEDACTIONS"]) == len(actions) > verified
    assert r["RESTARTS"] == "1" and int(r["REPLANING"]) >= 1
    assert boxes(positions) == boxes(undisturbed[2])
    # the low-level moves and the physical limit count the part before the crash too (about
    # as many as undisturbed: the replan may go another way; without that part, about half)
    assert int(r["LOWLEVELMOVES"]) >= int(undisturbed[0]["LOWLEVELMOVES"]) - 2
    assert float(r["MISSIONBOUND"]) >= 0.8 * float(undisturbed[0]["MISSIONBOUND"])
    events = [x["event"] for x in read(str(journal_file))[0]]
    assert events.count("start") == 1 and events.count("resume") == 1


def test_pelea_launch_restarts_a_killed_monitoring_which_resumes(tmp_path, undisturbed):
    out = run_to_the_end(launch(write_config(tmp_path, "experiment-3.pddl", PLAYERS)),
                         "M1", "action 7 of")
    assert "[launch] M1 was killed by SIGKILL; restarting it (1 of 3)" in out
    assert "[M1] resuming the mission of" in out and "[M1] result: SOLVED" in out
    actions, positions = final_journal(tmp_path)
    assert int(results(tmp_path)["EXECUTEDACTIONS"]) == len(actions)
    assert boxes(positions) == boxes(undisturbed[2])
    # a Monitoring that ended its run is not started again
    assert out.count("[launch] started M1") == 2


def test_the_command_line_checks_type_and_mode(tmp_path):
    config = write_config(tmp_path, "experiment-2.pddl", ["PLAYER-01", "PLAYER-02"])
    env = dict(os.environ, PYTHONPATH=os.pathsep.join([TEST_DIR, os.path.join(ROOT, "src")]))
    for args, words in ((["-n", "LLP", "-t", "6", "-m", "2"], "LLP is of type 5"),
                        (["-n", "M1", "-t", "7", "-m", "2"], "runs as server (-m 1)"),
                        (["-n", "NOBODY", "-t", "2", "-m", "2"], "no node block with id")):
        run = subprocess.run([os.path.join(ROOT, "scripts", "pelea"), "-c", config] + args,
                             capture_output=True, text=True, env=env, timeout=60)
        assert run.returncode == 2 and words in run.stderr, run.stderr


def test_parallel_mode_runs_the_partial_order_in_fewer_steps(tmp_path):
    config = write_config(tmp_path, "experiment-2.pddl", ["PLAYER-01", "PLAYER-02"],
                          monitoring={"EXECUTION_MODE": "parallel"})
    out = run_to_end(config)
    steps = int(re.search(r"\[M1\] plan \((\d+) actions, (\d+) parallel steps", out).group(2))
    assert steps < 9
    # the actions run in the partial order, each as soon as it may: an action starts while
    # one begun earlier is still under way
    events = re.findall(r"\[M1\] (?:action (\d+) of 9|    action (\d+) done)", out)
    running, overlapped = set(), False
    for started, done in events:
        if started:
            overlapped = overlapped or bool(running)
            running.add(started)
        else:
            running.discard(done)
    assert overlapped and not running and len(events) == 18
    # the two joint pushes of the big box straight on: one run, both robots' advances of
    # both cells in one low-level group, sent together
    assert re.search(r"\] action \d+ of 9: \(push-big-\S+ player-01 player-02 [^\n]*"
                     r"\(in one run with action \d+\)", out)
    assert len(re.findall(r"low level: player-01 advance 1.00 m, player-02 advance 1.00 m",
                          out)) == 1
    assert "[M1] result: SOLVED" in out
