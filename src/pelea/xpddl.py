"""XPDDL, PELEA's XML form of PDDL (pelea.md section 7), read and written with lxml.

Knowledge items: domain, problem, state (high level: the problem's layout; low level: robot
sensor reports), action-plan (actions sent to executors; low-level actions too), plans
(planner output: steps of parallel actions) and error. Documents are <define> elements in the
xPddl namespace holding one or more items. Attribute values are trimmed when read, so the
padded output of PELEA's PDDL2XML (name=" move ") reads too.
"""
from typing import Dict, List, Sequence

from lxml import etree

from .bound import LIMIT_FIELDS
from .pddl.model import (Action, Atom, Domain, Function, Increase, Literal, Metric, Predicate,
                         Problem, TypedName)
from .pddl.plan import Step
from .xml import XmlError, local, parse_text, to_text

NS = "http://www.pelea.org/xPddl"
XSI = "http://www.w3.org/2001/XMLSchema-instance"


class XpddlError(ValueError):
    """A document that does not have the expected XPDDL layout."""


def _a(element, name, default=None):
    value = element.get(name)
    return default if value is None else value.strip()


def _need(element, name):
    value = _a(element, name)
    if value is None:
        raise XpddlError("line %s: <%s> needs a %r attribute" % (element.sourceline,
                                                                 local(element), name))
    return value


def _float(element, name):
    """A number attribute (None when absent); a clear error when it is not a number."""
    value = _a(element, name)
    if value is None:
        return None
    try:
        return float(value)
    except ValueError:
        raise XpddlError("line %s: <%s %s=%r>: not a number" % (
            element.sourceline, local(element), name, value)) from None


def _children(element, tag):
    return [c for c in element if isinstance(c.tag, str) and local(c) == tag]


def _child(element, tag, required=True):
    found = _children(element, tag)
    if not found:
        if required:
            raise XpddlError("line %s: <%s> has no <%s>" % (element.sourceline, local(element),
                                                            tag))
        return None
    return found[0]


def _sub(parent, tag, **attrs):
    return etree.SubElement(parent, tag, {k: str(v) for k, v in attrs.items() if v is not None})


# --- documents ------------------------------------------------------------------------------

def define(*items):
    root = etree.Element("{%s}define" % NS, nsmap={None: NS, "xsi": XSI})
    root.set("{%s}schemaLocation" % XSI, "%s xPddl.xsd" % NS)
    for item in items:
        root.append(item)
    return root


def document(*items):
    return to_text(define(*items))


def read(text, where="<message>"):
    """{item name: element} of a document (a <define> or a bare item such as <action-plan>)."""
    try:
        root = parse_text(text, where)
    except XmlError as e:
        raise XpddlError(str(e)) from None
    if local(root) != "define":
        return {local(root): root}
    return {local(c): c for c in root if isinstance(c.tag, str)}


def item(text, name, where="<message>"):
    items = read(text, where)
    if "error" in items:
        code, message = error_from_xml(items["error"])
        raise XpddlError("%s: error %s: %s" % (where, code, message))
    if name not in items:
        raise XpddlError("%s: expected a <%s>, found %s" % (where, name,
                                                            ", ".join(items) or "nothing"))
    return items[name]


# --- terms, atoms, goal descriptions ------------------------------------------------------

def _terms(parent, typed):
    for t in typed:
        _sub(parent, "term", name=t.name, type=t.type)


def _read_terms(parent):
    return tuple(TypedName(_need(t, "name"), _a(t, "type", "object"))
                 for t in _children(parent, "term"))


def _atom(parent, atom, fluent=False):
    el = _sub(parent, "atom", **({"name": atom.predicate} if fluent else
                                 {"predicate": atom.predicate}))
    for arg in atom.args:
        _sub(el, "term", name=arg)
    return el


def _read_atom(el):
    name = _a(el, "predicate") or _a(el, "name")
    if name is None:
        raise XpddlError("line %s: <atom> needs a predicate or name" % el.sourceline)
    return Atom(name.lower(), tuple(_need(t, "name").lower() for t in _children(el, "term")))


def _gd(parent, literals):
    """A conjunction of literals as PDDL2XML writes it."""
    and_ = _sub(parent, "gd", type="and")
    for lit in literals:
        holder = and_
        if not lit.positive:
            holder = _sub(and_, "gd", type="not")
        _atom(_sub(holder, "gd", type="predicate"), lit.atom)
    return and_


