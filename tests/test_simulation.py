import numpy as np
import pytest
import sympy as sp

import controlproofs as cp
from controlproofs import Law, ModelError, Plant, SimulationError, close_loop, rate
from controlproofs.simulation import compile_signal

v, d, u = sp.symbols("v d u", real=True)
k_p = sp.Symbol("k_p", positive=True)
k_d = sp.Symbol("k_d", real=True)
P_LOOP = close_loop(Plant((v,), (u + d,), u, d), Law(-k_p * v, (k_p,)))


@pytest.mark.parametrize("kp,dist,v0", [(2.0, 0.0, 1.0), (0.7, 1.3, -0.5), (5.0, -2.0, 2.0)])
def test_p_loop_against_its_closed_form(kp, dist, v0):
    ts = np.linspace(0, 4, 41)
    traj = cp.simulate(P_LOOP, {"k_p": kp}, {"v": v0}, dist, 4.0, t_eval=ts)
    exact = v0 * np.exp(-kp * ts) + dist / kp * (1 - np.exp(-kp * ts))
    np.testing.assert_allclose(traj["v"], exact, rtol=1e-8, atol=1e-10)


def test_stiff_small_tau_is_fast_and_accurate():
    tau = sp.Symbol("tau", positive=True)
    loop = close_loop(Plant((v,), (u + d,), u, d), Law(-v / tau, (tau,)))
    ts = np.linspace(0, 2, 21)
    traj = cp.simulate(loop, {"tau": 1e-4}, {"v": 1.0}, 1.0, 2.0, t_eval=ts)
    exact = np.exp(-ts / 1e-4) + 1e-4 * (1 - np.exp(-ts / 1e-4))
    np.testing.assert_allclose(traj["v"], exact, rtol=1e-7, atol=1e-12)
    assert traj.method == "LSODA" and traj.nfev < 5000


def test_unsolved_path_agrees_with_the_solved_loop():
    loop = close_loop(Plant((v,), (u + d,), u, d), Law(-k_p * v - k_d * rate(v), (k_p, k_d)))
    ts = np.linspace(0, 2, 11)
    for kd in (0.5, -0.5, -2.0):
        params = {"k_p": 1.5, "k_d": kd}
        a = cp.simulate(loop, params, {"v": 1.0}, sp.sin(cp.t), 2.0, t_eval=ts)
        b = cp.simulate_unsolved(loop, params, {"v": 1.0}, sp.sin(cp.t), 2.0, t_eval=ts)
        np.testing.assert_allclose(a["v"], b["v"], rtol=1e-8, atol=1e-10)


def test_unsolved_path_fails_loudly_where_the_loop_has_no_solution():
    loop = close_loop(Plant((v,), (u + d,), u, d), Law(-k_p * v - k_d * rate(v), (k_p, k_d)))
    with pytest.raises(SimulationError, match="singular"):
        cp.simulate_unsolved(loop, {"k_p": 1.0, "k_d": -1.0}, {"v": 1.0}, 0.0, 1.0)


def test_csv_columns():
    traj = cp.simulate(P_LOOP, {"k_p": 1.0}, {"v": 1.0}, 0.0, 1.0, samples=3)
    lines = traj.to_csv().splitlines()
    assert lines[0] == "t,v" and len(lines) == 4


@pytest.mark.parametrize("call,message", [
    (lambda: cp.simulate(P_LOOP, {}, {"v": 1.0}), "needs value"),
    (lambda: cp.simulate(P_LOOP, {"k_p": 1.0}, {"w": 1.0}), "unknown state"),
    (lambda: cp.simulate(P_LOOP, {"k_p": 1.0}, t_end=-1.0), "t_end"),
    (lambda: cp.simulate(P_LOOP, {"k_p": 1.0}, samples=1), "samples"),
    (lambda: compile_signal(sp.Symbol("q") * cp.t, {}), "no value"),
])
def test_bad_simulation_input(call, message):
    with pytest.raises(ModelError, match=message):
        call()
