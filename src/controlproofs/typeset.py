"""Typesetting: expressions as LaTeX and as MathML, prose escaped for LaTeX and HTML, figure labels.

Every renderer of maths goes through here, so that a symbol reads the same in the text report, the
notes (Markdown, HTML, LaTeX, notebooks), a figure and a Jupyter cell: ``v_dot`` is
:math:`\\dot v`, ``x1`` is :math:`x_1`, ``sigma`` is :math:`\\sigma`.

Both printers set terms in the order a textbook prints them (:mod:`controlproofs.ordering`): a
polynomial in ``s`` in descending powers, each power's coefficient collected (``(1 + k_d) s +
k_p``, never ``k_d s + k_p + s``), and a sum that opens with a positive term where it has one
(``t - r``, never ``-r + t``); maths written in prose (``order="none"``) keeps its own order.

MathML is SymPy's presentation printer with four repairs: a decaying exponential is a factor
(``x_0 e^{-t}``, never ``x_0/e^{t}``), a rate symbol prints with its dot (as
``latex()`` does with ``symbol_names``), ``Piecewise`` prints as cases behind a brace rather than as
a function ``piecewise(...)``, a relation's ``<`` is escaped (SymPy writes text
nodes raw), and named entities (``&InvisibleTimes;``, which an XML parser
rejects) are written as numeric character references.
"""

from __future__ import annotations

import html
import re
from html.entities import html5

import sympy as sp
from sympy.core.function import AppliedUndef
from sympy.printing.conventions import split_super_sub
from sympy.printing.latex import LatexPrinter
from sympy.printing.mathml import MathMLPresentationPrinter
from sympy.printing.precedence import PRECEDENCE
from sympy.printing.str import StrPrinter

from .ordering import WrittenPower, coefficient_terms, textbook_terms

_RATE = re.compile(r"^(?P<base>.+?)_(?P<dots>d?dot)(?:_(?P<sub>.+))?$")


def _rate_parts(symbol) -> tuple | None:
    """The letter under the dot and the subscripts of a rate symbol: ``("x", ["1"])`` for
    ``x1_dot``, ``("g", ["fast"])`` for ``g_dot_fast``; None for any other symbol."""
    m = _RATE.match(symbol.name) if isinstance(symbol, sp.Symbol) else None
    if not m:
        return None
    letter, supers, subs = split_super_sub(m["base"])
    if supers:
        return None
    return letter, subs + ([m["sub"]] if m["sub"] else []), m["dots"]


def _rate_names(expr) -> dict:
    """The LaTeX of the symbols SymPy would print otherwise: a rate with its dot, a name with
    several subscripts with commas between them (``x2_0`` is :math:`x_{2,0}`, not :math:`x_{2 0}`)."""
    names = {}
    for x in expr.free_symbols:
        parts = _rate_parts(x)
        if parts is None and isinstance(x, sp.Symbol):
            letter, supers, subs = split_super_sub(x.name)
            if len(subs) > 1 and not supers:
                names[x] = f"{sp.latex(sp.Symbol(letter))}_{{{','.join(subs)}}}"
            continue
        if parts is not None:
            letter, subs, dots = parts
            names[x] = rf"\{dots}{{{sp.latex(sp.Symbol(letter))}}}" + (
                "_{" + " ".join(sub if sub.isdigit() else rf"\mathrm{{{sub}}}" for sub in subs) + "}" if subs else "")
    return names


class _TextbookOrder:
    """The order of a sum's terms for every printer here: a textbook's (:func:`textbook_terms`),
    or as written with ``order="none"`` (prose)."""

    def _as_ordered_terms(self, expr, order=None):
        if (order or self.order) == "none":
            return list(expr.args)
        return textbook_terms(expr, order or self.order)


class _Latex(_TextbookOrder, LatexPrinter):
    """SymPy's LaTeX printer with terms in a textbook's order, a written power kept a power, and a
    fraction in an exponent set on one line (``e^{- k_p t / k_d}``)."""

    def _print_PowerTerm(self, term):
        c, power = term.coefficient, self._print(term.power)
        if c == 1:
            return power
        if c == -1:
            return "- " + power
        if c.is_Add:
            return r"\left(" + self._join(coefficient_terms(c)) + r"\right) " + power
        return self.parenthesize(c, PRECEDENCE["Mul"]) + " " + power

    def _join(self, terms) -> str:
        tex = ""
        for i, term in enumerate(terms):
            if i and term.could_extract_minus_sign():
                tex, term = tex + " - ", -term
            elif i:
                tex += " + "
            piece = self._print(term)
            tex += r"\left(%s\right)" % piece if self._needs_add_brackets(term) else piece
        return tex

    def _print_WrittenPower(self, expr):
        base = self.parenthesize(expr.base, PRECEDENCE["Pow"])
        return f"{base}^{{{self._print(expr.exp)}}}"

    def _print_Mul(self, expr):
        if not any(isinstance(f, WrittenPower) for f in expr.args):
            return super()._print_Mul(expr)
        # a written power among the factors: each factor in its place, as written
        factors = list(expr.args)
        sign = ""
        if factors and factors[0] == -1:
            sign, factors = "- ", factors[1:]
        return sign + " ".join(self.parenthesize(f, PRECEDENCE["Mul"]) for f in factors)

    def _print_ExpBase(self, expr, exp=None):
        folded = self._settings["fold_short_frac"]
        self._settings["fold_short_frac"] = True
        try:
            tex = r"e^{%s}" % self._print(expr.args[0])
        finally:
            self._settings["fold_short_frac"] = folded
        return self._do_exponent(tex, exp)


