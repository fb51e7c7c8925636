"""Scenario errors that point at the offending line of the YAML file.

Every problem found in a scenario becomes one :class:`Problem`; a
:class:`ScenarioError` carries them all and prints one line per problem::

    study.yaml:12: track.sleepers[3].mass: Input should be greater than 0
    study.yaml:4: track.rail_pad: unknown key 'stifness' (did you mean 'stiffness'?)

:func:`from_validation_error` turns a pydantic ``ValidationError`` raised
while validating the data of a :class:`~vtirun.config.yamlsource.YamlSource`
into such an error.
"""

from __future__ import annotations

import difflib
import re
import types
import typing
from collections.abc import Mapping, Sequence
from typing import TYPE_CHECKING, Any

import pydantic

from vtirun.errors import Path, Problem, ScenarioError
from vtirun.units import excerpt

if TYPE_CHECKING:
    from vtirun.config.yamlsource import YamlSource

__all__ = ["describe", "from_validation_error", "line_of"]



def from_validation_error(
    exc: pydantic.ValidationError,
    source: YamlSource,
    *,
    model: type[pydantic.BaseModel] | None = None,
) -> ScenarioError:
    """Turn a pydantic ``ValidationError`` for ``source.data`` into a ScenarioError.

    Each pydantic error becomes one Problem whose path follows the YAML keys
    and whose line comes from ``source.lines`` (for a key that is missing, the
    line of the nearest parent that is present).

    An unknown key is reported with the closest accepted key, if any is close
    enough: "unknown key 'spacin' (did you mean 'spacing'?)". Pydantic does
    not say which keys a model accepts, so the candidates are the required
    keys reported missing from the same mapping, plus, if ``model`` (the
    model that was validated) is given, the field names found for that
    mapping by following the type hints. When a misspelt key is suggested
    for a missing required key, only the unknown key is reported, as fixing
    the spelling fixes both.
    """
    data = source.data
    errors = exc.errors(include_url=False)
    # a value that fails one member of a union (Q | list[Q]) also fails the others as
    # "should be a valid list": that says nothing when a specific problem is known
    paths = [_key_path(error, data) for error in errors]
    specific = {path for path, error in zip(paths, errors) if error["type"] not in _CONTAINER_TYPES}
    drafts = [_draft(path, error, data, model) for path, error in zip(paths, errors)
              if not (error["type"] in _CONTAINER_TYPES and path in specific)]

    missing: dict[Path, set[str | int]] = {}
    for path, _, kind in drafts:
        if kind == "missing":
            missing.setdefault(path[:-1], set()).add(path[-1])

    suggested: set[Path] = set()
    for index, (path, message, kind) in enumerate(drafts):
        if kind != "unknown":
            continue
        parent, key = path[:-1], path[-1]
        candidates = missing.get(parent, set()) | _accepted_keys(model, parent)
        candidates -= set(_node(data, parent))
        guess = difflib.get_close_matches(str(key)[:100], sorted(map(str, candidates)), n=1)
        if guess:
            drafts[index] = (path, f"{message} (did you mean {guess[0]!r}?)", kind)
            suggested.add(parent + (guess[0],))

    problems: list[Problem] = []
    for path, message, kind in drafts:
        if kind == "missing" and path in suggested:
            continue
        problem = Problem(source.file, path, line_of(source, path), message)
        # Union members that fail in the same way would otherwise repeat a
        # problem once per member.
        if problem not in problems:
            problems.append(problem)
    # Pydantic orders errors by field declaration; the file's order is the
    # one the user reads and fixes in.
    problems.sort(key=lambda problem: (problem.line is None, problem.line or 0))
    return ScenarioError(problems)


_CONTAINER_TYPES = {"list_type", "dict_type", "tuple_type", "set_type", "model_type", "model_attributes_type"}


def describe(exc: pydantic.ValidationError, data: Any, model: type[pydantic.BaseModel] | None = None
             ) -> list[tuple[Path, str]]:
    """The errors of ``exc`` (raised validating ``data`` as ``model``) as (key path in
    ``data``, message in the user's words), as :func:`from_validation_error` words them,
    without a file: for data that is not read from one (a sweep's generated cases)."""
    errors = exc.errors(include_url=False)
    paths = [_key_path(error, data) for error in errors]
    specific = {path for path, error in zip(paths, errors) if error["type"] not in _CONTAINER_TYPES}
    out: list[tuple[Path, str]] = []
    for path, error in zip(paths, errors):
        if error["type"] in _CONTAINER_TYPES and path in specific:
            continue
        path, message, _ = _draft(path, error, data, model)
        if (path, message) not in out:
            out.append((path, message))
    return _collapse(out)


