"""What every command shares: printing that escapes every control character, ``NAME=VALUE``
options, the progress bar, and the checks of the tolerance and executor options."""

from __future__ import annotations

import math
import re
import sys

from ..errors import InputError

_CONTROL = re.compile(r"[\x00-\x08\x0b-\x1f\x7f-\x9f\u061c\u200e\u200f\u2028\u2029\u202a-\u202e\u2066-\u2069]")


def safe(text: str) -> str:
    """``text`` with every control character (ANSI, OSC, backspace, bidirectional overrides)
    written as a visible escape, so that nothing printed can hide or rewrite other output.

    >>> print(safe("D/(2*k_p) \\x1b[8m"))
    D/(2*k_p) \\x1b[8m
    """
    return _CONTROL.sub(lambda m: f"\\x{ord(m.group()):02x}" if ord(m.group()) < 0x100 else f"\\u{ord(m.group()):04x}",
                        text)


def _out(text: str, end: str = "\n") -> None:
    sys.stdout.write(safe(text) + end)
    sys.stdout.flush()


def _err(text: str) -> None:
    sys.stderr.write(safe(text) + "\n")
    sys.stderr.flush()


def _pairs(items, what: str) -> dict:
    out = {}
    for item in items or ():
        name, sep, value = item.partition("=")
        if not sep or not name.strip() or not value.strip():
            raise InputError(f"{what} {item!r}: expected NAME=VALUE")
        if name.strip() in out:
            raise InputError(f"{what} {name.strip()!r} is given twice; give it once")
        out[name.strip()] = value.strip()
    return out


def _number(text: str) -> float | None:
    """``text`` as a number: a decimal (``1.5``, ``2e-3``) or a ratio as a teacher writes one
    (``3/2``); None for anything else."""
    from fractions import Fraction

    try:
        return float(text)
    except ValueError:
        pass
    try:
        return float(Fraction(text))
    except (ValueError, ZeroDivisionError, OverflowError):
        return None


def _numbers(items, what: str) -> dict:
    out = {}
    for name, text in _pairs(items, what).items():
        value = _number(text)
        if value is None:
            raise InputError(f"{what} {name}: {text!r} is not a number (a decimal, or a ratio such as 3/2)")
        if not math.isfinite(value):
            raise InputError(f"{what} {name}={text!r}: not a finite number")
        out[name] = value
    return out


class _Progress:
    """A bar ``[#####     ] 12/44 id`` on stderr, rewritten in place, only when stderr is a terminal
    (never in piped output or JSON)."""

    WIDTH = 24

    def __init__(self, total: int, enabled: bool):
        self.total, self.enabled, self.done = total, enabled and sys.stderr.isatty(), 0

    def step(self, cid: str) -> None:
        self.done += 1
        if self.enabled:
            filled = self.WIDTH * self.done // max(self.total, 1)
            bar = "#" * filled + " " * (self.WIDTH - filled)
            sys.stderr.write(f"\r\x1b[K[{bar}] {self.done}/{self.total} {safe(cid)}")
            sys.stderr.flush()

    def clear(self) -> None:
        if self.enabled:
            sys.stderr.write("\r\x1b[K")
            sys.stderr.flush()


def _tolerance(args) -> dict:
    if args.exact and args.rtol is not None:
        raise InputError("--exact and --rtol say different things; give one")
    if args.rtol is not None and not (math.isfinite(args.rtol) and 0 < args.rtol < 1):
        raise InputError(f"--rtol {args.rtol:g}: a relative tolerance between 0 and 1 (1e-3)")
    return {"exact": args.exact, "rtol": args.rtol}


def _check_executor(args) -> None:
    if args.jobs is not None and not 1 <= args.jobs <= 64:
        raise InputError(f"--jobs {args.jobs}: must be from 1 to 64")
    if args.executor == "dask" and not args.scheduler:
        raise InputError("--executor dask needs --scheduler ADDRESS (tcp://host:8786)")
    if args.scheduler and args.executor != "dask":
        raise InputError("--scheduler is for --executor dask")


def _one_line(err: BaseException) -> str:
    text = " ".join(str(err).split())
    return text if len(text) <= 400 else text[:397] + "..."