class _Str(_TextbookOrder, StrPrinter):
    """SymPy's ``str`` with terms in a textbook's order: the text of maths a sentence is built
    with (:func:`controlproofs.prose.maths`), read back as written."""

    def _print_PowerTerm(self, term):
        c, power = term.coefficient, self._print(term.power)
        if term.could_extract_minus_sign():  # a sign in front, which the sum reads as its minus
            return "-" + self._print_PowerTerm(-term)
        if c == 1:
            return power
        if c.is_Add:
            return "(" + self._print_Add(sp.Add(*coefficient_terms(c), evaluate=False), order="none") + ")*" + power
        return self.parenthesize(c, PRECEDENCE["Mul"]) + "*" + power


def text(expr) -> str:
    """``expr`` as SymPy's ``str`` writes it, its terms in a textbook's order (``1 + k_d``).

    >>> text(sp.Symbol("k_d") + 1)
    '1 + k_d'
    """
    return _Str().doprint(sp.sympify(expr))


def latex(expr, order: str | None = None) -> str:
    """``expr`` in LaTeX, rate symbols with a dot; ``order="none"`` keeps the terms in the order
    they were written (prose maths, :mod:`controlproofs.prose`).

    >>> latex(sp.Eq(sp.Symbol("v_dot"), -sp.Symbol("k_p") * sp.Symbol("v")))
    '\\\\dot{v} = - k_{p} v'
    >>> latex(sp.Symbol("x2_0"))
    'x_{2,0}'
    """
    expr = sp.sympify(expr)
    return _Latex({"symbol_names": _rate_names(expr), "order": order}).doprint(expr)


