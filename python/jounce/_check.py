"""Argument checks shared by every entry point of the package.

Every value a user passes is converted here before it reaches C: numbers must be real and
finite (bool is refused, huge ints too) and lie in the range the command line allows, names
must be strings without NUL characters. A bad value raises jounce.InputError with one line
that names the keyword, worded like the command line's message for the same option.
"""
import math
import numbers
import operator

from . import _jounce

InputError = _jounce.InputError


def number(name, value, lo=-math.inf, hi=math.inf):
    """A finite float in [lo, hi]; the CLI's "--opt X: not a finite number" as "name=X: ..."."""
    if type(value) is float and lo <= value <= hi:  # the common cases first (ABCs are slow)
        return value
    if type(value) is int and -2**53 <= value <= 2**53 and lo <= value <= hi:
        return float(value)
    if isinstance(value, bool) or not isinstance(value, numbers.Real):
        raise InputError(f"{name}={_show(value)}: not a finite number")
    try:
        v = float(value)
    except (OverflowError, ValueError, TypeError):
        raise InputError(f"{name}={_show(value)}: not a finite number") from None
    if not math.isfinite(v):
        raise InputError(f"{name}={_show(value)}: not a finite number")
    if v < lo or v > hi:
        raise InputError(f"{name}={_show(value)}: out of range, allowed {lo:g} .. {hi:g}")
    return v


def integer(name, value, lo, hi):
    """An int in [lo, hi] (hi None: no upper end; an integral float such as 3.0 is refused: say
    what you mean)."""
    if isinstance(value, bool):
        raise InputError(f"{name}={_show(value)}: not an integer")
    try:
        v = operator.index(value)
    except TypeError:
        raise InputError(f"{name}={_show(value)}: not an integer") from None
    if v < lo or (hi is not None and v > hi):
        allowed = f"{lo} .. {hi}" if hi is not None else f"{lo} or more"
        raise InputError(f"{name}={_show(value)}: out of range, allowed {allowed}")
    return int(v)


def text(name, value):
    """A str without NUL characters."""
    if not isinstance(value, str):
        raise InputError(f"{name}={_show(value)}: expected a string")
    if "\0" in value:
        raise InputError(f"{name}: contains a NUL character")
    return value


def _show(value):
    """A value as a message shows it: short, one line."""
    try:
        s = repr(value)
    except Exception:  # a hostile __repr__ must not replace the message
        s = f"<{type(value).__name__}>"
    s = s.replace("\n", " ")
    return s if len(s) <= 60 else s[:57] + "..."
