"""Mathematics in a line of feedback, as the notes print it, never as Python writes it.

A student reads ``k_p² + 1`` or ``√(k1 − k2)/√(k1 + k2)``, not ``k_p**2 + 1`` or
``sqrt(k1 - k2)/sqrt(k1 + k2)``: products are juxtaposed (``2 k_p``), powers are superscripts,
roots are radicals, ``<=`` is ``≤``, ``&`` is "and", Greek names are letters and ``pi`` is ``π``.
:func:`text` writes Unicode for terminals, CSV and Gradescope's plain output; :func:`html` the
same line with subscripts and superscripts as HTML (``k<sub>p</sub><sup>2</sup>``), escaped, for
Gradescope's HTML output. Both print only; they compute nothing.
"""

from __future__ import annotations

import html as _html
import re

import sympy as sp
from sympy.printing.precedence import PRECEDENCE, precedence
from sympy.printing.str import StrPrinter

_GREEK = {"alpha": "α", "beta": "β", "gamma": "γ", "delta": "δ", "epsilon": "ε", "zeta": "ζ", "eta": "η",
          "theta": "θ", "kappa": "κ", "lambda": "λ", "mu": "μ", "nu": "ν", "xi": "ξ", "rho": "ρ", "sigma": "σ",
          "tau": "τ", "phi": "φ", "chi": "χ", "psi": "ψ", "omega": "ω", "Omega": "Ω", "Delta": "Δ"}
_SUPER = str.maketrans("0123456789-+()/", "⁰¹²³⁴⁵⁶⁷⁸⁹⁻⁺⁽⁾ᐟ")
_SUB = str.maketrans("0123456789,", "₀₁₂₃₄₅₆₇₈₉,")
_RELATION = {"==": "=", "!=": "≠", "<=": "≤", ">=": "≥", "<": "<", ">": ">"}


def _name_parts(name: str) -> tuple:
    """``(letter, subscripts)`` as the notes typeset a name: ``k_p`` is k with p, ``k1`` k with 1,
    ``x1_0`` x with 1, 0, ``tau`` τ, ``lambda2`` λ with 2."""
    head, _, rest = name.partition("_")
    match = re.fullmatch(r"([A-Za-z]+?)(\d+)", head)
    letters, digits = (match.group(1), match.group(2)) if match and match.group(1) in _GREEK or (
        match and len(match.group(1)) == 1) else (head, "")
    subscripts = [s for s in [digits] + ([rest] if rest else []) if s]
    return _GREEK.get(letters, letters), subscripts


