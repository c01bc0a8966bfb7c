"""A course's own systems through the bridge: python-control's and SymPy's own test cases of
feedback, conversion and poles, every way a system can be silently wrong, block diagrams, and
random round trips against python-control."""

from __future__ import annotations

import numpy as np
import pytest
import sympy as sp

import controlproofs as cp
from controlproofs import Law, close_loop, rate
from controlproofs.bridge import compensator, dc_gain, feedback, parallel, pid, series, transfer_function
from controlproofs.errors import DerivationError, InputError, ModelError
from optional import Optional

control = Optional("control", reason="python-control is an optional extra: pip install 'controlproofs[control]'")
s = sp.Symbol("s")


def coefficients(G) -> tuple:
    """A SymPy transfer function's coefficients, normalised so its denominator is monic."""
    num, den = sp.Poly(G.num, G.var), sp.Poly(G.den, G.var)
    lead = den.LC()
    return tuple(float(c / lead) for c in num.all_coeffs()), tuple(float(c / lead) for c in den.all_coeffs())


def python_control_coefficients(sys) -> tuple:
    tf = control.tf(sys) if not isinstance(sys, control.TransferFunction) else sys
    num, den = np.trim_zeros(np.atleast_1d(tf.num[0][0]), "f"), np.atleast_1d(tf.den[0][0])
    return tuple(num / den[0]), tuple(den / den[0])


def same_function(G, sys, rtol=1e-9):
    """Our transfer function and python-control's agree at several points of the plane."""
    points = [0.3 + 0.7j, -1.7 + 2.1j, 2.5j, 4.0, -0.45 + 0.1j]
    ours = sp.lambdify(G.var, G.to_expr(), "numpy")
    for z in points:
        theirs = complex(sys(z))
        assert abs(complex(ours(z)) - theirs) <= rtol * (1 + abs(theirs)), (z, complex(ours(z)), theirs)


# --- never silently wrong ----------------------------------------------------------------------------


def test_discrete_time_is_refused_with_a_reason():
    with pytest.raises(InputError, match=r"discrete-time transfer function \(dt = True\)"):
        cp.Plant.from_transfer_function(control.tf(0.5, [1, -0.5], True))
    with pytest.raises(InputError, match=r"discrete-time state space \(dt = 0.1\)"):
        cp.Plant.from_state_space(control.ss([[0.5]], [[1]], [[1]], 0, dt=0.1))


def test_c_and_d_of_a_state_space_are_kept():
    plant = cp.Plant.from_state_space(control.ss([[-4, -1], [-1, -4]], [[1], [3]], [[3, 1]], 0))
    G = plant.transfer_function()
    assert sp.cancel(G.to_expr() - (6 * s + 14) / (s ** 2 + 8 * s + 15)) == 0
    loop = close_loop(plant, Law(-sp.Symbol("y", real=True), ()))
    assert sp.cancel(loop.transfer_function().to_expr() - (6 * s + 14) / (s ** 2 + 14 * s + 29)) == 0


def test_a_sympy_transfer_function_in_another_variable_keeps_a_parameter_named_s():
    from sympy.physics.control import TransferFunction

    omega_o, zeta, p = sp.symbols("omega_o zeta p")
    G = TransferFunction(omega_o ** 2, s ** 2 + p * omega_o * zeta * s + omega_o ** 2, omega_o)
    plant = cp.Plant.from_transfer_function(G)
    assert sp.Symbol("s") in plant.parameters and len(plant.states) == 2
    assert plant.rhs[1] != 0  # realised as x2' = 0 when s was merged with the variable
    H = transfer_function(plant)
    assert H.var.name == "s_1"  # the parameter s keeps its name; the variable takes another
    back = H.to_expr().subs(H.var, omega_o)
    assert sp.cancel(back - G.to_expr()) == 0


@pytest.mark.parametrize("G,dc", [(3 * (10 + s) / (2 + s), 15), ((s + 3) * (s - 1) / ((s - 1) * (s + 5)), sp.Rational(3, 5)),
                                  (2 / (s + sp.Rational(1, 2)), 4), (1 / (s * (s + 1)), sp.oo)])
