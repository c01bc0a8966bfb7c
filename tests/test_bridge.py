"""The bridge to sympy.physics.control and python-control: plants in, closed loops out."""

from __future__ import annotations

import numpy as np
import pytest
import sympy as sp
from sympy.physics.control import Feedback, TransferFunction

import controlproofs as cp
from controlproofs import Law, Plant, close_loop, rate
from controlproofs.analysis.linear import derive_characteristic_polynomial, s
from controlproofs.bridge import linear_parts
from controlproofs.claims import claim_rng, draw_parameters
from controlproofs.errors import InputError, ModelError
from controlproofs.registry import find_claims
from interpreters import python


def _linear_claims():
    out, seen = [], set()
    for claim in find_claims():
        try:
            linear_parts(claim.loop)
        except ModelError:
            continue
        if claim.loop not in seen:
            seen.add(claim.loop)
            out.append(claim)
    return out


LINEAR = _linear_claims()


def test_the_linear_loops_are_found():
    assert len(LINEAR) >= 10


def test_the_coefficients_read_off_are_the_jacobians_and_a_nonlinear_loop_is_read_by_jacobians():
    """``linear_parts`` reads the matrices off as coefficients where that is plain, and by jacobians
    where it is not: on every loop of the lecture, both give the same matrices."""
    from controlproofs.bridge.export import _linear_by_jacobians, _linear_coefficients, inputs_of, outputs_of

    read = 0
    for claim in find_claims():
        loop = claim.loop
        states, ins, outs = list(loop.states), list(inputs_of(loop)), [h for _, h in outputs_of(loop)]
        try:
            slow = tuple(M.applyfunc(sp.cancel) for M in _linear_by_jacobians(loop, states, ins, outs))
        except ModelError:
            assert _linear_coefficients(loop, states, ins, outs) is None, claim.id
            continue
        fast = _linear_coefficients(loop, states, ins, outs)
        if fast is not None:
            read += 1
            assert tuple(M.applyfunc(sp.cancel) for M in fast) == slow, claim.id
    assert read >= 10
    v, u, d, k = sp.symbols("v u d k", real=True)
    product = Plant((v,), (v * (1 + v) - v ** 2 + u + d,), u, d)  # linear, once expanded: the jacobians see it
    assert _linear_coefficients(product, [v], [u, d], [v]) is None
    assert linear_parts(product)[0] == sp.Matrix([[1]])
    with pytest.raises(ModelError, match="not linear"):
        linear_parts(Plant((v,), (sp.sin(v) + u + d,), u, d))


def _law_operator(loop):
    """The law as a row of operators on the plant's states: U(s) = K(s) X(s) (rates are s, an
    integral state z with z' = e(x) is e(X)/s)."""
    plant, law = loop.plant, loop.law
    control = sp.sympify(law.control)
    K = []
    for x in plant.states:
        k = sp.diff(control, x) + s * sp.diff(control, rate(x))
        for z, e in law.integrals:
            k += sp.diff(control, z) * sp.diff(sp.sympify(e), x) / s
        K.append(k)
    return sp.Matrix([K])


def _tf(expr):
    return TransferFunction.from_rational_expression(sp.cancel(expr), s)


@pytest.mark.parametrize("claim", LINEAR, ids=[c.id for c in LINEAR])
def test_transfer_function_agrees_with_sympy_feedback_of_the_plant_and_law(claim):
    """``loop.transfer_function`` against sympy.physics.control's ``Feedback`` (with ``Series`` and
    ``Parallel``) built from the plant and the law alone: with ``X = G_u U + G_d D`` and
    ``U = K X``, ``U/D = Feedback(K G_d, -K G_u/(K G_d))`` and ``X_j/D = G_dj + G_uj U/D``."""
    from sympy.physics.control import Parallel, Series

    loop = claim.loop
    plant = loop.plant
    X = sp.Matrix(plant.states)
    f = sp.Matrix(plant.rhs)
    A, b_u, b_d = f.jacobian(X), f.jacobian([plant.input]), f.jacobian([plant.disturbance])
    resolvent = (s * sp.eye(len(X)) - A).inv()
    G_u, G_d = resolvent * b_u, resolvent * b_d
    K = _law_operator(loop)
    forward, back = sp.cancel((K * G_d)[0, 0]), sp.cancel(-(K * G_u)[0, 0])
    for j, x in enumerate(plant.states):
        if forward == 0:
            expected = _tf(G_d[j, 0])
        else:
            u_over_d = Feedback(_tf(forward), _tf(back / forward)).doit()
            expected = Parallel(_tf(G_d[j, 0]), Series(_tf(G_u[j, 0]), u_over_d)).doit()
        got = loop.transfer_function(x.name)
        assert isinstance(got, TransferFunction)
        assert sp.cancel(got.to_expr() - expected.to_expr()) == 0, (x, got, expected)


