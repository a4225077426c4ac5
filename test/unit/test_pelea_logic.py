"""LowToHigh, the Low-level planner and Monitoring's logic, pure."""
import math
import os

import pytest

from pelea import lowlevel, monitoring
from pelea.lowtohigh import GridModel, heading_of
from pelea.pddl import Atom, Step, load_domain, load_problem
from pelea.sokoban import SokobanGrid
from support import DOMAINS

TWO = os.path.join(DOMAINS, "sokoban-twoplayer.pddl")


@pytest.fixture(scope="module")
def experiment_3():
    domain = load_domain(TWO)
    problem = load_problem(os.path.join(DOMAINS, "experiment-3.pddl"), domain)
    return domain, problem


# --- Low-level planner --------------------------------------------------------------------

@pytest.mark.parametrize("heading", lowlevel.ORDER)
@pytest.mark.parametrize("direction", lowlevel.ORDER)
def test_every_heading_and_direction(heading, direction):
    headings = {"player-01": heading}
    groups = lowlevel.expand(Step("move", ("player-01", "a", "b", direction)), headings)
    turns = [g[0] for g in groups[:-1]]
    yaw = lowlevel.ORDER.index(heading)
    for t in turns:
        yaw += (1 if t["direction"] == "left" else -1) * t["quarters"]
    assert lowlevel.ORDER[yaw % 4] == direction          # the turn faces the direction
    # at most one turn, a half turn in one piece
    assert [t["quarters"] for t in turns] == {0: [], 1: [1], 2: [2], 3: [1]}[
        (lowlevel.ORDER.index(direction) - lowlevel.ORDER.index(heading)) % 4]
    assert groups[-1] == [{"robot": "player-01", "kind": "advance", "distance": 0.5,
                           "speed": 0.3, "clear_ahead": True}]     # a move: into a free cell
    assert headings["player-01"] == direction


def test_push_big_turns_each_robot_then_both_stand_still_then_one_simultaneous_advance():
    headings = {"player-01": "dir-right", "player-02": "dir-left"}
    step = Step("push-big-to-goal", ("player-01", "player-02", "big-01", "pos-7-2", "pos-8-2",
                                     "pos-7-3", "pos-8-3", "pos-7-4", "pos-8-4", "dir-down",
                                     "dir-right"))
    groups = lowlevel.expand(step, headings, lowlevel.Speeds(0.2, 0.5, 0.5))
    assert groups[0] == [{"robot": "player-01", "kind": "turn", "direction": "right",
                          "quarters": 1, "speed": 0.5},
                         {"robot": "player-02", "kind": "turn", "direction": "left",
                          "quarters": 1, "speed": 0.5}]
    # both have their last move judged (the turn) before either starts pushing
    assert groups[1] == [{"robot": "player-01", "kind": "stand_still"},
                         {"robot": "player-02", "kind": "stand_still"}]
    assert [a["robot"] for a in groups[-1]] == ["player-01", "player-02"]
    assert all(a["kind"] == "advance" for a in groups[-1]) and len(groups) == 3
    assert not any(a.get("clear_ahead") for a in groups[-1])      # the big box is ahead
    assert headings == {"player-01": "dir-down", "player-02": "dir-down"}
    # one robot turns about, the other a quarter: both in the one turn group
    headings = {"player-01": "dir-up", "player-02": "dir-left"}
    groups = lowlevel.expand(step, headings)
    assert [(a["robot"], a["direction"], a["quarters"]) for a in groups[0]] == [
        ("player-01", "left", 2), ("player-02", "left", 1)] and len(groups) == 3
    assert lowlevel.finish(["player-01", "player-02"]) == [[
        {"robot": "player-01", "kind": "finish"}, {"robot": "player-02", "kind": "finish"}]]


