"""Reading YAML input files: bounded, parsed once, with a key-to-line map (a bottom module).

Every file the framework reads (studies, vehicles, market data, benchmark and published
files) goes through :func:`read_yaml`, which:

* refuses a file over :data:`LIMITS` ``max_bytes`` before reading it, and a file that is not
  UTF-8 (naming the file and the line of the first bad byte);
* parses once, with libyaml's C parser when PyYAML has it (``yaml.CSafeLoader``), with the
  safe constructor only (no Python tags);
* reads ``1e-6``, ``2E3`` and ``1.5e3`` as numbers (YAML 1.2's float form; PyYAML's YAML 1.1
  resolver wants a dot and a signed exponent and would read them as strings);
* refuses, before building any Python object, a document nested deeper than ``max_depth``,
  one using more than ``max_aliases`` aliases or whose aliases would expand into more than
  ``max_alias_nodes`` nodes (a "billion laughs" file), and a recursive alias;
* refuses a key given twice in one mapping, naming both lines (YAML says keys are unique;
  PyYAML would keep the last silently).

The checks walk the composed node graph once, iteratively (no recursion limit to hit), and
build the line map on the way, so memory stays proportional to the file.
"""

from __future__ import annotations

import re
import warnings
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import yaml

from mdo_handling import schema
from mdo_handling.schema import Problem, StudyError


@dataclass(frozen=True)
class ParserLimits:
    """Limits of :func:`read_yaml` (see the module docstring)."""

    max_bytes: int = 32 * 2**20
    max_depth: int = 64
    max_aliases: int = 100
    max_alias_nodes: int = 10_000


LIMITS = ParserLimits()
"""The limits in force (README: "Limits of the parser")."""

_BaseLoader = getattr(yaml, "CSafeLoader", yaml.SafeLoader)

_FLOAT_TAG = "tag:yaml.org,2002:float"
_FLOAT = re.compile(r"""^(?:[-+]?(?:[0-9][0-9_]*)\.[0-9_]*(?:[eE][-+]?[0-9]+)?
    |[-+]?(?:[0-9][0-9_]*)[eE][-+]?[0-9]+
    |[-+]?\.[0-9][0-9_]*(?:[eE][-+]?[0-9]+)?
    |[-+]?[0-9][0-9_]*(?::[0-5]?[0-9])+\.[0-9_]*
    |[-+]?\.(?:inf|Inf|INF)
    |\.(?:nan|NaN|NAN))$""", re.X)


class _Loader(_BaseLoader):  # type: ignore[misc,valid-type]
    """The safe loader whose float resolver also takes ``1e-6`` (YAML 1.2 core schema).

    The tag of a plain scalar depends on its text only, so it is looked up once per distinct
    text (a large file repeats its values); the cache is per loader, i.e. per file.
    """

    def resolve(self, kind: type, value: Any, implicit: Any) -> str:
        """Return the tag of a node (plain scalars through a per-file cache)."""
        if kind is not yaml.ScalarNode or not implicit[0]:
            return super().resolve(kind, value, implicit)
        cache = self.__dict__.setdefault("_tags", {})
        tag = cache.get(value)
        if tag is None:
            tag = cache[value] = super().resolve(kind, value, implicit)
        return tag


_Loader.yaml_implicit_resolvers = {
    first: [(tag, _FLOAT if tag == _FLOAT_TAG else regexp) for tag, regexp in resolvers]
    for first, resolvers in _BaseLoader.yaml_implicit_resolvers.items()
}

_MERGE_TAG = "tag:yaml.org,2002:merge"


def _problem(file: Path, line: int | None, message: str, keypath: tuple = ()) -> StudyError:
    key = ".".join(map(str, keypath))
    return StudyError([Problem(str(file), line, key if len(key) <= 80 else "..." + key[-77:],
                               message)])


def _decode(file: Path, raw: bytes) -> str:
    try:
        return raw.decode("utf-8")
    except UnicodeDecodeError as exc:
        line = raw[:exc.start].count(b"\n") + 1
        raise _problem(file, line, f"not UTF-8 text: byte 0x{raw[exc.start]:02x} at offset "
                       f"{exc.start} cannot be decoded; save the file as UTF-8") from None


