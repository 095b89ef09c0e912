"""jounce.Model: a preset, a model file or INI text, with `section.key=value` overrides.

A Model remembers where it came from and its overrides in order, and holds the loaded C
model. model.set() loads the model again with one more override, exactly as the command
line's --set does, so a bad key or value fails at once, with the library's message, and leaves
the model as it was. The loaded C model is immutable: a run in another thread keeps the one it
started with.
"""
import math
import numbers
import os

import numpy as np

from . import _check, _jounce

InputError = _jounce.InputError


def presets():
    """The built-in presets as {name: summary}."""
    return dict(_jounce.presets())


class Model:
    """A model in the mechanical form; make one with Model.preset, from_file or from_ini."""

    def __init__(self, *_args, **_kw):
        raise TypeError("use jounce.Model.preset(name), .from_file(path) or .from_ini(text)")

    @classmethod
    def _load(cls, name, ini_text, source, sets, linearized):
        c = _jounce.load(name, ini_text, source, tuple(sets), bool(linearized))
        self = object.__new__(cls)
        self._spec = (name, ini_text, source, bool(linearized))
        self._sets = list(sets)
        self._c = c
        return self

    @classmethod
    def preset(cls, name, linearized=False):
        """A built-in preset (jounce.presets() lists them); linearized: its linearised twin."""
        name = _check.text("name", name)
        if name not in presets():
            raise InputError(f"unknown preset '{name}'; the presets are {', '.join(presets())}")
        return cls._load(name, None, name, (), _flag("linearized", linearized))

    @classmethod
    def from_file(cls, path, linearized=False):
        """An INI model file (the format of docs/models.md, `jounce show` writes one)."""
        if isinstance(path, os.PathLike):
            path = os.fspath(path)
        path = _check.text("path", path)
        if path in presets():  # the library takes a bare preset name for the preset
            path = os.path.join(".", path)
        return cls._load(path, None, path, (), _flag("linearized", linearized))

    @classmethod
    def from_ini(cls, text, source="<ini>", linearized=False):
        """INI text held in memory; `source` names it in messages."""
        text = _check.text("text", text)
        source = _check.text("source", source)
        return cls._load(None, text, source, (), _flag("linearized", linearized))

    def set(self, key, value):
        """Overrides `section.key` (as `jounce --set section.key=value`); returns the model."""
        key = _check.text("key", key)
        if not key or "=" in key or any(ch in key for ch in "\n\r"):
            raise InputError(f"--set {key}: expected SECTION.KEY, e.g. damper.c1_rebound")
        entry = f"{key}={_value_text(key, value)}"
        name, ini_text, source, linearized = self._spec
        self._c = _jounce.load(name, ini_text, source, tuple(self._sets + [entry]), linearized)
        self._sets.append(entry)
        return self

    def copy(self):
        """An independent model with the same source and overrides."""
        new = object.__new__(type(self))
        new._spec, new._sets, new._c = self._spec, list(self._sets), self._c
        return new

    def linearized(self):
        """The linearised twin (linear springs, mean linear dampers), overrides kept."""
        name, ini_text, source, _ = self._spec
        return type(self)._load(name, ini_text, source, self._sets, True)

    @property
    def _guard_array(self):
        """The guard names as an object array (events index it)."""
        return np.array(list(self._c.guards) or [""], dtype=object)

    @property
    def states(self):
        """State names in order: positions, then velocities (`_dot`)."""
        return list(self._c.states)

    @property
    def coords(self):
        return list(self._c.coords)

    @property
    def guards(self):
        """Guard names (one per piecewise damper or contact): the events' `guard` column."""
        return list(self._c.guards)

    @property
    def name(self):
        return self._c.name

    @property
    def type(self):
        return self._c.type

    @property
    def overrides(self):
        return list(self._sets)

    @property
    def is_linearized(self):
        return self._spec[3]

    def ini(self):
        """The resolved model as INI text (what `jounce show` prints)."""
        return self._c.ini()

    def energy(self, y):
        """Mechanical energy of each row of a (rows x 2 ndof) state array, J."""
        return self._c.energy(y)

    def __repr__(self):
        extra = "".join(f", set {s}" for s in self._sets)
        lin = ", linearized" if self._spec[3] else ""
        return f"<jounce.Model {self.name} ({self.type}, {len(self.states)} states{lin}{extra})>"


def _flag(name, value):
    if not isinstance(value, (bool, int)) or isinstance(value, int) and value not in (0, 1):
        raise InputError(f"{name}={_check._show(value)}: expected True or False")
    return bool(value)


def _value_text(key, value):
    """The override's value as the library parses it: floats by repr (the shortest text that
    reads back to the same double), ints in decimal, strings as given."""
    if isinstance(value, str):
        if "\0" in value or "\n" in value or "\r" in value:
            raise InputError(f"--set {key}: the value contains a line break or NUL")
        return value
    if isinstance(value, bool) or not isinstance(value, numbers.Real):
        raise InputError(f"--set {key}={_check._show(value)}: expected a number or a string")
    try:
        v = float(value)
    except (OverflowError, ValueError):
        v = math.nan
    if isinstance(value, numbers.Integral) and abs(v) < 1e15:
        return str(int(value))
    if not math.isfinite(v):
        raise InputError(f"--set {key}={_check._show(value)}: not a finite number")
    return repr(v)
