"""Scenario -> model: turn a validated scenario into the arrays the numerics take.

This is the one place that knows both the scenario schema and the model
constructors. Checks that need the assembled model (the vehicle must stay on
the track, the time step must resolve the contact, the files must be readable)
are made here and reported against the scenario's key path and line.
:func:`prepare` (in :mod:`vtirun.build.scenario`) is the entry point; the parts are
built by ``track``, ``vehicle``, ``irregularity`` and ``profiles`` (3-D contact).
"""

from vtirun.build.scenario import Prepared, prepare

__all__ = ["Prepared", "prepare"]