def _read_gd(el, positive=True):
    """Literals of a gd tree (and / not / predicate; atoms wrapped or bare, as PDDL2XML)."""
    if local(el) == "atom":
        return [Literal(_read_atom(el), positive)]
    kind = (_a(el, "type") or "").lower()
    if kind == "predicate":
        return [Literal(_read_atom(_child(el, "atom")), positive)]
    if kind in ("and", "not"):
        out = []
        for child in el:
            if isinstance(child.tag, str):
                out += _read_gd(child, positive if kind == "and" else not positive)
        return out
    raise XpddlError("line %s: goal description of type %r is not supported (and, not, "
                     "predicate)" % (el.sourceline, kind))


def _number_text(value):
    return str(int(value)) if isinstance(value, (int, float)) and float(value).is_integer() \
        else str(value)


def _read_number(text):
    value = float(text)
    return int(value) if value.is_integer() and "." not in text else value


# --- domain -------------------------------------------------------------------------------

def domain_to_xml(domain: Domain):
    el = etree.Element("domain", name=domain.name)
    if domain.requirements:
        reqs = _sub(el, "requirements")
        for r in domain.requirements:
            _sub(reqs, "require-key", name=r)
    _terms(_sub(el, "types"), domain.types)
    if domain.constants:
        _terms(_sub(el, "constants"), domain.constants)
    preds = _sub(el, "predicates")
    for p in domain.predicates:
        a = _sub(preds, "atom", predicate=p.name)
        _terms(a, p.parameters)
    if domain.functions:
        funcs = _sub(el, "functions")
        for f in domain.functions:
            a = _sub(funcs, "atom", name=f.name)
            _terms(a, f.parameters)
    for action in domain.actions:
        a = _sub(el, "action-def", name=action.name, type="no-durative")
        _terms(_sub(a, "parameters"), action.parameters)
        _gd(_sub(a, "precondition"), action.precondition)
        eff = _sub(_sub(a, "effects"), "effect", type="and")
        for lit in action.effect:
            holder = eff if lit.positive else _sub(eff, "effect", type="not")
            _atom(_sub(holder, "effect", type="predicate"), lit.atom)
        for inc in action.cost_effects:
            b = _sub(_sub(eff, "effect", type="binary"), "binary", type="op", literal="increase")
            _atom(b, inc.fluent, fluent=True)
            if isinstance(inc.amount, Atom):
                _atom(b, inc.amount, fluent=True)
            else:
                _sub(b, "term", type="NUMBER", value=_number_text(inc.amount))
    return el


def _read_effects(el, positive=True):
    kind = (_a(el, "type") or "").lower()
    if kind == "predicate":
        return [Literal(_read_atom(_child(el, "atom")), positive)], []
    if kind in ("and", "not"):
        lits, incs = [], []
        for child in el:
            if isinstance(child.tag, str):
                l, i = _read_effects(child, positive if kind == "and" else not positive)
                lits += l
                incs += i
        return lits, incs
    if kind == "binary":
        b = _child(el, "binary")
        if (_a(b, "literal") or "").lower() != "increase":
            raise XpddlError("line %s: only 'increase' numeric effects are supported"
                             % b.sourceline)
        atoms = _children(b, "atom")
        numbers = _children(b, "term")
        amount = _read_atom(atoms[1]) if len(atoms) > 1 else _read_number(_need(numbers[0],
                                                                                 "value"))
        return [], [Increase(_read_atom(atoms[0]), amount)]
    raise XpddlError("line %s: effect of type %r is not supported" % (el.sourceline, kind))


