"""The two kinds of failure a vtirun command reports, and their exit codes.

Every error the package raises on purpose is one of these, so a command (or a batch
driver) can tell "the input cannot be used" from "the run failed" without knowing
which module raised it. This module imports nothing from the package.
"""

from __future__ import annotations


class InputError(Exception):
    """A scenario, sweep or data file that cannot be used: exit code 2.

    The message names the file, the key (or line) and the problem.
    """

    exit_code = 2


class NumericalFailure(RuntimeError):
    """A valid scenario whose run failed numerically (no static contact, a diverged
    step, a wheel off its rail): exit code 1."""

    exit_code = 1
