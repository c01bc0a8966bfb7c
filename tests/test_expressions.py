import pytest
import sympy as sp

from controlproofs import ExpressionError, parse_expression

k_p = sp.Symbol("k_p", positive=True)
D = sp.Symbol("D", positive=True)
SYMBOLS = {"k_p": k_p, "D": D}


@pytest.mark.parametrize("text,expected", [
    ("D/(2*k_p)", D / (2 * k_p)),
    ("0.5*D", D / 2),
    ("k_p^2", k_p ** 2),
    ("sqrt(k_p)*pi", sp.sqrt(k_p) * sp.pi),
    ("[I*sqrt(k_p), -I*sqrt(k_p)]", sp.Tuple(sp.I * sp.sqrt(k_p), -sp.I * sp.sqrt(k_p))),
    ("Abs(D - k_p)", sp.Abs(D - k_p)),
])
def test_parses_with_the_callers_symbols(text, expected):
    assert parse_expression(text, SYMBOLS) == expected


def test_conditions():
    k_i = sp.Symbol("k_i", real=True)
    cond = parse_expression("(k_i > 0) & (k_i < 2)", {"k_i": k_i})
    assert cond == sp.And(k_i > 0, k_i < 2)


@pytest.mark.parametrize("text,message", [
    ("__import__('os').system('true')", "not an allowed function"),
    ("__import__('os')", "'__import__' is not an allowed function"),
    ("().__class__", "Attribute"),
    ("D[0]", "Subscript"),
    ("lambda: 1", "Lambda"),
    ("'text'", "only numbers"),
    ("k_p**10**10", "exponent"),
    ("eval('1')", "'eval' is not an allowed function"),
    ("sqrt(x=1)", "keyword"),
    ("K/k_p", "unknown name 'K'"),
    ("D/(", "not a valid expression"),
    ("", "empty"),
    ("D" + "+D" * 600, "longer than"),
    ("[x for x in (1,)]", "ListComp"),
])
def test_rejects_unsafe_or_malformed_text(text, message):
    with pytest.raises(ExpressionError, match=message.replace("(", r"\(").replace("[", r"\[")):
        parse_expression(text, SYMBOLS)


def test_never_calls_eval(monkeypatch):
    import builtins

    def forbidden(*args, **kwargs):
        raise AssertionError("eval was called")

    monkeypatch.setattr(builtins, "eval", forbidden)
    monkeypatch.setattr(sp, "sympify", forbidden)
    assert parse_expression("D/k_p", SYMBOLS) == D / k_p