def test_biproper_and_cancelled_plants_export_their_real_output(G, dc):
    plant = cp.Plant.from_transfer_function(G)
    assert dc_gain(plant) == dc
    sys = plant.to_control({})
    assert sys.output_labels[0] == "y" and sys.input_labels == ["u", "d"]
    if dc != sp.oo:
        assert abs(control.dcgain(sys[0, 0]) - float(dc)) < 1e-12
    gm, pm, _, _ = control.margin(sys[0, 0])
    theirs = control.margin(control.tf(*[[float(c) for c in sp.Poly(part, s).all_coeffs()]
                                          for part in sp.fraction(sp.cancel(G))]))
    for ours_, theirs_ in zip((gm, pm), theirs[:2]):  # an infinite margin comes out huge from a state space
        assert (np.isinf(theirs_) and (np.isinf(ours_) or ours_ > 1e12)) or np.isclose(ours_, theirs_, equal_nan=True)


@pytest.mark.parametrize("make,message", [
    (lambda: cp.Plant.from_transfer_function(control.tf([1, float("nan")], [1, 2])), "not a finite number"),
    (lambda: cp.Plant.from_transfer_function(control.tf([1], [1, float("inf")])), "not a finite number"),
    (lambda: cp.Plant.from_state_space([[1j]], [[1]]), "not a real number"),
    (lambda: cp.Plant.from_state_space([[float("nan")]], [[1]]), "not a finite number"),
    (lambda: cp.Plant.from_state_space(sp.Matrix([[sp.oo]]), sp.Matrix([[1]])), "not a finite number"),
    (lambda: cp.Plant.from_transfer_function(1 / (s + sp.oo)), r"the denominator s \+ oo is not finite"),
    (lambda: cp.Plant.from_transfer_function(1 / (s + sp.I)), "not a real number"),
    (lambda: cp.Plant.from_state_space([[0, 1], [0, 0]], [[0], [1]], states=["k_p", "k_p"]), "given twice"),
    (lambda: cp.Plant.from_state_space(sp.Matrix([[-sp.Symbol("k_p")]]), sp.Matrix([[1]]), states=["k_p"]),
     "the name k_p is given twice"),
    (lambda: cp.Plant.from_transfer_function(s ** 2 + 2 * s + 1), r"\(s\*\*2 \+ 2\*s \+ 1\)/\(1\) is not proper"),
    (lambda: cp.Plant.from_transfer_function(sp.exp(-s) / (s + 1)), "not a ratio of polynomials"),
    (lambda: cp.Plant.from_transfer_function(control.tf([[[1], [1]]], [[[1, 1], [1, 2]]])), "one input and one output"),
    (lambda: cp.Plant.from_state_space(control.ss([[-1]], [[1, 1]], [[1]], [[0, 0]])), "one control input"),
])
def test_bad_systems_are_refused_at_entry_naming_the_value(make, message):
    with pytest.raises((InputError, ModelError), match=message):
        make()


def test_to_control_at_a_singular_or_complex_point_is_refused_naming_it():
    loop = cp.get_claim("first-order/pd/ultimate-bound").loop
    with pytest.raises(InputError, match=r"at k_d=-1 the loop cannot be closed: it needs Ne\(k_d, -1\)"):
        loop.to_control({"k_p": 2.0, "k_d": -1.0})
    with pytest.raises(InputError, match="not a finite number"):
        loop.to_control({"k_p": float("nan"), "k_d": 1.0})


# --- outputs, feedthrough, references, blocks --------------------------------------------------------


