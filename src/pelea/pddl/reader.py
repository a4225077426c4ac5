"""Read PDDL domains and problems (typed STRIPS, negative literals, equality in preconditions,
action costs) into the model.

Every rejection names the file, line and column and what was expected there. A problem read
with its domain is also checked against it: declared predicates and types, arities, argument
types, known objects.
"""
from .model import (EQUALITY, OBJECT, Action, Atom, Domain, Function, Increase, Literal,
                    Metric, Predicate, Problem, TypedName)
import os

from .sexpr import PddlError, SList, Symbol, describe, parse_sexpr

SUPPORTED_REQUIREMENTS = (":strips", ":typing", ":negative-preconditions", ":equality",
                          ":action-costs")


class _Reader:
    """Shared helpers: each one either returns what it was asked for or raises PddlError."""

    def __init__(self, filename):
        self.filename = filename

    def error(self, node, message):
        return PddlError(message, self.filename, getattr(node, "line", None),
                         getattr(node, "column", None))

    def expect_list(self, node, what):
        if not isinstance(node, SList):
            raise self.error(node, "expected %s, found %s" % (what, describe(node)))
        return node

    def expect_symbol(self, node, what):
        if not isinstance(node, Symbol):
            raise self.error(node, "expected %s, found %s" % (what, describe(node)))
        return node

    def expect_name(self, node, what):
        name = self.expect_symbol(node, what)
        if name.startswith("?") or name.startswith(":") or name == "-":
            raise self.error(node, "expected %s, found '%s'" % (what, name))
        return name

    def expect_head(self, node, keyword, what):
        """A list whose first symbol is keyword, e.g. '(domain NAME)'."""
        node = self.expect_list(node, what)
        if not node or node[0] != keyword:
            raise self.error(node, "expected %s, found %s" % (what, describe(node)))
        return node

    def header(self, root, kind):
        """'(define (KIND NAME) sections...)' -> (NAME, sections)."""
        root = self.expect_head(root, "define", "'(define ...)'")
        if len(root) < 2:
            raise self.error(root, "expected '(%s NAME)' after 'define'" % kind)
        head = self.expect_head(root[1], kind, "'(%s NAME)'" % kind)
        if len(head) != 2:
            raise self.error(head, "expected '(%s NAME)' with exactly one name" % kind)
        return self.expect_name(head[1], "a %s name" % kind), root[2:]

    def sections(self, nodes, allowed):
        """Yield (keyword, section) for '(:keyword ...)' sections, each at most once
        (':action' may repeat)."""
        seen = set()
        for node in nodes:
            node = self.expect_list(node, "a section '(%s ...)'" % allowed[0])
            if not node or not isinstance(node[0], Symbol) or node[0] not in allowed:
                raise self.error(node, "expected one of %s, found %s"
                                 % (", ".join("'(%s ...)'" % a for a in allowed), describe(node)))
            keyword = str(node[0])
            if keyword in seen and keyword != ":action":
                raise self.error(node, "second '%s' section" % keyword)
            seen.add(keyword)
            yield keyword, node

    def typed_list(self, nodes, what, variables):
        """'a b - t c' -> [TypedName(a, t), TypedName(b, t), TypedName(c, object)]."""
        result, pending = [], []
        i = 0
        while i < len(nodes):
            node = nodes[i]
            if node == "-":
                if not pending:
                    raise self.error(node, "expected %s before '-'" % what)
                if i + 1 >= len(nodes):
                    raise self.error(node, "expected a type name after '-'")
                type_node = nodes[i + 1]
                if isinstance(type_node, SList):
                    raise self.error(type_node, "expected a type name after '-', found %s "
                                     "('either' types are not supported)" % describe(type_node))
                type_name = self.expect_name(type_node, "a type name")
                result.extend(TypedName(str(n), str(type_name)) for n in pending)
                pending = []
                i += 2
                continue
            name = self.expect_symbol(node, what)
            if variables and not name.startswith("?"):
                raise self.error(node, "expected a variable '?name', found '%s'" % name)
            if not variables:
                self.expect_name(node, what)
            pending.append(name)
            i += 1
        result.extend(TypedName(str(n), OBJECT) for n in pending)
        names = [t.name for t in result]
        for k, name in enumerate(names):
            if name in names[:k]:
                raise self.error(_find(nodes, name, k), "'%s' is declared twice" % name)
        return result

    def requirements(self, section):
        reqs = []
        for node in section[1:]:
            req = self.expect_symbol(node, "a requirement such as ':typing'")
            if req not in SUPPORTED_REQUIREMENTS:
                raise self.error(node, "unsupported requirement '%s': this reader handles %s"
                                 % (req, " ".join(SUPPORTED_REQUIREMENTS)))
            reqs.append(str(req))
        return tuple(reqs)

    def term(self, node, what):
        return str(self.expect_symbol(node, what))

    def atom(self, node, what="an atom '(predicate args...)'"):
        node = self.expect_list(node, what)
        if not node:
            raise self.error(node, "expected %s, found '()'" % what)
        name = self.expect_name(node[0], "a predicate name")
        for arg in node[1:]:
            self.expect_symbol(arg, "an argument (object or ?variable)")
        return Atom(str(name), tuple(str(a) for a in node[1:]))

    def literal(self, node, equality=False):
        """A literal; equality: '(= a b)' and '(not (= a b))' are literals too (an action's
        precondition)."""
        node = self.expect_list(node, "a literal '(predicate ...)' or '(not (predicate ...))'")
        if node and node[0] == "not":
            if len(node) != 2:
                raise self.error(node, "expected '(not (predicate ...))' with one atom")
            inner = self.expect_list(node[1], "an atom '(predicate args...)'")
            if inner and inner[0] == "not":
                raise self.error(node, "expected '(not (predicate ...))' with one atom")
            return Literal(self.literal(inner, equality).atom, False)
        if node and node[0] == EQUALITY:
            if not equality:
                raise self.error(node, "'(= ...)' is allowed only in an action's precondition")
            if len(node) != 3:
                raise self.error(node, "expected '(= a b)' with two arguments")
        elif node and node[0] in ("and", "or", "imply", "exists", "forall", "when"):
            raise self.error(node, "expected a literal, found '(%s ...)': this reader handles "
                             "conjunctions of literals only" % node[0])
        return Literal(self.atom(node), True)

    def conjunction(self, node, what, equality=False):
        """'(and L...)', a single literal, or '()' -> list of (Literal, node)."""
        node = self.expect_list(node, what)
        if not node:
            return []
        if node[0] == "and":
            return [(self.literal(child, equality), child) for child in node[1:]]
        return [(self.literal(node, equality), node)]

    def number(self, node, what):
        text = self.expect_symbol(node, what)
        try:
            value = float(text)
        except ValueError:
            raise self.error(node, "expected %s, found '%s'" % (what, text)) from None
        return int(value) if value.is_integer() and "." not in text else value


