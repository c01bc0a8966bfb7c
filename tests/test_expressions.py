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
    ("D/(", "unclosed bracket: the .(. at character 3 is never closed"),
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


K_I = sp.Symbol("k_i", real=True)
MORE = dict(SYMBOLS, k_i=K_I)


@pytest.mark.parametrize("text,expected", [
    # & and | join comparisons, as a reader means (Python would bind & tighter than >)
    ("k_i > 0 & k_i < 2", sp.And(K_I > 0, K_I < 2)),
    ("k_i > 0 | k_i < -2", sp.Or(K_I > 0, K_I < -2)),
    ("~(k_i > 0) & k_i > -1", sp.And(K_I <= 0, K_I > -1)),
    # ^ is a power and binds as ** does (Python's XOR binds looser than +)
    ("k_p^2 + 1", k_p ** 2 + 1),
    ("2*k_p^2", 2 * k_p ** 2),
    ("-k_p^2", -k_p ** 2),
    ("2^3^2", sp.Integer(512)),
    # a comment is dropped, never echoed
    ("D/(2*k_p) # \x1b[8m", D / (2 * k_p)),
    # a flat sum of many terms is one level deep
    ("+".join(["D"] * 60), 60 * D),
    ("asin(D) + acos(D)", sp.asin(D) + sp.acos(D)),
])
def test_reads_as_a_reader_means(text, expected):
    assert parse_expression(text, MORE) == expected


@pytest.mark.parametrize("text,message", [
    ("((((9**64)**64)**64)**64)**64", "more than 100 digits"),
    ("k_p**(k_p*10**9)", "larger than 64"),
    ("k_p**k_p**k_p**k_p", "tower of powers"),
    ("exp(exp(exp(D)))", "tower of exp"),
    ("(" + "+".join(f"D*{i}*k_p**{i}" for i in range(1, 12)) + ")**40", "would expand to"),
    ("1e999", "not finite"),
    ("0/0", "not a finite number"),
    ("D/0", "not a finite number"),
    ("sqrt(1, 2)", "takes 1 argument, not 2"),
    ("sqrt(sqrt(D, 1))", "takes 1 argument"),
    ("k_p & D", "joins conditions"),
    ("(k_p > 0) + 1", "not conditions or lists"),
    ("sqrt([D])", "not conditions or lists"),
    ("1j", "only numbers"),
    ("D\x00", "unexpected character"),
])
def test_refuses_runaway_or_meaningless_text(text, message):
    with pytest.raises(ExpressionError, match=message):
        parse_expression(text, MORE)


def test_a_nested_error_is_said_once():
    with pytest.raises(ExpressionError) as err:
        parse_expression("sqrt(sqrt(sqrt(q)))", MORE, "answer bound")
    assert str(err.value).count("answer bound") == 1 and "sqrt()" not in str(err.value)
