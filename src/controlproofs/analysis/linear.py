"""Linear analyses of a closed loop: characteristic polynomial, eigenvalues, Routh-Hurwitz.

References
----------
E. J. Routh (1877), A. Hurwitz (1895); see K. Ogata, *Modern Control Engineering*, ch. 5, for the
Routh array with symbolic coefficients.
"""

from __future__ import annotations

import sympy as sp

from ..errors import DerivationError, InputError
from ..model import ClosedLoop, Step
from ..prose import maths
from .conditions import condition_from_atoms, normalize_condition, positives_of
from .polymatrix import characteristic_polynomial
from .result import Result

#: The Laplace variable.
s = sp.Symbol("s")


def linearize(loop: ClosedLoop) -> sp.Matrix:
    """The Jacobian of the closed loop at its operating point (the origin with ``d = 0`` unless
    :func:`~controlproofs.operating_point` gave one)."""
    from .saturation import unclip

    if not loop.states:  # a static loop: no state, no mode
        return sp.zeros(0, 0)
    rhs = sp.Matrix([unclip(f, loop.branches()) for f in loop.rhs]) if loop.operating else sp.Matrix(loop.rhs)
    J = rhs.jacobian(loop.states).xreplace(loop.point())
    return J.applyfunc(sp.cancel) if loop.operating else J


def where_linearised(loop: ClosedLoop) -> str:
    """``at the origin with d = 0`` or ``about the operating point v = v_e, z = ... (d = 0)``."""
    if not loop.operating:
        return f"at the origin with {maths(sp.Eq(loop.disturbance, 0))}"
    at = loop.point()
    shown = ", ".join(maths(sp.Eq(x, at[x])) for x in loop.states)
    return f"about the operating point {shown}, with {maths(sp.Eq(loop.disturbance, at[loop.disturbance]))}"


def derive_characteristic_polynomial(loop: ClosedLoop, var: sp.Symbol = s) -> Result:
    """``det(s I - A)`` of the loop linearised at the origin, denominators cleared.

    Returns
    -------
    Result
        ``char_poly`` (a polynomial in ``s``, equal to ``det(sI - A)`` up to a non-zero factor)
        and ``A``.

    Examples
    --------
    >>> from controlproofs.model import Plant, Law
    >>> from controlproofs.closing import close_loop
    >>> v, d, u, k_p = sp.symbols("v d u k_p", real=True)
    >>> derive_characteristic_polynomial(close_loop(Plant((v,), (u + d,), u, d), Law(-k_p*v, (k_p,))))["char_poly"]
    k_p + s
    """
    A = linearize(loop)
    steps = [Step(f"Linearise {where_linearised(loop)}: the Jacobian is", sp.Eq(sp.Symbol("A"), A, evaluate=False))]
    what = f"the characteristic polynomial of {loop.name} ({A.rows} states)"
    num, den = bounded(characteristic_polynomial, A, var, what=what)
    poly = sp.collect(num, var)
    if A.rows <= SMALL_SYSTEM:  # the determinant as one fraction, then its numerator
        det = sp.factor(num / den)
        steps.append(Step(f"Its characteristic polynomial $det({var} I - A)$ is", det))
        if sp.fraction(det)[1] != 1:
            steps.append(Step(f"Multiply by the non-zero factor {maths(sp.fraction(det)[1])}:", poly))
    else:
        steps.append(Step(f"Its characteristic polynomial $det({var} I - A)$, computed over the polynomials in the "
                          "parameters (Berkowitz's algorithm), times the non-zero factor", den))
        steps.append(Step("is", poly))
    return Result({"char_poly": poly, "A": A}, tuple(steps))


#: Systems up to this order show det(sI - A) as one factored fraction; larger ones its numerator.
SMALL_SYSTEM = 4
#: Seconds one linear-algebra step on a user's system may take.
LINEAR_SECONDS = 60.0


def bounded(function, *args, what: str):
    """``function(*args)`` under :data:`LINEAR_SECONDS` and a memory limit, a runaway reported as
    a :class:`DerivationError` naming ``what``."""
    from ..limits import LimitError, run_bounded

    try:
        return run_bounded(function, *args, seconds=LINEAR_SECONDS, what=what)
    except LimitError as err:
        raise DerivationError(str(err)) from None


