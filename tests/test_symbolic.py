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


def test_a_wrong_answer_is_refuted_at_the_first_points_before_an_identity_is_sought(monkeypatch):
    from controlproofs import symbolic
    from controlproofs.analysis import cases

    grid = [{k: sp.Rational(n, 4) + 1, D: sp.Rational(1, n), a: sp.Rational(n - 3, 2), b: sp.Rational(2, n)}
            for n in range(1, 8)]
    fresh = {c: decide(x, y, c, grid, isolated=False) for x, y, c in
             ((D / (2 * k), D / k, Comparison.EXPRESSION), (sp.Abs(a) + b, a + b, Comparison.EXPRESSION),
              ((a < 0) & (b > 3), (a < 0) & (b > 1), Comparison.CONDITION))}

    def never(*args, **kwargs):
        raise AssertionError("an identity was sought for an answer the first points refute")

    monkeypatch.setattr(symbolic, "_is_zero", never)
    monkeypatch.setattr(symbolic, "equivalent_by_cases", never)
    monkeypatch.setattr(cases, "equivalent_by_cases", never)
    monkeypatch.setattr(symbolic, "condition_clauses", never)
    again = {c: decide(x, y, c, grid, isolated=False) for x, y, c in
             ((D / (2 * k), D / k, Comparison.EXPRESSION), (sp.Abs(a) + b, a + b, Comparison.EXPRESSION),
              ((a < 0) & (b > 3), (a < 0) & (b > 1), Comparison.CONDITION))}
    for comparison, decision in again.items():
        assert decision.status is Symbolic.REFUTED
        # the point is the one the search of every point finds
        assert (decision.reason, decision.counterexample) == (fresh[comparison].reason, fresh[comparison].counterexample)


def test_a_counterexample_does_not_depend_on_the_hash_seed():
    """The atoms of a condition are visited in SymPy's sorted order, not its sets' hash order: the
    boundary point a decision refutes at is the same in every interpreter."""
    import subprocess
    import sys

    program = ("import itertools\nimport sympy as sp\nfrom controlproofs.symbolic import Comparison, decide\n"
               "a, b = sp.symbols('a b', real=True); k = sp.Symbol('k', positive=True)\n"
               "grid = [sp.Rational(n, 2) for n in range(-4, 5, 2)]\n"
               "points = [{a: x, b: y, k: abs(z) + sp.Rational(1, 4)}\n"
               "          for x, y, z in itertools.product(grid, grid, [-2, sp.Rational(-3, 2), -1])][:12]\n"
               "d = decide((a >= -1) & (a + k > 0) & (-a + b**2 >= 0) & (a*k - b <= 0),\n"
               "           (a - b <= 0) & ((a >= 1) | (k - 1 < 0)), Comparison.CONDITION, points,\n"
               "           admissible=lambda p: p.get(k, 1) > 0, isolated=False)\n"
               "print(d.status.value, d.counterexample)\n")
    seen = {subprocess.run([sys.executable, "-c", program], capture_output=True, text=True, check=True,
                           env={**__import__("os").environ, "PYTHONHASHSEED": str(seed)}).stdout
            for seed in (1, 2)}  # two seeds that gave two points before
    assert len(seen) == 1 and next(iter(seen)).startswith("refuted"), seen
