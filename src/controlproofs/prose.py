"""Prose that carries mathematics: a statement, a step, a note, a caption.

A derivation writes its sentences as text with mathematics between dollar signs, in the notation
of answers (:mod:`controlproofs.expressions`), as a lecturer would write on the board:

    ``"absorbing the $v'$ term gives $v' = (d - k_p v)/(1 + k_d)$: solvable iff $k_d != -1$"``

Between the dollars, ``v'`` is the rate of ``v``, a space between two factors multiplies
(``k_p v``), ``|x|`` is the absolute value, ``x^2`` a power, ``->`` an arrow (``tau -> 0``), a
relation may chain (``0 < k_d < 1``) and a name called that is not a known function is written as
called (``G(s)``, ``sat_U(sigma)``). The maths is kept as written (``1 + k_d`` is not reordered to
``k_d + 1``), typeset in LaTeX and MathML by :mod:`controlproofs.typeset`, and read without ever
evaluating Python (the text is parsed by :mod:`ast` and rebuilt node by node). In a terminal the
dollars are dropped (:func:`plain`).

>>> plain("stable iff $k_d > -1$")
'stable iff k_d > -1'
>>> [part.get("latex", part.get("text")) for part in forms("stable iff $k_d > -1$")["parts"]]
['stable iff ', 'k_{d} > -1']
"""

from __future__ import annotations

import ast
import functools
import io
import re
import tokenize

from .errors import DerivationError

#: Longest maths between two dollars: prose is read at every build.
MAX_MATH = 400

_RELATIONS = {ast.Lt: ("<", "<", "&lt;"), ast.LtE: ("<=", r"\leq", "&#x2264;"), ast.Gt: (">", ">", "&gt;"),
              ast.GtE: (">=", r"\geq", "&#x2265;"), ast.Eq: ("=", "=", "="), ast.NotEq: ("!=", r"\neq", "&#x2260;"),
              ast.In: ("->", r"\to", "&#x2192;"), ast.Is: ("~", r"\approx", "&#x2248;")}
_NOT_FACTORS = {"in", "is", "and", "or", "not"}


class ProseError(DerivationError):
    """Maths in a derivation's prose that cannot be read (an unbalanced ``$``, a syntax error).

    Examples
    --------
    Maths in a derivation's prose that cannot be read is refused with where it stands:

    >>> import controlproofs as cp
    >>> from controlproofs.prose import check
    >>> try:
    ...     check("the bound is $D/$", "my/claim: statement")
    ... except cp.ProseError as err:
    ...     print(err)
    ...
    my/claim: statement: cannot read $D/$ (invalid syntax)
    """


def split(text: str) -> list:
    """``[(is_maths, source), ...]``: the text between dollars and around them.

    >>> split("v -> $d/k_p$ as $t -> oo$")
    [(False, 'v -> '), (True, 'd/k_p'), (False, ' as '), (True, 't -> oo')]
    """
    pieces = text.split("$")
    if len(pieces) % 2 == 0:
        raise ProseError(f"unbalanced $ in {text!r}: maths goes between two dollar signs")
    return [(i % 2 == 1, piece) for i, piece in enumerate(pieces) if piece or i % 2 == 1]


def plain(text: str) -> str:
    """The prose as a terminal shows it: the dollars dropped, the maths as written."""
    return text.replace("$", "")


def _source(maths: str) -> str:
    """The maths in Python's syntax: typography and Greek read, ``v'`` as ``v_dot``, ``=`` as
    ``==``, ``->`` as ``in`` and ``~`` (approximately) as ``is``, ``|x|`` as ``Abs(x)``, ``^`` as
    ``**``, and a space between two factors a product."""
    from .expressions import read_typed

    if len(maths) > MAX_MATH:
        raise ProseError(f"maths longer than {MAX_MATH} characters")
    text = read_typed(maths).replace("\u2248", "~")
    text = re.sub(r"([A-Za-z][A-Za-z0-9_]*)''", r"\1_ddot", text)
    text = re.sub(r"([A-Za-z][A-Za-z0-9_]*)'", r"\1_dot", text)
    text = re.sub(r"\blambda\b", "lamda", text)  # Python's keyword; SymPy prints lamda as the letter
    text = text.replace("->", " in ").replace("~", " is ")
    text = re.sub(r"(?<![<>!=])=(?!=)", "==", text)
    try:
        tokens = list(tokenize.generate_tokens(io.StringIO(text).readline))
    except (tokenize.TokenError, IndentationError, SyntaxError):
        raise ProseError(f"unbalanced brackets in ${maths}$") from None
    out, previous, bars = [], None, 0  # previous: (is a factor's end, is a name, end position)
    for tok in tokens:
        if tok.type in (tokenize.NEWLINE, tokenize.NL, tokenize.ENDMARKER, tokenize.INDENT, tokenize.DEDENT):
            continue
        string = tok.string
        if tok.type == tokenize.ERRORTOKEN and string.isspace():
            continue
        factor_end = previous is not None and previous[0]
        if string == "|":  # an opening bar follows an operator or nothing; a closing one a factor
            if factor_end and bars:
                out.append(")")
                bars -= 1
                previous = (True, False, tok.end)
            else:
                out += ["*", "Abs("] if factor_end else ["Abs("]
                bars += 1
                previous = (False, False, tok.end)
            continue
        if factor_end and _starts_factor(tok):
            called = previous[1] and string == "(" and previous[2] == tok.start
            if not called:
                out.append("*")
        out.append("**" if string == "^" else string)
        previous = (_ends_factor(tok), tok.type == tokenize.NAME, tok.end)
    if bars:
        raise ProseError(f"an unclosed |...| in ${maths}$")
    return " ".join(out)