def _find(nodes, name, occurrence):
    """The node of the occurrence-th declaration of name (for pointing at a duplicate)."""
    count = -1
    for node in nodes:
        if node == name:
            count += 1
            if count == occurrence:
                return node
    return nodes[0] if nodes else None


def parse_domain(text, filename="<string>"):
    r = _Reader(filename)
    name, body = r.header(parse_sexpr(text, filename), "domain")
    requirements, types, constants, predicates, functions, actions = (), [], [], [], [], []
    allowed = (":requirements", ":types", ":constants", ":predicates", ":functions", ":action")
    action_nodes = []
    for keyword, section in r.sections(body, allowed):
        if keyword == ":requirements":
            requirements = r.requirements(section)
        elif keyword == ":types":
            types = r.typed_list(section[1:], "a type name", variables=False)
        elif keyword == ":constants":
            constants = r.typed_list(section[1:], "a constant name", variables=False)
        elif keyword == ":predicates":
            for node in section[1:]:
                node = r.expect_list(node, "a predicate declaration '(name ?x - type ...)'")
                if not node:
                    raise r.error(node, "expected a predicate declaration, found '()'")
                pname = r.expect_name(node[0], "a predicate name")
                if any(p.name == pname for p in predicates):
                    raise r.error(node, "predicate '%s' is declared twice" % pname)
                params = r.typed_list(node[1:], "a parameter ?name", variables=True)
                predicates.append(Predicate(str(pname), tuple(params)))
        elif keyword == ":functions":
            functions = _functions(r, section[1:])
        else:
            action_nodes.append(section)
    domain = Domain(str(name), requirements, tuple(types), tuple(constants), tuple(predicates),
                    tuple(functions), ())
    _check_types(r, domain, body)
    for node in action_nodes:
        action = _action(r, domain, node)
        if any(a.name == action.name for a in actions):
            raise r.error(node, "action '%s' is defined twice" % action.name)
        actions.append(action)
    return Domain(domain.name, requirements, domain.types, domain.constants, domain.predicates,
                  domain.functions, tuple(actions))