def test_a_robots_actions_straight_on_are_one_advance():
    move = lambda a, b, d="dir-right", p="player-01": Step("move", (p, a, b, d))
    push = lambda a, b, c, s="stone-01": Step("push-to-nongoal", ("player-01", s, a, b, c,
                                                                  "dir-right"))
    assert lowlevel.continues(move("pos-2-2", "pos-3-2"), move("pos-3-2", "pos-4-2"))
    assert not lowlevel.continues(move("pos-2-2", "pos-3-2"), move("pos-3-2", "pos-3-3",
                                                                   "dir-down"))
    assert not lowlevel.continues(move("pos-2-2", "pos-3-2"), move("pos-3-2", "pos-4-2",
                                                                   p="player-02"))
    assert not lowlevel.continues(move("pos-2-2", "pos-3-2"), move("pos-5-2", "pos-6-2"))
    assert lowlevel.continues(push("pos-2-2", "pos-3-2", "pos-4-2"),
                              push("pos-3-2", "pos-4-2", "pos-5-2"))
    assert not lowlevel.continues(push("pos-2-2", "pos-3-2", "pos-4-2"),
                                  push("pos-3-2", "pos-4-2", "pos-5-2", s="stone-02"))
    # a move into the stone's cell then a push: the move's sonar guard would see the stone
    assert not lowlevel.continues(move("pos-1-2", "pos-2-2"),
                                  push("pos-2-2", "pos-3-2", "pos-4-2"))
    headings = {"player-01": "dir-up"}
    groups = lowlevel.expand_run([move("pos-2-2", "pos-3-2"), move("pos-3-2", "pos-4-2"),
                                  move("pos-4-2", "pos-5-2")], headings)
    assert groups == [[{"robot": "player-01", "kind": "turn", "direction": "right",
                        "quarters": 1, "speed": 0.8}],
                      [{"robot": "player-01", "kind": "advance", "distance": 1.5,
                        "speed": 0.3, "clear_ahead": True}]]
    assert headings == {"player-01": "dir-right"}
    with pytest.raises(ValueError, match="does not continue"):
        lowlevel.expand_run([move("pos-2-2", "pos-3-2"), move("pos-3-2", "pos-3-3", "dir-down")],
                            {"player-01": "dir-right"})


def test_two_robots_pushes_of_a_big_box_straight_on_are_one_advance_of_each():
    def big(row, name="push-big-to-nongoal", pair=("player-01", "player-02"), way="dir-down"):
        # the pushers on row, the box on the next two rows, pushed down (rows grow downwards)
        cells = ["pos-7-%d" % r for r in (row, row + 1, row + 2)]
        right = ["pos-8-%d" % r for r in (row, row + 1, row + 2)]
        return Step(name, pair + ("big-01", cells[0], right[0], cells[1], right[1], cells[2],
                                  right[2], way, "dir-right"))
    assert lowlevel.continues(big(2), big(3, "push-big-to-goal"))
    assert not lowlevel.continues(big(2), big(4))                       # not from where it ended
    assert not lowlevel.continues(big(2), big(3, pair=("player-01", "player-03")))
    assert not lowlevel.continues(big(2), big(3, way="dir-up"))
    headings = {"player-01": "dir-right", "player-02": "dir-down"}
    groups = lowlevel.expand_run([big(2), big(3), big(4, "push-big-to-goal")], headings)
    assert groups == [[{"robot": "player-01", "kind": "turn", "direction": "right",
                        "quarters": 1, "speed": 0.8}],
                      [{"robot": "player-01", "kind": "stand_still"},
                       {"robot": "player-02", "kind": "stand_still"}],
                      [{"robot": "player-01", "kind": "advance", "distance": 1.5, "speed": 0.3},
                       {"robot": "player-02", "kind": "advance", "distance": 1.5, "speed": 0.3}]]
    assert headings == {"player-01": "dir-down", "player-02": "dir-down"}


def test_moves_without_a_box_go_at_move_speed_and_pushes_at_advance_speed():
    speeds = lowlevel.Speeds(advance=0.3, turn=0.8, cell=0.5, move=0.5)
    assert lowlevel.Speeds(advance=0.25).move == 0.25            # by default as fast as pushes
    move = lambda a, b: Step("move", ("player-01", a, b, "dir-right"))
    push = Step("push-to-nongoal", ("player-01", "stone-01", "pos-2-2", "pos-3-2", "pos-4-2",
                                    "dir-right"))
    headings = {"player-01": "dir-right"}
    [[advance]] = lowlevel.expand(move("pos-1-2", "pos-2-2"), headings, speeds)
    assert advance["speed"] == 0.5 and advance["clear_ahead"]
    [[advance]] = lowlevel.expand(push, headings, speeds)
    assert advance["speed"] == 0.3 and "clear_ahead" not in advance
    [[run]] = lowlevel.expand_run([move("pos-1-2", "pos-2-2"), move("pos-2-2", "pos-3-2")],
                                  headings, speeds)
    assert (run["distance"], run["speed"]) == (1.0, 0.5)
    # onto the grid after a halt: slowly, a box may be ahead
    assert lowlevel.onto_grid(["player-01"], speeds)[0]["speed"] == 0.3