_STR, _MAP, _SEQ = ("tag:yaml.org,2002:str", "tag:yaml.org,2002:map",
                    "tag:yaml.org,2002:seq")


class _Walk:
    """One iterative pass over a composed document: limits, duplicate keys, lines, data.

    A node met a second time is an alias (PyYAML shares the anchored node); its subtree is
    walked again, within ``max_alias_nodes``, so that the depth limit holds for the expanded
    document, while the data shares the object built the first time. Plain maps, lists and
    scalars are built here; a document with merge keys, complex keys or collection tags
    (``!!set``, ``!!omap``) is left to PyYAML's safe constructor (:attr:`plain` False).
    """

    def __init__(self, file: Path, loader: Any, limits: ParserLimits):
        self.file, self.loader, self.limits = file, loader, limits
        self.lines: dict[tuple, int] = {}
        self.built: dict[int, Any] = {}
        self.plain = True
        self.aliases = self.alias_nodes = 0

    def _fail(self, node: yaml.Node, message: str, keypath: tuple = ()) -> StudyError:
        """The error at ``keypath``'s line (where an alias is used), else at the node's."""
        line = self.lines.get(keypath) if keypath else None
        return _problem(self.file, line or node.start_mark.line + 1, message, keypath)

    def _value(self, node: yaml.Node) -> Any:
        if isinstance(node, yaml.ScalarNode):
            if node.tag == _STR:
                return node.value
            try:
                return self.loader.construct_object(node)
            except (ValueError, OverflowError) as exc:  # e.g. an integer of 5000 digits
                raise self._fail(node, f"cannot read the value: {exc}") from None
        if isinstance(node, yaml.MappingNode) and node.tag == _MAP:
            return {}
        if isinstance(node, yaml.SequenceNode) and node.tag == _SEQ:
            return [None] * len(node.value)
        self.plain = False
        return None

    def _alias(self, node: yaml.Node, keypath: tuple, in_alias: bool) -> None:
        limits = self.limits
        if not in_alias:
            self.aliases += 1
            if self.aliases > limits.max_aliases:
                raise self._fail(node, f"more than {limits.max_aliases} aliases; refused "
                                 "(parser limit)", keypath)
        self.alias_nodes += 1
        if self.alias_nodes > limits.max_alias_nodes:
            raise self._fail(node, f"aliases expand to more than {limits.max_alias_nodes} "
                             "nodes; refused (parser limit)", keypath)

    def run(self, root: yaml.Node) -> Any:
        """Walk the document from ``root``; return its data (None if not :attr:`plain`)."""
        built, lines = self.built, self.lines
        path: list[int] = []  # ids of the nodes from the root to the current one
        top: list[Any] = [None]
        # (node, key path, depth, inside an alias, parent container, slot in it)
        stack: list[tuple[yaml.Node, tuple, int, bool, Any, Any]] = [
            (root, (), 0, False, top, 0)]
        while stack:
            node, keypath, depth, in_alias, parent, slot = stack.pop()
            del path[depth:]
            ident = id(node)
            if ident in path:
                raise self._fail(node, "recursive alias (an anchor used inside itself) is "
                                 "not allowed", keypath)
            path.append(ident)
            if depth > self.limits.max_depth:
                raise self._fail(node, f"nested deeper than {self.limits.max_depth} levels; "
                                 "refused (parser limit)", keypath)
            revisit = ident in built
            if revisit:
                self._alias(node, keypath, in_alias)
                in_alias = True
                value = built[ident]
            else:
                value = built[ident] = self._value(node)
            if self.plain:
                parent[slot] = value
            if isinstance(node, yaml.MappingNode):
                self._push_mapping(node, keypath, depth, in_alias, value, revisit, stack)
            elif isinstance(node, yaml.SequenceNode):
                floor = lines.get(keypath, 0)  # an alias item's mark is its anchor's
                for i in range(len(node.value) - 1, -1, -1):
                    item = node.value[i]
                    key = (*keypath, i)
                    lines.setdefault(key, max(item.start_mark.line + 1, floor))
                    stack.append((item, key, depth + 1, in_alias, value if not revisit
                                  else [None] * len(node.value), i))
        return top[0] if self.plain else None

    def _push_mapping(self, node: yaml.MappingNode, keypath: tuple, depth: int,
                      in_alias: bool, value: Any, revisit: bool, stack: list) -> None:
        first: dict[tuple, int] = {}
        sink: dict = {} if revisit else value
        items = []
        for key_node, value_node in node.value:
            line = key_node.start_mark.line + 1
            if not isinstance(key_node, yaml.ScalarNode) or key_node.tag == _MERGE_TAG:
                self.plain = False
                key = (*keypath, key_node.value if isinstance(key_node, yaml.ScalarNode)
                       else "?")
            else:
                ident_key = (key_node.tag, key_node.value)
                if ident_key in first:
                    raise _problem(self.file, line, f"duplicate key {key_node.value!r} "
                                   f"(lines {first[ident_key]} and {line}): each key may be "
                                   "given once", (*keypath, key_node.value))
                first[ident_key] = line
                key = (*keypath, key_node.value)
                if self.plain:
                    slot = self._value(key_node)
                    try:
                        hash(slot)
                    except TypeError:
                        self.plain = False
                    items.append((value_node, key, slot))
                    self.lines.setdefault(key, line)
                    continue
            self.lines.setdefault(key, line)
            items.append((value_node, key, None))
        for value_node, key, slot in reversed(items):
            stack.append((value_node, key, depth + 1, in_alias, sink, slot))


