"""The writers of the notes, one a format, each over the same plain data.

The data is what :mod:`controlproofs.notes` collects (``{"settings", "topics"}``), each claim a
:func:`~controlproofs.report.claim_notes` dict with its maths already typeset and its prose in
parts (text, and maths in LaTeX and MathML: :func:`controlproofs.prose.forms`), so no writer
computes or imports SymPy: a rebuild from cached data is string work. Every output is a function
of the derivations alone: no dates, no paths of this machine, and no digits of a numerical error
(they move with the machine's round-off); two builds give the same bytes.

The pages read as lecture notes: a topic's title is the lecture's words, with its id as a small
anchor; the steps that close a loop, and the steps several claims share, are shown once; a
quantity whose derived form is the stated one is shown once.

- :mod:`.common`: what every format shares (page names, verdicts in words, which steps a page shows);
- :mod:`.markdown`, :mod:`.html`, :mod:`.latex`, :mod:`.notebook`: one format each;
- :mod:`.jupyter`: what a notebook shows of a claim, a verdict and an answer (HTML and LaTeX cells).
"""
