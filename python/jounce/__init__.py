"""jounce: event-driven simulation of piecewise-smooth suspensions, from Python.

    import jounce
    car = jounce.Model.preset("full-car-pwl")
    r = jounce.simulate(car, ic={"z": 0.1}, t_end=5)
    r.t, r.y, r["z"], r.events, r.stats

A binding over libjounce's public C API (docs/python.md): the runs release the GIL, so
threads run in parallel; errors raise InputError (what the command line reports with exit
status 2) or SolverError (exit status 3) with the same message.
"""
from . import _jounce
from ._analysis import NNM, Modes, Settle, modes, nnm, settle
from ._forced import Frc, Ride, frc, ride
from ._model import Model, presets
from ._run import EVENT, GRID, Event, Events, Result, RunWarning, simulate
from ._sweep import sweep

Error = _jounce.Error
InputError = _jounce.InputError
SolverError = _jounce.SolverError
__version__ = _jounce.version


def integrators():
    """The integrator names simulate() takes (besides "auto")."""
    return list(_jounce.integrators())


__all__ = ["Model", "presets", "integrators", "simulate", "Result", "Events", "Event", "GRID",
           "EVENT", "modes", "Modes", "nnm", "NNM", "settle", "Settle", "sweep", "ride", "Ride",
           "frc", "Frc", "Error", "InputError", "SolverError", "RunWarning"]
