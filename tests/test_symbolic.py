import sympy as sp

from controlproofs.symbolic import Comparison, Symbolic, decide

k, D = sp.symbols("k D", positive=True)
a, b = sp.symbols("a b", real=True)
s = sp.Symbol("s")
POINTS = [{k: sp.Rational(3, 2), D: sp.Rational(1, 3), a: sp.Rational(-1, 2), b: sp.Rational(5, 4)},
          {k: 2, D: 1, a: 1, b: -1}]


def test_expression_three_ways():
    assert decide(D / k, D / k, Comparison.EXPRESSION, POINTS).status is Symbolic.PROVED
    wrong = decide(D / (2 * k), D / k, Comparison.EXPRESSION, POINTS)
    assert wrong.status is Symbolic.REFUTED and wrong.counterexample
    # no point separates them and SymPy cannot simplify: undecided, never "false"
    undecided = decide(sp.Function("f")(k), sp.Function("g")(k), Comparison.EXPRESSION, [])
    assert undecided.status is Symbolic.UNPROVED


def test_polynomial_up_to_a_factor():
    assert decide(2 * (s ** 2 + k * s), s ** 2 + k * s, Comparison.POLYNOMIAL, POINTS, var=s).status is Symbolic.PROVED
    assert decide(s ** 2 - k * s, s ** 2 + k * s, Comparison.POLYNOMIAL, POINTS, var=s).status is Symbolic.REFUTED


def test_multiset():
    assert decide(sp.Tuple(-k, 0), sp.Tuple(0, -k), Comparison.MULTISET, POINTS).status is Symbolic.PROVED
    assert decide(sp.Tuple(-k, -k), sp.Tuple(0, -k), Comparison.MULTISET, POINTS).status is Symbolic.REFUTED
    assert decide(sp.Tuple(-k), sp.Tuple(0, -k), Comparison.MULTISET, POINTS).status is Symbolic.REFUTED


def test_condition():
    assert decide((2 * a > 0) & (b > 0), (a > 0) & (b > 0), Comparison.CONDITION, POINTS).status is Symbolic.PROVED
    assert decide((a > 0) | (b > 0), (a > 0) & (b > 0), Comparison.CONDITION, POINTS).status is Symbolic.REFUTED
    assert decide(a > 0, a < 0, Comparison.CONDITION, POINTS).status is Symbolic.REFUTED
