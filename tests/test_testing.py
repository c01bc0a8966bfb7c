"""controlproofs.testing: true statements pass, false ones fail with the counterexample in the message."""

from __future__ import annotations

import importlib.util
import re
from pathlib import Path

import pytest

from controlproofs.testing import ClaimFailure, assert_answer, assert_equivalent

SAMPLE = Path(__file__).parent / "teaching" / "test_sample_course.py"


def _sample():
    spec = importlib.util.spec_from_file_location("sample_course", SAMPLE)
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


@pytest.mark.parametrize("name", [n for n in dir(_sample()) if n.startswith("test_")])
def test_the_sample_course_passes_for_true_statements(name):
    getattr(_sample(), name)()


EXPECT = {
    "wrong_bound": [r"is WRONG", r"expected \(derived\): bound = D/k_p", r"counterexample: at D=[\d/]+, k_d=[-\d/]+, k_p=[\d/]+: the answer is [\d.]+, the derived value is",
                    r"under constant d = D, at t = [\d.]+"],
    "wrong_bound_along_trajectories": [r"is violated", r"at parameters k_p=2, D=0.5", r"under d = D \(= 0.5\)",
                                       r"at t = [\d.]+, above the bound by 0.125"],
    "wrong_eigenvalue": [r"is WRONG", r"expected \(derived\): eigenvalues = ", r"symbolic: refuted",
                         r"counterexample: at k1="],
    "wrong_condition": [r"is WRONG", r"symbolic: refuted: .*k_p=0",
                        r"counterexample: at k_i=[\d/]+, k_p=0: the answer holds, the derived value does not hold"],
    "wrong_hurwitz": [r"is not \(a > 0\) & \(b > 0\) & \(c > 0\)", r"the condition says stable, but the roots are"],
    "wrong_trajectory": [r"is not the solution", r"at t = [\d.]+ the simulation gives [\d.]+, the formula [\d.]+"],
}


@pytest.mark.parametrize("name", sorted(EXPECT))
def test_false_statements_fail_with_the_counterexample(name):
    with pytest.raises(ClaimFailure) as failure:
        getattr(_sample(), name)()
    message = str(failure.value)
    for pattern in EXPECT[name]:
        assert re.search(pattern, message), f"{pattern!r} not in:\n{message}"


def test_every_false_statement_of_the_sample_is_covered():
    assert {f.__name__ for f in _sample().FALSE} == set(EXPECT)


def test_unproved_fails_with_its_own_message_unless_allowed():
    text = "D/k_p*(1 + atan(tan(k_p/8)) - k_p/8)"
    with pytest.raises(ClaimFailure, match="is UNPROVED(.|\n)*neither prove nor refute(.|\n)*allow_unproved"):
        assert_answer("first-order/p/ultimate-bound", "bound", text, draws=2)
    assert assert_answer("first-order/p/ultimate-bound", "bound", text, draws=2, allow_unproved=True).grade.value == \
        "unproved"


def test_equivalence_needs_its_assumptions():
    with pytest.raises(ClaimFailure, match=r"differ\n  differs from x: at x=-"):
        assert_equivalent("sqrt(x**2)", "x")
    with pytest.raises(ClaimFailure, match="unproved"):
        assert_equivalent("sqrt(x + 2*sqrt(x - 1))", "sqrt(x - 1) + 1", "x > 1")
    assert assert_equivalent("sqrt(x + 2*sqrt(x - 1))", "sqrt(x - 1) + 1", "x > 1", allow_unproved=True) is None


def test_text_is_parsed_safely():
    from controlproofs.errors import ExpressionError

    with pytest.raises(ExpressionError):
        assert_equivalent("__import__('os').system('true')", "1")


def test_the_readme_example_runs():
    readme = (Path(__file__).resolve().parent.parent / "README.md").read_text()
    section = readme[readme.index("## Teaching assertions in tests"):]
    code = section[section.index("```python") + len("```python"):]
    code = code[:code.index("```")]
    exec(compile(code, "README.md", "exec"), {})


def test_a_hurwitz_mistake_is_shown_where_the_conditions_part_whatever_symbols_the_boundary_names():
    """The boundary of the conditions names some symbols only (here the gains): the others take
    values too, so the counterexample's roots can be computed (it raised TypeError before)."""
    import sympy as sp

    from controlproofs.testing import assert_hurwitz

    symbols = {n: sp.Symbol(n, positive=True) for n in ("J", "b", "K")} | {n: sp.Symbol(n, real=True) for n in ("k_p", "k_i")}
    with pytest.raises(AssertionError, match=r"is not .*\n.*derived.*\n  at J=.*the roots are"):
        assert_hurwitz("J*s**2 + K*k_p*s + K*k_i", "(k_i > 0) & (b + K*k_p > 0)", symbols=symbols)
