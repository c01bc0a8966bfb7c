"""A law on the rate of an expression (``rate(y_d - y)``), references held constant, and the
control carried by every simulated trajectory."""

from __future__ import annotations


import numpy as np
import pytest
import sympy as sp

import controlproofs as cp
from controlproofs.simulation.smooth import with_control
from interpreters import python

y, v, u, d, y_d = sp.symbols("y v u d y_d", real=True)
k_p, k_d = sp.symbols("k_p k_d", positive=True)


def test_the_rate_of_an_expression_is_the_chain_rule_of_its_symbols():
    assert cp.rate(y_d - y) == cp.rate(y_d) - cp.rate(y)
    assert cp.rate(3 * y - 2 * v) == 3 * cp.rate(y) - 2 * cp.rate(v)
    assert cp.rate(y**2) == 2 * y * cp.rate(y)
    with pytest.raises(cp.ModelError, match="in the time t"):
        cp.rate(cp.t * y)


def test_a_pd_on_the_error_of_a_constant_reference_closes_with_its_rate_zero():
    plant = cp.Plant((y, v), (v, u + d), u, d, name="cart")
    law = cp.Law(k_p * (y_d - y) + k_d * cp.rate(y_d - y), (k_p, k_d), inputs=(y_d,), name="PD law")
    loop = cp.close_loop(plant, law)
    assert loop.rhs == (v, d - k_d * v + k_p * (y_d - y))
    assert any("$y_d' = 0$" in s.text for s in loop.steps)
    wrong = cp.close_loop(plant, cp.Law(k_p * (y_d - y) + k_d * cp.rate(y - y_d), (k_p, k_d), inputs=(y_d,)))
    assert wrong.rhs != loop.rhs


def test_a_rate_of_a_symbol_that_is_no_signal_is_still_refused():
    plant = cp.Plant((y, v), (v, u + d), u, d)
    q = sp.Symbol("q", real=True)
    with pytest.raises(cp.ModelError, match="q_dot"):
        cp.close_loop(plant, cp.Law(-k_p * y - cp.rate(q), (k_p,)))


def test_a_trajectory_carries_the_control_and_it_is_the_law_along_the_states():
    plant = cp.Plant((y, v), (v, u + d), u, d)
    loop = cp.close_loop(plant, cp.Law(-k_p * y - k_d * v, (k_p, k_d)))
    params = {"k_p": 2.0, "k_d": 3.0}
    traj = with_control(loop, cp.simulate_loop(loop, params, {"y": 1.0}, t_end=2.0, samples=5), params, 0.5)
    assert traj.names == ("y", "v", "u")
    assert np.allclose(traj["u"], -2.0 * traj["y"] - 3.0 * traj["v"], atol=1e-12)
    assert not np.allclose(traj["u"], -2.0 * traj["y"], atol=1e-3)


def test_the_simulate_command_prints_the_control_column():
    proc = python("-m", "controlproofs.cli", "simulate", "double-integrator/pd/decoupling", "--t-end", "1", "--samples",
                  "3", timeout=600)
    assert proc.returncode == 0, proc.stderr
    header, *rows = proc.stdout.splitlines()
    assert header.split(",")[-1] == "u" and len(rows) == 3


theta_d = sp.Symbol("theta_d", real=True)
g_p, g_d = sp.symbols("g_p g_d", real=True)


def _stability_claim(parameters):
    plant = cp.Plant((y, v), (v, u + d), u, d, name="cart")
    loop = cp.close_loop(plant, cp.Law(g_p * (theta_d - y) - g_d * v, (g_p, g_d), inputs=(theta_d,)))
    poly = cp.derive_characteristic_polynomial(loop)
    hurwitz = cp.derive_hurwitz(poly["char_poly"])
    return cp.make_claim("mine/stability", "stable if and only if $g_p > 0$ and $g_d > 0$", loop,
                         parameters=parameters, results=[poly, hurwitz],
                         quantities=[("char_poly", poly["char_poly"], "s**2 + g_d*s + g_p",
                                      cp.CharacteristicPolynomial(cp.s), cp.Comparison.POLYNOMIAL),
                                     ("hurwitz", hurwitz["hurwitz"], "g_p > 0 and g_d > 0", cp.StabilityCondition(),
                                      cp.Comparison.CONDITION)])


@pytest.mark.parametrize("declared", [False, True])
def test_a_reference_a_stability_claim_does_not_use_is_held_not_drawn(declared):
    from controlproofs.sampling import draw_parameters

    gains = [cp.Parameter(g_p, -2, 4), cp.Parameter(g_d, -2, 4)]
    claim = _stability_claim(gains + ([cp.Parameter(theta_d, -1, 1)] if declared else []))
    draws = draw_parameters(claim, np.random.default_rng(0), 20)
    assert all(draw["theta_d"] == 0.0 for draw in draws)
    assert len({draw["g_p"] for draw in draws}) == 20
    verdict = cp.check_claim(claim, draws=5)
    assert verdict.passed
    assert verdict.quantities[0].numeric.max_error < 1e-12  # no noise from a drawn set point


