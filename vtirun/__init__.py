"""vtirun: batch study runner for railway vehicle-track interaction.

``vtirun.simulate(scenario) -> Result`` runs one scenario (a
:class:`vtirun.config.schema.Scenario` or the path of a YAML file).
"""

__version__ = "0.2.0"


def simulate(scenario, progress=None):
    """Run one scenario; see :func:`vtirun.runner.simulate`."""
    from vtirun.runner import simulate as _simulate

    return _simulate(scenario, progress)


__all__ = ["__version__", "simulate"]
