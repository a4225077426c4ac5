"""The pictures of a run (docs/experiments.md, "Looking at a run afterwards"): where every
robot and box went over the map (trajectories.png), and who did what when (timeline.png).
No ROS here: the tracks come from the run's bag (p3dx_sokoban.recording), the timeline from
Monitoring's lines as they arrived (the work folder's events.json). matplotlib, headless (Agg).
"""
import re
from dataclasses import dataclass, field
from typing import Dict, List, Optional, Tuple

ACTION_START = re.compile(r"^\[M1\] action (\d+) of \d+: (.*?)(?: \(in one run with action (\d+)\))?$")
LOW_LEVEL = re.compile(r"^\[M1\]\s+low level: (.*) \(action (\d+)\)$")
ACTION_DONE = re.compile(r"^\[M1\]\s+action (\d+) done")
ACTION_FAILED = re.compile(r"^\[M1\]\s+action (\d+): the world is not as expected")
REPLAN = re.compile(r"^\[M1\] replan (\d+) from the observed state \((.*)\)")
FINISHED = re.compile(r"^\[M1\] (the goals hold|result:)")
PLAN = re.compile(r"^\[M1\] plan \(")
LOW_MOVE = re.compile(r"(player-\d+) (advance|turn|finish)")
PLAYER = re.compile(r"player-\d+")


@dataclass
class Action:
    index: int
    text: str
    robots: List[str]
    start: float
    end: Optional[float] = None
    ok: Optional[bool] = None
    moves: List[Tuple[float, str, str]] = field(default_factory=list)   # (time, robot, kind)
    last: Optional[int] = None        # a run done in one advance: its last action's index

    @property
    def number(self):
        """'4', or '4-6' for a run."""
        return "%d-%d" % (self.index, self.last) if self.last else str(self.index)


@dataclass
class Timeline:
    actions: List[Action]
    replans: List[Tuple[float, str]]              # (time, reason)
    start: Optional[float]                        # the first action's start
    end: Optional[float]                          # the goals held (or the run's result)

    @property
    def robots(self):
        return sorted({r for a in self.actions for r in a.robots})


def timeline(events):
    """A Timeline from [(seconds, line)]: Monitoring's lines with the time each arrived.
    Each plan (the first, and each replan's) numbers its actions from 1, and a line names
    an action of the latest plan: the actions are kept per plan, so that a replan's
    action 1 is a bar of its own beside the first plan's action 1."""
    actions: Dict[Tuple[int, int], Action] = {}      # (plan, index) -> its action
    in_run: Dict[int, int] = {}         # an action done in one advance with an earlier one
    replans, end, plan = [], None, 0
    for seconds, line in events:
        line = line.rstrip("\n")
        if PLAN.match(line):
            plan += 1
            in_run = {}
            continue
        m = ACTION_START.match(line)
        if m and m.group(3) and (plan, int(m.group(3))) in actions:
            # one bar for the run: the first action's, labelled with every action of it
            first = actions[plan, int(m.group(3))]
            first.text += " " + m.group(2)
            first.last = int(m.group(1))
            in_run[int(m.group(1))] = first.index
            continue
        if m:
            index = int(m.group(1))
            in_run.pop(index, None)
            actions[plan, index] = Action(index, m.group(2),
                                          sorted(set(PLAYER.findall(m.group(2)))), seconds)
            continue
        m = LOW_LEVEL.match(line)
        if m and (plan, int(m.group(2))) in actions:
            action = actions[plan, int(m.group(2))]
            action.moves += [(seconds, robot, kind) for robot, kind in LOW_MOVE.findall(m.group(1))]
            action.robots = sorted(set(action.robots) | {robot for _, robot, _ in action.moves})
            continue
        m = ACTION_DONE.match(line) or ACTION_FAILED.match(line)
        if m and int(m.group(1)) in in_run:
            continue                         # the run's first action says when it ended
        if m and (plan, int(m.group(1))) in actions:
            action = actions[plan, int(m.group(1))]
            action.end, action.ok = seconds, ACTION_DONE.match(line) is not None
            continue
        m = REPLAN.match(line)
        if m:
            replans.append((seconds, m.group(2)))
            continue
        if FINISHED.match(line) and end is None:
            end = seconds
    ordered = [actions[k] for k in sorted(actions)]
    start = min((a.start for a in ordered), default=None)
    return Timeline(ordered, replans, start, end)