@pytest.mark.parametrize("claim", LINEAR, ids=[c.id for c in LINEAR])
def test_poles_of_to_control_are_the_roots_of_the_characteristic_polynomial(claim):
    pytest.importorskip("control", reason="python-control is an optional extra: pip install 'controlproofs[control]'")
    poly = derive_characteristic_polynomial(claim.loop)["char_poly"]
    params = [p for p in draw_parameters(claim, claim_rng(claim, 7, "bridge"), 10)]
    for point in params:
        values = {p.name: point[p.name] for p in claim.loop.parameters if p.name in point}
        if len(values) < len(claim.loop.parameters):
            values.update({p.name: 1.0 for p in claim.loop.parameters if p.name not in values})
        coeffs = [complex(c) for c in sp.Poly(poly.subs({sp.Symbol(n): v for n, v in values.items()})
                                                   .subs({q: values[q.name] for q in poly.free_symbols
                                                          if q.name in values}), s).all_coeffs()]
        roots = list(np.roots(coeffs))
        poles = list(np.asarray(claim.loop.to_control(values).poles(), dtype=complex))
        assert len(roots) == len(poles)
        scale = max(1.0, float(np.max(np.abs(roots))))
        for root in roots:  # each root matched to its own pole
            j = int(np.argmin([abs(root - p) for p in poles]))
            assert abs(root - poles.pop(j)) <= 1e-9 * scale, (values, roots, poles)


def _pd_char_poly(plant):
    y = plant.states[0]
    k_p, k_d = sp.symbols("k_p k_d", real=True)
    loop = close_loop(plant, Law(-k_p * y - k_d * rate(y), (k_p, k_d), name="PD law"))
    return sp.Poly(derive_characteristic_polynomial(loop)["char_poly"], s)


def _same_up_to_factor(p, q):
    ratio = sp.cancel(p.as_expr() / q.as_expr())
    return ratio.free_symbols <= set() and ratio != 0


def test_a_transfer_function_plant_closes_like_the_hand_built_one():
    control = pytest.importorskip("control")
    v, u, d = sp.symbols("v u d", real=True)
    m = sp.Rational(1, 2)
    hand = Plant((v,), ((u + d - v) / (2 * m) * 1,), u, d, (), "hand-built first-order plant")  # 1/(s + 1)
    by_control = Plant.from_transfer_function(control.tf([1], [1, 1]))
    by_sympy = Plant.from_transfer_function(TransferFunction(1, s + 1, s))
    by_expr = Plant.from_transfer_function(1 / (s + 1))
    reference = _pd_char_poly(hand)
    for plant in (by_control, by_sympy, by_expr):
        assert _same_up_to_factor(_pd_char_poly(plant), reference)
    # the double integrator 1/s^2 under PD: the lecture's s^2 + k_d s + k_p
    x1, x2 = sp.symbols("x1 x2", real=True)
    double = Plant((x1, x2), (x2, u + d), u, d, (), "double integrator")
    assert _same_up_to_factor(_pd_char_poly(Plant.from_transfer_function(control.tf([1], [1, 0, 0]))),
                              _pd_char_poly(double))


def test_symbolic_coefficients_are_kept_and_improper_is_refused():
    a, b = sp.symbols("a b", positive=True)
    plant = Plant.from_transfer_function(TransferFunction(b, s ** 2 + a * s, s))
    assert set(plant.parameters) == {a, b}
    with pytest.raises(InputError, match="not proper"):
        Plant.from_transfer_function(s ** 2 / (s + 1))
    with pytest.raises(InputError, match="zero"):
        Plant.from_transfer_function(sp.Integer(0) * s)
    with pytest.raises(ModelError, match="Plant.from_transfer_function"):
        close_loop(TransferFunction(1, s, s), Law(sp.Integer(0)))


