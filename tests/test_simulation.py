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



def test_a_smooth_run_within_the_bound_is_the_exact_solution_and_one_past_it_says_where_and_when():
    """simulate_loop integrates a smooth loop without the divergence event where every sample
    stays within 1e12, and again with it where one does not: a stable run is the closed form to
    1e-8, an unstable one stops where the state passes the bound, as the event finds it, and a
    finite-time blow-up (``v' = v**2``, the solver giving up near ``t = 1``) is the same stop."""
    from controlproofs.simulation import DIVERGED, DivergenceError, simulate_loop

    ts = np.linspace(0.0, 30.0, 301)
    traj = simulate_loop(P_LOOP, {"k_p": 0.5}, {"v": 2.0}, sp.sin(3 * cp.t), 30.0, 301)
    exact = (2.0 + 3 / (0.25 + 9)) * np.exp(-0.5 * ts) + (0.5 * np.sin(3 * ts) - 3 * np.cos(3 * ts)) / (0.25 + 9)
    np.testing.assert_allclose(traj["v"], exact, rtol=1e-8, atol=1e-8)
    crossing = np.log(DIVERGED) / 0.5  # where e^(t/2) passes the bound
    with pytest.raises(DivergenceError, match=rf"\|v\| passed 1e\+12 at t = {crossing:.6g} ") as unstable:
        simulate_loop(P_LOOP, {"k_p": -0.5}, {"v": 1.0}, 0.0, 100.0, 11)
    assert unstable.value.partial.t.tolist() == [0.0, 10.0, 20.0, 30.0, 40.0, 50.0]
    blowup = close_loop(Plant((v,), (u + d,), u, d), Law(v ** 2, (), name="square law"))
    with pytest.raises(DivergenceError, match=r"\|v\| passed 1e\+12 at t = 1\b"):
        simulate_loop(blowup, {}, {"v": 1.0}, 0.0, 2.0, 21)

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


def test_the_method_of_steps_is_the_exact_solution_of_a_delayed_decay():
    """``v' = -v(t - 1)`` from the history ``v = 1``: on ``[k, k + 1]`` the solution is the
    polynomial ``sum_j (-1)**j (t - j + 1)**j / j!`` over ``j <= k + 1`` (integrated interval by
    interval); the run agrees to 1e-9 over five delays, where each interval reads the last."""
    from controlproofs.model import delayed
    from controlproofs.simulation.delay import simulate_delay

    v, u, d, h = sp.symbols("v u d h", real=True)
    y, entry = delayed(v, h)
    loop = close_loop(Plant((v,), (u + d,), u, d), Law(-y, (h,), delays=(entry,)))
    traj = simulate_delay(loop, {"h": 1.0}, {"v": 1.0}, t_end=5.0, samples=101)
    time = sp.Symbol("t")
    exact = lambda tm: float(sum((-1) ** j * (time - j + 1) ** j / sp.factorial(j)  # noqa: E731
                                 for j in range(int(tm) + 2) if j <= tm + 1).subs(time, tm))
    errors = [abs(traj.y[0, k] - exact(tk)) for k, tk in enumerate(traj.t)]
    assert max(errors) < 1e-9, max(errors)
    assert abs(traj.y[0, -1] - exact(5.0)) < 1e-9 and abs(exact(5.0) - 1.0) > 0.1  # it moved


def test_a_delayed_state_is_read_from_the_dense_output_as_the_integrator_gives_it():
    from scipy.integrate import solve_ivp

    from controlproofs.simulation.delay import _component

    rng = np.random.default_rng(7)
    print("seed 7")
    for _ in range(10):
        A = rng.normal(size=(3, 3))
        sol = solve_ivp(lambda tm, z: A @ z + np.sin(tm), (0.3, 2.1), rng.normal(size=3), method="DOP853",
                        rtol=1e-10, atol=1e-12, dense_output=True).sol
        for i in range(3):
            read = _component(sol, i)
            for tm in [*rng.uniform(0.3, 2.1, 20), *sol.ts]:
                assert read(float(tm)) == sol(tm)[i]
    sol = solve_ivp(lambda tm, z: -z, (0.0, 1.0), [1.0], method="RK45", dense_output=True).sol  # another's output
    assert _component(sol, 0)(0.5) == sol(0.5)[0]
