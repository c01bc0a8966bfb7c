"""The exact simulation of sign-based laws against closed forms."""

import math

import numpy as np
import pytest
import sympy as sp

import controlproofs as cp
from controlproofs import Law, Plant, SimulationError, close_loop
from controlproofs.simulation import method_for, simulate_fixed_step, simulate_switching

x1, x2, d, u = sp.symbols("x1 x2 d u", real=True)
k, k1, k2, c, K, D = sp.symbols("k k1 k2 c K D", positive=True)
DOUBLE = Plant((x1, x2), (x2, u + d), u, d)
TWISTING = close_loop(DOUBLE, Law(-k1 * sp.sign(x1) - k2 * sp.sign(x2), (k1, k2)))


def twisting_time(a, b, v0):
    q = math.sqrt((a - b) / (a + b))
    return v0 * (1 / (a + b) + q / (a - b)) / (1 - q)


@pytest.mark.parametrize("a,b,v0", [(3.0, 1.0, 1.0), (2.0, 1.5, 0.5), (5.0, 0.5, 2.0)])
def test_twisting_reaches_the_origin_at_the_closed_form_time(a, b, v0):
    traj = simulate_switching(TWISTING, {"k1": a, "k2": b}, {"x1": 0.0, "x2": v0}, t_end=50.0)
    assert traj.stopped == "origin"
    assert traj.t_stop == pytest.approx(twisting_time(a, b, v0), rel=1e-6)
    assert np.all(traj.y[:, -1] == 0.0)


def test_twisting_crossings_grow_without_bound_as_the_radius_shrinks():
    counts = [len(simulate_switching(TWISTING, {"k1": 3.0, "k2": 1.0}, {"x1": 0, "x2": 1}, t_end=10,
                                     stop_radius=r).switches) for r in (1e-2, 1e-5, 1e-8, 1e-11)]
    assert counts == sorted(counts) and counts[-1] - counts[0] > 30


def test_first_half_turn_matches_the_parabolas():
    traj = simulate_switching(TWISTING, {"k1": 3.0, "k2": 1.0}, {"x1": 0, "x2": 1}, t_end=10)
    t_first = traj.switches[0][0]
    assert t_first == pytest.approx(1 / 4, rel=1e-12)  # x2 = 1 - 4 t reaches 0
    assert traj.crossings(traj.surfaces.index("x1"))[0] == pytest.approx(1 / 4 + math.sqrt(0.5) / 2, rel=1e-12)


def test_relay_conserves_energy_over_many_switchings():
    relay = close_loop(DOUBLE, Law(-k * sp.sign(x1), (k,)))
    traj = simulate_switching(relay, {"k": 2.0}, {"x1": 1.0, "x2": 0.0}, t_end=40.0, samples=4001)
    energy = traj["x2"] ** 2 / 2 + 2.0 * np.abs(traj["x1"])
    assert np.max(np.abs(energy - 2.0)) < 1e-10
    assert len(traj.switches) > 15 and traj.stopped == "t_end"


def test_filippov_sliding_on_the_surface():
    """sigma = x2 + c x1 under u = -c x2 - K sign(sigma): reach, then slide with x1' = -c x1."""
    sigma = x2 + c * x1
    smc = close_loop(DOUBLE, Law(-c * x2 - K * sp.sign(sigma), (c, K)))
    traj = simulate_switching(smc, {"c": 1.0, "K": 2.0}, {"x1": 1.0, "x2": 1.0}, t_end=6.0, samples=601)
    kinds = [kind for _, _, kind in traj.switches]
    assert kinds[0] == "slide"
    t_reach = traj.switches[0][0]
    assert t_reach == pytest.approx(2.0 / 2.0, rel=1e-9)  # |sigma(0)| / K with d = 0
    late = traj.t > t_reach + 0.01
    assert np.max(np.abs(traj["x2"][late] + traj["x1"][late])) < 1e-9
    x1_reach = np.interp(t_reach, traj.t, traj["x1"])
    np.testing.assert_allclose(traj["x1"][late], x1_reach * np.exp(-(traj.t[late] - t_reach)), rtol=1e-6)


def test_worst_disturbance_can_stall_twisting_on_an_axis():
    traj = simulate_switching(TWISTING, {"k1": 2.0, "k2": 1.0, "D": 1.5}, {"x1": 0, "x2": 1}, D, t_end=10)
    assert any(kind == "slide" for _, _, kind in traj.switches) and traj.stopped == "t_end"
    assert abs(traj.y[1, -1]) < 1e-12 and traj.y[0, -1] > 0


def test_too_many_switchings_is_an_error_unless_asked_otherwise():
    with pytest.raises(SimulationError, match="switches"):
        simulate_switching(TWISTING, {"k1": 3.0, "k2": 1.0}, {"x1": 0, "x2": 1}, t_end=10, max_switches=5)
    traj = simulate_switching(TWISTING, {"k1": 3.0, "k2": 1.0}, {"x1": 0, "x2": 1}, t_end=10, max_switches=5, strict=False)
    assert traj.stopped == "max_switches"


def test_method_choice():
    sigma = x2 + c * x1
    st = close_loop(DOUBLE, Law(-c * x2 - k1 * sp.sqrt(sp.Abs(sigma)) * sp.sign(sigma), (c, k1)))
    assert method_for(TWISTING) == "switching"
    assert method_for(st) == "fixed-step"
    assert method_for(close_loop(DOUBLE, Law(-k1 * x1 - k2 * x2, (k1, k2)))) == "smooth"


