"""Read scenario YAML while remembering the line of every key.

The data is what ``yaml.safe_load`` would give (plain dicts, lists and
scalars with YAML 1.1 typing, anchors, aliases and ``<<`` merge keys), except
that a key given twice in one mapping is an error instead of silently
keeping the last value, and that merging a mapping which itself merges
others follows the YAML merge rules (PyYAML can let a value from the inner
merge win over a key written in the merged mapping). Alongside the data, :class:`YamlSource` keeps the
line of each key path so that later errors (see
:func:`vtirun.config.errors.from_validation_error`) can point into the file.

Every failure is raised as a :class:`~vtirun.config.errors.ScenarioError`
with one problem naming the file and, when known, the line.

Hostile documents are refused before they cost time or memory (limits of
:mod:`vtirun.limits`): a file larger than ``yaml_mb``, nesting deeper than
``yaml_depth`` (checked while composing, and again with aliases followed), more
than ``yaml_values`` values once aliases are expanded (a "billion laughs" is
counted over the shared nodes in linear time, never expanded), and a list
longer than ``list_length``. The document's own ``limits:`` block may raise the
last two.
"""

from __future__ import annotations

import os
from dataclasses import dataclass
from typing import Any, Callable

import yaml

from vtirun import limits as _limits
from vtirun.errors import Path, Problem, ScenarioError
from vtirun.units import excerpt

__all__ = ["YamlSource", "load_yaml", "parse_yaml"]

_MAP_TAG = "tag:yaml.org,2002:map"
_SEQ_TAG = "tag:yaml.org,2002:seq"
_MERGE_TAG = "tag:yaml.org,2002:merge"


@dataclass(frozen=True)
class YamlSource:
    """Data read from a YAML document, with the line of each key path.

    ``data`` is the top-level mapping. ``file`` is the file it came from, or
    ``None`` for text given directly. ``lines`` maps a key path (a tuple of
    mapping keys and list indices, as in ``("track", "sleepers", 3)``) to a
    1-based line: for a mapping key the line of the key, for a list item the
    line where the item starts, and for ``()`` the line where the top-level
    mapping starts. A value reached through an alias or a merge key has the
    lines where it is written, i.e. of the anchored node.
    """

    data: Any
    file: str | None
    lines: dict[Path, int]


def load_yaml(path: str | os.PathLike[str]) -> YamlSource:
    """Read the YAML scenario file at ``path`` (UTF-8 text)."""
    from vtirun.io.text import InputFileError, read_input

    file = os.fsdecode(path)
    try:
        text = read_input(path, "file", limit="yaml_mb")
    except InputFileError as exc:
        raise _error(file.replace("\x00", "\\0"), exc.line, exc.reason) from None
    return parse_yaml(text, file)


def parse_yaml(text: str, file: str | None = None) -> YamlSource:
    """Read a YAML scenario from ``text``; ``file`` names it in error messages."""
    limit = _limits.environment().get("yaml_depth", _limits.LIMITS["yaml_depth"][0])
    try:
        loader = _Loader(text, int(limit))
    # The loader checks a str for unprintable characters when it is created.
    except yaml.reader.ReaderError as exc:
        line = text.count("\n", 0, exc.position) + 1
        raise _error(file, line, f"invalid YAML: character #x{exc.character:04x} is not allowed") from None
    try:
        root = loader.get_single_node()
        if root is None:
            raise _error(file, None, "the scenario is empty; expected a mapping of keys")
        if not (isinstance(root, yaml.MappingNode) and root.tag == _MAP_TAG):
            raise _error(file, _line(root), f"expected a mapping of keys at the top level, got {_kind(root)}")
        limits = _limits.resolve(_peek_limits(root))
        _check_size(root, file, int(limits["yaml_values"]), int(limits["yaml_depth"]))
        lines: dict[Path, int] = {(): _line(root)}
        data = _Builder(loader, file, int(limits["list_length"])).build(root, (), lines)
    except _TooDeep as exc:
        raise _error(file, exc.line, f"the YAML nests deeper than {exc.limit} levels "
                     f"({_limits.how_to_raise('yaml_depth')})") from None
    except RecursionError:
        raise _error(file, None, "the YAML nests too deeply to be read") from None
    except yaml.MarkedYAMLError as exc:
        mark = exc.problem_mark or exc.context_mark
        message = exc.problem
        if exc.context:
            started = f" (from line {exc.context_mark.line + 1})" if exc.context_mark else ""
            message = f"{exc.context}{started}: {exc.problem}"
        if len(message) > 160:  # the problem may quote a name of any length
            message = message[:157] + "..."
        raise _error(file, mark.line + 1 if mark else None, f"invalid YAML: {message}") from None
    finally:
        loader.dispose()
    return YamlSource(data, file, lines)