# --- LowToHigh ----------------------------------------------------------------------------

def test_robot_cells_from_odometry_and_pushed_boxes(experiment_3):
    domain, problem = experiment_3
    model = GridModel.from_grid(SokobanGrid.from_problem(problem, domain))
    # player-01 starts at pos-6-3 facing +x; its odometry runs in its own frame
    model.observe("player-01", -0.49, 0.01, math.pi)      # one cell to the -x: pos-5-3
    assert model.robots["player-01"] == (5, 3) and model.headings["player-01"] == "dir-left"
    assert model.stones["stone-01"] == (4, 3)             # it was on pos-5-3: pushed on
    model.observe("player-01", -0.74, 0.0, math.pi)       # still within pos-5-3 (rounding)
    assert model.robots["player-01"] == (5, 3)
    model.observe("player-01", -1.02, 0.0, math.pi)
    assert model.stones["stone-01"] == (3, 3)
    facts = model.facts(problem)
    assert Atom("at", ("player-01", "pos-4-3")) in facts
    assert Atom("at", ("stone-01", "pos-3-3")) in facts
    assert Atom("clear", ("pos-6-3",)) in facts and Atom("clear", ("pos-3-3",)) not in facts
    assert Atom("move-dir", ("pos-2-3", "pos-3-3", "dir-right")) in facts      # static facts


def test_a_run_of_two_cells_pushes_the_stone_two_cells(experiment_3):
    domain, problem = experiment_3
    model = GridModel.from_grid(SokobanGrid.from_problem(problem, domain))
    # player-01 at pos-6-3, stone-01 at pos-5-3: one advance of two cells to the -x
    model.observe("player-01", -1.0, 0.0, math.pi)
    assert model.robots["player-01"] == (4, 3) and model.stones["stone-01"] == (3, 3)
    # a jump that is not along a row or a column pushes nothing
    before = dict(model.stones)
    model.observe("player-01", -1.5, 0.5, math.pi)
    assert model.robots["player-01"] == (3, 2) and model.stones == before


def test_a_big_box_moves_whole_and_reaches_its_goal(experiment_3):
    domain, problem = experiment_3
    model = GridModel.from_grid(SokobanGrid.from_problem(problem, domain))
    # walk both robots to the cells above the big box (player-01 to pos-7-2, player-02 to 8-2)
    model.robots.update({"player-01": (7, 2), "player-02": (8, 2)})
    model.starts.update({"player-01": (3.0, -0.5), "player-02": (3.5, -0.5)})
    model.observe("player-01", 0.0, -0.5, -math.pi / 2)    # down into pos-7-3
    model.observe("player-02", 0.0, -0.5, -math.pi / 2)    # down into pos-8-3
    assert model.bigs["big-01"] == ((7, 4), (8, 4))
    facts = model.facts(problem)
    assert Atom("big-at-goal", ("big-01",)) in facts
    assert Atom("at", ("player-02", "pos-8-3")) in facts


def test_heading_of_yaw():
    assert [heading_of(math.radians(a)) for a in (3, 88, 179, -92, -179)] == [
        "dir-right", "dir-up", "dir-left", "dir-down", "dir-left"]


# --- Monitoring ---------------------------------------------------------------------------

def test_comparisons():
    expected = {Atom("at", ("p", "a")), Atom("clear", ("b",))}
    assert monitoring.standard(expected, {Atom("at", ("p", "a"))})          # missing: fine
    assert not monitoring.standard(expected, expected | {Atom("at", ("s", "c"))})   # extra
    assert not monitoring.strict(expected, {Atom("at", ("p", "a"))})
    assert monitoring.strict(expected, set(expected))
    from pelea.pddl import Literal
    pre = (Literal(Atom("clear", ("b",))), Literal(Atom("at", ("s", "b")), False))
    assert monitoring.effects(set(), expected, pre)
    assert not monitoring.effects(set(), {Atom("at", ("s", "b"))}, pre)
    assert monitoring.comparison("org.pelea.languages.pddl.comparison.StrictPDDLComparison") \
        is monitoring.strict
    with pytest.raises(ValueError):
        monitoring.comparison("fuzzy")