def test_fixed_step_is_first_order():
    loop = close_loop(DOUBLE, Law(-k1 * x1 - k2 * x2, (k1, k2)))
    exact = cp.simulate(loop, {"k1": 2.0, "k2": 1.0}, {"x1": 1.0}, 0.0, 2.0, t_eval=[2.0])["x1"][-1]
    errors = [abs(simulate_fixed_step(loop, {"k1": 2.0, "k2": 1.0}, {"x1": 1.0}, 0, 2.0, h)["x1"][-1] - exact)
              for h in (1e-2, 1e-3)]
    assert 8 < errors[0] / errors[1] < 12


def test_a_fixed_step_run_continued_from_its_end_is_one_run_over_both_spans():
    claim = cp.get_claim("double-integrator/super-twisting")
    params, x0, d = {"c": 1.0, "k1": 3.0, "k2": 1.5, "L": 1.0}, {"x1": 1.0, "x2": -0.5}, sp.sin(2 * cp.t)
    whole = simulate_fixed_step(claim.loop, params, x0, d, 2.0, 1e-3)
    first = simulate_fixed_step(claim.loop, params, x0, d, 1.0, 1e-3)
    rest = simulate_fixed_step(claim.loop, params, {n: first[n][-1] for n in first.names}, d, 2.0, 1e-3,
                               t_start=1.0)
    assert rest.t[0] == 1.0 and rest.t[-1] == pytest.approx(2.0)
    assert np.allclose(np.concatenate([first.t, rest.t[1:]]), whole.t, rtol=0, atol=1e-12)
    for name in whole.names:
        assert np.allclose(np.concatenate([first[name], rest[name][1:]]), whole[name], rtol=0, atol=1e-9)
    with pytest.raises(cp.ModelError, match="t_end a number after t_start"):
        simulate_fixed_step(claim.loop, params, x0, d, 1.0, 1e-3, t_start=1.0)



@pytest.mark.parametrize("disturbance", [sp.Integer(0), sp.sin(2 * cp.t) / 3], ids=["d=0", "d=sin(2t)/3"])
def test_the_fused_euler_loop_is_the_step_by_step_one_to_the_bit(disturbance, monkeypatch):
    """The generated loop computes the sliding variable and its sign once per step and keeps a
    point every so many steps; the step-by-step path (one compiled call per step) gives the same
    numbers to the last bit, for super-twisting and for a law whose root, sign and magnitude share
    one argument, kept at every 37th step of 3 s."""
    from controlproofs.simulation import fixed_step

    shared = close_loop(DOUBLE, Law(-k * x1 - sp.sqrt(sp.Abs(x1 + x2)) * sp.sign(x1 + x2)
                                    - sp.Abs(x1 + x2) * sp.sign(x1), (k,)))
    cases = [(cp.get_claim("double-integrator/super-twisting").loop, {"c": 1.3, "k1": 2.1, "k2": 1.7},
              {"x1": 0.8, "x2": -0.3}), (shared, {"k": 2.0}, {"x1": -0.6, "x2": 0.9})]
    for loop, params, x0 in cases:
        assert fixed_step._compiled_run(loop, disturbance) is not None
        fused = simulate_fixed_step(loop, params, x0, disturbance, 3.0, 1e-4, every=37)
        with monkeypatch.context() as m:
            m.setattr(fixed_step, "_compiled_run", lambda *args: None)
            stepped = simulate_fixed_step(loop, params, x0, disturbance, 3.0, 1e-4, every=37)
        assert len(fused.t) == 30000 // 37 + 2 and np.array_equal(fused.t, stepped.t)
        assert np.array_equal(fused.y, stepped.y)

def test_a_sliding_limit_names_the_window_it_measured():
    claim = cp.get_claim("double-integrator/super-twisting")
    q = claim.quantity("phi_inf")
    at = {"c": 1.25, "L": 0.6, "k1": 6.5, "k2": 1.55}
    wrong = q.check.measure(claim.loop, 2 * q.derived, at, np.random.default_rng(0))
    last = q.check.t_end * 2 ** q.check.MAX_DOUBLINGS
    assert wrong.error > q.check.tolerance and f"on [{last / 2:g}, {last:g}]" in wrong.detail
    right = q.check.measure(claim.loop, q.derived, at, np.random.default_rng(0))
    assert right.error <= q.check.tolerance and f"on [{q.check.t_end / 2:g}, {q.check.t_end:g}]" in right.detail


def test_popular_super_twisting_tuning_converges_in_simulation_only():
    """k1 = 1.5 sqrt(L), k2 = 1.1 L lies outside Levant's condition (the audit says so), yet it converges here."""
    claim = cp.get_claim("double-integrator/super-twisting")
    (audit,) = claim.audit
    assert audit.holds is False
    L = 1.0
    params = {"c": 1.0, "k1": 1.5 * math.sqrt(L), "k2": 1.1 * L, "L": L}
    traj = simulate_fixed_step(claim.loop, params, {"x1": 1.0, "x2": 0.0}, L * sp.sin(cp.t), 15.0, 2e-4)
    late = traj.t > 10.0
    assert np.max(np.abs(traj["x2"][late] + traj["x1"][late])) < 1e-4  # sigma = 0
    assert np.max(np.abs(traj["phi"][late] + L * np.sin(traj.t[late]))) < 1e-2  # phi = -d