class _TooDeep(Exception):
    def __init__(self, line: int | None, limit: int):
        self.line, self.limit = line, limit


class _Loader(yaml.SafeLoader):
    """PyYAML's safe loader with a limit on the nesting depth: its composer is
    recursive, so a deep document would otherwise end in a RecursionError."""

    def __init__(self, stream: str, max_depth: int) -> None:
        super().__init__(stream)
        self.max_depth, self.depth = max_depth, 0

    def compose_node(self, parent, index):
        self.depth += 1
        try:
            if self.depth > self.max_depth:
                raise _TooDeep(self.peek_event().start_mark.line + 1, self.max_depth)
            return super().compose_node(parent, index)
        finally:
            self.depth -= 1


def _peek_limits(root: yaml.MappingNode) -> dict[str, float]:
    """The ``limits:`` mapping of the document, read from its nodes before the
    document is built (its values that are not positive numbers are left to
    the schema to report)."""
    out: dict[str, float] = {}
    for key, value in root.value:
        if isinstance(key, yaml.ScalarNode) and key.value == "limits" and isinstance(value, yaml.MappingNode):
            for k, v in value.value:
                if isinstance(k, yaml.ScalarNode) and isinstance(v, yaml.ScalarNode) and k.value in _limits.LIMITS:
                    try:
                        number = float(v.value)
                    except ValueError:
                        continue
                    if number > 0 and number != float("inf"):
                        out[k.value] = number
    return out


def _check_size(root: yaml.Node, file: str | None, max_values: int, max_depth: int) -> None:
    """Count the values of the document with its aliases expanded, and its depth
    through them, without expanding anything: each node is visited once and its
    size and depth kept (an alias is a second reference to the same node)."""
    size: dict[int, int] = {}
    depth: dict[int, int] = {}
    stack: list[tuple[yaml.Node, bool]] = [(root, False)]
    while stack:
        node, done = stack.pop()
        key = id(node)
        if isinstance(node, yaml.ScalarNode):
            size[key], depth[key] = 1, 1
            continue
        children = ([n for pair in node.value for n in pair] if isinstance(node, yaml.MappingNode)
                    else list(node.value))
        if done:
            size[key] = 1 + sum(size[id(c)] for c in children)
            depth[key] = 1 + max((depth[id(c)] for c in children), default=0)
            if size[key] > max_values:
                raise _error(file, _line(node), f"the YAML holds more than {max_values} values with its aliases "
                             f"expanded ({_limits.how_to_raise('yaml_values')})")
            if depth[key] > max_depth:
                raise _error(file, _line(node), f"the YAML nests deeper than {max_depth} levels through its "
                             f"aliases ({_limits.how_to_raise('yaml_depth')})")
            continue
        if key in size:
            continue
        if key in depth:  # on the stack and not finished: an alias inside its own anchor
            raise _error(file, _line(node), "an alias may not refer to a node that contains it")
        depth[key] = -1  # in progress
        stack.append((node, True))
        for child in children:
            if id(child) not in size:
                if depth.get(id(child)) == -1:
                    raise _error(file, _line(child), "an alias may not refer to a node that contains it")
                stack.append((child, False))


def _error(file: str | None, line: int | None, message: str, path: Path = ()) -> ScenarioError:
    return ScenarioError([Problem(file, path, line, message)])


def _line(node: yaml.Node) -> int:
    return node.start_mark.line + 1


def _kind(node: yaml.Node) -> str:
    if isinstance(node, yaml.SequenceNode):
        return "a list"
    if isinstance(node, yaml.MappingNode):
        return f"a mapping tagged {node.tag}"
    return f"the value {excerpt(node.value)}"


