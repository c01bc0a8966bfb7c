"""Whether SymPy shows an expression zero in the admissible region: by ``cancel``, by
``simplify`` inside the region (each positive expression a positive symbol), with ``Min`` and
``Max`` written out, radicals denested, the symbols of a chain of inequalities replaced, the
identities of angles and exponentials expanded, and at last by ``Expr.equals``. A decision of
:mod:`controlproofs.symbolic` proves an expression right when its difference from the derived one
is shown zero here.
"""

from __future__ import annotations

import sympy as sp

from .analysis.conditions import chain_substitution, region_substitution, simplify_given


def is_zero(expr, positive) -> bool:
    """SymPy shows ``expr == 0``: by ``cancel``, by ``simplify`` inside the admissible region, or by
    ``Expr.equals`` (which ``simplify`` alone does not always settle for nested radicals)."""
    expr = sp.sympify(expr)
    try:
        if sp.cancel(sp.together(expr)) == 0:
            return True
    except sp.polys.polyerrors.BasePolynomialError:  # CRootOf - CRootOf has no generators to cancel over
        pass
    try:
        if simplify_given(expr, positive) == 0:
            return True
        inside, _ = region_substitution(positive)
        inner = expr.subs(inside)
        if inner.has(sp.Min, sp.Max):  # Max(a, b) = (a + b + |a - b|)/2
            inner = inner.rewrite(sp.Abs)
            if sp.simplify(inner) == 0:
                return True
        # sqrt(x**2) is Abs(x), radicals denested, denominators rationalised
        for form in (sp.radsimp(sp.powdenest(inner, force=False)), sp.sqrtdenest(inner)):
            if sp.simplify(form) == 0:
                return True
        chained = expr.subs(chain_substitution(positive))
        if chained != inner and sp.simplify(chained) == 0:
            return True
        if inner.has(*_TRANSCENDENTAL):  # identities of sums of angles, of exponentials
            for form in _transcendental_forms(inner):
                if sp.simplify(form) == 0:
                    return True
        return bool(inner.equals(0))
    except (ValueError, TypeError, NotImplementedError, AttributeError, sp.polys.polyerrors.BasePolynomialError):
        return False


_TRANSCENDENTAL = (sp.sin, sp.cos, sp.tan, sp.cot, sp.sec, sp.csc, sp.sinh, sp.cosh, sp.tanh, sp.exp, sp.log)


def _transcendental_forms(expr):
    """``expr`` as the simplifications of trigonometric and exponential identities see it:
    angles of sums expanded, everything in exponentials, logarithms expanded."""
    yield sp.expand_trig(expr)
    yield sp.trigsimp(sp.expand(sp.expand_trig(expr)))
    yield sp.expand(expr.rewrite(sp.exp))
    yield sp.expand_log(expr, force=False)
    yield sp.powsimp(sp.expand(sp.expand_power_exp(expr)))