def test_preconditions_of_several_actions():
    domain = load_domain(TWO)
    problem = load_problem(os.path.join(DOMAINS, "experiment-2.pddl"), domain)
    group = [Step("move", ("player-01", "pos-2-2", "pos-3-2", "dir-right")),
             Step("move", ("player-02", "pos-8-2", "pos-7-2", "dir-left"))]
    pre = monitoring.preconditions(domain, problem, group)
    assert {str(lit) for lit in pre} == {
        "(at player-01 pos-2-2)", "(clear pos-3-2)", "(move-dir pos-2-2 pos-3-2 dir-right)",
        "(at player-02 pos-8-2)", "(clear pos-7-2)", "(move-dir pos-8-2 pos-7-2 dir-left)"}


def test_a_busy_hub_does_not_take_queued_heartbeats_for_a_dead_node():
    import time
    from pelea.transport import free_port
    from pelea.core import NodeType
    from pelea.transport import Client, Hub, NodeDied
    port = free_port()
    hub = Hub("127.0.0.1", port, dead_after=1.5)
    client = Client("127.0.0.1", port, "DS1", NodeType.DECISION_SUPPORT)
    try:
        client.register()
        assert hub.receive(5).sender == "DS1"
        time.sleep(3.0)                       # the hub is busy; heartbeats wait in its queue
        assert hub.receive(0.2) is None       # no NodeDied: they are read before judging
        client.close()                        # now the node really goes quiet
        with pytest.raises(NodeDied, match="DS1"):
            hub.receive(4.0)
    finally:
        hub.close()


def test_a_node_silent_for_half_a_second_is_unreachable_then_back_and_a_halt_reaches_it():
    import time
    from pelea.core import NodeType
    from pelea.transport import (UNREACHABLE_AFTER, Client, Hub, LinkChanged, NodeDied,
                                 free_port)
    port = free_port()
    hub = Hub("127.0.0.1", port, dead_after=5.0)
    links, halts = [], []
    client = Client("127.0.0.1", port, "PLAYER-02", NodeType.EXECUTION, on_link=links.append,
                    on_halt=lambda: halts.append(time.monotonic()))
    try:
        client.register()
        assert hub.wait_for(lambda m: m.sender == "PLAYER-02", 5).type == 1   # REGISTER
        deadline = time.monotonic() + 2
        while not links and time.monotonic() < deadline:     # its heartbeat connection
            time.sleep(0.01)
        assert links == [True]
        hub.halt("PLAYER-02")
        deadline = time.monotonic() + 2
        while not halts and time.monotonic() < deadline:
            time.sleep(0.01)
        assert halts
        # the node's heartbeats stop (as when its link goes down): unreachable, not dead
        client._stop.set()
        client._beat.join(2)
        with pytest.raises(LinkChanged) as down:
            hub.wait_for(lambda m: False, 3.0, links=True)
        assert down.value.name == "PLAYER-02" and not down.value.reachable
        # timed from the last heartbeat the hub read: the client's last beat went up to a
        # beat period before its thread stopped, so the thread's end is no reference
        heard = hub.last_seen["PLAYER-02"]
        assert UNREACHABLE_AFTER <= time.monotonic() - heard < UNREACHABLE_AFTER + 0.3
        assert hub.unreachable == {"PLAYER-02"}
        # without links=True the change is kept for later, and the node is not dead yet
        with pytest.raises(TimeoutError):
            hub.wait_for(lambda m: False, 0.5)
        # heard again: back
        again = Client("127.0.0.1", port, "PLAYER-02", NodeType.EXECUTION)
        try:
            with pytest.raises(LinkChanged) as back:
                hub.wait_for(lambda m: False, 3.0, links=True)
            assert back.value.reachable and hub.unreachable == set()
        finally:
            again.close()
        # silent for dead_after: dead
        with pytest.raises(NodeDied, match="PLAYER-02"):
            hub.wait_for(lambda m: False, 8.0)
    finally:
        client.socket.close()
        hub.close()


