"""``.. controlproofs-command:: NAME``: a command of the command line, documented from the parser
the program itself uses (its description, usage and every option with its help and default), so
the page cannot drift from ``controlproofs NAME --help``."""

from __future__ import annotations

import argparse


def _subcommands() -> argparse._SubParsersAction:
    from controlproofs.cli import _parser

    return next(a for a in _parser()._actions if isinstance(a, argparse._SubParsersAction))


def commands() -> dict:
    """``{name: subparser}`` of ``controlproofs``."""
    return dict(_subcommands().choices)


def _help(action: argparse.Action) -> str:
    text = action.help or ""
    if action.default not in (None, False, argparse.SUPPRESS) and "default" not in text and action.option_strings:
        text += f" (default: {action.default})"
    if action.choices:
        text = text.rstrip()
        text += ("" if not text or text.endswith((".", ")", ":")) else ".") + (" " if text else "")
        text += "One of: " + ", ".join(map(str, action.choices)) + "."
    return text


def epilog(parser) -> tuple:
    """``(examples, statuses)`` of a command's epilog: the command lines, and ``(code, meaning)``."""
    examples, statuses, section = [], [], None
    for line in (parser.epilog or "").splitlines():
        if line.endswith(":") and not line.startswith(" "):
            section = line[:-1]
        elif line.strip() and section == "examples":
            examples.append(line.strip())
        elif line.strip() and section == "exit status":
            code, _, what = line.strip().partition("  ")
            statuses.append((code, what.strip()))
    return examples, statuses


def _directive():
    """The directive's class, made when Sphinx loads the extension (docutils comes with Sphinx;
    :func:`commands` alone needs nothing but the program)."""
    from docutils import nodes
    from docutils.parsers.rst import Directive

    class CommandDirective(Directive):
        required_arguments = 1
        has_content = False

        def run(self):
            return _render(self, nodes)

    return CommandDirective


def _render(directive, nodes) -> list:
    """The nodes of one command's page: what it does, its usage, and every option."""
    name = directive.arguments[0]
    sub = _subcommands()
    found = dict(sub.choices)
    if name not in found:
        raise directive.error(f"controlproofs has no command {name!r} (it has {', '.join(found)})")
    parser = found[name]
    out = []
    about = parser.description or next((a.help for a in sub._choices_actions if a.dest == name), "")
    if about:
        out.append(nodes.paragraph(text=about))
    usage = parser.format_usage().replace("usage: ", "").strip()
    out.append(nodes.literal_block(usage, usage, language="none"))
    table = nodes.definition_list()
    for action in parser._actions:
        if isinstance(action, argparse._HelpAction):
            continue
        names = ", ".join(action.option_strings) or (action.metavar or action.dest)
        if action.option_strings and action.nargs != 0:
            names += " " + (action.metavar or action.dest.upper())
        item = nodes.definition_list_item()
        item += nodes.term("", "", nodes.literal(text=names))
        item += nodes.definition("", nodes.paragraph(text=_help(action)))
        table += item
    out.append(table)
    examples, statuses = epilog(parser)
    if examples:
        out.append(nodes.rubric(text="Examples"))
        out.append(nodes.literal_block("\n".join(examples), "\n".join(examples), language="bash"))
    if statuses:
        out.append(nodes.rubric(text="Exit status"))
        codes = nodes.definition_list()
        for code, what in statuses:
            item = nodes.definition_list_item()
            item += nodes.term("", "", nodes.literal(text=code))
            item += nodes.definition("", nodes.paragraph(text=what[:1].upper() + what[1:] + "."))
            codes += item
        out.append(codes)
    return out


def setup(app):
    app.add_directive("controlproofs-command", _directive())
    return {"parallel_read_safe": True, "parallel_write_safe": True}