def derive_eigenvalues(char_poly: sp.Expr, var: sp.Symbol = s) -> Result:
    """The roots of ``char_poly`` with their multiplicities, as a tuple (a multiset).

    Examples
    --------
    The roots of a characteristic polynomial:

    >>> import sympy as sp
    >>> import controlproofs as cp
    >>> k = sp.Symbol("k", positive=True)
    >>> cp.derive_eigenvalues(cp.s**2 + k)["eigenvalues"]
    (-I*sqrt(k), I*sqrt(k))
    """
    if isinstance(char_poly, ClosedLoop) or not isinstance(sp.sympify(char_poly, strict=False), sp.Expr):
        raise InputError(f"derive_eigenvalues takes a characteristic polynomial in {var} "
                         "(derive_characteristic_polynomial(loop)['char_poly']), not a "
                         f"{type(char_poly).__name__}")
    char_poly = sp.sympify(char_poly)
    degree = sp.degree(char_poly, var)
    roots = bounded(_roots, char_poly, var, what=f"the roots of a degree-{degree} polynomial")
    if sum(roots.values()) != degree:
        free = sorted(map(str, char_poly.free_symbols - {var}))
        raise DerivationError(
            f"SymPy found {sum(roots.values())} of the {degree} roots of {char_poly}: a polynomial of degree 5 or more "
            f"whose coefficients hold parameters ({', '.join(free)}) has in general no roots in radicals; give them "
            "numbers (the roots are then exact, as CRootOf), or claim its stability condition instead"
            if free else f"SymPy found only some roots of {char_poly}")
    values = tuple(r for r, m in roots.items() for _ in range(m))
    steps = [Step("The eigenvalues are the roots of the characteristic polynomial:", sp.Tuple(*values))]
    if any(isinstance(r, sp.CRootOf) for r in values):  # roots without radicals: their values beside them
        steps.append(Step("They have no radicals; numerically, they are", sp.Tuple(*(_approximately(r) for r in values))))
    return Result({"eigenvalues": sp.Tuple(*values)}, tuple(steps))


def _approximately(root, digits: int = 6):
    """A root to ``digits`` figures: a ``CRootOf`` by the secant method inside its isolating
    interval (SymPy's ``eval_approx``, which keeps it there; a third of the time of refining the
    interval with rationals, as ``N`` does), anything else by ``N``."""
    if isinstance(root, sp.CRootOf):
        try:
            return sp.N(root.eval_approx(digits + 2), digits)
        except (ValueError, ArithmeticError, TypeError):
            pass
    return sp.N(root, digits)


#: The small positive symbol that stands in for a zero in the first column (the epsilon method).
EPSILON = sp.Symbol("epsilon", positive=True)
#: Seconds the Routh-Hurwitz analysis of one polynomial may take.
ROUTH_SECONDS = 10.0


#: Entries larger than this (in operations) are kept as they come, unsimplified, as SymPy's own
#: table does in its EXRAW domain: simplifying a 25-symbol quartic's entries takes minutes.
SMALL_ENTRY = 200


def _entry(expr: sp.Expr) -> sp.Expr:
    """A Routh entry, cancelled while it is small."""
    return sp.cancel(sp.together(expr)) if sp.count_ops(expr) < SMALL_ENTRY else expr


def _is_zero_entry(expr: sp.Expr) -> bool:
    """Zero for every parameter value; a large entry is tested only structurally."""
    if expr.is_zero:
        return True
    return sp.count_ops(expr) < SMALL_ENTRY and sp.simplify(expr) == 0


def _real_coefficients(char_poly: sp.Expr, var: sp.Symbol) -> list:
    try:
        coeffs = sp.Poly(sp.expand(char_poly), var).all_coeffs()
    except (sp.PolynomialError, sp.GeneratorsNeeded) as err:
        raise DerivationError(f"{char_poly} is not a polynomial in {var} ({err})") from None
    if all(c == 0 for c in coeffs):
        raise DerivationError("the zero polynomial has no roots to locate; Routh-Hurwitz needs a non-zero polynomial")
    if any(c.has(sp.I) or c.is_real is False for c in coeffs):
        raise DerivationError(f"{char_poly} has complex coefficients; the Routh array needs real ones")
    return coeffs