def test_a_node_heard_by_its_heartbeat_before_it_registers_is_not_taken_for_restarted():
    import time
    from pelea.core import NodeType
    from pelea.transport import Client, Hub, NodeRestarted, free_port
    port = free_port()
    hub = Hub("127.0.0.1", port)
    hub.join_by_heartbeat = True              # a resuming hub
    first = Client("127.0.0.1", port, "L2H", NodeType.LOW_TO_HIGH)
    second = None
    try:
        deadline = time.monotonic() + 3
        while "L2H" not in hub.nodes and time.monotonic() < deadline:
            hub.receive(0.1)
        assert hub.nodes.get("L2H") == NodeType.LOW_TO_HIGH      # taken in by its heartbeat
        first.register()                      # the same process's REGISTER, after it
        assert hub.wait_for(lambda m: m.type == 1, 3).sender == "L2H"
        assert hub.restarted == []
        second = Client("127.0.0.1", port, "L2H", NodeType.LOW_TO_HIGH)    # a new process
        second.register()
        with pytest.raises(NodeRestarted):
            hub.wait_for(lambda m: False, 3)
    finally:
        first.close()
        if second is not None:
            second.close()
        hub.close()


def test_a_resuming_hub_keeps_a_message_for_a_node_it_knows_by_its_heartbeat_only():
    """A resuming hub takes a node in by its heartbeat, whose own connection may come a
    moment later: what the hub sends it meanwhile (START, a move) waits for that connection,
    instead of being dropped (the resumed run then waited for ever for the move's report)."""
    import time
    import zmq
    from pelea.core import Message, Msg, NodeType
    from pelea.transport import Hub, free_port
    port = free_port()
    hub = Hub("127.0.0.1", port)
    hub.join_by_heartbeat = True
    context = zmq.Context.instance()
    beat = context.socket(zmq.DEALER)
    beat.setsockopt(zmq.IDENTITY, b"PLAYER-01#heartbeat")
    beat.connect("tcp://127.0.0.1:%d" % port)
    main = None
    try:
        deadline = time.monotonic() + 3
        while "PLAYER-01" not in hub.nodes and time.monotonic() < deadline:
            beat.send(b"%d 0123456789abcdef" % int(NodeType.EXECUTION))
            hub.receive(0.1)
        assert hub.nodes.get("PLAYER-01") == NodeType.EXECUTION
        request = hub.send("PLAYER-01", Message(int(Msg.EXECUTEPLAN), "M1",
                                                int(NodeType.MONITORING)))
        main = context.socket(zmq.DEALER)
        main.setsockopt(zmq.IDENTITY, b"PLAYER-01")
        main.connect("tcp://127.0.0.1:%d" % port)
        main.send_multipart(Message(int(Msg.REGISTER), "PLAYER-01", int(NodeType.EXECUTION),
                                    content="0123456789abcdef").encode())
        assert hub.wait_for(lambda m: m.type == Msg.REGISTER, 3).sender == "PLAYER-01"
        assert main.poll(3000), "the message kept for PLAYER-01 never came"
        got = Message.decode(main.recv_multipart())
        assert (got.type, got.request) == (Msg.EXECUTEPLAN, request)
    finally:
        beat.close(0)
        if main is not None:
            main.close(0)
        hub.close()


def test_a_client_hears_that_the_hub_is_gone_and_back():
    import time
    from pelea.core import NodeType
    from pelea.transport import Client, Hub, free_port
    port = free_port()
    hub = Hub("127.0.0.1", port)
    links = []
    client = Client("127.0.0.1", port, "DS1", NodeType.DECISION_SUPPORT,
                    on_link=lambda up: links.append((up, time.monotonic())))
    try:
        def wait(count):
            deadline = time.monotonic() + 3
            while len(links) < count and time.monotonic() < deadline:
                time.sleep(0.01)
            assert len(links) == count, links
        wait(1)
        assert links[0][0] and client.hub_reachable
        gone = time.monotonic()
        hub.close()
        wait(2)
        assert not links[1][0] and not client.hub_reachable and links[1][1] - gone < 1.0
        hub = Hub("127.0.0.1", port)
        wait(3)
        assert links[2][0] and client.hub_reachable
    finally:
        client.close()
        hub.close()