def _functions(r, nodes):
    """'(f ?x - t) (g) - number' -> [Function(...)]; only 'number' functions are accepted."""
    functions, pending = [], []
    i = 0
    while i < len(nodes):
        node = nodes[i]
        if node == "-":
            if i + 1 >= len(nodes) or r.expect_symbol(nodes[i + 1], "'number'") != "number":
                raise r.error(nodes[i + 1] if i + 1 < len(nodes) else node,
                              "expected 'number' after '-' in ':functions'")
            i += 2
            pending = []
            continue
        node = r.expect_list(node, "a function declaration '(name ?x - type ...)'")
        if not node:
            raise r.error(node, "expected a function declaration, found '()'")
        fname = r.expect_name(node[0], "a function name")
        params = r.typed_list(node[1:], "a parameter ?name", variables=True)
        functions.append(Function(str(fname), tuple(params)))
        pending.append(fname)
        i += 1
    return functions


def _check_types(r, domain, body):
    known = domain.type_names()
    parents = {t.name: t.type for t in domain.types}
    for t in domain.types:
        if t.type not in known:
            raise r.error(_locate(body, t.type), "type '%s' of type '%s' is not declared"
                          % (t.type, t.name))
        seen = {t.name}
        up = t.type
        while up in parents and up != OBJECT:
            if up in seen:
                raise r.error(_locate(body, t.name), "type '%s' is its own ancestor" % t.name)
            seen.add(up)
            up = parents[up]
    for typed in list(domain.constants) + [p for pred in domain.predicates
                                           for p in pred.parameters]:
        if typed.type not in known:
            raise r.error(_locate(body, typed.type), "type '%s' is not declared in ':types'"
                          % typed.type)


def _locate(nodes, name):
    """The first symbol equal to name anywhere in nodes (for error positions)."""
    for node in nodes:
        if isinstance(node, SList):
            found = _locate(node, name)
            if found is not None:
                return found
        elif node == name:
            return node
    return None


def _action(r, domain, node):
    if len(node) < 2:
        raise r.error(node, "expected an action name after ':action'")
    name = r.expect_name(node[1], "an action name")
    parameters, precondition, effect = [], [], []
    i = 2
    seen = set()
    while i < len(node):
        key = r.expect_symbol(node[i], "':parameters', ':precondition' or ':effect'")
        if key not in (":parameters", ":precondition", ":effect"):
            raise r.error(node[i], "expected ':parameters', ':precondition' or ':effect', "
                          "found '%s'" % key)
        if key in seen:
            raise r.error(node[i], "second '%s' in action '%s'" % (key, name))
        seen.add(key)
        if i + 1 >= len(node):
            raise r.error(node[i], "expected a value after '%s'" % key)
        value = node[i + 1]
        if key == ":parameters":
            value = r.expect_list(value, "a parameter list '(?x - type ...)'")
            parameters = r.typed_list(value, "a parameter ?name", variables=True)
            for p in parameters:
                if p.type not in domain.type_names():
                    raise r.error(_locate(value, p.type), "type '%s' is not declared" % p.type)
        elif key == ":precondition":
            precondition = r.conjunction(value, "a precondition '(and ...)'", equality=True)
        else:
            effect = _effects(r, value)
        i += 2
    scope = {p.name: p.type for p in parameters}
    scope.update({c.name: c.type for c in domain.constants})
    for lit, lit_node in precondition:
        _check_atom(r, domain, lit.atom, lit_node, scope, "action '%s'" % name)
    literals = []
    increases = []
    for item, item_node in effect:
        if isinstance(item, Increase):
            _check_fluent(r, domain, item.fluent, item_node, scope)
            increases.append(item)
        else:
            _check_atom(r, domain, item.atom, item_node, scope, "action '%s'" % name)
            literals.append(item)
    return Action(str(name), tuple(parameters), tuple(lit for lit, _ in precondition),
                  tuple(literals), tuple(increases))


