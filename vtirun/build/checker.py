"""The problems found while building a model from a scenario, each with its YAML line."""

from __future__ import annotations

from vtirun.config.errors import line_of
from vtirun.config.yamlsource import YamlSource
from vtirun.errors import Problem, ScenarioError


class Checker:
    """Collects problems with their YAML lines."""

    def __init__(self, source: YamlSource | None):
        self.source = source
        self.problems: list[Problem] = []

    def add(self, path: tuple, message: str):
        src = self.source
        line = line_of(src, tuple(path)) if src is not None else None
        self.problems.append(Problem(src.file if src else None, tuple(path), line, message))

    def raise_if_any(self):
        if self.problems:
            raise ScenarioError(self.problems)
