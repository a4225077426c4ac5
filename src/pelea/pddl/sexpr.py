"""S-expressions with source positions: the first stage of reading PDDL.

Every symbol and list remembers the line and column it started at, so that later stages can
report "file:line:col: expected X, found Y" for any node they reject.
PDDL is case-insensitive: symbols are lower-cased here, once.
"""


class PddlError(Exception):
    """Malformed or inconsistent PDDL. str() is one line: 'file:line:col: message'."""

    def __init__(self, message, filename="<string>", line=None, column=None):
        self.message = message
        self.filename = filename
        self.line = line
        self.column = column
        where = filename
        if line is not None:
            where += ":%d" % line
            if column is not None:
                where += ":%d" % column
        super().__init__("%s: %s" % (where, message))


class Symbol(str):
    """A lower-cased PDDL token with the position where it started."""

    line = 0
    column = 0

    def __new__(cls, text, line, column):
        self = super().__new__(cls, text.lower())
        self.line = line
        self.column = column
        return self


class SList(list):
    """A parenthesised list with the position of its '('."""

    def __init__(self, items, line, column):
        super().__init__(items)
        self.line = line
        self.column = column


def describe(node):
    """How a node reads in an error message."""
    if isinstance(node, SList):
        if node and isinstance(node[0], Symbol):
            return "'(%s ...)'" % node[0]
        return "a list"
    return "'%s'" % node


def tokenize(text, filename="<string>"):
    """Yield (token, line, column); tokens are '(', ')' or a symbol's text."""
    line, column = 1, 1
    i, n = 0, len(text)
    while i < n:
        ch = text[i]
        if ch == "\n":
            line += 1
            column = 1
            i += 1
        elif ch in " \t\r\f\v":
            i += 1
            column += 1
        elif ch == ";":
            while i < n and text[i] != "\n":
                i += 1
        elif ch in "()":
            yield ch, line, column
            i += 1
            column += 1
        else:
            start, start_column = i, column
            while i < n and text[i] not in " \t\r\n\f\v();":
                i += 1
            column += i - start
            yield text[start:i], line, start_column


def parse_sexpr(text, filename="<string>"):
    """Parse exactly one top-level s-expression (a PDDL file holds one 'define')."""
    stack = []
    result = None
    for token, line, column in tokenize(text, filename):
        if result is not None:
            raise PddlError("unexpected text after the closing ')' of the definition, found '%s'"
                            % token, filename, line, column)
        if token == "(":
            stack.append(SList([], line, column))
        elif token == ")":
            if not stack:
                raise PddlError("unbalanced ')'", filename, line, column)
            done = stack.pop()
            if stack:
                stack[-1].append(done)
            else:
                result = done
        else:
            if not stack:
                raise PddlError("expected '(', found '%s'" % token, filename, line, column)
            stack[-1].append(Symbol(token, line, column))
    if stack:
        opened = stack[-1]
        raise PddlError("end of file inside the list opened here: expected ')'",
                        filename, opened.line, opened.column)
    if result is None:
        raise PddlError("empty file: expected '(define ...)'", filename, 1, 1)
    return result
