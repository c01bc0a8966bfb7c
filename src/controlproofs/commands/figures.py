"""``controlproofs figures``: the figures as PNG and SVG."""

from __future__ import annotations

from ..errors import InputError
from .common import _out


def _cmd_figures(args) -> int:
    from ..portraits import figure_names, get_figure

    names = figure_names()
    chosen = [n for n in names if not args.names or any(n == g or n.startswith(g.rstrip("/") + "/") for g in args.names)]
    if args.names and not chosen:
        raise InputError(f"no figure matches {' '.join(args.names)}; figures are {', '.join(names)}")
    if args.list:
        _out("\n".join(chosen))
        return 0
    from ..files import output_folder

    folder = output_folder(args.out)
    from ..plotting import plot_figure, save_figure

    for name in chosen:
        try:
            paths = save_figure(plot_figure(get_figure(name)), folder / name.replace("/", "--"))
        except OSError as err:
            raise InputError(f"--out {args.out!r}: cannot write {name} ({err.strerror or err})") from None
        for path in paths:
            _out(str(path))
    return 0
