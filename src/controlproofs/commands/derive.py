"""``controlproofs derive``: a claim's proof steps, as text, LaTeX or JSON."""

from __future__ import annotations

import json

from .common import _out


def _cmd_derive(args) -> int:
    from ..registry import find_claims
    from ..render import render_derivation_text
    from ..report import claim_notes, derivation_dict

    fmt = "json" if args.json else args.format
    claims = find_claims([args.id])
    if fmt == "latex":
        # a fragment for the notes' preamble (docs/notes/preamble.tex)
        from ..writers.latex import render_tex_claim

        _out("\n".join(render_tex_claim(claim_notes(c)) for c in claims), end="")
        return 0
    data = [derivation_dict(c) for c in claims]
    if fmt == "json":
        _out(json.dumps(data[0] if len(data) == 1 else data, indent=2))
    else:
        _out("\n".join(render_derivation_text(d) for d in data), end="")
    return 0