def _ends_factor(tok) -> bool:
    return (tok.type == tokenize.NAME and tok.string not in _NOT_FACTORS) or tok.type == tokenize.NUMBER or \
        tok.string in (")", "]")


def _starts_factor(tok) -> bool:
    return (tok.type == tokenize.NAME and tok.string not in _NOT_FACTORS) or tok.type == tokenize.NUMBER or \
        tok.string == "("


class _Written:
    """An expression tree rebuilt as written: nothing evaluated, reordered or simplified."""

    def __init__(self, source: str):
        self.source = source

    def fail(self, message: str):
        raise ProseError(message)

    def build(self, node):
        import sympy as sp

        from .expressions import FUNCTIONS

        if isinstance(node, ast.Constant) and isinstance(node.value, (int, float)) and not isinstance(node.value, bool):
            written = ast.get_source_segment(self.source, node) or repr(node.value)
            return sp.Integer(node.value) if isinstance(node.value, int) else sp.Float(written.replace("_", ""))
        if isinstance(node, ast.Name):
            return {"pi": sp.pi, "oo": sp.oo}.get(node.id) or sp.Symbol(node.id)
        if isinstance(node, ast.UnaryOp) and isinstance(node.op, (ast.USub, ast.UAdd)):
            x = self.build(node.operand)
            if isinstance(node.op, ast.UAdd):
                return x
            return -x if x.is_Number else sp.Mul(-1, x, evaluate=False)
        if isinstance(node, ast.BinOp):
            a, b = self.build(node.left), self.build(node.right)
            for side in (a, b):
                if not isinstance(side, sp.Expr):
                    self.fail("arithmetic takes expressions")
            op = type(node.op)
            if op is ast.Add:
                return sp.Add(*(a.args if a.is_Add else (a,)), b, evaluate=False)
            if op is ast.Sub:
                negative = -b if b.is_Number else sp.Mul(-1, b, evaluate=False)
                return sp.Add(*(a.args if a.is_Add else (a,)), negative, evaluate=False)
            if op is ast.Mult:
                return sp.Mul(*(a.args if a.is_Mul and not _is_fraction(a) else (a,)), b, evaluate=False)
            if op is ast.Div:
                reciprocal = sp.Pow(b, -1, evaluate=False)
                if a == 1:
                    return reciprocal
                if a.is_Mul and a.args[0] == -1 and not _is_fraction(a):  # -v0/a is minus v0/a
                    return sp.Mul(*a.args, reciprocal, evaluate=False)
                return sp.Mul(a, reciprocal, evaluate=False)
            if op is ast.Pow:  # a negative power stays a power where it is written: C (s I - A)^(-1) B
                from .ordering import WrittenPower

                return (WrittenPower if b.is_Number and b.is_negative else sp.Pow)(a, b, evaluate=False)
            self.fail(f"the operator {ast.unparse(node)} is not arithmetic")
        if isinstance(node, ast.Call) and isinstance(node.func, ast.Name) and not node.keywords:
            args = [self.build(a) for a in node.args]
            name = node.func.id
            if name in ("sqrt",) and len(args) == 1:
                return sp.Pow(args[0], sp.Rational(1, 2), evaluate=False)
            if name in FUNCTIONS and name not in ("Eq", "Ne", "Max", "Min"):
                try:
                    return FUNCTIONS[name](*args, evaluate=False)
                except TypeError:
                    self.fail(f"{name}() takes other arguments")
            return sp.Function(name)(*args)
        if isinstance(node, ast.Compare):
            terms = [self.build(node.left)] + [self.build(c) for c in node.comparators]
            return Relation(tuple(terms), tuple(_RELATIONS[type(op)] for op in node.ops))
        if isinstance(node, ast.Tuple):
            return Listed(tuple(self.build(e) for e in node.elts))
        self.fail(f"{ast.unparse(node)!r} is not maths")


def _is_fraction(expr) -> bool:
    from .ordering import WrittenPower

    return any(f.is_Pow and f.exp == -1 and not isinstance(f, WrittenPower) for f in expr.args)