def test_a_reference_a_quantity_uses_is_still_drawn():
    from controlproofs.sampling import draw_parameters

    plant = cp.Plant((y, v), (v, u + d), u, d, name="cart")
    loop = cp.close_loop(plant, cp.Law(g_p * (theta_d - y) - g_d * v, (g_p, g_d), inputs=(theta_d,)))
    claim = cp.make_claim("mine/loop", "$v' = g_p (theta_d - y) - g_d v + d$", loop,
                          parameters=[cp.Parameter(g_p, 1, 4), cp.Parameter(g_d, 1, 4), cp.Parameter(theta_d, -1, 1)],
                          quantities=[("v_dot", loop.rate(v), "g_p*(theta_d - y) - g_d*v + d", cp.MatchesTrajectory(v))])
    draws = draw_parameters(claim, np.random.default_rng(0), 10)
    assert len({draw["theta_d"] for draw in draws}) == 10


@pytest.mark.parametrize("b,c", [(1, 1), (0, 0), (sp.Rational(1, 2), 0), (1, sp.Rational(1, 4))])
def test_a_two_degree_of_freedom_pid_passes_the_textbooks_transfer_function(b, c):
    s = sp.Symbol("s")
    G = 1 / ((s + 1) * (s + 2))
    kp, ki, kd, N = 3, 2, sp.Rational(1, 2), 10
    plant = cp.Plant.from_transfer_function(G)
    loop = cp.close_loop(plant, cp.pid(kp, ki, kd, N, reference="r", b=b, c=c))
    ours = sp.cancel(loop.transfer_function("y", "r").to_expr())
    C_r = kp * b + ki / s + kd * c * N * s / (s + N)
    C_y = kp + ki / s + kd * N * s / (s + N)
    textbook = sp.cancel(G * C_r / (1 + G * C_y))
    assert sp.cancel(ours - textbook) == 0
    check = cp.FrequencyResponse("y", "r")
    rng = np.random.default_rng(0)
    assert check.measure(loop, textbook, {"r": 0.0}, rng).error <= 1e-6
    unweighted = sp.cancel(G * C_y / (1 + G * C_y))
    if (b, c) != (1, 1):
        assert check.measure(loop, unweighted, {"r": 0.0}, rng).error > 1e-3


def test_set_point_weights_need_a_reference():
    with pytest.raises(cp.InputError, match="give reference="):
        cp.pid(1, 1, 0, b=0)


def test_a_derivative_on_the_error_gives_the_textbooks_transfer_function_from_the_reference():
    """``u = k_p e + k_i z + k_d e'`` with ``e = r - y``: the loop simulated has ``r' = 0`` (a
    constant reference), and its transfer function from ``r`` has the term ``k_d s`` of ``e'``,
    as python-control's ``feedback(C G, 1)`` has."""
    s = sp.Symbol("s")
    r, z = sp.symbols("r z", real=True)
    kp, ki, kd = 3, 2, sp.Rational(1, 2)
    plant = cp.Plant.from_transfer_function(1 / (s**2 + 3 * s + 2))
    y1 = plant.states[0]
    law = cp.Law(kp * (r - y1) + ki * z + kd * cp.rate(r - y1), (), ((z, r - y1),), inputs=(r,))
    loop = cp.close_loop(plant, law)
    C = kp + ki / s + kd * s
    G = 1 / (s**2 + 3 * s + 2)
    textbook = sp.cancel(C * G / (1 + C * G))
    assert sp.cancel(loop.transfer_function("y", "r").to_expr() - textbook) == 0
    on_output = sp.cancel((kp + ki / s) * G / (1 + C * G))  # what differentiating -y alone gives
    assert sp.cancel(on_output - textbook) != 0
    check = cp.FrequencyResponse("y", "r")
    rng = np.random.default_rng(0)
    assert check.measure(loop, textbook, {"r": 0.0}, rng).error <= 1e-6
    assert check.measure(loop, on_output, {"r": 0.0}, rng).error > 1e-3
    control_ = pytest.importorskip("control")
    theirs = control_.feedback(control_.tf([0.5, 3, 2], [1, 0]) * control_.tf([1], [1, 3, 2]), 1)
    for w in (0.3, 1.0, 4.0):
        ours = complex(sp.N(textbook.subs(s, sp.I * w)))
        assert abs(ours - complex(theirs(1j * w))) < 1e-9


@pytest.mark.parametrize("c", [1, 0])
def test_an_unfiltered_pid_on_the_error_has_the_textbooks_transfer_function(c):
    s = sp.Symbol("s")
    G = 1 / (s**2 + 3 * s + 2)
    kp, ki, kd = 3, 2, sp.Rational(1, 2)
    loop = cp.close_loop(cp.Plant.from_transfer_function(G), cp.pid(kp, ki, kd, reference="r", c=c))
    C_r, C_y = kp + ki / s + c * kd * s, kp + ki / s + kd * s
    assert sp.cancel(loop.transfer_function("y", "r").to_expr() - G * C_r / (1 + G * C_y)) == 0
    assert cp.FrequencyResponse("y", "r").measure(loop, sp.cancel(G * C_r / (1 + G * C_y)), {"r": 0.0},
                                                  np.random.default_rng(0)).error <= 1e-6
    other = kp + ki / s + (1 - c) * kd * s
    assert cp.FrequencyResponse("y", "r").measure(loop, sp.cancel(G * other / (1 + G * C_y)), {"r": 0.0},
                                                  np.random.default_rng(0)).error > 1e-3