class _Presentation(_TextbookOrder, MathMLPresentationPrinter):
    def _print_PowerTerm(self, term):
        c = term.coefficient
        if c == 1:
            return self._print(term.power)
        row = self.dom.createElement("mrow")
        if c == -1:
            row.appendChild(self._operator("-"))
        elif c.is_Add:
            fenced = self.dom.createElement("mrow")
            fenced.appendChild(self._operator("("))
            fenced.appendChild(self._sum(coefficient_terms(c)))
            fenced.appendChild(self._operator(")"))
            row.appendChild(fenced)
            row.appendChild(self._operator("&InvisibleTimes;"))
        else:
            row.appendChild(self.parenthesize(c, PRECEDENCE["Mul"]))
            row.appendChild(self._operator("&InvisibleTimes;"))
        row.appendChild(self._print(term.power))
        return row

    def _print_WrittenPower(self, expr):
        power = self.dom.createElement("msup")
        power.appendChild(self.parenthesize(expr.base, PRECEDENCE["Pow"]))
        exponent = self.dom.createElement("mrow")  # one child however its minus is written
        exponent.appendChild(self._print(expr.exp))
        power.appendChild(exponent)
        return power

    def _operator(self, text: str):
        node = self.dom.createElement("mo")
        node.appendChild(self.dom.createTextNode(text))
        return node

    def _sum(self, terms: list):
        row = self.dom.createElement("mrow")
        for i, term in enumerate(terms):
            if i and term.could_extract_minus_sign():
                row.appendChild(self._operator("-"))
                term = -term
            elif i:
                row.appendChild(self._operator("+"))
            row.appendChild(self._print(term))
        return row

    def _decaying(self, expr):
        """``x e^{-t}`` as a product with the exponential a factor (SymPy's printer makes it
        ``x/e^{t}``); None when ``expr`` has no exponential of a negative argument."""
        factors = sp.Mul.make_args(expr)
        decays = [f for f in factors if isinstance(f, sp.exp) and f.args[0].could_extract_minus_sign()]
        if not decays:
            return None
        rest = sp.Mul(*[f for f in factors if f not in decays])
        row = self.dom.createElement("mrow")
        if rest == -1:
            row.appendChild(self._operator("-"))
        elif rest != 1:
            row.appendChild(self.parenthesize(rest, PRECEDENCE["Mul"]) if rest.is_Add else self._print(rest))
            row.appendChild(self._operator("&InvisibleTimes;"))
        for i, f in enumerate(decays):
            if i:
                row.appendChild(self._operator("&InvisibleTimes;"))
            row.appendChild(self._print(f))
        return row

    def _print_Symbol(self, sym, style="plain"):
        parts = _rate_parts(sym)
        if parts is None:
            letter, supers, subs = split_super_sub(sym.name)
            if len(subs) < 2 or supers:
                return super()._print_Symbol(sym, style)
            low = self.dom.createElement("msub")
            low.appendChild(super()._print_Symbol(sp.Symbol(letter), style))
            row = self.dom.createElement("mrow")
            for i, sub in enumerate(subs):
                if i:
                    comma = self.dom.createElement("mo")
                    comma.appendChild(self.dom.createTextNode(","))
                    row.appendChild(comma)
                row.appendChild(self._mi(sub))
            low.appendChild(row)
            return low
        letter, subs, dots = parts
        over = self.dom.createElement("mover")
        over.setAttribute("accent", "true")
        over.appendChild(super()._print_Symbol(sp.Symbol(letter), style))
        dot = self.dom.createElement("mo")
        dot.appendChild(self.dom.createTextNode("\u02d9" if dots == "dot" else "\u00a8"))
        over.appendChild(dot)
        if not subs:
            return over
        low = self.dom.createElement("msub")
        low.appendChild(over)
        low.appendChild(self._mi(" ".join(subs)))
        return low

    def _print_Function(self, e):
        if not isinstance(e, AppliedUndef):
            return super()._print_Function(e)
        # a function of one's own (G(s), sat_U(x)) keeps its name's case, subscripts typeset
        row = self.dom.createElement("mrow")
        row.appendChild(self._print_Symbol(sp.Symbol(type(e).__name__)))
        row.appendChild(self._paren_comma_separated(*e.args))
        return row

    def _print_Mul(self, expr):
        if self._settings.get("order") != "none":
            decaying = self._decaying(expr)
            return super()._print_Mul(expr) if decaying is None else decaying
        # as written (prose): the factors in their order, a reciprocal as a fraction, -1 as a minus
        factors = list(expr.args)
        row = self.dom.createElement("mrow")
        if factors and factors[0] == -1:
            minus = self.dom.createElement("mo")
            minus.appendChild(self.dom.createTextNode("-"))
            row.appendChild(minus)
            factors = factors[1:]
        over = [f for f in factors if not (f.is_Pow and f.exp == -1 and not isinstance(f, WrittenPower))]
        under = [f.base for f in factors if f.is_Pow and f.exp == -1 and not isinstance(f, WrittenPower)]

        def product(items):
            if not items:
                return self._print(sp.Integer(1))
            if len(items) == 1:
                return self._print(items[0]) if under else self.parenthesize(items[0], PRECEDENCE["Mul"])
            inner = self.dom.createElement("mrow")
            for i, item in enumerate(items):
                if i:
                    times = self.dom.createElement("mo")
                    times.appendChild(self.dom.createTextNode("&InvisibleTimes;"))
                    inner.appendChild(times)
                inner.appendChild(self.parenthesize(item, PRECEDENCE["Mul"]))
            return inner

        if under:
            frac = self.dom.createElement("mfrac")
            frac.appendChild(product(over))
            frac.appendChild(product(under))
            row.appendChild(frac)
        else:
            row.appendChild(product(over))
        return row

    def _mi(self, text: str):
        node = self.dom.createElement("mn" if text.isdigit() else "mi")
        node.appendChild(self.dom.createTextNode(text))
        return node

    def _print_Relational(self, e):
        # SymPy writes text nodes raw (to pass its entities through): escape the operator here
        row = self.dom.createElement("mrow")
        row.appendChild(self._print(e.lhs))
        op = self.dom.createElement("mo")
        tag = self.mathml_tag(e)
        op.appendChild(self.dom.createTextNode(tag if tag.startswith("&") else html.escape(tag, quote=False)))
        row.appendChild(op)
        row.appendChild(self._print(e.rhs))
        return row

    def _print_Piecewise(self, expr):
        row = self.dom.createElement("mrow")
        brace = self.dom.createElement("mo")
        brace.appendChild(self.dom.createTextNode("{"))
        row.appendChild(brace)
        table = self.dom.createElement("mtable")
        table.setAttribute("columnalign", "left left")
        for value, condition in expr.args:
            tr = self.dom.createElement("mtr")
            for part in (value, condition):
                td = self.dom.createElement("mtd")
                if part is value:
                    td.appendChild(self._print(value))
                elif condition is sp.true:
                    td.appendChild(self._text("otherwise"))
                else:
                    inner = self.dom.createElement("mrow")
                    inner.appendChild(self._text("if\u2002"))
                    inner.appendChild(self._print(condition))
                    td.appendChild(inner)
                tr.appendChild(td)
            table.appendChild(tr)
        row.appendChild(table)
        return row

    def _text(self, text: str):
        node = self.dom.createElement("mtext")
        node.appendChild(self.dom.createTextNode(text))
        return node

    def _print_BooleanTrue(self, expr):
        return self._text("true")

    def _print_BooleanFalse(self, expr):
        return self._text("false")


