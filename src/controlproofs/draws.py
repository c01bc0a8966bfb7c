"""The settings of a run's random parameter draws: the seed, how many, and their validation.

Light on purpose (no SymPy, no NumPy): the CLI and the pytest plugin check these before any work.
"""

from __future__ import annotations

import numbers

from .errors import InputError

DEFAULT_SEED = 0
DEFAULT_DRAWS = 5
#: The most draws one check may ask for (a condition check multiplies them by its draw factor).
MAX_DRAWS = 200


def validate_run(seed, draws, seed_option: str = "--seed", draws_option: str = "--draws") -> None:
    """Raise for a ``seed`` or ``draws`` that a check cannot use (``TypeError`` for the wrong
    type, :class:`InputError` for a value out of range, naming the option).

    >>> validate_run(0, 5)
    >>> validate_run(-5, 5)
    Traceback (most recent call last):
    ...
    controlproofs.errors.InputError: --seed -5: must be a whole number from 0 to 2**63 - 1
    """
    if isinstance(seed, bool) or not isinstance(seed, numbers.Integral):
        raise TypeError(f"seed must be a whole number, not {type(seed).__name__} {seed!r}")
    if not 0 <= seed < 2 ** 63:
        raise InputError(f"{seed_option} {seed}: must be a whole number from 0 to 2**63 - 1")
    if isinstance(draws, bool) or not isinstance(draws, numbers.Integral):
        raise TypeError(f"draws must be a whole number, not {type(draws).__name__} {draws!r}")
    if not 1 <= draws <= MAX_DRAWS:
        raise InputError(f"{draws_option} {draws}: must be from 1 to {MAX_DRAWS}")