def read_yaml(file: str | Path, limits: ParserLimits | None = None
              ) -> tuple[Any, dict[tuple, int]]:
    """Read a YAML file safely and within limits; return ``(data, {key path: line})``.

    Raises
    ------
    StudyError
        If the file is missing, unreadable, too large, not UTF-8, not valid YAML, over a
        parser limit or has a duplicate key (with the line where there is one).
    """
    limits = limits or LIMITS
    file = Path(file)
    try:
        size = file.stat().st_size
        if size > limits.max_bytes:
            raise _problem(file, None, f"file of {size} bytes is larger than the limit of "
                           f"{limits.max_bytes} bytes; refused (parser limit)")
        if not file.is_file():
            raise _problem(file, None, "not a regular file")
        raw = file.read_bytes()
    except OSError as exc:
        raise _problem(file, None, f"cannot read file: {exc.strerror or exc}") from None
    text = _decode(file, raw)
    loader = _Loader(text)
    try:
        node = loader.get_single_node()
        if node is None:
            return None, {}
        walk = _Walk(file, loader, limits)
        data = walk.run(node)
        lines = walk.lines
        if not walk.plain:
            data = loader.construct_document(node)
    except yaml.YAMLError as exc:
        mark = getattr(exc, "problem_mark", None)
        line = mark.line + 1 if mark is not None else None
        if line is None and isinstance(exc, yaml.reader.ReaderError):
            line = text[:exc.position].count("\n") + 1
        problem = getattr(exc, "problem", None) or getattr(exc, "reason", None) or str(exc)
        raise _problem(file, line, f"YAML syntax error: {problem}") from None
    except StudyError:
        raise
    except (ValueError, OverflowError, RecursionError, MemoryError) as exc:
        # e.g. an integer of more digits than Python converts
        raise _problem(file, None, f"cannot read a value: {exc}") from None
    finally:
        loader.dispose()
    return data, lines


def load_document(file: str | Path, declaration: schema.Field) -> dict[str, Any]:
    """Read and validate a YAML data file against ``declaration``; raise :class:`StudyError`."""
    file = Path(file)
    data, lines = read_yaml(file)
    ctx = schema.Context(str(file), lines, file.parent.resolve())
    out = schema.validate(data, declaration, ctx)
    if ctx.problems:
        raise StudyError(ctx.problems)
    for warning in ctx.warnings:
        warnings.warn(str(warning), schema.InputWarning, stacklevel=2)
    return out
