"""Reading YAML input files: bounded, parsed once, with a key-to-line map (a bottom module).

Every file the framework reads (studies, vehicles, market data, benchmark and published
files) goes through :func:`read_yaml`, which:

* refuses a file over :data:`LIMITS` ``max_bytes`` before reading it, and a file that is not
  UTF-8 (naming the file and the line of the first bad byte);
* parses once, with libyaml's C parser when PyYAML has it (``yaml.CSafeLoader``), with the
  safe constructor only (no Python tags);
* reads ``1e-6``, ``2E3`` and ``1.5e3`` as numbers (YAML 1.2's float form; PyYAML's YAML 1.1
  resolver wants a dot and a signed exponent and would read them as strings);
* refuses, as soon as the parser reaches it, a document nested deeper than ``max_depth``,
  one using more than ``max_aliases`` aliases or whose aliases would expand into more than
  ``max_alias_nodes`` nodes (a "billion laughs" file), a recursive alias, a key that is not
  a scalar, and any tag outside YAML's safe set;
* refuses a key given twice in one mapping, naming both lines (YAML says keys are unique;
  PyYAML would keep the last silently).

The data and the line map are built straight from the parser's event stream, iteratively
(no recursion limit to hit) and without PyYAML's node graph, so memory is that of the data
and the line map; an alias shares the object built for its anchor.
"""

from __future__ import annotations

import gc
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


class _Frame:
    """An open mapping or sequence while its events stream in."""

    __slots__ = (
        "anchor",
        "deepest",
        "key",
        "keypath",
        "merge",
        "merges",
        "seen",
        "start",
        "value",
    )

    def __init__(self, value: Any, keypath: tuple, anchor: str | None, start: int,
                 depth: int):
        self.value, self.keypath, self.anchor = value, keypath, anchor
        self.start, self.deepest = start, depth
        self.key: Any = _NO_KEY
        self.merge = False
        self.seen: dict[Any, int] = {}
        self.merges: list[dict] = []


_NO_KEY = object()