def routh_table(char_poly: sp.Expr, var: sp.Symbol = s) -> tuple:
    """The Routh array of ``char_poly`` and what was done on the way.

    A zero in the first column (for every parameter value) is replaced by :data:`EPSILON`, a
    small positive number (the epsilon method); a row of zeros is replaced by the coefficients of
    the derivative of the auxiliary polynomial formed from the row above, as SymPy's
    ``routh_table`` does.

    Returns
    -------
    (rows, events)
        ``rows``: lists of entries, highest power first; ``events``: ``(row, "epsilon" | "zero
        row")`` for each such replacement.
    """
    coeffs = _real_coefficients(char_poly, var)
    while coeffs and coeffs[0] == 0:
        coeffs = coeffs[1:]
    n = len(coeffs) - 1
    width = n // 2 + 1
    rows = [coeffs[0::2], coeffs[1::2]]
    rows = [r + [sp.Integer(0)] * (width - len(r)) for r in rows]
    events = []
    for k in range(2, n + 1):
        above, top = rows[-1], rows[-2]
        if all(_is_zero_entry(e) for e in above):
            # auxiliary polynomial of the row above: degree n - k + 2, every other power
            degree = n - k + 2
            aux = sum(c * var ** (degree - 2 * j) for j, c in enumerate(top) if degree - 2 * j >= 0)
            derivative = sp.Poly(sp.diff(aux, var), var).all_coeffs()[0::2]
            above = [sp.expand(c) for c in derivative] + [sp.Integer(0)] * (width - len(derivative))
            rows[-1] = above
            events.append((k - 1, "zero row"))
        pivot = above[0]
        if _is_zero_entry(pivot):
            above = [EPSILON] + above[1:]
            rows[-1] = above
            pivot = EPSILON
            events.append((k - 1, "epsilon"))
        new = [_entry((pivot * top[j + 1] - top[0] * above[j + 1]) / pivot) for j in range(width - 1)]
        rows.append(new + [sp.Integer(0)])
    if n >= 1 and all(_is_zero_entry(e) for e in rows[n]):
        events.append((n, "zero row"))
    return rows[: n + 1], tuple(events)


def _roots(char_poly, var) -> dict:
    """Every root with its multiplicity: by radicals where they exist, else (for a polynomial with
    rational coefficients) as SymPy's exact ``CRootOf`` of each irreducible factor."""
    poly = sp.Poly(char_poly, var)
    found = sp.roots(poly)
    if sum(found.values()) == poly.degree() or not (poly.domain.is_ZZ or poly.domain.is_QQ):
        return found
    out: dict = {}
    for factor, multiplicity in poly.factor_list()[1]:
        roots = sp.roots(factor)
        if sum(roots.values()) != factor.degree():
            roots = {}
            for root in factor.all_roots():  # exact, isolated: CRootOf(p, k)
                roots[root] = roots.get(root, 0) + 1
        for root, m in roots.items():
            out[root] = out.get(root, 0) + m * multiplicity
    return out


def routh_array(char_poly: sp.Expr, var: sp.Symbol = s) -> list:
    """The Routh array of ``char_poly`` (rows of symbolic entries, highest power first).

    Examples
    --------
    The rows of the Routh array of ``s^3 + 2 s^2 + 3 s + 1``:

    >>> import controlproofs as cp
    >>> cp.routh_array(cp.s**3 + 2 * cp.s**2 + 3 * cp.s + 1)
    [[1, 3], [2, 1], [5/2, 0], [1, 0]]
    """
    return routh_table(char_poly, var)[0]


def derive_hurwitz(char_poly: sp.Expr, var: sp.Symbol = s, region: sp.Basic = sp.true) -> Result:
    """Routh-Hurwitz conditions for ``char_poly`` with symbolic coefficients, of any degree.

    All roots have negative real part iff the first column of the Routh array has no sign
    change and no zero. Each entry ``c_i`` gives the condition ``c_i c_0 > 0``; factors that are
    positive by assumption or in ``region`` (the claim's admissible range, e.g. ``k_d > -1``) are
    dropped. A zero in the first column for every parameter value (handled by the epsilon method)
    or a row of zeros (roots symmetric about the origin) means no parameter value is stable: the
    condition is ``False``, and the steps say why.

    Raises
    ------
    DerivationError
        For the zero polynomial, complex coefficients, or an analysis over :data:`ROUTH_SECONDS`.

    Returns
    -------
    Result
        ``hurwitz`` (an ``And`` of relationals, or ``False``) and ``routh_column``.

    Examples
    --------
    >>> k_p, k_i = sp.symbols("k_p k_i", real=True)
    >>> derive_hurwitz(s**2 + k_p*s + k_i)["hurwitz"]
    (k_i > 0) & (k_p > 0)
    >>> derive_hurwitz(s**3 + s**2 + 4*s + 4)["hurwitz"]
    False
    """
    from ..limits import LimitError, run_bounded

    try:
        return run_bounded(_hurwitz, char_poly, var, region, seconds=ROUTH_SECONDS,
                           what=f"the Routh-Hurwitz analysis of a degree-{sp.degree(char_poly, var)} polynomial")
    except LimitError as err:
        raise DerivationError(str(err)) from None