class Tracks:
    """Paths as they are observed, thinned to one point per min_step metres: robots' true
    path, odometry and estimate, boxes' true path (plot_trajectories' tracks)."""

    def __init__(self, min_step=0.01):
        self.min_step = min_step
        self.robots, self.boxes = {}, {}

    def add_robot(self, name, kind, x, y):
        self._add(self.robots.setdefault(name, {}).setdefault(kind, []), x, y)

    def add_box(self, name, box_kind, x, y):
        self._add(self.boxes.setdefault(name, {"kind": box_kind, "truth": []})["truth"], x, y)

    def _add(self, points, x, y):
        if not points or (x - points[-1][0]) ** 2 + (y - points[-1][1]) ** 2 >= self.min_step ** 2:
            points.append((x, y))

    def as_dict(self):
        return {"robots": self.robots, "boxes": self.boxes}


def _figure(width_in, height_in):
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    return plt, plt.figure(figsize=(width_in, height_in), dpi=100)


ROBOT_COLOURS = ["tab:blue", "tab:orange", "tab:green", "tab:red", "tab:purple", "tab:brown"]
WAIT_GREY = 0.93                 # a lane's background: the robot waits
BAR_ALPHA = 0.55                 # an action's bar, over the lane


def bar_rgb(colour):
    """The RGB an action's bar of this colour has in timeline.png (over the lane's grey)."""
    import matplotlib.colors
    return tuple(BAR_ALPHA * c + (1 - BAR_ALPHA) * WAIT_GREY
                 for c in matplotlib.colors.to_rgb(colour))
BOX_COLOUR = {"stone": "saddlebrown", "big": "dimgray"}


def plot_trajectories(path, grid, cell_centre, tracks, title=""):
    """trajectories.png: the map (walls, goals) and, per robot, its true path (solid), its
    odometry (dotted) and its localised estimate (dashed); per box its true path; a circle
    marks each start, a square each end. tracks: {"robots": {name: {"truth": [(x, y)],
    "odometry": [...], "estimate": [...]}}, "boxes": {name: {"kind": "stone"|"big",
    "truth": [(x, y)]}}}, in the map frame (metres); cell_centre(cell) -> (x, y)."""
    columns = max(c for c, _ in grid.walls | grid.floor)
    rows = max(r for _, r in grid.walls | grid.floor)
    plt, fig = _figure(max(5.0, 0.6 * columns + 1.5), max(3.5, 0.6 * rows + 1.0))
    ax = fig.add_subplot(1, 1, 1)
    half = 0.25
    for cell in grid.walls:
        x, y = cell_centre(cell)
        ax.add_patch(plt.Rectangle((x - half, y - half), 2 * half, 2 * half, color="0.25"))
    for cell in grid.goals:
        x, y = cell_centre(cell)
        ax.add_patch(plt.Rectangle((x - half, y - half), 2 * half, 2 * half, color="gold",
                                   alpha=0.35, lw=0))
    for i, (name, t) in enumerate(sorted(tracks.get("robots", {}).items())):
        colour = ROBOT_COLOURS[i % len(ROBOT_COLOURS)]
        for kind, style, label in (("truth", "-", "true path"), ("odometry", ":", "odometry"),
                                   ("estimate", "--", "estimate")):
            points = t.get(kind) or []
            if len(points) > 1:
                xs, ys = zip(*points)
                ax.plot(xs, ys, style, color=colour, lw=1.6 if kind == "truth" else 1.0,
                        label="%s %s" % (name, label))
        _ends(ax, t.get("truth") or [], colour)
    for name, b in sorted(tracks.get("boxes", {}).items()):
        points = b.get("truth") or []
        colour = BOX_COLOUR.get(b.get("kind"), "black")
        if len(points) > 1:
            xs, ys = zip(*points)
            ax.plot(xs, ys, "-", color=colour, lw=2.5, alpha=0.8, label=name)
        _ends(ax, points, colour)
    ax.set_aspect("equal")
    ax.autoscale_view()
    ax.set_xlabel("x (m, map)")
    ax.set_ylabel("y (m, map)")
    ax.set_title(title or "trajectories")
    if ax.get_legend_handles_labels()[0]:
        ax.legend(loc="upper left", bbox_to_anchor=(1.01, 1.0), fontsize=7)
    fig.tight_layout()
    fig.savefig(path)
    to_display, height = ax.transData, fig.bbox.height
    plt.close(fig)
    return Picture(path, lambda x, y: _pixel(to_display, height, x, y))