def domain_from_xml(el) -> Domain:
    reqs = _child(el, "requirements", required=False)
    requirements = tuple(_need(r, "name").lower() for r in _children(reqs, "require-key")) \
        if reqs is not None else ()
    types_el = _child(el, "types", required=False)
    types = _read_terms(types_el) if types_el is not None else ()
    constants_el = _child(el, "constants", required=False)
    constants = _read_terms(constants_el) if constants_el is not None else ()
    predicates = tuple(Predicate(_need(a, "predicate").lower(), _read_terms(a))
                       for a in _children(_child(el, "predicates"), "atom"))
    funcs_el = _child(el, "functions", required=False)
    functions = tuple(Function(_need(a, "name").lower(), _read_terms(a))
                      for a in _children(funcs_el, "atom")) if funcs_el is not None else ()
    actions = []
    for a in _children(el, "action-def"):
        params_el = _child(a, "parameters", required=False)
        params = _read_terms(params_el) if params_el is not None else ()
        pre_el = _child(a, "precondition", required=False)
        pre = []
        if pre_el is not None:
            for g in pre_el:
                if isinstance(g.tag, str):
                    pre += _read_gd(g)
        lits, incs = [], []
        eff_el = _child(a, "effects", required=False)
        if eff_el is not None:
            for e in eff_el:
                if isinstance(e.tag, str):
                    l, i = _read_effects(e)
                    lits += l
                    incs += i
        actions.append(Action(_need(a, "name").lower(), tuple(TypedName(p.name.lower(), p.type.lower())
                                                              for p in params),
                              tuple(pre), tuple(lits), tuple(incs)))
    return Domain(_need(el, "name").lower(), requirements,
                  tuple(TypedName(t.name.lower(), t.type.lower()) for t in types),
                  tuple(TypedName(c.name.lower(), c.type.lower()) for c in constants),
                  predicates, functions, tuple(actions))


# --- problem and high-level state ------------------------------------------------------------

def problem_to_xml(problem: Problem, tag="problem", init=None, level=None):
    """A <problem>, or with tag="state" a high-level state: the same layout, whose init is
    the state's facts (init: the atoms, default the problem's own)."""
    el = etree.Element(tag, name=problem.name, domain=problem.domain_name)
    if level:
        el.set("level", level)
    if problem.requirements and tag == "problem":
        reqs = _sub(el, "requirements")
        for r in problem.requirements:
            _sub(reqs, "require-key", name=r)
    _terms(_sub(el, "objects"), problem.objects)
    init_el = _sub(el, "init")
    for atom in (problem.init if init is None else sorted(init, key=str)):
        _atom(init_el, atom)
    for fluent, value in problem.numeric_init:
        b = _sub(_sub(init_el, "gd", type="binary"), "binary", type="init-assign", literal="=")
        _atom(b, fluent, fluent=True)
        _sub(b, "term", type="NUMBER", value=_number_text(value))
    _gd(_sub(el, "goals"), problem.goal)
    if problem.metric is not None:
        m = _sub(_sub(el, "metrics", domain=problem.domain_name, problem=problem.name), "metric",
                 type=problem.metric.direction)
        _atom(_sub(m, "gd", type="predicate"), problem.metric.expression, fluent=True)
    return el


def problem_from_xml(el) -> Problem:
    reqs = _child(el, "requirements", required=False)
    requirements = tuple(_need(r, "name").lower() for r in _children(reqs, "require-key")) \
        if reqs is not None else ()
    objects = tuple(TypedName(t.name.lower(), t.type.lower())
                    for t in _read_terms(_child(el, "objects")))
    init, numeric = [], []
    for node in _child(el, "init"):
        if not isinstance(node.tag, str):
            continue
        if local(node) == "atom":
            init.append(_read_atom(node))
        else:
            b = _child(node, "binary")
            numeric.append((_read_atom(_child(b, "atom")), _read_number(_need(_child(b, "term"),
                                                                              "value"))))
    goal = []
    for g in _child(el, "goals"):
        if isinstance(g.tag, str):
            goal += _read_gd(g)
    metric = None
    metrics = _child(el, "metrics", required=False)
    if metrics is not None:
        m = _child(metrics, "metric")
        metric = Metric(_need(m, "type").lower(), _read_atom(_child(_child(m, "gd"), "atom")))
    return Problem(_need(el, "name").lower(), _need(el, "domain").lower(), objects, tuple(init),
                   tuple(goal), tuple(numeric), metric, requirements)


def state_to_xml(problem, atoms):
    return problem_to_xml(problem, tag="state", init=atoms, level="h")


def model_to_xml(problem, atoms):
    """A <model>: LowToHigh's model as high-level facts (where every robot and box is),
    for a restarted LowToHigh to take before it translates (state_from_xml reads it)."""
    return problem_to_xml(problem, tag="model", init=atoms, level="h")


