"""What every writer of the notes shares: page names and anchors, verdicts in words, which steps a
page shows and which it points back to, the notes' opening sentence.

Nothing here knows a format: each writer (:mod:`.markdown`, :mod:`.html`, :mod:`.latex`,
:mod:`.notebook`) turns these pieces into its own markup.
"""

from __future__ import annotations

import json



def page_name(slug: str) -> str:
    """The file name (without suffix) of a topic's page: ``first-order--pd``."""
    return slug.replace("/", "--")


def anchor(cid: str) -> str:
    """The fragment that links to a claim: ``first-order-pd-closed-loop``."""
    return cid.replace("/", "-")


_SYMBOLIC = {"proved": "Proved", "refuted": "Refuted", "unproved": "Not proved"}


def verdict_line(c: dict) -> str:
    """A claim's verdict in one short sentence: ``Proved; the simulation agrees (5 draws, seed 0).``

    >>> verdict_line({"passed": True, "symbolic": "proved",
    ...               "numeric": {"status": "passed", "tolerance": 1e-6, "draws": 5, "seed": 0}})
    'Proved; the simulation agrees (5 draws, seed 0).'
    """
    n = c["numeric"]
    said = _SYMBOLIC.get(c["symbolic"], c["symbolic"])
    runs = f"{n['draws']} draw{'s' if n['draws'] != 1 else ''}, seed {n['seed']}"
    simulation = {"passed": f"the simulation agrees ({runs})", "failed": f"the simulation disagrees ({runs})",
                  "skipped": "not simulated"}.get(n["status"], n["status"])
    if c.get("symbolic_only"):
        return f"{said}; symbolic only: some quantity is not simulated."
    return f"{said}; {simulation}." if c["passed"] else f"Failed: {said.lower()}; {simulation}."


def status_class(c: dict) -> str:
    return "passed" if c["passed"] else "symbolic-only" if c.get("symbolic_only") else "failed"


def verdict_word(c: dict) -> str:
    """A claim's verdict in a word or two, for a table: ``proved``, ``checked`` (simulated, not
    proved), ``failed``.

    >>> verdict_word({"passed": True, "symbolic": "proved", "numeric": {"status": "passed"}})
    'proved'
    """
    if "symbolic" not in c:
        return "not checked"
    if c.get("symbolic_only"):
        return "proved, symbolic only"
    if not c["passed"]:
        return "failed"
    return "proved" if c["symbolic"] == "proved" else "checked by simulation"


def quantity_check(q: dict) -> str:
    """How one quantity was checked: ``proved; simulated within 1e-06``."""
    symbolic = {"proved": "proved", "refuted": "refuted", "unproved": "not proved"}.get(q["symbolic"], q["symbolic"])
    numeric = {"passed": q.get("summary") or f"simulated within {q['tolerance']:g}",
               "failed": "the simulation disagrees", "skipped": "not simulated"}.get(q["numeric"], q["numeric"])
    return f"{symbolic}; {numeric}"


def holds(value) -> str:
    return {True: "Holds", False: "Does not hold", None: "Undecided"}[value]


def has_verdict(c: dict) -> bool:
    return "symbolic" in c


def all_audits(data: dict) -> list:
    """``(topic, claim)`` for every claim that carries an audit, in lecture order."""
    return [(t, c) for t in data["topics"] for c in t["claims"] if c["audit"]]


def audits_title(data: dict) -> str:
    """The heading of the audits: the lecture's notes set its words against the analysis; one's
    own derivations' notes have readings checked."""
    return "Where the lecture is imprecise" if _is_lecture(data) else "Readings checked"


def _is_lecture(data: dict) -> bool:
    return any(t.get("lecture", True) for t in data["topics"])


def stated_as(topic: dict) -> str:
    """What a claim's own form is called: the lecture's, or the statement's in one's own notes."""
    return "the lecture's form" if topic.get("lecture", True) else "as stated"