def test_a_law_on_a_feedthrough_output_solves_its_algebraic_loop():
    """python-control's testSSSS2: D = -2 and a dynamic feedback path with D = 3."""
    sys3 = control.ss([[-1., 4.], [2., -3]], [[2.], [3.]], [[-3., 1.]], [[-2.]])
    sys4 = control.ss([[-3., -2.], [1., 4.]], [[-2.], [-6.]], [[2., -3.]], [[3.]])
    loop = feedback(cp.Plant.from_state_space(sys3), sys4)
    assert loop.solvable == sp.true or loop.solvable  # a number: solvable
    for sign in (-1, 1):
        ours = feedback(cp.Plant.from_state_space(sys3), sys4, sign=sign)
        G = ours.transfer_function("y", "r")
        same_function(G, control.feedback(sys3, sys4, sign=sign))
        poles = np.sort_complex(np.asarray(ours.to_control({}).poles(), dtype=complex))
        theirs = np.sort_complex(control.feedback(sys3, sys4, sign=sign).poles())
        assert np.allclose(poles, theirs, rtol=1e-9, atol=1e-12)


def test_a_symbolic_feedthrough_loop_keeps_its_condition():
    k = sp.Symbol("k", real=True)
    plant = cp.Plant.from_transfer_function(3 * (10 + s) / (2 + s))
    loop = close_loop(plant, Law(-k * sp.Symbol("y", real=True), (k,)))
    assert loop.solvable == sp.Ne(k, -sp.Rational(1, 3))
    assert sp.cancel(loop.transfer_function().to_expr() - (3 * s + 30) / ((3 * k + 1) * s + 30 * k + 2)) == 0


def test_the_rate_of_a_feedthrough_output_is_refused_with_the_fix():
    plant = cp.Plant.from_transfer_function(s / (s + 1))
    y = sp.Symbol("y", real=True)
    with pytest.raises(DerivationError, match=r"depends on u, d directly.*filter the derivative"):
        close_loop(plant, Law(-rate(y), ()))


def _pair(make_g, make_h):
    """A case of (G, H), made when its test runs (python-control is imported by the first)."""
    return lambda: (make_g(), make_h())


_A2 = ([[1., 4.], [3., 2.]], [[1.], [-4.]], [[1., 0.]], [[0.]])


@pytest.mark.parametrize("case", [
    pytest.param(_pair(lambda: control.tf([1, 2], [1, 2, 3]), lambda: 2.5), id="tf-gain"),
    pytest.param(_pair(lambda: control.tf([1, 2], [1, 2, 3]), lambda: control.tf([1, 2], [1, 2, 3])), id="tf-tf"),
    pytest.param(_pair(lambda: control.ss(*_A2), lambda: -3.0), id="ss-gain"),
    pytest.param(_pair(lambda: control.ss(*_A2), lambda: control.ss(*_A2)), id="ss-ss"),
    pytest.param(_pair(lambda: control.ss([[-1.]], [[1.]], [[1.]], [[0.]]), lambda: control.tf([1], [1, 1])), id="ss-tf"),
    pytest.param(_pair(lambda: control.tf(2.5, 1), lambda: -3.0), id="scalar-scalar"),  # bdalg testScalarScalar
    pytest.param(_pair(lambda: control.tf(2.5, 1), lambda: control.ss(*_A2)), id="scalar-ss"),
])
@pytest.mark.parametrize("sign", [-1, 1])
def test_feedback_agrees_with_python_control(case, sign):
    """bdalg_test.py's TestFeedback cases: r -> y of our loop is control.feedback(G, H, sign)."""
    G, H = case()
    plant = cp.Plant.from_state_space(G) if isinstance(G, control.StateSpace) else cp.Plant.from_transfer_function(G)
    H_ours = float(H) if isinstance(H, float) else (H if isinstance(H, control.TransferFunction) else control.tf(H))
    loop = feedback(plant, H_ours, sign=sign)
    same_function(loop.transfer_function("y", "r"), control.feedback(G, H, sign=sign))


def test_series_and_parallel_agree_with_python_control():
    g1, g2 = control.tf([1, 2], [1, 2, 3]), control.tf([3], [1, 1])
    same_function(series(g1, g2).transfer_function(), control.series(g1, g2))
    same_function(parallel(g1, g2).transfer_function(), control.parallel(g1, g2))
    same_function(series(g1, g2, control.tf([1, 0.5], [1, 4])).transfer_function(),
                  control.series(g1, g2, control.tf([1, 0.5], [1, 4])))


