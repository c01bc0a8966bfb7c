"""PD feedback on the double integrator: $u = -k_1 x_1 - k_2 x_2$.

The lecture "decouples" the system before its one-dimensional argument: in the modal
coordinates $xi_1 = x_2 - lambda_2 x_1$, $xi_2 = x_2 - lambda_1 x_1$ each coordinate obeys
$xi_i' = lambda_i xi_i$, which exists only when the eigenvalues differ ($k_2^2 != 4 k_1$).
"""


import sympy as sp

from controlproofs import (CharacteristicPolynomial, Comparison, Eigenvalues, FinalValue, Law, ModalCoordinate,
                           Parameter, SecondOrderParameter, StabilityCondition, claim, close_loop,
                           derive_characteristic_polynomial, derive_eigenvalues, derive_equilibrium, derive_hurwitz,
                           derive_modal_coordinates, derive_second_order_form, figure, make_claim, phase_portrait,
                           quantity)

from .plant import d, double_integrator, x1, x2

k1, k2 = sp.symbols("k1 k2", positive=True)
GAINS = [Parameter(k1, 0.5, 4.0), Parameter(k2, 0.5, 4.0)]


def pd_loop(g1: sp.Symbol = k1, g2: sp.Symbol = k2):
    return close_loop(double_integrator(), Law(-g1 * x1 - g2 * x2, (g1, g2), name="PD law"))


@claim("double-integrator/pd/eigenvalues")
def eigenvalues():
    r1, r2 = sp.symbols("k1 k2", real=True)
    loop = pd_loop(r1, r2)
    poly = derive_characteristic_polynomial(loop)
    eig = derive_eigenvalues(poly["char_poly"])
    form = derive_second_order_form(poly["char_poly"])
    hurwitz = derive_hurwitz(poly["char_poly"])
    return make_claim(
        "double-integrator/pd/eigenvalues", "PD places both eigenvalues in the left half-plane if and only if "
        "$k_1 > 0$ and $k_2 > 0$: then $x_1 -> 0$ and $x_2 -> 0$", loop, results=[poly, eig, form, hurwitz],
        parameters=[Parameter(r1, -2.0, 4.0), Parameter(r2, -2.0, 4.0)],
        quantities=[
            quantity("char_poly", poly["char_poly"], "s**2 + k2*s + k1", CharacteristicPolynomial(sp.Symbol("s")),
                     Comparison.POLYNOMIAL),
            quantity("eigenvalues", eig["eigenvalues"], "[(-k2 + sqrt(k2**2 - 4*k1))/2, (-k2 - sqrt(k2**2 - 4*k1))/2]",
                     Eigenvalues(), Comparison.MULTISET),
            quantity("omega_n", form["omega_n"], "sqrt(k1)", SecondOrderParameter("omega_n"), given=r1 > 0),
            quantity("zeta", form["zeta"], "k2/(2*sqrt(k1))", SecondOrderParameter("zeta"), given=r1 > 0),
            quantity("hurwitz", hurwitz["hurwitz"], "(k1 > 0) & (k2 > 0)", StabilityCondition(), Comparison.CONDITION)],
        notes=["The stability condition is decided and checked with both gains of either sign. $omega_n$ and $zeta$ are "
               "those of $s^2 + 2 zeta omega_n s + omega_n^2$, so they alone assume $k_1 > 0$."])


@claim("double-integrator/pd/decoupling")
def decoupling():
    loop = pd_loop()
    modal = derive_modal_coordinates(loop)
    return make_claim(
        "double-integrator/pd/decoupling", "in $xi_1 = x_2 - lambda_2 x_1$ and $xi_2 = x_2 - lambda_1 x_1$ the loop "
        "decouples, $xi_i' = lambda_i xi_i$, when $k_2^2 != 4 k_1$; a repeated root is a Jordan block", loop, results=[modal],
        parameters=GAINS, region=sp.Ne(k2 ** 2, 4 * k1),
        definitions={"lambda1": modal["lambda1"], "lambda2": modal["lambda2"]},
        quantities=[("xi1", modal["xi1"], "x2 - (-k2 - sqrt(k2**2 - 4*k1))/2*x1", ModalCoordinate(x1, x2, "upper")),
                    ("xi2", modal["xi2"], "x2 - (-k2 + sqrt(k2**2 - 4*k1))/2*x1", ModalCoordinate(x1, x2, "lower"))],
        notes=list(modal.notes))


@claim("double-integrator/pd/constant-disturbance")
def constant_disturbance():
    loop = pd_loop()
    rest = derive_equilibrium(loop, derive_hurwitz(derive_characteristic_polynomial(loop)["char_poly"]))
    return make_claim(
        "double-integrator/pd/constant-disturbance", "a constant $d$ leaves the offset $x_1 -> d/k_1$, $x_2 -> 0$", loop,
        results=[rest], parameters=GAINS + [Parameter(d, -2.0, 2.0)],
        quantities=[("x1_inf", rest["x1"], "d/k1", FinalValue(x1)), ("x2_inf", rest["x2"], "0", FinalValue(x2))])


@figure("double-integrator/pd")
def portrait():
    starts = [{"x1": a, "x2": b} for a, b in ((1.5, 0.0), (-1.0, 1.5), (0.0, -1.5))]
    return phase_portrait("double-integrator/pd", "$u = -k_1 x_1 - k_2 x_2$ ($k_1 = 2$, $k_2 = 1$): spirals into the origin",
                          pd_loop(), {"k1": 2.0, "k2": 1.0}, starts, t_end=12.0)
