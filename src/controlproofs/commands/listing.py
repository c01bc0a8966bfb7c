"""``controlproofs list``: the claim ids and their statements."""

from __future__ import annotations

import json

from .common import _out


def _cmd_list(args) -> int:
    from ..registry import listing
    from ..render import render_list

    summaries = listing(args.ids)
    _out(json.dumps(summaries, indent=2) if args.json else render_list(summaries), end="\n" if args.json else "")
    return 2 if any(s.get("error") for s in summaries) else 0