def test_sympy_block_diagrams_are_accepted():
    """SymPy's test_lti: Series, Parallel, Feedback and a 1x1 TransferFunctionMatrix."""
    from sympy.physics.control import Feedback, Parallel, Series, TransferFunction, TransferFunctionMatrix

    tf1, tf2 = TransferFunction(s + 1, s ** 2 + 3 * s + 2, s), TransferFunction(2, s + 5, s)
    for system in (Series(tf1, tf2), Parallel(tf1, tf2), Feedback(tf1, tf2), TransferFunctionMatrix([[tf1]])):
        expected = system.doit().to_expr() if not isinstance(system, TransferFunctionMatrix) else tf1.to_expr()
        G = cp.Plant.from_transfer_function(system).transfer_function()
        assert sp.cancel(G.to_expr() - expected) == 0, system


def test_sympy_pid_controller_on_a_biproper_plant():
    """SymPy's PIDController as the compensator of s/(s + 1): the feedthrough loop is solved."""
    from sympy.physics.control import Feedback, PIDController, TransferFunction

    kp, ki, kd, tf = sp.Rational(2), sp.Rational(1), sp.Rational(1, 2), sp.Rational(1, 10)
    controller = PIDController(kp, ki, kd, tf, s)
    plant_tf = TransferFunction(s, s + 1, s)
    loop = close_loop(cp.Plant.from_transfer_function(plant_tf), compensator(controller, reference="r"))
    expected = Feedback(controller.doit() * plant_tf, TransferFunction(1, 1, s)).doit().to_expr()
    assert sp.cancel(loop.transfer_function("y", "r").to_expr() - expected) == 0


def test_an_unfiltered_compensator_differentiates_the_error():
    """SymPy's PIDController without a filter, (k_d s^2 + k_p s + k_i)/s: its s term acts on e = r - y,
    so the loop from r is the textbook's C G/(1 + C G), from d G/(1 + C G), and r -> u C/(1 + C G)."""
    from sympy.physics.control import PIDController

    k_p, k_i, k_d = sp.symbols("k_p k_i k_d", positive=True)
    G = 1 / (s ** 2 + s)
    C = k_p + k_i / s + k_d * s
    loop = close_loop(cp.Plant.from_transfer_function(G), compensator(PIDController(k_p, k_i, k_d), reference="r"))
    for output, input, expected in (("y", "r", C * G / (1 + C * G)), ("u", "r", C / (1 + C * G)),
                                    ("y", "d", G / (1 + C * G))):
        assert sp.cancel(loop.transfer_function(output, input).to_expr() - expected) == 0, (output, input)
    derivative_of_y_only = (k_p + k_i / s) * G / (1 + C * G)  # what differentiating -y alone gives
    assert sp.cancel(loop.transfer_function("y", "r").to_expr() - derivative_of_y_only) != 0
    # numerically: the frequency response at s = 2j of the exported loop, against the textbook's
    point = {k_p: 2, k_i: 1, k_d: sp.Rational(1, 2), s: 2 * sp.I}
    ours = complex(loop.transfer_function("y", "r").to_expr().subs(point))
    assert abs(ours - complex((C * G / (1 + C * G)).subs(point))) < 1e-12
    assert abs(ours - complex(derivative_of_y_only.subs(point))) > 0.1


def test_a_static_gain_is_a_plant_with_no_state():
    for system in (control.tf(23, 46), control.ss(control.tf(23, 46))):
        plant = cp.Plant.from_transfer_function(system) if isinstance(system, control.TransferFunction) \
            else cp.Plant.from_state_space(system)
        assert plant.states == () and dc_gain(plant) == sp.Rational(1, 2)
    k_i = sp.Symbol("k_i", real=True)
    loop = close_loop(cp.Plant.from_transfer_function(control.tf(23, 46)), pid(0, k_i, 0, reference="r"))
    assert sp.cancel(loop.transfer_function("y", "r").to_expr() - k_i / (2 * s + k_i)) == 0


