"""Monitoring: the hub and the run's driver (its pure logic: pelea/monitoring.py,
pelea/partial_order.py, pelea/bound.py)."""
import dataclasses
import math
import os
import time
from typing import Dict

from lxml import etree

from .. import bound, journal, keys, lowlevel, monitoring, partial_order, xpddl
from ..config import ConfigError
from ..core import BLOCK, DEADEND, ERROR, OUTCOME_NAMES, SOLVED, Message, Msg, NodeType
from ..pddl import Atom, Literal, PlanError, ground, replay
from ..sokoban import GridError, SokobanGrid, location_name, parse_location
from ..transport import UNREACHABLE_AFTER, Hub, LinkChanged, NodeDied, NodeRestarted
from .client import load_world, log


RUN_NOTE = " (in one run with action %d)"
# s: a robot's report that reaches Monitoring later than this after its move ended is logged
# (the whole chain Controller -> Execution -> hub is to keep up; same clock on one machine,
# synchronised clocks across hosts)
LATE_REPORT = 0.1


class Monitoring:
    """The hub and the run's driver."""

    LOOK_READINGS = 3        # readings of every robot in a second look (plan_or_look_again)
    LOOK_INTERVAL = 0.3      # s between them: 3 SIPs, fresh sonar

    def __init__(self, config, name):
        self.config = config
        self.name = name
        self.network = config.network(name)
        self.domain_file, self.domain, self.problem = load_world(config)
        self.compare = monitoring.comparison(config.get(name, "COMPARISON_CLASS", "standard"))
        # sequential: the thesis's one action at a time; parallel: the plan's partial order,
        # each action started as soon as the actions it must follow have finished
        mode = config.get(name, "EXECUTION_MODE", "sequential").strip().lower()
        if mode not in ("sequential", "parallel"):
            raise ConfigError("%s: %s.EXECUTION_MODE = %r is neither sequential nor parallel"
                              % (config.where(name, "EXECUTION_MODE"), name, mode))
        self.parallel = mode == "parallel"
        self.max_replans = config.integer(name, "MAX_REPLANS", 10)
        # a robot's consecutive actions in one direction go as one advance of up to this many
        # cells (1: cell by cell, as the thesis did)
        self.max_run = config.integer(name, "MAX_RUN", 4)
        if self.max_run < 1:
            raise ConfigError("%s: %s.MAX_RUN = %d: it must be 1 or more" % (
                config.where(name, "MAX_RUN"), name, self.max_run))
        self.reply_timeout = config.number(name, "REPLY_TIMEOUT", 300.0)
        self.output = config.path_value("GENERAL", "OUTPUT_DIR")
        self.record = monitoring.RunRecord(config.get("GENERAL", "NAME", self.problem.name),
                                           self.domain.name, self.problem.name)
        self.headings = {}
        self.debug = config.flag("GENERAL", "DEBUG")
        # below this voltage a robot is brought to its home cell (its Execution block's HOME,
        # by default its start cell) and the run stops
        self.battery_min = config.number(name, "BATTERY_MIN", 11.0)
        grid = self.grid = SokobanGrid.from_problem(self.problem, self.domain)
        self.predicted = self.problem.init    # the state the plan last predicted
        self.journal = None                   # the run's journal, opened by run()
        self.known = self.problem.init        # LowToHigh's last state: its model, as facts
        self.model_lost = False               # LowToHigh restarted: give it self.known
        self.resumed = None                   # the journal's Resumption, when resuming
        self.phase = None                     # the run's phase (monitoring.PHASES)
        self.bound_before = 0.0               # s: the physical limit before a resume
        self.homes = dict(grid.players)
        for execution in config.nodes_of_type(NodeType.EXECUTION):
            home = config.get(execution, "HOME")
            if home is None:
                continue
            try:
                cell = parse_location(home.strip())
            except GridError:
                cell = None
            if cell not in grid.floor:
                raise ConfigError("%s: %s.HOME = %r is not a floor cell (pos-COLUMN-ROW) of %s"
                                  % (config.where(execution, "HOME"), execution, home,
                                     self.problem.name))
            self.homes[execution.lower()] = cell
        self.cell = config.number("GENERAL", "CELL_SIZE", 0.5)
        self.boxes = {n for n, _ in grid.stones} | {n for n, _ in grid.bigs}
        self.homing = None                   # (robot, voltage, home cell name)
        self.failures = monitoring.FailureMemory(n for n, _ in grid.players)
        # the physical limit of what is executed, from each robot's reported limits
        self.bound = bound.BoundTracker()
        self.limits: Dict[str, bound.Limits] = {}
        key = config.mission_key()
        self.hub = Hub(config.get("GENERAL", "IP"), config.integer("GENERAL", "PORT"), name,
                       key=key, log=self.log)
        if key is None:
            self.log("no KEY_FILE: any process that reaches %s:%s can join the hub "
                     "(docs/security.md)" % (config.get("GENERAL", "IP"),
                                             config.get("GENERAL", "PORT")))
        else:
            self.log("hub: CURVE, mission key %s" % keys.fingerprint(key))

    def log(self, text):
        log(self.name, text)

    # --- requests through the hub -----------------------------------------------------------
    def ask(self, node_type, kind, content, reply_kind):
        """The request to every node of node_type, and their replies {name: message}. content
        may be a function of no arguments giving it: a node that is restarted before it
        replies is asked again, with the content made anew (it may depend on what the
        restart lost)."""
        targets = self.hub.names_of(node_type)
        make = content if callable(content) else lambda: content
        send = lambda target, text: self.hub.send(target, Message(
            int(kind), self.name, int(NodeType.MONITORING), target, int(node_type), text))
        text = make()
        if self.debug:
            self.log("-> %s to %s (%d bytes)" % (Msg(kind).name, ", ".join(targets),
                                                 len(text or "")))
        requests = {target: send(target, text) for target in targets}

        def again(target):
            self.log("    asking %s again (%s)" % (target, Msg(kind).name))
            return send(target, make())
        replies = {}
        while requests:
            m = self.next_reply(requests, reply_kind, again, moving=kind == Msg.EXECUTEPLAN)
            del requests[m.sender]
            replies[m.sender] = m
            if self.debug:
                self.log("<- %s (%d bytes)" % (m.describe(), len(m.content or "")))
        return replies

    def next_reply(self, requests, reply_kind, again, moving, on_link_down=lambda: None):
        """The next reply of reply_kind that answers requests[its sender] ({node: request
        id}, updated as nodes are asked again; a reply to an earlier request is dropped).
        A node that was restarted lost its request: again(name) sends it anew (-> its id).
        An Execution whose link went down is waited for; once it is back, it is asked where
        its robot is now (what it sent or was sent meanwhile may be lost). moving: the
        requests move robots, and while one robot cannot be reached every other one of them
        is halted (no robot goes on alone, e.g. into a big box the two push together);
        on_link_down() is called then."""
        while True:
            try:
                return self.hub.wait_for(lambda m: m.type == reply_kind and m.answers is not None
                                         and requests.get(m.sender) == m.answers,
                                         self.reply_timeout, links=True)
            except NodeRestarted as e:
                self.restarted(e.name)
                if e.name in requests:
                    self.hub.forget(requests[e.name])
                    requests[e.name] = again(e.name)
            except LinkChanged as e:
                if self.hub.nodes.get(e.name) != NodeType.EXECUTION:
                    continue              # no robot: it is waited for as any node
                self.journal_write("link", node=e.name, reachable=e.reachable)
                if e.reachable:
                    self.log("the link to %s is back" % e.name)
                    if e.name in requests:
                        self.log("    asking %s where its robot is now" % e.name)
                        self.hub.forget(requests[e.name])
                        requests[e.name] = self.sense(e.name)
                    continue
                others = sorted(n for n in requests if n != e.name) if moving else []
                self.log("the link to %s is down (not heard from for %.1f s)%s" % (
                    e.name, UNREACHABLE_AFTER, ": halting %s" % ", ".join(others)
                    if others else ""))
                for name in others:
                    self.hub.halt(name)
                if moving:
                    on_link_down()

    def sense(self, name):
        """GETSENSORS to one Execution -> the request id."""
        return self.hub.send(name, Message(int(Msg.GETSENSORS), self.name,
                                           int(NodeType.MONITORING), name,
                                           int(NodeType.EXECUTION)))

    def executions_down(self):
        """The Executions whose link is down now."""
        return sorted(self.hub.unreachable & set(self.hub.names_of(NodeType.EXECUTION)))

    def wait_for_links(self):
        """Until every Execution can be reached (NodeDied after the hub's dead_after)."""
        down = self.executions_down()
        if down:
            self.log("waiting for the link to %s" % ", ".join(down))
            self.hub.wait_until_reachable(down)
        # the changes seen meanwhile are over: every Execution is reachable now
        for e in self.hub.link_events:
            if self.hub.nodes.get(e.name) == NodeType.EXECUTION and e.reachable:
                self.log("the link to %s is back" % e.name)
                self.journal_write("link", node=e.name, reachable=True)
        self.hub.link_events = [e for e in self.hub.link_events
                                if self.hub.nodes.get(e.name) != NodeType.EXECUTION]

    def ask_one(self, node_type, kind, content, reply_kind):
        return next(iter(self.ask(node_type, kind, content, reply_kind).values()))

    def wait_for_network(self, timeout=None):
        counts = lambda: {t: len(self.hub.names_of(t)) for t in self.network}
        wanted = {t: c for t, c in self.network.items() if t != NodeType.MONITORING}
        self.log("waiting for %s" % ", ".join("%d %s" % (c, t.name) for t, c in wanted.items()))
        deadline = None if timeout is None else time.monotonic() + timeout
        while any(counts()[t] < c for t, c in wanted.items()):
            if deadline is not None and time.monotonic() > deadline:
                raise TimeoutError("the network did not complete: %s" % counts())
            m = self.hub.receive(0.5)
            if m is not None and m.type == Msg.REGISTER:
                self.log("registered %s (%s)" % (m.sender, NodeType(m.sender_type).name))
        self.hub.restarted.clear()     # before START, a node started twice has lost nothing
        self.hub.broadcast(Message(int(Msg.START), self.name, int(NodeType.MONITORING)))

    def resume(self, r):
        """This Monitoring was started again on a mission whose journal has no result (the
        one before died): the run counts what was verified, LowToHigh gets where everything
        last was (boxes are remembered, not sensed; LowToHigh may have been restarted too),
        and the first plan is a replan from the observed state."""
        self.record.executed_actions = len(r.actions)
        self.record.pushes = r.pushes
        self.record.planning_episodes = list(r.episodes)
        self.record.restarts = r.restarts + 1
        self.record.low_level_moves = r.low_level_moves
        self.bound_before = r.bound
        self.headings = dict(r.headings)
        if r.positions:
            self.known = self.predicted = frozenset(
                Atom("big-at" if len(cells) == 2 else "at", (thing, cell))
                for thing, cells in r.positions.items() for cell in cells)
            self.model_lost = True
        self.log("resuming the mission of %s: %d actions verified before, %d replans; "
                 "Monitoring started again %d time(s)" % (
                     self.journal.path, len(r.actions), r.replans, r.resumes + 1))
        self.journal_write("resume", executed_actions=len(r.actions), positions=r.positions)

    def restarted(self, name):
        """A node registered again after a restart (pelea-launch supervises the nodes): what
        it held is gone. LowToHigh held the model (where the boxes are: they are remembered,
        not sensed), so the next translation gives it the model again."""
        kind = self.hub.nodes[name]
        self.record.restarts += 1
        self.log("%s (%s) was restarted and registered again" % (name, kind.name))
        self.journal_write("restart", node=name, kind=kind.name)
        if kind == NodeType.LOW_TO_HIGH:
            self.model_lost = True

    # --- the steps of a run ---------------------------------------------------------------------
    def translate(self, reports, forget_obstacles=False):
        for robot, report in reports.items():
            sensors = report.get("sensors") or {}
            if any(f in sensors for f in bound.LIMIT_FIELDS):
                self.limits[robot.lower()] = bound.Limits.from_sensors(sensors)
        def request():
            low = [xpddl.low_state_to_xml(reports, forget_obstacles)]
            if self.model_lost:         # a restarted LowToHigh: where everything last was
                low.append(xpddl.model_to_xml(self.problem, self.known))
            return xpddl.document(*low)
        reply = self.ask_one(NodeType.LOW_TO_HIGH, Msg.TRANSLATELTH, request,
                             Msg.TRANSLATELTH_RES)
        self.model_lost = False
        items = xpddl.read(reply.content)
        self.headings = xpddl.headings_from_xml(items["headings"])
        self.known = xpddl.state_from_xml(items["state"])
        state, dropped = self.failures.apply(self.known)
        for hold in dropped:
            self.log("    %s is no longer held blocked (the world around it changed)"
                     % hold.cell_fact.args[0])
        return state

    def gather(self, kind, content):
        replies = self.ask(NodeType.EXECUTION, kind, content, Msg.GETSENSORS_RES)
        reports = {}
        for m in replies.values():
            reports.update(xpddl.low_state_from_xml(xpddl.item(m.content, "state")))
        return reports

    def plan(self, state, kind, target):
        """Decision Support's plan from state to target's goals, as a Schedule (None: no plan)."""
        t0 = time.monotonic()
        content = xpddl.document(xpddl.state_to_xml(target, state),
                                 xpddl.domain_to_xml(self.domain))
        reply_kind = Msg.GETPLANINFO_RES if kind == Msg.GETPLANINFO else Msg.REPAIRORREPLAN_RES
        reply = self.ask_one(NodeType.DECISION_SUPPORT, kind, content, reply_kind)
        seconds = time.monotonic() - t0
        items = xpddl.read(reply.content)
        self.record.planning_episodes.append({"type": "PLANNING" if kind == Msg.GETPLANINFO
                                              else "REPLANNING", "time": seconds})
        if "error" in items:
            code, text = xpddl.error_from_xml(items["error"])
            self.log("no plan: %s" % text)
            for hold in self.failures.holds:
                self.log("    while %s is held blocked: %s failed twice (%s)" % (
                    hold.cell_fact.args[0], hold.action, hold.why))
            return None
        steps = [s for g in xpddl.plans_from_xml(items["plans"]) for s in g]
        if self.parallel:
            schedule = partial_order.Schedule.partial(self.domain, self.problem, steps)
        else:
            schedule = partial_order.Schedule.sequential(steps)
        self.bound.new_episode(schedule.before)
        self.journal_write("plan", kind="planning" if kind == Msg.GETPLANINFO else "replanning",
                           steps=[str(s) for s in steps], seconds=round(seconds, 3))
        levels = schedule.levels()
        self.log("plan (%d actions%s, %.2f s):" % (
            len(steps), ", %d parallel steps" % len(levels) if self.parallel else "", seconds))
        for i, group in enumerate(levels, 1):
            self.log("  %3d %s" % (i, "  ".join(str(s) for s in group)))
        return schedule

    def execution_names(self, robots):
        """The Execution nodes of these robots (an Execution is named after its player)."""
        names = {n.lower(): n for n in self.hub.names_of(NodeType.EXECUTION)}
        missing = sorted(set(robots) - set(names))
        if missing:
            raise RuntimeError("no Execution node for %s" % ", ".join(missing))
        return [names[r] for r in sorted(robots)]

    def start_job(self, schedule, j, in_flight):
        """Action j, with the actions that go straight on from it (a run, done in one
        advance), to the Low-level planner and its first group to the robots; in_flight: the
        jobs under way."""
        run = schedule.run_from(j, lowlevel.continues, self.max_run)
        steps = [schedule.steps[i] for i in run]
        for i, step in zip(run, steps):
            schedule.start(i)
            self.log("action %d of %d: %s%s" % (i + 1, len(schedule.steps), step,
                                                "" if i == j else RUN_NOTE % (j + 1)))
        request = xpddl.document(xpddl.action_plan_to_xml(steps, self.domain, self.problem,
                                                          run=len(run) > 1),
                                 xpddl.headings_to_xml(self.headings))
        reply = self.ask_one(NodeType.LOW_LEVEL_PLANNER, Msg.TRANSLATEHTL, request,
                             Msg.TRANSLATEHTL_RES)
        job = monitoring.Job(run, steps, [ground(self.domain, self.problem, s) for s in steps],
                             xpddl.low_actions_from_xml(xpddl.item(reply.content,
                                                                   "action-plan")))
        self.journal_write("dispatch", indices=run, actions=[str(s) for s in steps])
        self.send_group(job, in_flight)
        return job

    def send_group(self, job, in_flight):
        """The job's next low-level group to its robots' Executions, one send after the other
        (a joint push starts both robots together: nothing waits between the two sends). In
        the sequential mode every Execution gets it, as in the thesis; the others stand still.
        in_flight: the jobs under way (with or without this one)."""
        group = job.groups[job.cursor]
        self.log("    low level: %s (action %d)" % (", ".join(lowlevel.describe(a) for a in group),
                                                     job.indices[0] + 1))
        # a move's sonar guard hears boxes beside the way (a real sonar's cone is wide):
        # it gets where the model has them; every move's localiser gets the boxes that
        # stand still meanwhile (not those that this job or another under way pushes)
        boxes = monitoring.box_centres(self.known, self.boxes, self.cell)
        still = monitoring.box_centres(self.known, self.boxes - monitoring.moved_boxes(
            list(in_flight) + [job], self.boxes), self.cell)
        group = [dict(a, occupied=boxes) if a.get("clear_ahead") and boxes else a
                 for a in group]
        # an empty list too: "no box stands still" must reach the localiser, which would
        # otherwise keep the boxes it had, among them the one this move pushes
        group = [dict(a, landmarks=still) if a["kind"] in ("advance", "turn") else a
                 for a in group]
        self.record.low_level_moves += len(group)
        self.bound.dispatched(job.indices, group, self.limits)
        if self.parallel:
            targets = self.execution_names({a["robot"].lower() for a in group})
        else:
            targets = self.hub.names_of(NodeType.EXECUTION)
        content = xpddl.to_text(xpddl.low_actions_to_xml([group]))
        job.reports = {}
        self.send_moves(job, targets, content)

    def send_moves(self, job, targets, content):
        """EXECUTEPLAN (content) to the Executions targets, whose reports the job waits for
        (they are added to job.reports)."""
        job.waiting = set(targets)
        job.requests = {target: self.hub.send(target, Message(
            int(Msg.EXECUTEPLAN), self.name, int(NodeType.MONITORING), target,
            int(NodeType.EXECUTION), content)) for target in targets}

    def recentre(self, job):
        """A job halted while a link was down: once every Execution can be reached, the
        robots that were advancing go onto the nearest grid point of their way, together (an
        advance of 0 m: the two pushers of a big box go the same way), so that the job is
        judged, and the next moves start, on the grid. A halted turn is judged as it is."""
        job.recentred = True
        self.wait_for_links()
        moves = lowlevel.onto_grid(a["robot"] for a in job.groups[job.cursor]
                                   if a["kind"] == "advance")
        if not moves:
            return False
        self.log("    onto the grid after the halt: %s" % ", ".join(
            a["robot"] for a in moves))
        targets = self.execution_names({a["robot"].lower() for a in moves})
        # the halted reports stay; the new ones replace those of the robots that move
        self.send_moves(job, targets, xpddl.to_text(xpddl.low_actions_to_xml([moves])))
        return True

    def next_report(self, jobs):
        """The next Execution report of a job in flight -> that job, with the report added."""
        waiting = {name: job for job in jobs for name in job.waiting}
        requests = {name: job.requests[name] for name, job in waiting.items()}

        def again(name):
            # its move's report is lost with it: the restarted Execution reports where its
            # robot is now (its Controller stopped the robot when the connection dropped),
            # and the job is judged from that, not repeated
            self.log("    asking %s where its robot is now" % name)
            return self.sense(name)

        def halted():
            for job in jobs:
                job.halted = True
        try:
            m = self.next_reply(requests, Msg.GETSENSORS_RES, again, True, halted)
        finally:
            for name, request in requests.items():
                waiting[name].requests[name] = request
        job = waiting[m.sender]
        job.waiting.discard(m.sender)
        reports = xpddl.low_state_from_xml(xpddl.item(m.content, "state"))
        for robot, report in reports.items():
            if report.get("ended") is not None:
                lag = time.time() - report["ended"]
                self.record.report_lag(lag)
                if lag > LATE_REPORT:
                    self.log("    the report of %s came %.0f ms after its move ended"
                             % (robot, 1000 * lag))
        job.reports.update(reports)
        return job

    def journal_write(self, event, **fields):
        """A record in the run's journal (pelea/journal.py), when the run has an OUTPUT_DIR,
        with the phase of the run it was written in."""
        if self.journal is not None:
            self.journal.write(event, phase=self.phase, **fields)

    def run(self):
        if self.output:
            os.makedirs(self.output, exist_ok=True)
            path = os.path.join(self.output, journal.FILE_NAME)
            if os.path.exists(path):
                self.resumed = journal.unfinished(journal.read(path)[0])
            self.journal = journal.Journal(path)
            if self.resumed:
                self.resume(self.resumed)
            else:
                self.journal_write("start", problem=self.problem.name, domain=self.domain.name,
                                   mode="parallel" if self.parallel else "sequential")
        self.hub.join_by_heartbeat = self.resumed is not None
        try:
            self.wait_for_network()
            self.record.mission_started = self.resumed.started if self.resumed else time.time()
            outcome = self.drive()
        except NodeDied as e:
            self.log("stopping the run: %s" % e)
            self.record.message = str(e)
            outcome = ERROR
        except (TimeoutError, RuntimeError, PlanError, xpddl.XpddlError) as e:
            self.log("stopping the run: %s" % e)
            self.record.message = str(e)
            outcome = BLOCK if isinstance(e, TimeoutError) else ERROR
        self.record.result = outcome
        self.record.mission_bound = self.bound_before + self.bound.seconds()
        self.journal_write("result", outcome=OUTCOME_NAMES[outcome], message=self.record.message,
                           executed_actions=self.record.executed_actions)
        self.log("result: %s; %d actions (%d pushes), %d low-level moves, %d replans"
                 % (OUTCOME_NAMES[outcome], self.record.executed_actions, self.record.pushes,
                    self.record.low_level_moves, max(0, len(self.record.planning_episodes) - 1)))
        if self.record.mission_ended:
            mission = self.record.mission_ended - self.record.mission_started
            self.log("mission time %.1f s; its physical limit %.1f s (x%.2f)" % (
                mission, self.record.mission_bound, mission / self.record.mission_bound
                if self.record.mission_bound else math.inf))
        if self.record.report_lag_max is not None:
            self.log("the latest report reached Monitoring %.0f ms after its move ended"
                     % (1000 * self.record.report_lag_max))
        self.write_results()
        if self.journal is not None:
            self.journal.close()
        self.hub.broadcast(Message(int(Msg.STOP), self.name, int(NodeType.MONITORING)))
        time.sleep(0.5)                       # let STOP leave before the socket closes
        self.hub.close()
        return 0 if outcome == SOLVED else 1

    def drive(self):
        """The run, phase after phase (monitoring.PHASES), until an outcome."""
        run = monitoring.Run()
        phase = "sensing"
        while phase in monitoring.PHASES:
            if phase != self.phase and self.debug:
                self.log("phase: %s" % phase)
            self.phase = phase
            phase = getattr(self, "phase_" + phase)(run)
        return phase

    def phase_sensing(self, run):
        if self.resumed:
            # the Executions halted their robots when the Monitoring before this one died,
            # perhaps mid-move: they go onto the grid first (together: two may push a box)
            robots = sorted(n for n, _ in self.grid.players)
            self.log("onto the grid before resuming: %s" % ", ".join(robots))
            self.gather(Msg.EXECUTEPLAN, xpddl.to_text(xpddl.low_actions_to_xml(
                [lowlevel.onto_grid(robots)])))
        reports = self.gather(Msg.GETSENSORS, None)
        if self.debug:                       # PU-003: the sensors in XML, then the state
            self.log("sensors (XPDDL, low level):\n" + etree.tostring(
                xpddl.low_state_to_xml(reports), pretty_print=True, encoding="unicode"))
        run.state = self.translate(reports)
        self.log("initial state from the sensors: %d facts" % len(run.state))
        if self.debug:
            self.log("high-level state (XPDDL):\n" + etree.tostring(
                xpddl.state_to_xml(self.problem, run.state), pretty_print=True,
                encoding="unicode"))
        self.check_batteries(reports)
        run.target = self.target()
        run.plan_kind = Msg.REPAIRORREPLAN if self.resumed else Msg.GETPLANINFO
        return "planning"

    def phase_planning(self, run):
        run.schedule, run.state = self.plan_or_look_again(run.state, run.plan_kind, run.target)
        run.why = None
        return "dispatching" if run.schedule is not None else DEADEND

    def phase_dispatching(self, run):
        if run.why is None and self.homing and run.target is self.problem:
            run.why = "low battery"
        down = self.executions_down()
        if run.why is None and down:
            # no robot starts while another cannot be reached: replan once all can be
            run.why = "the link to %s went down" % ", ".join(down)
        if run.why is None:
            for j in run.schedule.ready():
                run.jobs.append(self.start_job(run.schedule, j, run.jobs))
        if run.jobs:
            return "judging"
        if run.target.goal_holds(run.state):
            return "finishing"
        # the world differs from the expectation, the plan ended without the goals, or a
        # robot must go home: replan from the observed state once all stopped
        return "homing" if self.homing and run.target is self.problem else "replanning"

    def phase_replanning(self, run):
        self.wait_for_links()
        why = run.why or "the plan ended without the goals"
        if run.replans >= self.max_replans:
            self.record.message = "giving up after %d replans (MAX_REPLANS); the last " \
                "reason to replan: %s" % (run.replans, why)
            self.log(self.record.message)
            return DEADEND
        run.replans += 1
        run.target = self.target()
        self.log("replan %d from the observed state (%s)" % (run.replans, why))
        self.journal_write("replan", number=run.replans, why=why)
        run.plan_kind = Msg.REPAIRORREPLAN
        return "planning"

    phase_homing = phase_replanning      # the same, towards the home cell (self.target())

    def phase_judging(self, run):
        job = self.next_report(run.jobs)
        if job.waiting or (job.halted and not job.recentred and self.recentre(job)):
            return "judging"
        observed = self.translate(job.reports)
        self.check_batteries(job.reports)
        failed = [monitoring.Failure(r, rep["reason"]) for r, rep in job.reports.items()
                  if not rep["ok"]]
        failed = failed or [monitoring.Failure(r, "turn_unfinished")
                            for r in job.unfinished_turns(self.headings)]
        job.cursor += 1
        if not failed and job.cursor < len(job.groups):
            # before the next move (the advance): the actions must still be possible, e.g.
            # the sonar may now see an obstacle in a cell the robot goes to
            unsatisfied = job.applicable(observed)
            if not unsatisfied:
                self.send_group(job, run.jobs)
                return "judging"
            failed = [monitoring.Failure("", "its way is blocked: %s does not hold" % ", ".join(
                str(a) for a in unsatisfied))]
        run.jobs.remove(job)
        schedule = run.schedule
        expected = self.predicted = job.expected(run.state)
        before_job, run.state = run.state, observed
        if not failed and self.compare(expected, observed, monitoring.preconditions(
                self.domain, self.problem, schedule.successors(job.indices[-1]))):
            self.verified(schedule, job.indices, job.steps, run.state)
            problem = self.rest_of_plan_fails(schedule, run.state, run.target)
            if problem and run.why is None:
                self.log("    the rest of the plan no longer applies: %s" % problem)
                run.why = problem
            return "dispatching"
        # the action that did not happen: the first of the run whose effects are missing;
        # the run's actions before it happened (a run stopped mid-way: the sonar guard saw
        # something), and count
        action = job.failed_action(before_job, observed)
        reached = job.actions.index(action)
        if reached:
            self.verified(schedule, job.indices[:reached], job.steps[:reached], run.state,
                          " (the run stopped after it)")
        missing = sorted(str(a) for a in set(expected) - set(observed))[:4]
        extra = sorted(str(a) for a in set(observed) - set(expected))[:4]
        self.log("    action %d: the world is not as expected%s: missing %s; unexpected %s%s"
                 % (job.indices[reached] + 1, " (%s)" % "; ".join(map(str, failed))
                    if failed else "",
                    missing, extra, " (the run of %s)" % job.names
                    if len(job.indices) > 1 else ""))
        run.why = run.why or "%s did not go as expected" % job.names
        self.journal_write("failed", indices=job.indices[reached:],
                           reasons=[str(f) for f in failed],
                           missing=missing, unexpected=extra,
                           positions=journal.positions(run.state), **self.totals())
        for hold in self.failures.failed(
                action, failed or [monitoring.Failure("", "the world was not as expected")],
                observed):
            self.log("    %s failed twice the same way (%s): %s is held blocked, so the "
                     "replan goes another way" % (hold.action, hold.why, hold.cell_fact.args[0]))
            run.state = run.state - {hold.cell_fact}
        return "dispatching"

    def verified(self, schedule, indices, steps, state, note=""):
        """These actions of the schedule happened: counted, logged and journalled (what a
        restart needs: the boxes are remembered, not sensed)."""
        for i, step in zip(indices, steps):
            schedule.finish(i)
            self.record.executed_actions += 1
            self.record.pushes += step.action.startswith("push")
            self.log("    action %d done%s" % (i + 1, note))
        self.journal_write("done", indices=list(indices), actions=[str(s) for s in steps],
                           positions=journal.positions(state), headings=self.headings,
                           **self.totals())

    def totals(self):
        """The run's running totals a resumed Monitoring takes up (journal.Resumption)."""
        return {"low_level_moves": self.record.low_level_moves,
                "bound": round(self.bound_before + self.bound.seconds(), 3)}

    def phase_finishing(self, run):
        self.record.mission_ended = time.time()
        if run.target is self.problem:
            self.log("the goals hold: execution finished")
        self.finish_robots()
        if run.target is not self.problem:
            robot, voltage, home = self.homing
            self.record.message = ("the battery of %s is at %.2f V, below %.2f V: it went back "
                                   "to its home cell %s and the run stopped" % (
                                       robot, voltage, self.battery_min, home))
            self.log(self.record.message)
            return BLOCK
        return SOLVED

    def plan_or_look_again(self, state, kind, target):
        """plan(), and when there is no plan from state, a second look: the obstacles only
        the sonar saw (and the cells held blocked after moves the sonar stopped) are forgotten
        and sensed again; one not seen again is dropped and the planner asked once more.
        Returns (the Schedule or None, the state planned from); with no plan, the results'
        message says what in the state made it so."""
        schedule = self.plan(state, kind, target)
        if schedule is not None:
            return schedule, state
        # a cell held blocked because moves into it were stopped by the sonar ("blocked") is
        # the sonar's word too: it is looked at again like the obstacles
        released = self.failures.release(lambda h: all(r.code == "blocked"
                                                        for r in h.reasons))
        sonar_only = lambda s: [c for c in monitoring.unexplained_obstacles(self.grid, s)
                                if c not in {h.cell_fact.args[0] for h in self.failures.holds}]
        seen = sorted(set(sonar_only(state)) | {h.cell_fact.args[0] for h in released})
        if seen:
            self.log("no plan with the obstacles only the sonar saw (%s): forgetting them and "
                     "looking again" % ", ".join(seen))
            state = self.look_again()
            dropped = sorted(set(seen) - set(sonar_only(state)))
            if dropped:
                self.log("    not seen again: %s; planning without %s" % (
                    ", ".join(dropped), "it" if len(dropped) == 1 else "them"))
                schedule = self.plan(state, Msg.REPAIRORREPLAN, target)
                if schedule is not None:
                    return schedule, state
            seen = sonar_only(state)
        self.record.message = self.why_no_plan(state, seen)
        self.log(self.record.message)
        self.journal_write("no-plan", message=self.record.message)
        return None, state

    def look_again(self):
        """Fresh readings from every robot (LOOK_READINGS of them, LOOK_INTERVAL s apart, so
        that a real obstacle echoes from more than one), with the sonar's obstacles placed
        from them alone. Returns the observed state."""
        state = None
        for i in range(self.LOOK_READINGS):
            if i:
                time.sleep(self.LOOK_INTERVAL)
            state = self.translate(self.gather(Msg.GETSENSORS, None), forget_obstacles=i == 0)
        return state

    def why_no_plan(self, state, sonar_only):
        """What in an observed state with no plan the model did not predict."""
        facts = []
        if sonar_only:
            facts.append("obstacles the sonar saw and saw again in %s" % ", ".join(sonar_only))
        for hold in self.failures.holds:
            facts.append("%s held blocked (%s failed twice: %s)" % (
                hold.cell_fact.args[0], hold.action, hold.why))
        for thing, seen, predicted in monitoring.position_differences(self.predicted, state):
            facts.append("%s in %s, not %s" % (thing, "+".join(seen) or "no cell",
                                               "+".join(predicted)))
        return "no plan from the observed state: %s" % (
            "; ".join(facts) if facts else "it holds nothing the model did not predict")

    def rest_of_plan_fails(self, schedule, state, target):
        """Why the plan's unfinished actions cannot run from state, or None."""
        try:
            final = replay(self.domain, self.problem, schedule.unfinished(), state)[-1]
        except PlanError as e:
            return str(e)
        return None if target.goal_holds(final) else "the plan no longer ends in the goals"

    def check_batteries(self, reports):
        """A robot below BATTERY_MIN volts: from now on the run brings it home, then stops."""
        for robot, report in sorted(reports.items()):
            voltage = report["sensors"].get("battery")
            if self.homing or voltage is None or voltage >= self.battery_min:
                continue
            home = self.homes.get(robot.lower())
            self.homing = (robot.lower(), voltage, location_name(home))
            self.log("the battery of %s is at %.2f V, below %.2f V: it goes home to %s"
                     % (robot, voltage, self.battery_min, location_name(home)))

    def target(self):
        """The problem pursued: the mission, or bringing a robot with a low battery home."""
        if not self.homing:
            return self.problem
        robot, _, home = self.homing
        return dataclasses.replace(self.problem, goal=(Literal(Atom("at", (robot, home))),))

    def finish_robots(self):
        finish = xpddl.document(etree.Element("finish"), xpddl.headings_to_xml(self.headings))
        reply = self.ask_one(NodeType.LOW_LEVEL_PLANNER, Msg.TRANSLATEHTL, finish,
                             Msg.TRANSLATEHTL_RES)
        low = xpddl.low_actions_from_xml(xpddl.item(reply.content, "action-plan"))
        for lowgroup in low:
            self.gather(Msg.EXECUTEPLAN, xpddl.to_text(xpddl.low_actions_to_xml([lowgroup])))

    def write_results(self):
        if not self.output:
            return
        os.makedirs(self.output, exist_ok=True)
        path = os.path.join(self.output, "results_%s.xml" % time.strftime("%H_%M_%S_%d_%m_%Y"))
        with open(path, "wb") as f:
            f.write(self.record.to_xml())
        self.log("results in %s" % path)