def test_merge_starts_every_robots_moves_together():
    a = lowlevel.expand(Step("move", ("player-01", "x", "y", "dir-right")), {"player-01": "dir-right"})
    b = lowlevel.expand(Step("move", ("player-02", "x", "y", "dir-up")), {"player-02": "dir-right"})
    merged = lowlevel.merge([a, b])
    assert [[(m["robot"], m["kind"]) for m in g] for g in merged] == [
        [("player-01", "advance"), ("player-02", "turn")], [("player-02", "advance")]]


# --- failed actions ---------------------------------------------------------------------------

def test_a_push_that_fails_twice_the_same_way_holds_its_cell_blocked(experiment_3):
    from pelea.pddl.plan import ground
    domain, problem = experiment_3
    state = frozenset(problem.init)
    push = ground(domain, problem, Step("push-to-nongoal", (
        "player-01", "stone-01", "pos-6-3", "pos-5-3", "pos-4-3", "dir-left")))
    memory = monitoring.FailureMemory(["player-01", "player-02"])
    clear = Atom("clear", ("pos-4-3",))
    assert clear in state
    stalled = monitoring.Failure("player-01", "stalled")
    assert memory.failed(push, [stalled], state) == []                   # once: may be chance
    assert memory.failed(push, [monitoring.Failure("player-01", "timeout")], state) == []
    [hold] = memory.failed(push, [stalled], state)                       # twice the same way
    assert hold.cell_fact == clear and hold.why == "player-01 stalled"
    held, dropped = memory.apply(state)
    assert clear not in held and dropped == []
    assert set(state) - set(held) == {clear}
    # the stone moves (e.g. pushed some other way): the hold is dropped
    moved = (state - {Atom("at", ("stone-01", "pos-5-3"))}) | {Atom("at", ("stone-01",
                                                                         "pos-5-2"))}
    held, dropped = memory.apply(moved)
    assert clear in held and dropped == [hold] and memory.holds == []
    # a robot without sensor readings or motors says nothing about the way: no hold
    for code in ("no_sensors", "motors_off"):
        reason = monitoring.Failure("player-01", code)
        assert [memory.failed(push, [reason], state) for _ in range(3)] == [[], [], []]
    assert memory.holds == []


def test_holds_can_be_released_by_what_made_them(experiment_3):
    from pelea.pddl.plan import ground
    domain, problem = experiment_3
    state = frozenset(problem.init)
    move = ground(domain, problem, Step("move", ("player-02", "pos-7-4", "pos-7-3", "dir-up")))
    push = ground(domain, problem, Step("push-to-nongoal", (
        "player-01", "stone-01", "pos-6-3", "pos-5-3", "pos-4-3", "dir-left")))
    memory = monitoring.FailureMemory(["player-01", "player-02"])
    for _ in range(2):
        memory.failed(move, [monitoring.Failure("player-02", "blocked")], state)   # the sonar
        memory.failed(push, [monitoring.Failure("player-01", "stalled")], state)   # the box
    assert len(memory.holds) == 2
    sonar = lambda h: all(r.code == "blocked" for r in h.reasons)
    [released] = memory.release(sonar)
    assert released.action == str(move.step) and [h.action for h in memory.holds] == [
        str(push.step)]


# --- a state with no plan: what the model did not predict ------------------------------------

def test_an_observed_state_names_the_cells_only_the_sonar_blocked_and_what_moved():
    from pelea.sokoban import read_map
    grid = read_map("######\n#@ $.#\n#    #\n######")
    model = GridModel.from_grid(grid)
    model.obstacles.add((3, 3))                      # a sonar obstacle, nothing known in it
    problem = type("P", (), {"init": ()})()
    state = model.facts(problem)
    assert monitoring.unexplained_obstacles(grid, state) == ["pos-3-3"]
    predicted = state
    model.obstacles.clear()
    model.robots["player-01"] = (2, 3)
    observed = model.facts(problem)
    assert monitoring.unexplained_obstacles(grid, observed) == []
    assert monitoring.position_differences(predicted, observed) == [
        ("player-01", ("pos-2-3",), ("pos-2-2",))]