def _collapse(problems: list[tuple[Path, str]], keep: int = 3) -> list[tuple[Path, str]]:
    """The same message at more than ``keep`` items of one list, said once: a sweep's case
    has no file lines to tell the items apart, and a per-sleeper list has hundreds."""
    def family(path: Path) -> tuple:
        last = max((i for i, k in enumerate(path) if isinstance(k, int)), default=None)
        return path if last is None else (*path[:last], None, *path[last + 1:])

    groups: dict[tuple, list[Path]] = {}
    for path, message in problems:
        groups.setdefault((family(path), message), []).append(path)
    out = []
    for path, message in problems:
        members = groups[(family(path), message)]
        if len(members) <= keep:
            out.append((path, message))
        elif path == members[0]:
            out.append((path, f"{message} (and the same at {len(members) - 1} more items of this list)"))
    return out


def _key_path(error: Any, data: Any) -> Path:
    """The part of a pydantic ``loc`` that names keys and indices of ``data``.

    Pydantic puts labels into ``loc`` that are not in the input: the tag of a
    tagged union, the member of a plain union (a model class name, "int",
    "function-after[...]"), "[key]" for dictionary keys. They are recognised
    by following ``loc`` through the data: an entry that is not a key (or
    index) of the value reached so far is a label and is left out, except
    for the last entry of a "missing" error, which names a key that is
    absent by definition.
    """
    loc = error["loc"]
    path: list[str | int] = []
    node = data
    for position, entry in enumerate(loc):
        if isinstance(node, Mapping) and entry in node:
            node = node[entry]
            path.append(entry)
        elif isinstance(node, list) and isinstance(entry, int) and 0 <= entry < len(node):
            node = node[entry]
            path.append(entry)
        elif position == len(loc) - 1 and error["type"] == "missing":
            path.append(entry)
    return tuple(path)


def _draft(path: Path, error: Any, data: Any = None, model: type[pydantic.BaseModel] | None = None
           ) -> tuple[Path, str, str]:
    """Path, short message and kind ("missing", "unknown" or "other") of one error."""
    kind, ctx = error["type"], error.get("ctx") or {}
    if kind in BOUNDS:
        try:
            given = _node(data, path)
        except (KeyError, IndexError, TypeError):
            given = error.get("input")
        # a constant written for an along-track quantity is its model's "value"
        unit = _unit_of(model, path) or _unit_of(model, path + ("value",))
        return path, out_of_range(error, given, unit), "other"
    if kind == "missing":
        return path, f"missing required key {excerpt(path[-1])}", "missing"
    if kind == "extra_forbidden":
        return path, f"unknown key {excerpt(path[-1])}", "unknown"

    # The discriminator is quoted when it is a plain key; a callable one is
    # given by name and there is no key to point at.
    discriminator = str(ctx.get("discriminator", ""))
    tag_key = discriminator[1:-1] if re.fullmatch(r"'[^']*'", discriminator) else None
    if kind == "union_tag_not_found" and tag_key is not None:
        return path + (tag_key,), f"missing required key {tag_key!r}", "missing"
    if kind == "union_tag_invalid" and tag_key is not None:
        expected = ctx["expected_tags"]
        message = f"unknown {tag_key} {excerpt(ctx['tag'])}"
        guess = difflib.get_close_matches(str(ctx["tag"]), re.findall(r"'([^']*)'", expected), n=1)
        if guess:
            message += f" (did you mean {guess[0]!r}?)"
        return path + (tag_key,), f"{message}; expected one of {expected}", "other"

    # A ValueError raised in a validator reads "Value error, <message>";
    # the message alone is the useful part.
    return path, error["msg"].removeprefix("Value error, "), "other"


#: pydantic's bound errors: the bound's key in the error context and its words
BOUNDS = {"greater_than": ("gt", "above"), "greater_than_equal": ("ge", "at least"),
          "less_than": ("lt", "below"), "less_than_equal": ("le", "at most")}