def _hurwitz(char_poly, var, region) -> Result:
    rows, events = routh_table(char_poly, var)
    column = [r[0] for r in rows]
    steps = [Step("The first column of the Routh array, row by row, from the top:", sp.Tuple(*column))]
    refs = ("Routh (1877), Hurwitz (1895); Ogata, Modern Control Engineering, ch. 5",)
    if events:
        for row, kind in events:
            text = (f"Row {row} starts with $0$ for every parameter value: it is replaced by a small $epsilon > 0$"
                    if kind == "epsilon" else f"Row {row} is a row of zeros: the polynomial has roots symmetric about "
                    "the origin (it is replaced by the derivative of the auxiliary polynomial)")
            steps.append(Step(text + "."))
        steps.append(Step("A zero in the first column means a root with non-negative real part: no parameter value is "
                          "asymptotically stable:", sp.false))
        return Result({"hurwitz": sp.false, "routh_column": sp.Tuple(*column)}, tuple(steps), references=refs)
    positive = positives_of(region)
    products = [c * column[0] for c in column[1:]]
    small = all(sp.count_ops(p) < SMALL_ENTRY for p in products)
    relations = [sp.StrictGreaterThan(sp.expand(p) if small else p, 0) for p in products]
    try:
        cond = condition_from_atoms(normalize_condition(sp.And(*relations), positive)) if small else sp.And(*relations)
    except (TypeError, ValueError, sp.PolynomialError):
        cond = sp.And(*relations)  # a form SymPy cannot factor is kept as the array gives it
    if len(column) == 1:
        cond = sp.true if column[0] != 0 else sp.false
    text = "No sign change in the first column"
    if region is not sp.true:
        text += f" (with {maths(region)})"
    steps.append(Step(text + ":", cond))
    if _contradictory(cond):
        steps.append(Step("No value satisfies these together: no parameter value is asymptotically stable:", sp.false))
        cond = sp.false
    return Result({"hurwitz": cond, "routh_column": sp.Tuple(*column)}, tuple(steps), references=refs)


def _contradictory(cond) -> bool:
    """Whether a condition in one parameter holds for no real value of it (``k > -4`` and
    ``k < -5``: a mode no gain moves)."""
    if cond in (sp.true, sp.false) or len(cond.free_symbols) != 1:
        return False
    try:
        return cond.as_set().intersect(sp.S.Reals) is sp.S.EmptySet
    except (NotImplementedError, TypeError, ValueError):
        return False


def derive_second_order_form(char_poly: sp.Expr, var: sp.Symbol = s) -> Result:
    """Natural frequency and damping ratio of ``s^2 + a1 s + a0`` (after dividing by the leading term).

    Matches ``s^2 + 2 zeta omega_n s + omega_n^2``.

    Returns
    -------
    Result
        ``omega_n`` and ``zeta``.

    Examples
    --------
    Natural frequency and damping of ``s^2 + k2 s + k1``:

    >>> import sympy as sp
    >>> import controlproofs as cp
    >>> k1, k2 = sp.symbols("k1 k2", positive=True)
    >>> form = cp.derive_second_order_form(cp.s**2 + k2 * cp.s + k1)
    >>> form["omega_n"], form["zeta"]
    (sqrt(k1), k2/(2*sqrt(k1)))
    """
    coeffs = sp.Poly(char_poly, var).all_coeffs()
    if len(coeffs) != 3:
        raise DerivationError(f"{char_poly} is not of degree 2")
    a1, a0 = (sp.cancel(c / coeffs[0]) for c in coeffs[1:])
    wn, zeta = sp.Symbol("omega_n", positive=True), sp.Symbol("zeta", real=True)
    (sol,) = sp.solve([sp.Eq(2 * zeta * wn, a1), sp.Eq(wn ** 2, a0)], [zeta, wn], dict=True)
    steps = (Step(f"Match ${var}^2 + 2 zeta omega_n {var} + omega_n^2$ with", sp.expand(var ** 2 + a1 * var + a0)),
             Step("The coefficients match when", sp.Tuple(sp.Eq(wn, sol[wn]), sp.Eq(zeta, sol[zeta]))))
    return Result({"omega_n": sol[wn], "zeta": sol[zeta]}, steps)