def test_forgetting_the_sonar_obstacles_clears_them_and_their_echoes(experiment_3):
    domain, problem = experiment_3
    model = GridModel.from_grid(SokobanGrid.from_problem(problem, domain))
    model.obstacles.update({(3, 3), (4, 4)})
    model.sightings[(5, 5)] = {("player-01", 3, 0.7)}
    assert model.forget_obstacles() == {(3, 3), (4, 4)}
    assert model.obstacles == set() and model.sightings == {}


def test_the_box_centres_a_guarded_advance_gets_are_the_boxes_cells_and_nothing_else(
        experiment_3):
    from pelea.sokoban import cell_centre
    domain, problem = experiment_3
    grid = SokobanGrid.from_problem(problem, domain)
    boxes = {n for n, _ in grid.stones} | {n for n, _ in grid.bigs}
    cells = [c for _, c in grid.stones] + [c for _, pair in grid.bigs for c in pair]
    assert grid.bigs and len(cells) >= 3
    assert monitoring.box_centres(problem.init, boxes, 0.5) == sorted(cell_centre(c, 0.5)
                                                                      for c in cells)
    # a stone pushed one cell: where the state has it
    stone, cell = grid.stones[0]
    moved = (set(problem.init) - {Atom("at", (stone, "pos-%d-%d" % cell))}) | {
        Atom("at", (stone, "pos-%d-%d" % (cell[0] + 1, cell[1])))}
    assert cell_centre((cell[0] + 1, cell[1]), 0.5) in monitoring.box_centres(moved, boxes, 0.5)
    assert cell_centre(cell, 0.5) not in monitoring.box_centres(moved, boxes, 0.5)


def test_the_boxes_that_jobs_under_way_push_are_no_landmarks():
    boxes = {"stone-01", "stone-02", "big-01"}
    push = monitoring.Job([3], [Step("push", ("player-01", "stone-01", "pos-2-2", "pos-3-2",
                                             "pos-4-2", "dir-right"))], [], [])
    joint = monitoring.Job([4], [Step("push-big", ("player-02", "player-03", "big-01", "a",
                                                  "b", "c", "d", "e", "f", "dir-up"))], [], [])
    walk = monitoring.Job([5], [Step("move", ("player-04", "pos-5-5", "pos-5-4", "dir-up"))],
                          [], [])
    assert monitoring.moved_boxes([push, joint, walk], boxes) == {"stone-01", "big-01"}
    assert monitoring.moved_boxes([walk], boxes) == set()


def test_a_turn_that_did_not_end_facing_its_actions_way_is_unfinished():
    step = Step("push-big", ("player-01", "player-02", "big-01", "a", "b", "c", "d", "e",
                             "f", "dir-down"))
    groups = lowlevel.expand(step, {"player-01": "dir-right", "player-02": "dir-down"})
    job = monitoring.Job([4], [step], [], groups)
    assert [a["robot"] for a in groups[0]] == ["player-01"]         # only player-01 turns
    # cut off before half way: still facing right; player-02 did not turn at all
    assert job.unfinished_turns({"player-01": "dir-right", "player-02": "dir-right"}) == [
        "player-01"]
    assert job.unfinished_turns({"player-01": "dir-down", "player-02": "dir-down"}) == []
    job.cursor = 1                                                  # the advance: no turns
    assert job.unfinished_turns({"player-01": "dir-right"}) == []


def test_a_push_that_stalled_past_the_cell_border_moved_its_box_on():
    # a robot on pos-2-2 pushes the stone on pos-3-2 right; it stalls 0.46 m on (its
    # estimate short of the target: the stone met the wall beyond pos-4-2) and backs off
    from pelea.sokoban import read_map
    grid = read_map("######\n#@$.##\n######")
    for stall_x, stone in ((0.96, (4, 2)),
                           # 0.2 m on: the robot never entered the stone's cell
                           (0.7, (3, 2)),
                           # 0.3 m on: the stone is across pos-3-2 and pos-4-2; pos-3-2 is
                           # not free, and the model keeps the stone there (pushed again
                           # from behind, it goes onto pos-4-2's centre)
                           (0.8, (3, 2))):
        model = GridModel.from_grid(grid)
        model.observe("player-01", 0.5, -0.5, 0.0, "map", stalled_at=(stall_x, -0.5))
        assert model.stones["stone-01"] == stone and model.robots["player-01"] == (2, 2), \
            stall_x