def out_of_range(error: Any, given: Any, unit: str = "") -> str:
    """A bound error of pydantic in the user's words: the value as written (and in SI
    when written with a unit) and the allowed range, e.g. "-150 kN/mm (-1.5e+08 N/m) is
    out of range: it must be above 0 N/m" rather than "Input should be greater than 0"."""
    key, words = BOUNDS[error["type"]]
    bound, si = error["ctx"][key], error.get("input")
    unit_ = f" {unit}" if unit and unit != "1" else ""
    shown = excerpt(given)
    if isinstance(si, (int, float)) and not isinstance(given, (int, float)) and \
            str(given).replace(" ", "") != f"{si:g}{unit_}".replace(" ", ""):
        shown += f" ({si:g}{unit_})"  # a value written in other units, in the unit of the bound
    return f"{shown} is out of range: it must be {words} {bound:g}{unit_}"


def _unit_of(model: type[pydantic.BaseModel] | None, path: Path) -> str:
    """The SI unit of the quantity at ``path`` (the "[unit]" its description starts with,
    see vtirun.units.Q): a model's field, or an item of a list of quantities; "" when the
    path is not a quantity of ``model``."""
    if model is None or not path:
        return ""
    hints: list[Any] = [model]
    for entry in path[:-1]:
        hints = [child for hint in hints for child in _children(hint, entry)]
    descriptions = []
    for hint in hints:
        for member in _members(hint):
            if isinstance(member, type) and issubclass(member, pydantic.BaseModel):
                field = member.model_fields.get(str(path[-1]))
                if field is not None:  # Q(...) | None keeps its description inside the union
                    descriptions += [field.description, *_annotated_descriptions(field.annotation)]
        for item in _children(hint, path[-1]) if isinstance(path[-1], int) else []:
            descriptions += _annotated_descriptions(item)
    for text in descriptions:
        found = re.match(r"\[([^\]]+)\]", text or "")
        if found:
            return found[1]
    return ""


def _annotated_descriptions(hint: Any) -> list[str | None]:
    """The descriptions in the Annotated metadata of a hint or of its union members."""
    if typing.get_origin(hint) is typing.Annotated:
        return [getattr(meta, "description", None) for meta in typing.get_args(hint)[1:]]
    if typing.get_origin(hint) in (typing.Union, types.UnionType):
        return [d for arg in typing.get_args(hint) for d in _annotated_descriptions(arg)]
    return []


def _node(data: Any, path: Path) -> Any:
    for entry in path:
        data = data[entry]
    return data


def line_of(source: YamlSource, path: Path) -> int | None:
    """Line of the key at ``path``, or of its nearest parent present in the file."""
    for length in range(len(path), -1, -1):
        line = source.lines.get(path[:length])
        if line is not None:
            return line
    return None


def _accepted_keys(model: type[pydantic.BaseModel] | None, path: Path) -> set[str | int]:
    """Keys the mapping at ``path`` may hold, as far as the type hints tell."""
    if model is None:
        return set()
    hints: list[Any] = [model]
    for entry in path:
        hints = [child for hint in hints for child in _children(hint, entry)]
    return {
        field.validation_alias if isinstance(field.validation_alias, str) else field.alias or name
        for hint in hints
        for member in _members(hint)
        if isinstance(member, type) and issubclass(member, pydantic.BaseModel)
        for name, field in member.model_fields.items()
    }


def _members(hint: Any) -> list[Any]:
    """The types a hint may stand for, looking through Annotated and unions."""
    origin = typing.get_origin(hint)
    if origin is typing.Annotated:
        return _members(typing.get_args(hint)[0])
    if origin is typing.Union or origin is types.UnionType:
        return [member for arg in typing.get_args(hint) for member in _members(arg)]
    return [hint]


def _children(hint: Any, entry: str | int) -> list[Any]:
    """The hints for the value under key or index ``entry`` of a value of type ``hint``."""
    children = []
    for member in _members(hint):
        origin, args = typing.get_origin(member), typing.get_args(member)
        if isinstance(member, type) and issubclass(member, pydantic.BaseModel):
            children += [
                field.annotation
                for name, field in member.model_fields.items()
                if entry in (name, field.alias, field.validation_alias)
            ]
        elif isinstance(origin, type) and issubclass(origin, Mapping) and len(args) == 2:
            children.append(args[1])
        elif isinstance(origin, type) and issubclass(origin, Sequence) and args and isinstance(entry, int):
            # tuple[float, ...] and list[float] repeat one type; a fixed
            # tuple[float, str] has one per position.
            fixed = origin is tuple and args[-1] is not Ellipsis
            if not fixed:
                children.append(args[0])
            elif entry < len(args):
                children.append(args[entry])
    return children