def classify_stability(eigenvalues) -> Result:
    """Asymptotic stability from the real parts of the eigenvalues (True, False, or None).

    Examples
    --------
    Stability from the real parts of the eigenvalues:

    >>> import sympy as sp
    >>> import controlproofs as cp
    >>> k = sp.Symbol("k", positive=True)
    >>> cp.classify_stability([-k, -2 * k])["asymptotically_stable"]
    True
    >>> cp.classify_stability([sp.I * k, -sp.I * k])["asymptotically_stable"]
    False
    """
    parts = [sp.simplify(sp.re(e)) for e in eigenvalues]
    if all(p.is_negative for p in parts):
        verdict, text = sp.true, "Every real part is negative: asymptotically stable."
    elif any(p.is_nonnegative for p in parts):
        verdict, text = sp.false, "A real part is not negative: not asymptotically stable, for any parameter value."
    else:
        verdict, text = None, "The signs of the real parts depend on the parameters."
    steps = (Step("The real parts of the eigenvalues:", sp.Tuple(*parts)), Step(text))
    return Result({"asymptotically_stable": verdict} if verdict is not None else {}, steps)


def derive_eigenvalue_series(char_poly: sp.Expr, epsilon: sp.Symbol, var: sp.Symbol = s) -> Result:
    """The roots of ``char_poly`` as series in the small parameter ``epsilon``.

    A root that stays finite as ``epsilon -> 0`` is slow and is expanded to ``O(epsilon^2)``; a root
    that grows like ``1/epsilon`` is fast, and ``epsilon * root`` is expanded, giving it to
    ``O(epsilon)``.

    Returns
    -------
    Result
        ``slow`` and ``fast`` (one of each for a quadratic), and ``roots`` (exact).

    Examples
    --------
    The slow and fast roots of ``tau s^2 + k_d s + k_p`` as ``tau -> 0``:

    >>> import sympy as sp
    >>> import controlproofs as cp
    >>> tau, k_p, k_d = sp.symbols("tau k_p k_d", positive=True)
    >>> series = cp.derive_eigenvalue_series(tau * cp.s**2 + k_d * cp.s + k_p, tau)
    >>> series["slow"], series["fast"]
    (-k_p/k_d - k_p**2*tau/k_d**3, -k_d/tau + k_p/k_d)
    """
    roots = derive_eigenvalues(char_poly, var)["eigenvalues"]
    steps = [Step("The exact roots:", roots)]
    slow, fast = [], []
    for r in roots:
        at_zero = sp.limit(r, epsilon, 0, "+")
        if at_zero.is_finite:
            series = sp.series(r, epsilon, 0, 2).removeO()
            slow.append(sp.expand(series))
            steps.append(Step(f"A root with a finite limit as ${epsilon} -> 0$ (slow); to the order ${epsilon}^2$:", slow[-1]))
        else:
            series = sp.series(sp.expand(epsilon * r), epsilon, 0, 2).removeO()
            fast.append(sp.expand(series / epsilon))
            steps.append(Step(f"A root that grows like $1/{epsilon}$ (fast); {maths(epsilon)} times it to the order "
                              f"${epsilon}^2$ gives, to the order {maths(epsilon)}:", fast[-1]))
    if not slow or not fast:
        raise DerivationError(f"{char_poly}: no slow and fast branches in {epsilon}")
    out = {"roots": roots, "slow": slow[0] if len(slow) == 1 else sp.Tuple(*slow),
           "fast": fast[0] if len(fast) == 1 else sp.Tuple(*fast)}
    return Result(out, tuple(steps))