class _Builder:
    """Builds plain Python data from a composed node tree, recording lines.

    Scalars and explicitly tagged collections (``!!set``, ``!!omap``, ...)
    are left to the SafeLoader's constructor, so typing is exactly that of
    ``yaml.safe_load``; plain mappings and lists are walked here to know the
    key path of every node. Lines go into the ``lines`` dict passed along,
    which lets a merged mapping be built on the side first.
    """

    def __init__(self, loader: yaml.SafeLoader, file: str | None, max_list: int | None = None) -> None:
        self.loader = loader
        self.file = file
        self.max_list = max_list
        # Collection nodes being built, to catch an alias inside its own anchor.
        self.open: set[int] = set()

    def build(self, node: yaml.Node, path: Path, lines: dict[Path, int]) -> Any:
        build: Callable[..., Any]
        if isinstance(node, yaml.MappingNode) and node.tag == _MAP_TAG:
            build = self._mapping
        elif isinstance(node, yaml.SequenceNode) and node.tag == _SEQ_TAG:
            build = self._sequence
        else:
            return self._construct(node, path)
        if id(node) in self.open:
            raise _error(self.file, _line(node), "an alias may not refer to a node that contains it", path)
        self.open.add(id(node))
        try:
            return build(node, path, lines)
        finally:
            self.open.discard(id(node))

    def _construct(self, node: yaml.Node, path: Path) -> Any:
        try:
            return self.loader.construct_object(node, deep=True)
        # SafeConstructor lets the ValueError of e.g. `!!int abc` through.
        except ValueError as exc:
            reason = str(exc) if len(str(exc)) <= 100 else str(exc)[:97] + "..."
            raise _error(self.file, _line(node), f"invalid {excerpt(node.tag)[1:-1]} value: {reason}", path) from None

    def _sequence(self, node: yaml.SequenceNode, path: Path, lines: dict[Path, int]) -> list[Any]:
        if self.max_list is not None and len(node.value) > self.max_list:
            raise _error(self.file, _line(node), f"a list of {len(node.value)} items is longer than the limit of "
                         f"{self.max_list} ({_limits.how_to_raise('list_length')})", path)
        items = []
        for index, item in enumerate(node.value):
            lines[path + (index,)] = _line(item)
            items.append(self.build(item, path + (index,), lines))
        return items

    def _mapping(self, node: yaml.MappingNode, path: Path, lines: dict[Path, int]) -> dict[Any, Any]:
        own: dict[Any, tuple[yaml.Node, yaml.Node]] = {}
        sources: list[yaml.Node] = []
        for key_node, value_node in node.value:
            if key_node.tag == _MERGE_TAG:
                sources += value_node.value if isinstance(value_node, yaml.SequenceNode) else [value_node]
                continue
            key = self._key(key_node, path)
            if key in own:
                message = f"duplicate key {excerpt(key)} (first given on line {_line(own[key][0])})"
                raise _error(self.file, _line(key_node), message, path + (key,))
            own[key] = (key_node, value_node)

        # YAML merge rules: keys written in the mapping win over merged ones,
        # and among merged mappings the first listed wins.
        result: dict[Any, Any] = {}
        for source in sources:
            if not (isinstance(source, yaml.MappingNode) and source.tag == _MAP_TAG):
                message = f"'<<' merges a mapping or a list of mappings, not {_kind(source)}"
                raise _error(self.file, _line(source), message, path)
            source_lines: dict[Path, int] = {}
            for key, value in self.build(source, path, source_lines).items():
                if key not in own and key not in result:
                    result[key] = value
                    lines.update({p: n for p, n in source_lines.items() if p[len(path)] == key})
        for key, (key_node, value_node) in own.items():
            lines[path + (key,)] = _line(key_node)
            result[key] = self.build(value_node, path + (key,), lines)
        return result

    def _key(self, node: yaml.Node, path: Path) -> Any:
        if not isinstance(node, yaml.ScalarNode):
            raise _error(self.file, _line(node), f"a key must be a plain value, not {_kind(node)}", path)
        return self._construct(node, path)