def state_from_xml(el):
    """The facts of a high-level state (a frozenset of atoms)."""
    return frozenset(problem_from_xml(el).init)


# --- low-level state: robot sensor reports --------------------------------------------------

# the robot's acceleration limits too (bound.LIMIT_FIELDS), where its Controller reports them
# stalled_x, stalled_y: where an advance stalled before the robot backed off
SENSOR_FIELDS = ("x", "y", "yaw", "linear", "angular", "battery", "stamp", "stalled_x",
                 "stalled_y") + LIMIT_FIELDS


def low_state_to_xml(reports: Dict[str, dict], forget_obstacles=False):
    """reports: {robot name: {'ok', 'reason', 'sensors': {...}, optional 'ended'}} (the
    bridge's reports; 'ended': the wall-clock time the robot's move ended).
    forget_obstacles: LowToHigh is to forget the obstacles its sonar model holds and place
    them from these readings on (forget-obstacles="true")."""
    el = etree.Element("state", level="l")
    if forget_obstacles:
        el.set("forget-obstacles", "true")
    for name in sorted(reports):
        r = reports[name]
        s = r.get("sensors") or {}
        robot = _sub(el, "robot", name=name, status="ok" if r.get("ok", True) else "failed",
                     reason=r.get("reason"), frame=s.get("frame"), motors=s.get("motors"))
        if r.get("ended") is not None:
            robot.set("ended", repr(float(r["ended"])))
        for f in SENSOR_FIELDS:
            if s.get(f) is not None:
                robot.set(f, repr(float(s[f])))
        if s.get("sonar"):
            _sub(robot, "sonar").text = " ".join(repr(float(v)) for v in s["sonar"])
    return el


def low_state_forgets_obstacles(el):
    """Whether a low-level state asks LowToHigh to forget its sonar obstacles first."""
    return _a(el, "forget-obstacles", "false") == "true"


def low_state_from_xml(el) -> Dict[str, dict]:
    out = {}
    for robot in _children(el, "robot"):
        sensors = {f: _float(robot, f) for f in SENSOR_FIELDS if _a(robot, f) is not None}
        if _a(robot, "motors") is not None:
            sensors["motors"] = int(_a(robot, "motors"))
        if _a(robot, "frame") is not None:
            sensors["frame"] = _a(robot, "frame")
        sonar = _child(robot, "sonar", required=False)
        sensors["sonar"] = [float(v) for v in sonar.text.split()] if sonar is not None and \
            sonar.text else []
        out[_need(robot, "name")] = {"ok": _a(robot, "status", "ok") == "ok",
                                     "reason": _a(robot, "reason"), "sensors": sensors}
        if _a(robot, "ended") is not None:
            out[_need(robot, "name")]["ended"] = _float(robot, "ended")
    return out


# --- actions, action plans and plans --------------------------------------------------------

def action_plan_to_xml(steps: Sequence[Step], domain=None, problem=None, start=0, run=False):
    """<action-plan num_actions="N"> of high-level actions (terms typed when the model is
    given, as LPELEA's executors expect). run: the actions are the same robots', one
    after another, to be done in one advance (run="true"; pelea.lowlevel.expand_run)."""
    el = etree.Element("action-plan", num_actions=str(len(steps)))
    if run:
        el.set("run", "true")
    for i, step in enumerate(steps):
        a = _sub(el, "action", name=step.action, start_time=start + i, execution_time=1)
        for arg in step.args:
            kind = problem.object_type(arg) if problem is not None else None
            _sub(a, "term", name=arg, type=kind)
    return el


def action_plan_is_run(el) -> bool:
    return _a(el, "run") == "true"


def action_plan_from_xml(el) -> List[Step]:
    return [Step(_need(a, "name").lower(), tuple(_need(t, "name").lower()
                                                 for t in _children(a, "term")))
            for a in _children(el, "action")]


def plans_to_xml(domain_name, steps: Sequence[Sequence[Step]], **attributes):
    """<plans><plan ...><action-plan> per step (a group of parallel actions)...</plan></plans>"""
    el = etree.Element("plans", name="xPddlPlan", domain=domain_name)
    plan = _sub(el, "plan", **attributes)
    t = 0
    for group in steps:
        plan.append(action_plan_to_xml(list(group), start=t))
        t += 1
    return el