def distinct_loops(topic: dict) -> list:
    """The distinct loops of a topic's claims, in order of first use."""
    seen, out = set(), []
    for c in topic["claims"]:
        key = json.dumps(c["loop"], sort_keys=True)
        if key not in seen:
            seen.add(key)
            out.append(c["loop"])
    return out


def capitalised(prose: dict) -> dict:
    """Prose with its first letter a capital (a plant's name opening a sentence)."""
    parts = [dict(p) for p in prose["parts"]]
    if parts and "text" in parts[0]:
        parts[0]["text"] = parts[0]["text"][:1].upper() + parts[0]["text"][1:]
    return {"plain": prose["plain"][:1].upper() + prose["plain"][1:], "parts": parts}


def derivations(topic: dict | None, claims: list) -> dict:
    """For each claim id, its derivation as the pieces a page shows, in order:
    ``("steps", first, steps)``, steps numbered from ``first``, or ``("same", first, last, source)``,
    a sentence saying that steps ``first`` to ``last`` are shown already: ``source`` is ``"loop"``
    (they close the loop, under "The loop") or the earlier claim that has the same steps at the same
    places. That happens on a topic page (``topic`` given) only; a claim alone shows every step.

    >>> step = {"text": "t", "math": None}
    >>> a, b = {"id": "a", "steps": [step, step], "loop_steps": 1}, {"id": "b", "steps": [step, step, step]}
    >>> [piece[:3] for piece in derivations({}, [a, b])["b"]]  # b's first two steps are a's
    [('same', 1, 2), ('steps', 3, [{'text': 't', 'math': None}])]
    """
    out, earlier = {}, []
    for c in claims:
        steps = c["steps"]
        where = []  # for each step: "loop", an earlier claim, or None (shown here)
        for i, s in enumerate(steps):
            if topic is None:
                where.append(None)
            elif i < c.get("loop_steps", 0):
                where.append("loop")
            else:
                where.append(next((e for e in earlier if i < len(e["steps"]) and e["steps"][i] == s), None))
        pieces, i = [], 0
        while i < len(steps):
            j = i
            while j + 1 < len(steps) and where[j + 1] is where[i]:
                j += 1
            pieces.append(("steps", i + 1, steps[i:j + 1]) if where[i] is None else ("same", i + 1, j + 1, where[i]))
            i = j + 1
        out[c["id"]] = pieces
        earlier.append(c)
    return out


def same_words(first: int, last: int, source) -> tuple:
    """``(before, name, after)``: the sentence that points to steps shown already, around the name
    of where they are (a link in each format)."""
    if source == "loop":
        steps = f"Step {first} closes" if first == last else f"Steps {first} to {last} close"
        return f"{steps} the loop (under ", "The loop", ", above)."
    steps = f"Step {first} is that" if first == last else f"Steps {first} to {last} are those"
    return f"{steps} of ", source["heading"], ", above."


def ranges(c: dict) -> list:
    return [(p, f"{p['low']:g}", f"{p['high']:g}") for p in c["parameters"]]


def plural(n: int, word: str) -> str:
    return f"{n} {word}{'' if n == 1 else 's'}"


def settings_lines(settings: dict) -> list:
    return [f"seed {settings['seed']}, {plural(settings['draws'], 'draw')} per claim; each numerical check "
            "passes within the tolerance it names"]


def intro(data: dict) -> str:
    n = sum(len(t["claims"]) for t in data["topics"])
    what = "the lecture's claims" if _is_lecture(data) else "the claims"
    return (f"{plural(len(data['topics']), 'topic')}, {plural(n, 'claim')}: {what} derived with SymPy, step by step, "
            "and each checked by simulation at random admissible parameters. Built by controlproofs notes from the "
            "derivations; rebuild rather than edit.")

def audit_name(topic: dict | None) -> str:
    return "Where the lecture is imprecise" if (topic or {}).get("lecture", True) else "Readings checked"