def test_a_biproper_transfer_function_has_feedthrough_states():
    plant = Plant.from_transfer_function((s + 2) / (s + 1))
    assert [x.name for x in plant.states] == ["x1"]
    loop = close_loop(plant, Law(sp.Integer(0), name="no control"))
    assert sp.cancel(loop.transfer_function(loop.states[0]).to_expr() - 1 / (s + 1)) == 0


def test_state_space_in_and_out():
    k = sp.Symbol("k", positive=True)
    plant = Plant.from_state_space(sp.Matrix([[0, 1], [0, 0]]), sp.Matrix([0, 1]))
    loop = close_loop(plant, Law(-k * plant.states[0] - 2 * plant.states[1], (k,)))
    ss = loop.state_space()
    assert ss.A == sp.Matrix([[0, 1], [-k, -2]])
    assert sp.cancel(loop.transfer_function().to_expr() - 1 / (s ** 2 + 2 * s + k)) == 0


def test_a_switching_loop_exported_to_python_control_agrees_away_from_switchings():
    control = pytest.importorskip("control")
    claim = cp.get_claim("double-integrator/relay")
    loop = claim.loop
    params = {p.name: 1.0 for p in loop.parameters}
    system = loop.to_control(params)
    assert isinstance(system, control.NonlinearIOSystem)
    ts = np.linspace(0.0, 6.0, 601)
    theirs = control.input_output_response(system, ts, np.zeros_like(ts), X0=[0.5, 0.0],
                                           solve_ivp_kwargs={"rtol": 1e-9, "atol": 1e-11, "max_step": 1e-3})
    ours = cp.simulate_loop(loop, params, {"x1": 0.5, "x2": 0.0}, 0.0, 6.0, 601)
    away = np.abs(ours["x1"]) > 0.05  # away from the switching line x1 = 0
    assert away.sum() > 300
    assert np.max(np.abs(theirs.states[0][away] - ours["x1"][away])) < 1e-2


def test_a_linear_claim_loop_goes_to_bode():
    control = pytest.importorskip("control")
    loop = cp.get_claim("first-order/pd/ultimate-bound").loop
    system = loop.to_control({"k_p": 2.0, "k_d": 1.0})
    magnitude, phase, omega = control.frequency_response(system, [0.1, 1.0, 10.0])
    assert np.allclose(np.abs(np.asarray(magnitude)).ravel()[0], 1 / np.sqrt(4 + 4 * 0.01), rtol=1e-9)


def test_to_control_needs_every_parameter():
    pytest.importorskip("control")
    with pytest.raises(InputError, match="needs values for k_d"):
        cp.get_claim("first-order/pd/ultimate-bound").loop.to_control({"k_p": 2.0})


def test_a_trajectory_converts_to_a_dataframe():
    pytest.importorskip("pandas")
    loop = cp.get_claim("first-order/p/closed-loop").loop
    frame = cp.simulate(loop, {"k_p": 2.0}, {"v": 1.0}, t_end=1.0, samples=3).to_dataframe()
    assert list(frame.columns) == ["t", "v"] and len(frame) == 3 and abs(frame["v"].iloc[-1] - np.exp(-2)) < 1e-8


def test_the_python_control_example_checks_and_draws_its_bode_plot(tmp_path):
    from pathlib import Path

    pytest.importorskip("control")
    example = Path(__file__).resolve().parent.parent / "examples" / "bridge"
    proc = python("-m", "controlproofs.cli", "check", "--derivations", example, "--no-lecture", timeout=600)
    assert proc.returncode == 0 and proc.stdout.strip().endswith("2 of 2 claims passed"), proc.stdout + proc.stderr
    proc = python(example / "pid_from_python_control.py", tmp_path / "bode.svg", timeout=600)
    assert proc.returncode == 0 and (tmp_path / "bode.svg").read_bytes().startswith(b"<?xml"), proc.stderr
