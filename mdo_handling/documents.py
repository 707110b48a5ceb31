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
from collections.abc import Callable, Iterator
from contextlib import contextmanager
from contextvars import ContextVar
from dataclasses import dataclass
from pathlib import Path
from typing import Any, TypeVar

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


T = TypeVar("T")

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

    The tag of a plain scalar depends on its text only; :class:`_Builder` resolves each
    distinct text once per file.
    """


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
        "start",
        "value",
    )

    def __init__(self, value: Any, keypath: tuple, anchor: str | None, start: int,
                 depth: int):
        self.value, self.keypath, self.anchor = value, keypath, anchor
        self.start, self.deepest = start, depth
        self.key: Any = _NO_KEY
        self.merge = False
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
        self.plain: dict[str, tuple[str, Any]] = {}  # plain text -> (tag, value)

    def _fail(self, event: Any, message: str, keypath: tuple = ()) -> StudyError:
        return _problem(self.file, event.start_mark.line + 1, message, keypath)

    def _scalar(self, event: Any) -> tuple[str, Any]:
        """The tag and the value of a scalar event.

        A plain scalar's tag and value depend on its text alone, and every value a safe
        scalar tag constructs is immutable, so each distinct plain text is resolved and
        constructed once per file (:attr:`plain`); a quoted scalar without a tag is text.
        """
        tag = event.tag
        if tag is None or tag == "!":
            if not event.implicit[0]:
                return _STR, event.value
            hit = self.plain.get(event.value)
            if hit is not None:
                return hit
            tag = self.loader.resolve(yaml.ScalarNode, event.value, event.implicit)
            hit = self.plain[event.value] = self._construct(event, tag)
            return hit
        return self._construct(event, tag)

    def _construct(self, event: Any, tag: str) -> tuple[str, Any]:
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
                given = value in frame.value
            except TypeError:  # an alias of a collection used as a key
                raise self._fail(event, "a key must be a scalar", frame.keypath) from None
            if given:
                first = self.lines.get((*frame.keypath, value), "?")
                raise _problem(self.file, line, f"duplicate key {value!r} (lines {first} "
                               f"and {line}): each key may be given once",
                               (*frame.keypath, value))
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
        get_event = self.loader.get_event
        setdefault = self.lines.setdefault
        stack: list[_Frame] = []
        root: Any = None
        documents = 0
        while True:
            event = get_event()
            kind = type(event)
            top = stack[-1] if stack else None
            if kind is yaml.ScalarEvent:
                self.expanded += 1
                tag, value = self._scalar(event)
                if event.anchor is not None:
                    self.anchors[event.anchor] = (value, 1, 0)
                elif top is not None and tag != _MERGE_TAG and not top.merge:
                    # the common case, inline: an item, a key or a value
                    container = top.value
                    if container.__class__ is list:
                        setdefault((*top.keypath, len(container)), event.start_mark.line + 1)
                        container.append(value)
                        continue
                    if top.key is not _NO_KEY:
                        container[top.key] = value
                        top.key = _NO_KEY
                        continue
                    if value not in container:  # a new key (a duplicate goes on below)
                        top.key = value
                        setdefault((*top.keypath, value), event.start_mark.line + 1)
                        continue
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


_SHARED: ContextVar[dict | None] = ContextVar("mdo_handling_shared_reads", default=None)


@contextmanager
def shared_reads() -> Iterator[None]:
    """Within the block, :func:`load_document` reads and validates each file once.

    A study is validated as written and with each profile merged, and each validation
    loads the files it references (a market file, a vehicle): inside this block a file
    (same path, size and modification time) validated against the same declaration is
    not read again; the same result (or the same :class:`StudyError`) is returned.
    Callers must not change the returned data. Blocks nest (the outermost one holds the
    cache). :func:`reused` caches other results computed from a file the same way.
    """
    if _SHARED.get() is not None:
        yield
        return
    token = _SHARED.set({})
    try:
        yield
    finally:
        _SHARED.reset(token)


def reused(tag: Any, file: str | Path, compute: Callable[[], T]) -> T:
    """``compute()``, done once per ``tag`` and file inside :func:`shared_reads`.

    ``tag`` names what is computed from the file (an object kept alive, compared by
    identity: a declaration, a loader function); the file is known by its resolved path,
    size and modification time. A :class:`StudyError` is remembered and raised again.
    Outside the block, ``compute()`` is simply called.
    """
    cache = _SHARED.get()
    if cache is None:
        return compute()
    try:
        stat = Path(file).stat()
        key = (id(tag), str(Path(file).resolve()), stat.st_size, stat.st_mtime_ns)
    except (OSError, ValueError):
        return compute()
    hit = cache.get(key)
    if hit is not None and hit[0] is tag:
        if isinstance(hit[1], StudyError):
            raise StudyError(hit[1].problems)
        return hit[1]
    try:
        out = compute()
    except StudyError as exc:
        cache[key] = (tag, exc)
        raise
    cache[key] = (tag, out)
    return out


def load_document(file: str | Path, declaration: schema.Field) -> dict[str, Any]:
    """Read and validate a YAML data file against ``declaration``; raise :class:`StudyError`.

    Inside :func:`shared_reads`, a file already loaded against ``declaration`` is not read
    again (:func:`reused`).
    """
    file = Path(file)
    return reused(declaration, file, lambda: _load_document(file, declaration))


def _load_document(file: Path, declaration: schema.Field) -> dict[str, Any]:
    data, lines = read_yaml(file)
    ctx = schema.Context(str(file), lines, file.parent.resolve())
    out = schema.validate(data, declaration, ctx)
    if ctx.problems:
        raise StudyError(ctx.problems)
    for warning in ctx.warnings:
        warnings.warn(str(warning), schema.InputWarning, stacklevel=3)
    return out