_ENTITY = re.compile(r"&([A-Za-z][A-Za-z0-9]*);")


def _numeric_entities(text: str) -> str:
    """``&InvisibleTimes;`` as ``&#x2062;``: an HTML parser and an XML parser read the same."""

    def numeric(m):
        name = m.group(1)
        if name in ("amp", "lt", "gt", "quot"):
            return m.group()
        chars = html5.get(name + ";")
        if chars is None:
            raise ValueError(f"unknown entity &{name}; in MathML")
        return "".join(f"&#x{ord(c):x};" for c in chars)

    return _ENTITY.sub(numeric, text)


#: SymPy's double-struck e, i and d (U+2147, U+2148, U+2146) as a lecture writes them: upright.
_UPRIGHT = {"<mi>&#x2147;</mi>": '<mi mathvariant="normal">e</mi>', "<mi>&#x2148;</mi>": '<mi mathvariant="normal">i</mi>',
            "<mo>&#x2146;</mo>": '<mi mathvariant="normal">d</mi>'}


_FENCE = re.compile(r"<mo>([()|\[\]])</mo>")
_TALL = re.compile(r"<(mfrac|msqrt|mroot|munderover|mtable|msubsup)\b")


def _fences(body: str) -> str:
    """Brackets as fences: no operator spacing (Chromium gives a lone ``<mo>`` some), and not
    stretched around content of one line's height, where a stretched bracket (drawn from pieces
    in a font without a MATH table) stands apart from what it holds: ``sign ( b )``."""
    marks = list(_FENCE.finditer(body))
    flat = set()
    opened, bars = [], []
    for k, m in enumerate(marks):
        ch = m.group(1)
        if ch in "([":
            opened.append(k)
        elif ch in ")]" and opened:
            j = opened.pop()
            if not _TALL.search(body, marks[j].end(), m.start()):
                flat.update((j, k))
        elif ch == "|":
            if bars:
                j = bars.pop()
                if not _TALL.search(body, marks[j].end(), m.start()):
                    flat.update((j, k))
            else:
                bars.append(k)
    out, last = [], 0
    for k, m in enumerate(marks):
        stretch = ' stretchy="false"' if k in flat else ""
        out += [body[last:m.start()], f'<mo lspace="0" rspace="0"{stretch}>{m.group(1)}</mo>']
        last = m.end()
    return "".join(out) + body[last:]


def mathml_body(expr, order: str | None = None) -> str:
    """The content of the ``<math>`` element of ``expr`` (presentation MathML); a minus is the
    minus sign U+2212, not the hyphen SymPy writes; ``e``, ``i`` and the ``d`` of an integral
    upright; ``order="none"`` keeps terms and factors as written.

    >>> mathml_body(sp.exp(sp.Symbol("t")))
    '<msup><mi mathvariant="normal">e</mi><mi>t</mi></msup>'
    """
    body = _numeric_entities(_Presentation({"order": order}).doprint(sp.sympify(expr)))
    for double, upright in _UPRIGHT.items():
        body = body.replace(double, upright)
    body = _fences(body)
    return re.sub(r"<mn>-", "<mo>&#x2212;</mo><mn>", body.replace("<mo>-</mo>", "<mo>&#x2212;</mo>"))


def mathml(expr, display: bool = False) -> str:
    """``expr`` as a ``<math>`` element of presentation MathML (block when ``display``).

    >>> mathml(sp.Symbol("x1"))
    '<math><msub><mi>x</mi><mi>1</mi></msub></math>'
    """
    body = mathml_body(expr)
    return f'<math display="block">{body}</math>' if display else f"<math>{body}</math>"


# --- figures --------------------------------------------------------------------------------------


def label(name: str) -> str:
    """A symbol's name as matplotlib mathtext: ``$x_{1}$`` for ``x1``, ``$\\tau$`` for ``tau``."""
    return f"${latex(sp.Symbol(name))}$"