def plans_from_xml(el) -> List[List[Step]]:
    plan = _child(el, "plan", required=False)
    if plan is None:
        return []
    return [action_plan_from_xml(step) for step in plan if isinstance(step.tag, str)]


def plan_attributes(el) -> Dict[str, str]:
    plan = _child(el, "plan", required=False)
    return {} if plan is None else {k: v.strip() for k, v in plan.attrib.items()}


# --- low-level actions ------------------------------------------------------------------------

# a low-level action's lists of cell centres: its key, and the tag of each <TAG x y/> child
CELL_LISTS = (("occupied", "occupied"), ("landmarks", "landmark"))


def low_actions_to_xml(groups):
    """groups: lists of low-level actions done together, each a dict
    {'robot', 'kind' (turn/advance/stand_still/finish), 'direction', 'quarters' (of a turn:
    1 or 2 right angles), 'distance', 'speed',
    'clear_ahead' (an advance into a cell that should be empty), 'occupied' (of such an
    advance: (x, y) centres, m, map frame, of the cells known to hold a box), 'landmarks' (of
    an advance or a turn: those of the boxes that stand still meanwhile; given, its count is
    the attribute landmarks, so that an empty list is told from none)}."""
    el = etree.Element("action-plan", level="l", num_actions=str(sum(len(g) for g in groups)))
    for t, group in enumerate(groups):
        for action in group:
            action_el = _sub(
                el, "action", name=action["kind"], robot=action["robot"], start_time=t,
                direction=action.get("direction"), quarters=action.get("quarters"),
                distance=action.get("distance"), speed=action.get("speed"),
                clear_ahead="true" if action.get("clear_ahead") else None,
                landmarks=(str(len(action["landmarks"])) if "landmarks" in action else None))
            for key, tag in CELL_LISTS:
                for x, y in action.get(key, ()):
                    _sub(action_el, tag, x="%.3f" % x, y="%.3f" % y)
    return el


def low_actions_from_xml(el):
    groups = {}
    for a in _children(el, "action"):
        action = {"kind": _need(a, "name"), "robot": _need(a, "robot")}
        for f in ("direction",):
            if _a(a, f) is not None:
                action[f] = _a(a, f)
        for f in ("distance", "speed"):
            if _a(a, f) is not None:
                action[f] = _float(a, f)
        if _a(a, "quarters") is not None:
            action["quarters"] = int(_a(a, "quarters"))
        if _a(a, "clear_ahead") == "true":
            action["clear_ahead"] = True
        for key, tag in CELL_LISTS:
            cells = [(_float(c, "x"), _float(c, "y")) for c in _children(a, tag)]
            for c, (x, y) in zip(_children(a, tag), cells):
                if x is None or y is None:
                    raise XpddlError("line %s: <%s> needs x and y (m)" % (c.sourceline, tag))
            if cells:
                action[key] = cells
        count = _a(a, "landmarks")
        if count is not None:
            if not count.isdigit() or int(count) != len(action.get("landmarks", ())):
                raise XpddlError("line %s: <action landmarks=\"%s\"> has %d <landmark> children"
                                 % (a.sourceline, count, len(action.get("landmarks", ()))))
            action.setdefault("landmarks", [])
        groups.setdefault(int(_a(a, "start_time", "0")), []).append(action)
    return [groups[t] for t in sorted(groups)]


# --- errors -----------------------------------------------------------------------------------

def error_to_xml(code, message):
    el = etree.Element("error")
    _sub(el, "type").text = str(code)
    _sub(el, "message").text = message
    return el


def error_from_xml(el):
    code = _child(el, "type", required=False)
    message = _child(el, "message", required=False)
    return (code.text.strip() if code is not None and code.text else "",
            message.text.strip() if message is not None and message.text else
            (el.text or "").strip())


# --- robot headings (LowToHigh -> Monitoring -> Low-level planner) --------------------------

def headings_to_xml(headings):
    el = etree.Element("headings")
    for name in sorted(headings):
        _sub(el, "robot", name=name, heading=headings[name])
    return el


def headings_from_xml(el):
    return {_need(r, "name"): _need(r, "heading") for r in _children(el, "robot")}