def test_pid_with_a_derivative_filter_and_a_reference():
    k_p, k_i, k_d, N = sp.symbols("k_p k_i k_d N", real=True)
    plant = cp.Plant.from_transfer_function(1 / (s ** 2 + s))
    loop = close_loop(plant, pid(k_p, k_i, k_d, N, reference="r"))
    C = k_p + k_i / s + k_d * s / (1 + s / N)
    G = 1 / (s ** 2 + s)
    for output, input, expected in (("y", "r", C * G / (1 + C * G)), ("u", "r", C / (1 + C * G)),
                                    ("y", "d", G / (1 + C * G))):
        got = loop.transfer_function(output, input).to_expr()
        assert sp.cancel(got - expected) == 0, (output, input)
    assert dc_gain(loop, "y", "r") == 1 and dc_gain(loop, "y", "d") == 0


def test_refusals_say_what_is_supported():
    with pytest.raises(InputError, match="improper by 2 degrees"):
        compensator(s ** 3 / (s + 1))
    with pytest.raises(ModelError, match="is not an input of"):
        cp.get_claim("first-order/p/closed-loop").loop.transfer_function("v", "r")
    with pytest.raises(ModelError, match="is not an output of"):
        cp.get_claim("first-order/p/closed-loop").loop.transfer_function("nope")


# --- random round trips against python-control --------------------------------------------------------


def _random_system(rng, order: int):
    """A random state space of ``order`` states with an output and a feedthrough."""
    A = rng.normal(size=(order, order)) - 2.0 * np.eye(order)
    B = rng.normal(size=(order, 1))
    C = rng.normal(size=(1, order))
    D = rng.normal(size=(1, 1)) * 0.5
    return control.ss(np.round(A, 3), np.round(B, 3), np.round(C, 3), np.round(D, 3))


def test_random_plants_under_filtered_pid_match_control_feedback():
    """100 random plants of orders 1 to 6, with outputs and feedthrough, under PID with a
    derivative filter: our loop's poles are python-control's feedback poles, to 1e-9 relative."""
    rng = np.random.default_rng(20261215)
    print("seed 20261215")
    gains = {"k_p": 1.3, "k_i": 0.7, "k_d": 0.4, "N": 8.0}
    law = pid(*(sp.nsimplify(gains[k]) for k in ("k_p", "k_i", "k_d", "N")), reference="r")
    worst = 0.0
    for case in range(100):
        sys = _random_system(rng, 1 + case % 6)
        loop = close_loop(cp.Plant.from_state_space(sys), law)
        ours = np.sort_complex(np.asarray(loop.to_control({}).poles(), dtype=complex))
        C = control.tf([gains["k_d"] * gains["N"] + gains["k_p"], gains["k_p"] * gains["N"] + gains["k_i"],
                        gains["k_i"] * gains["N"]], [1, gains["N"], 0])
        theirs = np.sort_complex(control.feedback(control.series(C, sys), 1).poles())
        assert len(ours) == len(theirs), case
        for p in ours:
            j = int(np.argmin(np.abs(theirs - p)))
            error = abs(theirs[j] - p) / max(abs(theirs[j]), 1.0)
            worst = max(worst, error)
            theirs = np.delete(theirs, j)
    assert worst <= 1e-9, worst


def test_the_readme_bridge_examples_run():
    """The README's state space with an output, block diagram with a filter and margin."""
    import re
    from pathlib import Path

    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    readme = (Path(__file__).resolve().parent.parent / "README.md").read_text()
    section = readme[readme.index("## python-control and SymPy's control systems"):readme.index("## Lecture notes")]
    blocks = re.findall(r"```python\n(.*?)```", section, re.S)
    assert len(blocks) == 2
    first, second = {}, {}
    exec(compile(blocks[0], "README.md", "exec"), first)
    exec(compile(blocks[1], "README.md", "exec"), second)
    plt.close("all")
    k = sp.Symbol("k", real=True)
    assert sp.cancel(first["loop"].transfer_function("y", "d").to_expr() - (6 * s + 14) / (s ** 2 + (6 * k + 8) * s + 14 * k + 15)) == 0
    assert second["info"]["RiseTime"] > 0 and np.isinf(second["gm"]) and np.isinf(second["pm"])