class _Builder:
    """Build the data and the line map from the parser's event stream, within the limits.

    No node graph is kept: memory is the data and the line map. An alias shares the object
    built for its anchor and counts the anchor's expanded size (``max_alias_nodes``) and
    depth (``max_depth``); an alias of an anchor still open is recursive. Keys must be
    scalars and unique in their mapping (the merge key ``<<`` merges as YAML says: explicit
    keys win, then earlier merged mappings).
    """

    def __init__(self, file: Path, loader: Any, limits: ParserLimits):
        self.file, self.loader, self.limits = file, loader, limits
        self.lines: dict[tuple, int] = {}
        self.anchors: dict[str, tuple[Any, int, int] | None] = {}
        self.expanded = 0  # nodes of the expanded document so far
        self.aliases = self.alias_nodes = 0

    def _fail(self, event: Any, message: str, keypath: tuple = ()) -> StudyError:
        return _problem(self.file, event.start_mark.line + 1, message, keypath)

    def _scalar(self, event: Any) -> tuple[str, Any]:
        """The tag and the value of a scalar event."""
        tag = event.tag
        if tag is None or tag == "!":
            tag = self.loader.resolve(yaml.ScalarNode, event.value, event.implicit)
        if tag == _STR or tag == _MERGE_TAG:
            return tag, event.value
        construct = self.loader.yaml_constructors.get(tag)
        if construct is None:
            raise self._fail(event, f"the tag {tag!r} is not allowed (only YAML's standard "
                             "safe tags)")
        node = yaml.ScalarNode(tag, event.value, event.start_mark, event.end_mark,
                               event.style)
        try:
            return tag, construct(self.loader, node)
        except (ValueError, OverflowError, yaml.YAMLError) as exc:
            raise self._fail(event, f"cannot read the value: {exc}") from None

    def _child_keypath(self, frame: _Frame | None) -> tuple:
        if frame is None:
            return ()
        if isinstance(frame.value, list):
            return (*frame.keypath, len(frame.value))
        return (*frame.keypath, frame.key)

    def _attach(self, frame: _Frame, value: Any, event: Any, is_scalar: bool,
                merge_key: bool = False) -> None:
        """Put a finished value (or key) into the open collection ``frame``."""
        line = event.start_mark.line + 1
        if isinstance(frame.value, list):
            self.lines.setdefault((*frame.keypath, len(frame.value)), line)
            frame.value.append(value)
            return
        if frame.key is _NO_KEY:  # a key
            if not is_scalar:
                raise self._fail(event, "a key must be a scalar (text or a number)",
                                 frame.keypath)
            if merge_key:
                frame.key, frame.merge = "<<", True
                return
            try:
                first = frame.seen.get(value)
            except TypeError:  # an alias of a collection used as a key
                raise self._fail(event, "a key must be a scalar", frame.keypath) from None
            if first is not None:
                raise _problem(self.file, line, f"duplicate key {value!r} (lines {first} "
                               f"and {line}): each key may be given once",
                               (*frame.keypath, value))
            frame.seen[value] = line
            frame.key = value
            self.lines.setdefault((*frame.keypath, value), line)
            return
        if frame.merge:
            merged = value if isinstance(value, list) else [value]
            if not all(isinstance(m, dict) for m in merged):
                raise self._fail(event, "a merge key '<<' takes a mapping or a list of "
                                 "mappings", frame.keypath)
            frame.merges += merged
        else:
            frame.value[frame.key] = value
        frame.key, frame.merge = _NO_KEY, False

    def _alias(self, event: Any, stack: list[_Frame]) -> Any:
        limits = self.limits
        keypath = self._child_keypath(stack[-1] if stack else None)
        if event.anchor not in self.anchors:
            raise self._fail(event, f"YAML syntax error: found undefined alias "
                             f"{event.anchor!r}")
        found = self.anchors[event.anchor]
        if found is None:
            raise self._fail(event, "recursive alias (an anchor used inside itself) is not "
                             "allowed", keypath)
        value, size, depth = found
        self.aliases += 1
        if self.aliases > limits.max_aliases:
            raise self._fail(event, f"more than {limits.max_aliases} aliases; refused "
                             "(parser limit)", keypath)
        self.alias_nodes += size
        if self.alias_nodes > limits.max_alias_nodes:
            raise self._fail(event, f"aliases expand to more than {limits.max_alias_nodes} "
                             "nodes; refused (parser limit)", keypath)
        if len(stack) + depth > limits.max_depth:
            raise self._fail(event, f"nested deeper than {limits.max_depth} levels; refused "
                             "(parser limit)", keypath)
        self.expanded += size
        for frame in stack:
            frame.deepest = max(frame.deepest, len(stack) + depth)
        return value

    def run(self) -> Any:
        """Consume the event stream; return the document's data (None if empty)."""
        loader = self.loader
        stack: list[_Frame] = []
        root: Any = None
        documents = 0
        while True:
            event = loader.get_event()
            kind = type(event)
            top = stack[-1] if stack else None
            if kind is yaml.ScalarEvent:
                self.expanded += 1
                tag, value = self._scalar(event)
                if event.anchor is not None:
                    self.anchors[event.anchor] = (value, 1, 0)
                scalar, merge_key = True, tag == _MERGE_TAG
            elif kind is yaml.AliasEvent:
                value = self._alias(event, stack)
                scalar, merge_key = not isinstance(value, dict | list), False
            elif kind in (yaml.MappingStartEvent, yaml.SequenceStartEvent):
                self._open(event, kind is yaml.MappingStartEvent, stack)
                continue
            elif kind in (yaml.MappingEndEvent, yaml.SequenceEndEvent):
                value = self._close(stack)
                top = stack[-1] if stack else None
                scalar, merge_key = False, False
            elif kind is yaml.DocumentStartEvent:
                documents += 1
                if documents > 1:
                    raise self._fail(event, "YAML syntax error: expected a single document "
                                     "in the stream, but found another document")
                continue
            elif kind is yaml.StreamEndEvent:
                return root
            else:  # stream start, document end
                continue
            if top is None:
                root = value
            else:
                self._attach(top, value, event, scalar, merge_key)

    def _open(self, event: Any, mapping: bool, stack: list[_Frame]) -> None:
        limits = self.limits
        top = stack[-1] if stack else None
        if event.tag not in (None, "!", _MAP if mapping else _SEQ):
            raise self._fail(event, f"the tag {event.tag!r} is not allowed on a "
                             "collection (only plain mappings and lists)")
        if top is not None and not isinstance(top.value, list) and top.key is _NO_KEY:
            raise self._fail(event, "a key must be a scalar (text or a number)", top.keypath)
        keypath = self._child_keypath(top)
        depth = len(stack) + 1
        if depth > limits.max_depth:
            raise self._fail(event, f"nested deeper than {limits.max_depth} levels; refused "
                             "(parser limit)", keypath)
        if top is not None and isinstance(top.value, list):
            self.lines.setdefault(keypath, event.start_mark.line + 1)
        self.expanded += 1
        if event.anchor is not None:
            self.anchors[event.anchor] = None  # open: an alias to it is recursive
        stack.append(_Frame({} if mapping else [], keypath, event.anchor, self.expanded,
                            depth))

    def _close(self, stack: list[_Frame]) -> Any:
        frame = stack.pop()
        value = frame.value
        if frame.merges:
            merged: dict = {}
            for m in reversed(frame.merges):
                merged.update(m)
            merged.update(value)
            value = merged
        if frame.anchor is not None:
            self.anchors[frame.anchor] = (value, self.expanded - frame.start + 1,
                                          frame.deepest - len(stack))
        if stack:
            stack[-1].deepest = max(stack[-1].deepest, frame.deepest)
        return value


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
    collecting = gc.isenabled()
    gc.disable()  # building many containers triggers full collections over and over
    try:
        builder = _Builder(file, loader, limits)
        data = builder.run()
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
        if collecting:
            gc.enable()
    return data, builder.lines


class _Dumper(yaml.SafeDumper):
    """The safe dumper that quotes a string our loader would read as a number (``1e5``)."""


def _represent_str(dumper: yaml.SafeDumper, value: str) -> yaml.ScalarNode:
    style = "'" if _FLOAT.match(value) else None
    return dumper.represent_scalar("tag:yaml.org,2002:str", value, style=style)


_Dumper.add_representer(str, _represent_str)


def dump_yaml(payload: Any) -> str:
    """YAML text of ``payload`` that :func:`read_yaml` reads back as the same data."""
    return yaml.dump(payload, Dumper=_Dumper, sort_keys=False)


def parse_text(text: str) -> Any:
    """The data of YAML ``text`` read with :func:`read_yaml`'s rules (our own output)."""
    loader = _Loader(text)
    try:
        return _Builder(Path("<text>"), loader, LIMITS).run()
    finally:
        loader.dispose()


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
