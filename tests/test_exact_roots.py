"""Every root of a characteristic polynomial, exactly: radicals where they exist, ``CRootOf`` where
they do not, with the numeric values beside them."""

from __future__ import annotations

import numpy as np
import pytest
import sympy as sp

import controlproofs as cp
from controlproofs.symbolic import Comparison, Symbolic, decide

s = cp.s
SIXTH = 1520 * s**6 + 3 * s**5 + 7 * s**4 + 11 * s**3 + 2 * s**2 + 5 * s + 1


@pytest.mark.parametrize("poly", [SIXTH, (s + 1) ** 2 * (s**5 - s + 1), s**7 - 3 * s + 1])
def test_every_root_is_given_exactly_and_agrees_with_numpy(poly):
    roots = cp.derive_eigenvalues(poly)["eigenvalues"]
    assert len(roots) == sp.degree(poly, s)
    # a CRootOf by SymPy's root finder inside its isolating interval (sp.N refines the interval
    # with rationals to 20 digits, seconds a root); numpy's roots are the reference
    numeric = sorted((complex(r.eval_approx(20) if isinstance(r, sp.CRootOf) else sp.N(r, 20)) for r in roots),
                     key=lambda z: (round(z.real, 9), z.imag))
    expected = sorted(np.roots([float(c) for c in sp.Poly(poly, s).all_coeffs()]),
                      key=lambda z: (round(z.real, 9), z.imag))
    assert np.allclose(numeric, expected, atol=1e-8)


def test_roots_without_radicals_show_their_values_and_a_wrong_list_is_refused():
    result = cp.derive_eigenvalues(SIXTH)
    assert any(isinstance(r, sp.CRootOf) for r in result["eigenvalues"])
    assert result.steps[-1].text.startswith("They have no radicals")
    roots = result["eigenvalues"]
    assert decide(roots, roots, Comparison.MULTISET, []).status is Symbolic.PROVED
    wrong = sp.Tuple(*roots[:-1], roots[-1] + 1)
    assert decide(wrong, roots, Comparison.MULTISET, [{}]).status is Symbolic.REFUTED