class _Printer(StrPrinter):
    """One line of maths: juxtaposed products, superscript powers, radicals, words for logic."""

    html = False

    def _print_Symbol(self, expr):
        letter, subscripts = _name_parts(expr.name)
        if self.html:
            return _html.escape(letter) + (f"<sub>{_html.escape(','.join(subscripts))}</sub>" if subscripts else "")
        if all(s.isdigit() for s in subscripts):
            return letter + ",".join(subscripts).translate(_SUB)
        return letter + "".join(f"_{s}" for s in subscripts)

    _print_Dummy = _print_Symbol

    def _print_Pi(self, expr):
        return "π"

    def _print_Exp1(self, expr):
        return "e"

    def _print_ImaginaryUnit(self, expr):
        return "i"

    def _print_Infinity(self, expr):
        return "∞"

    def _print_NegativeInfinity(self, expr):
        return "−∞"

    def _print_BooleanTrue(self, expr):
        return "true"

    def _print_BooleanFalse(self, expr):
        return "false"

    def _print_Float(self, expr):
        return f"{float(expr):.6g}".replace("-", "−")

    def _print_Integer(self, expr):
        return str(expr.p).replace("-", "−")

    def _print_Rational(self, expr):
        return f"{self._print(sp.Integer(expr.p))}/{expr.q}"

    def _superscript(self, exponent) -> str:
        if self.html:
            return f"<sup>{self._print(exponent)}</sup>"
        if isinstance(exponent, sp.Integer):
            return str(exponent.p).translate(_SUPER)
        return "^(" + self._print(exponent) + ")"


    def _print_Pow(self, expr, rational=False):
        base, exponent = expr.as_base_exp()
        if exponent == sp.Rational(1, 2):
            return self._root(base)
        if exponent == -sp.Rational(1, 2):
            return f"1/{self._root(base)}"
        if exponent.is_Rational and exponent.is_negative:
            if exponent == -1:
                shown = self._print(base)
                return f"1/({shown})" if isinstance(base, (sp.Add, sp.Mul)) else f"1/{shown}"
            return f"1/{self._print(sp.Pow(base, -exponent, evaluate=False))}"
        shown = self.parenthesize(base, PRECEDENCE["Pow"], strict=True)
        if isinstance(base, sp.Function) and not isinstance(base, sp.Abs):
            shown = f"({shown})"
        return shown + self._superscript(exponent)

    def _root(self, base) -> str:
        inner = self._print(base)
        simple = isinstance(base, (sp.Symbol, sp.Integer)) or (isinstance(base, sp.Rational) and base.q == 1)
        return f"√{inner}" if simple else f"√({inner})"

    def _print_Mul(self, expr):
        coeff, rest = expr.as_coeff_Mul()
        if coeff == -1:
            return "−" + (f"({self._print(rest)})" if isinstance(rest, sp.Add) else self._print(rest))
        numer, denom = sp.fraction(expr, exact=True)
        if denom != 1:
            top = self._product(numer)
            bottom = self._product(denom)
            if isinstance(denom, (sp.Mul, sp.Add)) or (isinstance(denom, sp.Pow) and not denom.exp == sp.Rational(1, 2)
                                                      and not isinstance(denom.base, sp.Symbol)):
                bottom = f"({bottom})"
            if isinstance(numer, sp.Add):
                top = f"({top})"
            return f"{top}/{bottom}"
        return self._product(expr)

    def _product(self, expr) -> str:
        if not isinstance(expr, sp.Mul):
            return self.parenthesize(expr, PRECEDENCE["Mul"]) if isinstance(expr, sp.Add) else self._print(expr)
        coeff, rest = expr.as_coeff_Mul()
        factors = list(sp.Mul.make_args(rest)) if coeff != 1 else list(sp.Mul.make_args(expr))
        shown = []
        if coeff not in (1, -1):
            shown.append(self._print(coeff))
        for f in factors:
            shown.append(self.parenthesize(f, PRECEDENCE["Mul"]))
        text = " ".join(shown)
        return ("−" + text) if coeff == -1 else text

    def _print_Add(self, expr, order=None):
        terms = list(self._as_ordered_terms(expr, order=order))
        out = []
        for i, term in enumerate(terms):
            shown = self._print(term)
            if shown.startswith("−") and i:
                out.append(f" − {shown[1:]}")
            elif i:
                out.append(f" + {shown}")
            else:
                out.append(shown)
        return "".join(out)

    def _print_exp(self, expr):
        return "e" + self._superscript(expr.args[0]) if self.html else f"e^({self._print(expr.args[0])})"

    def _print_Abs(self, expr):
        return f"|{self._print(expr.args[0])}|"

    def _print_Function(self, expr):
        return f"{expr.func.__name__}({', '.join(self._print(a) for a in expr.args)})"

    def _print_Relational(self, expr):
        op = _RELATION.get(expr.rel_op, expr.rel_op)
        if self.html:
            op = _html.escape(op)
        return f"{self._print(expr.lhs)} {op} {self._print(expr.rhs)}"

    def _print_And(self, expr):
        return " and ".join(self.parenthesize(a, precedence(expr)) if isinstance(a, sp.Or) else self._print(a)
                            for a in expr.args)

    def _print_Or(self, expr):
        return " or ".join(f"({self._print(a)})" if isinstance(a, sp.And) else self._print(a) for a in expr.args)

    def _print_Not(self, expr):
        return f"not ({self._print(expr.args[0])})"

    def _print_Tuple(self, expr):
        return "[" + ", ".join(self._print(a) for a in expr) + "]"

    def _print_str(self, expr):
        return _html.escape(expr) if self.html else expr


class _HtmlPrinter(_Printer):
    html = True

    def _print_Add(self, expr, order=None):
        return super()._print_Add(expr, order)


def text(expr) -> str:
    """``expr`` as one line of Unicode maths.

    >>> k_p, k1, k2 = sp.symbols("k_p k1 k2", positive=True)
    >>> text(k_p**2 + 1)
    'k_p² + 1'
    >>> text(sp.sqrt(k1 - k2)/sp.sqrt(k1 + k2))
    '√(k₁ − k₂)/√(k₁ + k₂)'
    >>> text(sp.Symbol("k_i", real=True) >= 0)
    'k_i ≥ 0'
    """
    return _Printer().doprint(sp.sympify(expr))


def html(expr) -> str:
    """``expr`` as one line of HTML maths (escaped; subscripts and superscripts as tags).

    >>> html(sp.Symbol("k_p")**2 / 2)
    'k<sub>p</sub><sup>2</sup>/2'
    """
    return _HtmlPrinter().doprint(sp.sympify(expr))


def point(values, fmt: str = "text") -> str:
    """A point as a student reads it: ``k_i = 0, k_p = 9/16`` (names in the notes' notation)."""
    show = html if fmt == "html" else text
    return ", ".join(f"{show(sp.Symbol(str(k)))} = {show(_number(v))}" for k, v in sorted(dict(values).items(),
                                                                                          key=lambda kv: str(kv[0])))


def _number(value):
    if isinstance(value, float):
        return sp.Float(float(f"{value:.6g}"))
    return sp.sympify(value) if isinstance(value, (int, sp.Basic)) else sp.Symbol(str(value))