@pytest.mark.parametrize("states", [1, 2, 3, 5])
def test_conversions_round_trip_as_python_controls_convert_tests_do(states):
    """convert_test.py's round trips: a random state space (an output, a feedthrough) and its
    transfer function give one function and one set of poles, through our plant and back."""
    rng = np.random.default_rng(states)
    print("seed", states)
    for _ in range(5):
        sys = control.ss(np.round(rng.normal(size=(states, states)) - 3 * np.eye(states), 2),
                         np.round(rng.normal(size=(states, 1)), 2), np.round(rng.normal(size=(1, states)), 2),
                         np.round(rng.normal(size=(1, 1)), 2))
        from_ss = cp.Plant.from_state_space(sys)
        same_function(from_ss.transfer_function(), sys)
        from_tf = cp.Plant.from_transfer_function(control.tf(sys))
        same_function(from_tf.transfer_function(), sys, rtol=1e-7)
        back = from_ss.to_control({})["y", "u"]
        assert np.allclose(np.sort_complex(back.poles()), np.sort_complex(sys.poles()), rtol=1e-9)
        assert np.allclose(control.dcgain(back), control.dcgain(sys), rtol=1e-9)


@pytest.mark.parametrize("kind", ["sympy", "python-control", "plant"])
def test_the_feedback_of_two_state_space_blocks_is_python_controls(kind):
    """python-control's ``feedback(ss1, ss2)`` test case, with each block a SymPy StateSpace, a
    python-control one or a plant."""
    from sympy.physics.control import StateSpace

    A1, B1, C1, D1 = [[-1, 2], [0, -3]], [[0], [1]], [[1, 0]], [[0]]
    A2, B2, C2, D2 = [[-4]], [[1]], [[2]], [[1]]
    make = {"sympy": lambda *m: StateSpace(*map(sp.Matrix, m)), "python-control": control.ss,
            "plant": cp.Plant.from_state_space}[kind]
    loop = feedback(make(A1, B1, C1, D1), make(A2, B2, C2, D2))
    theirs = control.feedback(control.ss(A1, B1, C1, D1), control.ss(A2, B2, C2, D2))
    same_function(transfer_function(loop, "y", "r"), theirs)
    assert len(loop.states) == 3


def test_the_symbolic_transfer_function_of_a_six_state_nested_loop_is_quick_and_right():
    """A servo's position, speed and current loops, each PI, with eleven symbols: the gcd of two
    polynomials in eleven parameters took past 60 s; coprimality shown at a point takes none."""
    J, b, K, L, R = sp.symbols("J b K L R", positive=True)
    th, w, i, z1, z2, z3, u, d, r = sp.symbols("theta w i z1 z2 z3 u d r", real=True)
    gains = sp.symbols("k_p1 k_i1 k_p2 k_i2 k_p3 k_i3", real=True)
    kp1, ki1, kp2, ki2, kp3, ki3 = gains
    plant = cp.Plant((th, w, i), (w, (K * i - b * w + d) / J, (u - R * i - K * w) / L), u, d, (J, b, K, L, R),
                     name="servo")
    w_ref = kp3 * (r - th) + ki3 * z3
    i_ref = kp2 * (w_ref - w) + ki2 * z2
    law = Law(kp1 * (i_ref - i) + ki1 * z1, gains, ((z1, i_ref - i), (z2, w_ref - w), (z3, r - th)), inputs=(r,))
    loop = close_loop(plant, law)
    G = transfer_function(loop, "theta", "r")
    assert sp.degree(G.den, s) == 6
    values = {"J": 1, "b": 0.5, "K": 2, "L": 0.1, "R": 1, "k_p1": 3, "k_i1": 2, "k_p2": 5, "k_i2": 1, "k_p3": 2,
              "k_i3": 1 / 3, "r": 0.0}
    sys = loop.to_control(values)
    at = {x: sp.nsimplify(values[x.name]) for x in G.num.free_symbols | G.den.free_symbols if x.name in values}
    from sympy.physics.control import TransferFunction

    numeric = TransferFunction(G.num.xreplace(at), G.den.xreplace(at), G.var)
    same_function(numeric, sys[sys.output_labels.index("theta"), sys.input_labels.index("r")])


