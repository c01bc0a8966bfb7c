"""``.. controlproofs-notation::``: what a student types beside what the notes print, each row read
by the safe reader with a claim's symbols and typeset by the notes' own typesetter, so the table
shows what the program does, not what someone wrote it does.

.. code-block:: rst

   .. controlproofs-notation::
      :claim: first-order/pd/ultimate-bound

      D/(k_p*(1 + k_d))
      k_p v
"""

from __future__ import annotations


def rows(claim_id: str, typed: list) -> list:
    """``(typed, read, latex, readings)`` for each line typed: the text, the expression the safe
    reader makes of it (SymPy's syntax), its LaTeX in the notes' notation, and where the text was
    read in the notes' notation (``k_1 as k1``)."""
    import sympy as sp

    import controlproofs as cp
    from controlproofs.typeset import latex

    symbols = cp.get_claim(claim_id).symbols
    out = []
    for text in typed:
        readings = []
        expr = cp.parse_expression(text, symbols, readings=readings)
        out.append((text, sp.sstr(expr), latex(expr), readings))
    return out


def _directive():
    from docutils import nodes
    from docutils.parsers.rst import Directive, directives

    class NotationDirective(Directive):
        has_content = True
        option_spec = {"claim": directives.unchanged_required}

        def run(self):
            claim = self.options.get("claim")
            if not claim:
                raise self.error("controlproofs-notation needs :claim: (whose symbols the rows use)")
            try:
                found = rows(claim, [line.strip() for line in self.content if line.strip()])
            except Exception as err:  # a row that does not read is an error of the page
                raise self.error(f"controlproofs-notation: {err}") from None
            table = nodes.table()
            group = nodes.tgroup(cols=3)
            table += group
            for width in (3, 3, 2):
                group += nodes.colspec(colwidth=width)
            head = nodes.thead()
            group += head
            row = nodes.row()
            for title in ("A student types", "It is read as", "The notes print"):
                row += nodes.entry("", nodes.paragraph(text=title))
            head += row
            body = nodes.tbody()
            group += body
            for typed, read, tex, _ in found:
                row = nodes.row()
                row += nodes.entry("", nodes.paragraph("", "", nodes.literal(text=typed)))
                row += nodes.entry("", nodes.paragraph("", "", nodes.literal(text=read)))
                row += nodes.entry("", nodes.paragraph("", "", nodes.math(text=tex)))
                body += row
            return [table]

    return NotationDirective


def setup(app):
    app.add_directive("controlproofs-notation", _directive())
    return {"parallel_read_safe": True, "parallel_write_safe": True}