@dataclass
class Picture:
    """A PNG written, and where a map point (x, y) landed in it: pixel(x, y) -> (row, col)."""
    path: str
    pixel: object

    def __str__(self):
        return self.path


def _pixel(to_display, height, x, y):
    dx, dy = to_display.transform((x, y))
    return int(round(height - dy)), int(round(dx))


def _ends(ax, points, colour):
    if points:
        ax.plot(*points[0], "o", color=colour, ms=7, mfc="white")
        ax.plot(*points[-1], "s", color=colour, ms=6)


def plot_timeline(path, line, title="", bound=None):
    """timeline.png: one lane per robot; each high-level action a bar labelled with its name
    (red edge: it failed), its low-level moves as ticks inside (A advance, T turn), the gaps
    between a robot's actions its waits; replans as dashed lines; the mission's end, and
    the schedule's lower bound where one is given (bound, seconds of mission)."""
    robots = line.robots
    plt, fig = _figure(12.0, 1.2 + 0.9 * max(1, len(robots)))
    ax = fig.add_subplot(1, 1, 1)
    t0 = line.start or 0.0
    lanes = {r: i for i, r in enumerate(robots)}
    end = (line.end or max((a.end or a.start for a in line.actions), default=t0)) - t0
    # a character of the labels (6 pt, about 4 px) in seconds of the axis (about 1040 px)
    seconds_per_char = 4.0 / 1040 * max(end, 1.0) * 1.02
    for i, r in enumerate(robots):
        ax.broken_barh([(0, end)], (i - 0.4, 0.8), facecolors=str(WAIT_GREY))    # waiting
    for a in line.actions:
        stop = (a.end if a.end is not None else a.start) - t0
        for r in a.robots:
            i = lanes[r]
            colour = ROBOT_COLOURS[i % len(ROBOT_COLOURS)]
            ax.broken_barh([(a.start - t0, max(stop - (a.start - t0), 0.05))], (i - 0.3, 0.6),
                           facecolors=colour, alpha=BAR_ALPHA,
                           edgecolors="red" if a.ok is False else colour,
                           linewidth=2 if a.ok is False else 0.5)
            label = "%s %s" % (a.number, _short(a.text))
            if len(label) * seconds_per_char > stop - (a.start - t0):
                label = a.number                    # a short bar: its number only
            ax.text((a.start - t0 + stop) / 2, i + 0.05, label, ha="center", va="center",
                    fontsize=6, clip_on=True)
            for seconds, robot, kind in a.moves:
                if robot == r:
                    ax.plot([seconds - t0] * 2, [i - 0.3, i - 0.12], color="black", lw=0.8)
                    ax.text(seconds - t0, i - 0.36, kind[0].upper(), fontsize=5, ha="left",
                            va="top")
    for seconds, reason in line.replans:
        ax.axvline(seconds - t0, color="red", ls="--", lw=1)
        ax.text(seconds - t0, len(robots) - 0.45, "replan: " + reason[:40], color="red",
                fontsize=6, rotation=0, va="bottom")
    ax.axvline(end, color="black", lw=1)
    ax.text(end, -0.62, " mission %.1f s" % end, fontsize=7, va="top")
    if bound:
        ax.axvline(bound, color="green", lw=1.5)
        ax.text(bound, -0.62, "physical limit %.1f s " % bound, fontsize=7, va="top",
                ha="right", color="green")
    ax.set_yticks(range(len(robots)))
    ax.set_yticklabels(robots)
    ax.set_ylim(-0.8, len(robots) - 0.2)
    ax.set_xlim(0, max(end, 1.0) * 1.02)
    ax.set_xlabel("s since the first action    (grey: waiting; ticks: low-level moves, A "
                  "advance, T turn; red edge: the action failed; dashed red: a replan; green: the "
                  "schedule's physical limit)")
    ax.set_title(title or "timeline")
    fig.tight_layout()
    fig.savefig(path)
    plt.close(fig)
    return path


def _short(step_text):
    """'(push-big player-01 player-02 big-01 ...)' -> 'push-big big-01'."""
    words = step_text.split(")")[0].strip("() ").split()      # a run's: its first action
    if not words:
        return step_text
    things = [w for w in words[1:] if not PLAYER.fullmatch(w) and not w.startswith("pos-")
              and not w.startswith("dir-")]
    return " ".join([words[0]] + things[:1])