class Relation:
    """A chain of relations as written: ``0 < k_d < 1``, ``tau -> 0``."""

    def __init__(self, terms: tuple, ops: tuple):
        self.terms, self.ops = terms, ops

    def latex(self) -> str:
        from .typeset import latex

        out = [latex(self.terms[0], order="none")]
        for (_, tex, _), term in zip(self.ops, self.terms[1:]):
            out += [tex, latex(term, order="none")]
        return " ".join(out)

    def mathml(self) -> str:
        from .typeset import mathml_body

        out = [mathml_body(self.terms[0], order="none")]
        for (_, _, mo), term in zip(self.ops, self.terms[1:]):
            out += [f"<mo>{mo}</mo>", mathml_body(term, order="none")]
        return "<mrow>" + "".join(out) + "</mrow>"


class Listed:
    """Maths separated by commas: ``k_p > 0, k_d > 0``."""

    def __init__(self, items: tuple):
        self.items = items

    def latex(self) -> str:
        return ", ".join(_latex(x) for x in self.items)

    def mathml(self) -> str:
        return "<mrow>" + "<mo>,</mo>".join(_mathml(x) for x in self.items) + "</mrow>"


def _latex(x) -> str:
    from .typeset import latex

    return x.latex() if isinstance(x, (Relation, Listed)) else latex(x, order="none")


def _mathml(x) -> str:
    from .typeset import mathml_body

    return x.mathml() if isinstance(x, (Relation, Listed)) else mathml_body(x, order="none")


def read(maths: str, where: str = "prose"):
    """The maths between two dollars as written: a SymPy expression (unevaluated), or a
    :class:`Relation` or :class:`Listed` of them.

    Raises
    ------
    ProseError
        When the maths cannot be read; the message quotes it.

    Examples
    --------
    >>> from controlproofs.typeset import latex
    >>> latex(read("(d - k_p v)/(1 + k_d)"), order="none")
    '\\\\frac{d - k_{p} v}{1 + k_{d}}'
    >>> read("tau -> 0").latex()
    '\\\\tau \\\\to 0'
    """
    try:
        return _read(maths)
    except ProseError as err:
        raise ProseError(f"{where}: {err}") from None


@functools.lru_cache(maxsize=4096)
def _read(maths: str):
    """:func:`read` without the place in its messages, remembered: the steps that close a loop
    recur in every claim of it."""
    if not maths.strip():
        raise ProseError("empty maths $$")
    source = _source(maths)
    try:
        tree = ast.parse(source, mode="eval")
    except SyntaxError as err:
        raise ProseError(f"cannot read ${maths}$ ({err.msg})") from None
    except (ValueError, MemoryError, RecursionError):
        raise ProseError(f"cannot read ${maths}$") from None
    try:
        return _Written(source).build(tree.body)
    except ProseError as err:
        raise ProseError(f"{err} in ${maths}$") from None
    except (TypeError, ValueError, AttributeError) as err:  # SymPy refusing a construction
        raise ProseError(f"cannot read ${maths}$ ({err})") from None


def check(text: str, where: str = "prose") -> str:
    """``text`` itself, once every piece of maths in it reads (a derivation's prose is checked
    when its claim is made, so a typo is found at once, not at the notes build).

    Raises
    ------
    ProseError
        On an unbalanced dollar or maths that cannot be read.

    Examples
    --------
    >>> check("the bound is $D/k_p$")
    'the bound is $D/k_p$'
    >>> check("the bound is $D/$", "statement")
    Traceback (most recent call last):
    ...
    controlproofs.prose.ProseError: statement: cannot read $D/$ (invalid syntax)
    """
    if not isinstance(text, str):
        raise ProseError(f"{where}: expected text, not {type(text).__name__}")
    try:
        pieces = split(text)
    except ProseError as err:
        raise ProseError(f"{where}: {err}") from None
    for is_maths, piece in pieces:
        if is_maths:
            read(piece, where)
    return text


def forms(text: str, where: str = "prose") -> dict:
    """``{"plain", "parts"}``: the prose for a terminal, and its parts for the notes, each
    ``{"text": ...}`` or ``{"latex": ..., "mathml": ...}`` (the content of a ``<math>`` element)."""
    parts = []
    for is_maths, piece in split(text):
        if is_maths:
            expr = read(piece, where)
            parts.append({"latex": _latex(expr), "mathml": _mathml(expr)})
        else:
            parts.append({"text": piece})
    return {"plain": plain(text), "parts": parts}


def maths(expr) -> str:
    """An expression as prose writes it, between dollars, for a sentence built by code: its
    ``str`` read back as written.

    >>> maths(__import__("sympy").Symbol("v_dot"))
    "$v'$"
    >>> maths(__import__("sympy").Symbol("k_p") ** 2)
    '$k_p^2$'
    """
    import sympy as sp

    from .typeset import text as sstr  # SymPy's str, its terms in a textbook's order

    if isinstance(expr, sp.And):
        return " and ".join(maths(a) for a in expr.args)
    if isinstance(expr, sp.Equality):
        text = f"{sstr(expr.lhs)} = {sstr(expr.rhs)}"
    elif isinstance(expr, sp.Unequality):
        text = f"{sstr(expr.lhs)} != {sstr(expr.rhs)}"
    else:
        text = sstr(expr)
    return "$" + re.sub(r"\b([A-Za-z][A-Za-z0-9_]*)_dot\b", r"\1'", text).replace("**", "^") + "$"
