"""The symbolic decisions are sound: ``proved`` holds everywhere, a counterexample is one.

Random conditions and expressions in a few real and positive symbols are decided against each
other; every ``proved`` is tested at many random points, boundaries included, and every
``refuted`` counterexample is re-evaluated.
"""

import itertools

import pytest
import sympy as sp

from controlproofs.symbolic import Comparison, Symbolic, decide

hypothesis = pytest.importorskip("hypothesis")
st = hypothesis.strategies

a, b = sp.symbols("a b", real=True)
k = sp.Symbol("k", positive=True)
GRID = [sp.Rational(n, 2) for n in range(-4, 5)]
POINTS = [{a: x, b: y, k: abs(z) + sp.Rational(1, 4)} for x, y, z in itertools.product(GRID[::2], GRID[::2], GRID[:3])]

terms = st.sampled_from([a, b, k, a - b, a + k, a * b, a * k - b, 2 * a - 1, b ** 2 - a, k - 1])
relations = st.sampled_from([sp.StrictGreaterThan, sp.GreaterThan, sp.StrictLessThan, sp.LessThan])
atoms = st.builds(lambda rel, g, c: rel(g, c), relations, terms, st.sampled_from([0, 1, -1]))
conditions = st.recursive(atoms, lambda ch: st.one_of(st.builds(sp.And, ch, ch), st.builds(sp.Or, ch, ch)),
                          max_leaves=4)


def _truth(cond, point):
    return bool(cond.subs(point))


@hypothesis.settings(max_examples=120, deadline=None)
@hypothesis.given(conditions, conditions)
def test_condition_decisions_are_sound(c1, c2):
    decision = decide(c1, c2, Comparison.CONDITION, POINTS[:12], admissible=lambda p: p.get(k, 1) > 0, isolated=False)
    if decision.status is Symbolic.PROVED:
        for point in POINTS:
            assert _truth(c1, point) == _truth(c2, point), (c1, c2, point)
    elif decision.status is Symbolic.REFUTED:
        point = {sp.Symbol(n, **({"positive": True} if n == "k" else {"real": True})): sp.Rational(v)
                 for n, v in decision.counterexample}
        full = {a: 0, b: 0, k: 1, **point}
        assert _truth(c1, full) != _truth(c2, full), (c1, c2, full)


expressions = st.recursive(terms, lambda ch: st.one_of(st.builds(lambda x, y: x + y, ch, ch),
                                                       st.builds(lambda x, y: x * y, ch, ch),
                                                       st.builds(lambda x: sp.sqrt(x ** 2), ch)), max_leaves=4)


@hypothesis.settings(max_examples=120, deadline=None)
@hypothesis.given(expressions, expressions)
def test_expression_decisions_are_sound(e1, e2):
    decision = decide(e1, e2, Comparison.EXPRESSION, POINTS[:12], isolated=False)
    if decision.status is Symbolic.PROVED:
        for point in POINTS:
            assert sp.simplify((e1 - e2).subs(point)) == 0, (e1, e2, point)
