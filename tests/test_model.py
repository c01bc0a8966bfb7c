import pytest
import sympy as sp

from controlproofs import DerivationError, Law, ModelError, Plant, close_loop, rate

v, z, d, u = sp.symbols("v z d u", real=True)
k_p, k_i = sp.symbols("k_p k_i", positive=True)
k_d = sp.Symbol("k_d", real=True)
PLANT = Plant((v,), (u + d,), u, d, name="plant")


def test_substitution_builds_the_closed_loop():
    loop = close_loop(PLANT, Law(-k_p * v, (k_p,)))
    assert loop.rate(v) == d - k_p * v
    assert loop.solvable == sp.true
    assert loop.control == -k_p * v


def test_integral_becomes_a_state():
    loop = close_loop(PLANT, Law(-k_p * v - k_i * z, (k_p, k_i), ((z, v),)))
    assert loop.states == (v, z)
    assert loop.rate(z) == v


def test_algebraic_loop_is_solved_with_its_condition():
    loop = close_loop(PLANT, Law(-k_p * v - k_d * rate(v), (k_p, k_d)))
    assert sp.simplify(loop.rate(v) - (d - k_p * v) / (1 + k_d)) == 0
    assert loop.solvable == sp.Ne(k_d, -1)
    texts = [s.text for s in loop.steps]
    assert any("algebraic loop" in t for t in texts)
    # the solved rate satisfies the implicit equation it came from
    implicit = (u + d).subs(u, -k_p * v - k_d * rate(v)).subs(rate(v), loop.rate(v))
    assert sp.simplify(implicit - loop.rate(v)) == 0


def test_a_feedthrough_loop_is_solvable_wherever_the_gains_assumptions_keep_its_coefficient_from_0():
    """u = -k y with y = v + u: (1 + k) u = -k v, solvable unless k = -1; a positive k never is."""
    y = sp.Symbol("y", real=True)
    plant = Plant((v,), (u + d,), u, d, outputs=((y, v + u),), name="plant with feedthrough")
    assert close_loop(plant, Law(-k_d * y, (k_d,))).solvable == sp.Ne(k_d, -1)
    loop = close_loop(plant, Law(-k_p * y, (k_p,)))  # SymPy finds no positive root: once a crash
    assert loop.solvable == sp.true and sp.simplify(loop.control - (-k_p * v / (1 + k_p))) == 0


def test_a_loop_closed_by_substitution_alone_is_closed_here_and_one_to_solve_in_a_bounded_child(monkeypatch):
    """Nothing to solve: closed in this process (a fork costs more than the work); a law on the
    input through a feedthrough, or on a rate, has a loop to solve: closed in a bounded child.
    Either way the loop is the same as a child closes it."""
    from controlproofs import closing, limits

    children = []
    bounded = limits.run_bounded
    monkeypatch.setattr(limits, "run_bounded", lambda fn, *a, **k: children.append(fn.__name__) or bounded(fn, *a, **k))
    y = sp.Symbol("y", real=True)
    direct = Plant((v,), (u + d,), u, d, outputs=((y, v + u),), name="plant with feedthrough")
    here = {"P": (PLANT, Law(-k_p * v, (k_p,))), "PI": (PLANT, Law(-k_p * v - k_i * z, (k_p, k_i), ((z, v),)))}
    solved = {"PD on the rate": (PLANT, Law(-k_p * v - k_d * rate(v), (k_p, k_d))),
              "P on an output through D": (direct, Law(-k_p * y, (k_p,)))}
    for name, (plant, law) in {**here, **solved}.items():
        children.clear()
        loop = close_loop(plant, law)
        assert children == ([] if name in here else ["_close"]), name
        assert loop == bounded(closing._close, plant, law, None, seconds=60, what="closing"), name


def test_degenerate_algebraic_loop():
    with pytest.raises(DerivationError, match="no unique solution"):
        close_loop(PLANT, Law(rate(v), ()))


def test_nonlinear_algebraic_loop():
    with pytest.raises(DerivationError, match="not linear"):
        close_loop(PLANT, Law(-rate(v) ** 3, ()))


def test_undeclared_symbol_in_law():
    with pytest.raises(ModelError, match="undeclared symbol.*k_x"):
        close_loop(PLANT, Law(-sp.Symbol("k_x") * v, ()))


def test_undeclared_symbol_in_plant():
    with pytest.raises(ModelError, match="undeclared symbol.*b"):
        Plant((v,), (u - sp.Symbol("b") * v,), u, d)


def test_mismatched_plant():
    with pytest.raises(ModelError, match="1 states but 2"):
        Plant((v,), (u, d), u, d)


def test_unknown_state():
    loop = close_loop(PLANT, Law(-k_p * v, (k_p,)))
    with pytest.raises(ModelError, match="not a state"):
        loop.rate(z)