def _effects(r, node):
    node = r.expect_list(node, "an effect '(and ...)'")
    children = node[1:] if node and node[0] == "and" else ([node] if node else [])
    result = []
    for child in children:
        child = r.expect_list(child, "an effect literal or '(increase ...)'")
        if child and child[0] == "increase":
            if len(child) != 3:
                raise r.error(child, "expected '(increase (fluent) amount)'")
            fluent = r.atom(child[1], "a fluent '(name args...)'")
            amount_node = child[2]
            if isinstance(amount_node, SList):
                amount = r.atom(amount_node, "a fluent '(name args...)' or a number")
            else:
                amount = r.number(amount_node, "a number")
            result.append((Increase(fluent, amount), child))
        elif child and child[0] in ("decrease", "assign", "scale-up", "scale-down"):
            raise r.error(child, "unsupported effect '(%s ...)': only '(increase ...)' of an "
                          "action cost is handled" % child[0])
        else:
            result.append((r.literal(child), child))
    return result


def _check_atom(r, domain, atom, node, scope, where):
    """Predicate declared, arity right, each argument known (in scope) and of a fitting type.
    An equality '(= a b)': the domain requires :equality, and both arguments are known."""
    if atom.predicate == EQUALITY:
        if ":equality" not in domain.requirements:
            raise r.error(node, "'(= ...)' in %s needs the requirement ':equality'" % where)
        for arg in atom.args:
            _check_known(r, arg, node, scope, where)
        return
    pred = domain.predicate(atom.predicate)
    if pred is None:
        raise r.error(node, "unknown predicate '%s' in %s" % (atom.predicate, where))
    if len(atom.args) != pred.arity:
        raise r.error(node, "predicate '%s' takes %d argument(s), found %d in %s"
                      % (pred.name, pred.arity, len(atom.args), where))
    for arg, param in zip(atom.args, pred.parameters):
        arg_node = _check_known(r, arg, node, scope, where)
        if not domain.is_subtype(scope[arg], param.type):
            raise r.error(arg_node, "'%s' is a %s, but predicate '%s' expects a %s there (%s)"
                          % (arg, scope[arg], pred.name, param.type, where))


def _check_known(r, arg, node, scope, where):
    """An atom's argument is a parameter or object in scope; returns its node."""
    arg_node = _locate([node], arg) or node
    if arg not in scope:
        kind = "parameter" if arg.startswith("?") else "object"
        raise r.error(arg_node, "unknown %s '%s' in %s" % (kind, arg, where))
    return arg_node


def _check_fluent(r, domain, fluent, node, scope):
    func = domain.function(fluent.predicate)
    if func is None:
        raise r.error(node, "unknown function '%s' (declare it in ':functions')"
                      % fluent.predicate)
    if len(fluent.args) != len(func.parameters):
        raise r.error(node, "function '%s' takes %d argument(s), found %d"
                      % (func.name, len(func.parameters), len(fluent.args)))
    for arg in fluent.args:
        if arg not in scope:
            raise r.error(node, "unknown argument '%s' of function '%s'" % (arg, func.name))


def parse_problem(text, filename="<string>", domain=None):
    """Read a problem; with its domain, also check it against the domain."""
    r = _Reader(filename)
    name, body = r.header(parse_sexpr(text, filename), "problem")
    domain_name, requirements, objects = None, (), []
    init, numeric_init, goal, metric = [], [], [], None
    allowed = (":domain", ":requirements", ":objects", ":init", ":goal", ":metric")
    nodes = {}
    for keyword, section in r.sections(body, allowed):
        nodes[keyword] = section
        if keyword == ":domain":
            if len(section) != 2:
                raise r.error(section, "expected '(:domain NAME)'")
            domain_name = str(r.expect_name(section[1], "a domain name"))
        elif keyword == ":requirements":
            requirements = r.requirements(section)
        elif keyword == ":objects":
            objects = r.typed_list(section[1:], "an object name", variables=False)
        elif keyword == ":init":
            for node in section[1:]:
                node = r.expect_list(node, "an initial fact '(predicate objects...)'")
                if node and node[0] == "=":
                    if len(node) != 3:
                        raise r.error(node, "expected '(= (fluent) number)'")
                    fluent = r.atom(node[1], "a fluent '(name args...)'")
                    numeric_init.append((fluent, r.number(node[2], "a number")))
                elif node and node[0] == "not":
                    raise r.error(node, "expected a positive fact: the initial state lists "
                                  "only what is true")
                else:
                    init.append((r.atom(node, "an initial fact '(predicate objects...)'"), node))
        elif keyword == ":goal":
            if len(section) != 2:
                raise r.error(section, "expected '(:goal (and ...))' with one formula")
            goal = r.conjunction(section[1], "a goal '(and ...)'")
        else:
            metric = _metric(r, section)
    if domain_name is None:
        raise r.error(body[0] if body else None, "missing '(:domain NAME)' section")
    if ":goal" not in nodes:
        raise PddlError("missing '(:goal ...)' section", filename)
    problem = Problem(str(name), domain_name, tuple(objects), tuple(a for a, _ in init),
                      tuple(lit for lit, _ in goal), tuple(numeric_init), metric, requirements)
    if domain is not None:
        _check_problem(r, domain, problem, nodes, init, goal)
    return problem