def test_a_common_factor_in_s_is_still_cancelled_from_a_transfer_function():
    from sympy.physics.control import TransferFunction

    a, k = sp.symbols("a k", positive=True)
    plant = cp.Plant.from_transfer_function(TransferFunction(s + a, (s + a) * (s + k), s))
    assert len(plant.states) == 2  # the mode at -a is kept in the plant
    assert sp.cancel(transfer_function(plant).to_expr() - 1 / (s + k)) == 0
    G = transfer_function(plant)
    assert sp.degree(G.den, G.var) == 1  # and cancelled from its transfer function


def test_a_pid_without_filter_in_the_feedback_path():
    """feedback(G, PIDController(k_p, k_i, k_d)): the path's s term is the rate of y, and y/r is
    G/(1 + C G); one degree more is refused naming the path, and an improper plant with a hint."""
    from sympy.physics.control import PIDController

    k_p, k_i, k_d = sp.symbols("k_p k_i k_d", positive=True)
    G, C = 1 / (s ** 2 + s), k_p + k_i / s + k_d * s
    loop = feedback(G, PIDController(k_p, k_i, k_d))
    got = loop.transfer_function("y", "r").to_expr()
    assert sp.cancel(got - G / (1 + C * G)) == 0
    assert sp.cancel(got - G / (1 + (k_p + k_i / s) * G)) != 0  # the derivative left out
    point = {k_p: 3, k_i: 2, k_d: 1, s: sp.I}
    assert abs(complex(got.subs(point)) - complex((G / (1 + C * G)).subs(point))) < 1e-12
    with pytest.raises(InputError, match="the feedback path H is improper by 2 degrees"):
        feedback(G, s ** 2)
    with pytest.raises(InputError, match=r"not proper .*compensator\(C, reference='r'\)"):
        feedback(PIDController(k_p, k_i, k_d), G)


def test_a_sympy_numerator_that_is_a_ratio_is_read_as_one_fraction():
    """SymPy's test_lti builds TransferFunction(k_i/s + k_o s + k_p, s^2 + 2 omega s + omega^2, s):
    its numerator's 1/s is a pole, so the plant has three states and G is the user's G."""
    from sympy.physics.control import TransferFunction

    k_i, k_o, k_p, w = sp.symbols("k_i k_o k_p omega_o", positive=True)
    G = TransferFunction(k_i / s + k_o * s + k_p, s ** 2 + 2 * w * s + w ** 2, s)
    plant = cp.Plant.from_transfer_function(G)
    assert len(plant.states) == 3
    assert sp.cancel(plant.transfer_function().to_expr() - G.to_expr()) == 0
    assert sp.cancel(plant.transfer_function().to_expr() - (k_o * s + k_p) / (s ** 2 + 2 * w * s + w ** 2)) != 0
    # a common factor written in both stays a mode (never cancelled)
    assert len(cp.Plant.from_transfer_function(TransferFunction(s - 1, (s - 1) ** 2, s)).states) == 2


def test_a_block_sympy_cannot_form_is_refused_in_one_line():
    from sympy.physics.control import Series, TransferFunction

    improper = Series(TransferFunction(s + 1, 1, s), TransferFunction(s, 1, s))
    with pytest.raises(InputError, match="not proper|cannot form"):
        cp.Plant.from_transfer_function(improper)