def _metric(r, section):
    if len(section) != 3:
        raise r.error(section, "expected '(:metric minimize (fluent))'")
    direction = r.expect_symbol(section[1], "'minimize' or 'maximize'")
    if direction not in ("minimize", "maximize"):
        raise r.error(section[1], "expected 'minimize' or 'maximize', found '%s'" % direction)
    return Metric(str(direction), r.atom(section[2], "a fluent '(name args...)'"))


def _check_problem(r, domain, problem, nodes, init, goal):
    if problem.domain_name != domain.name:
        raise r.error(nodes[":domain"][1], "problem is for domain '%s', but the domain read is "
                      "'%s'" % (problem.domain_name, domain.name))
    scope = {c.name: c.type for c in domain.constants}
    for obj in problem.objects:
        if obj.type not in domain.type_names():
            raise r.error(_locate(nodes[":objects"], obj.type),
                          "type '%s' of object '%s' is not declared in the domain"
                          % (obj.type, obj.name))
        if obj.name in scope:
            raise r.error(_locate(nodes[":objects"], obj.name),
                          "object '%s' is already a domain constant" % obj.name)
        scope[obj.name] = obj.type
    for atom, node in init:
        _check_atom(r, domain, atom, node, scope, "':init'")
    for lit, node in goal:
        _check_atom(r, domain, lit.atom, node, scope, "':goal'")
    for fluent, _ in problem.numeric_init:
        if domain.function(fluent.predicate) is None:
            raise r.error(nodes[":init"], "unknown function '%s' in ':init'" % fluent.predicate)
    if problem.metric is not None and domain.function(problem.metric.expression.predicate) is None:
        raise r.error(nodes[":metric"], "unknown function '%s' in ':metric'"
                      % problem.metric.expression.predicate)


def read_file(path):
    with open(path, "rb") as f:
        data = f.read()
    try:
        return data.decode("utf-8")
    except UnicodeDecodeError as e:
        line = data[:e.start].count(b"\n") + 1
        raise PddlError("not UTF-8 text (byte 0x%02x)" % data[e.start], str(path), line) from None


def load_domain(path):
    return parse_domain(read_file(path), str(path))


def load_problem(path, domain=None):
    return parse_problem(read_file(path), str(path), domain)


def find_domain_file(problem_path, domain_name):
    """The domain file for a problem: DOMAIN_NAME.pddl or domain.pddl next to it."""
    folder = os.path.dirname(os.path.abspath(problem_path))
    for name in (domain_name + ".pddl", "domain.pddl"):
        candidate = os.path.join(folder, name)
        if os.path.isfile(candidate):
            return candidate
    raise PddlError("no domain file for domain '%s': pass the domain, or put %s.pddl next to "
                    "the problem" % (domain_name, domain_name), str(problem_path))


def load_problem_and_domain(problem_path, domain_path=None):
    """(domain file, domain, problem checked against it) for a problem file; without
    domain_path the domain is found next to the problem (find_domain_file)."""
    text = read_file(problem_path)
    bare = parse_problem(text, str(problem_path))
    domain_path = domain_path or find_domain_file(problem_path, bare.domain_name)
    domain = load_domain(domain_path)
    return domain_path, domain, parse_problem(text, str(problem_path), domain)
