"""A small declarative schema for study files: validation with file:line errors, JSON Schema.

Every entry carries a description, a default, units and bounds (the WISDEM way), so one
declaration serves validation, the expanded study written next to results, and the JSON
Schema that editors use for completion (``mdo-handling schema``).
"""

from __future__ import annotations

import difflib
import math
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any


class _Required:
    def __repr__(self) -> str:
        return "REQUIRED"


REQUIRED: Any = _Required()
"""Sentinel default: the key must be given."""


@dataclass(frozen=True)
class Problem:
    """One thing wrong with an input file."""

    file: str
    line: int | None
    key: str
    message: str

    def __str__(self) -> str:
        where = f"{self.file}:{self.line}" if self.line else self.file
        return f"{where}: {self.key or '<top level>'}: {self.message}"


class InputWarning(UserWarning):
    """A value that is allowed but implausible; shown as ``warning: file:line: key: ...``."""


class StudyError(ValueError):
    """Bad input in a study or data file; carries every problem found."""

    def __init__(self, problems: Sequence[Problem]):
        self.problems = list(problems)
        super().__init__("\n".join(str(p) for p in self.problems))


@dataclass
class Field:
    """Declaration of one value in a file.

    Parameters
    ----------
    kind : str
        ``number``, ``integer``, ``string``, ``boolean``, ``path``, ``list``, ``section``
        (fixed keys), ``mapping`` (free keys, values of one declaration) or ``any``.
    description : str
        Shown in the JSON Schema and in error messages.
    default : Any
        Value used when the key is absent; :data:`REQUIRED` if it must be given.
    units : str, optional
        OpenMDAO units of a number.
    minimum, maximum : float, optional
        Inclusive bounds of a number.
    choices : sequence, optional
        Allowed values.
    items : Field, optional
        Declaration of list items or mapping values.
    fields : dict of Field, optional
        Keys of a section.
    min_items : int, optional
        Smallest list length.
    check : callable, optional
        ``check(value, ctx, keypath)``: a further check of the validated value (names known
        to a registry, bounds in order, a file that must load), run only when the value
        itself had no problem; it reports with ``ctx.add`` (or ``ctx.extend``).
    """

    kind: str
    description: str = ""
    default: Any = REQUIRED
    units: str | None = None
    minimum: float | None = None
    maximum: float | None = None
    choices: Sequence[Any] | None = None
    items: Field | None = None
    fields: dict[str, Field] | None = None
    min_items: int | None = None
    check: Callable[[Any, Context, tuple], None] | None = None

    @property
    def required(self) -> bool:
        """Whether the key must be given."""
        return self.default is REQUIRED


def number(description: str = "", default: Any = REQUIRED, **kw: Any) -> Field:
    """Declare a real number."""
    return Field("number", description, default, **kw)


def integer(description: str = "", default: Any = REQUIRED, **kw: Any) -> Field:
    """Declare an integer."""
    return Field("integer", description, default, **kw)


def string(description: str = "", default: Any = REQUIRED, **kw: Any) -> Field:
    """Declare a string."""
    return Field("string", description, default, **kw)


def boolean(description: str = "", default: Any = REQUIRED) -> Field:
    """Declare a boolean."""
    return Field("boolean", description, default)


def path(description: str = "", default: Any = REQUIRED) -> Field:
    """Declare a file path, relative to the file that names it; it must exist."""
    return Field("path", description, default)


def list_of(items: Field, description: str = "", default: Any = REQUIRED, **kw: Any) -> Field:
    """Declare a list whose items follow ``items``."""
    return Field("list", description, default, items=items, **kw)


def mapping_of(values: Field, description: str = "", default: Any = REQUIRED) -> Field:
    """Declare a mapping with free keys whose values follow ``values``."""
    return Field("mapping", description, default, items=values)


def section(fields: dict[str, Field], description: str = "", default: Any = None,
            check: Callable[[Any, Context, tuple], None] | None = None) -> Field:
    """Declare a section with fixed keys; by default it may be omitted (all defaults)."""
    return Field("section", description, {} if default is None else default, fields=fields,
                 check=check)


@dataclass
class Context:
    """Where values come from: the file, its key-to-line map and its folder."""

    file: str
    lines: Mapping[tuple, int] = field(default_factory=dict)
    base_dir: Path = Path(".")
    problems: list[Problem] = field(default_factory=list)
    warnings: list[Problem] = field(default_factory=list)
    max_problems: int = 100
    suppressed: int = 0
    memo: dict[tuple, tuple] | None = None
    """Validated containers shared between validations (see :func:`validate`): a study and
    its profiles merged over it share every subtree a profile does not change."""

    @property
    def full(self) -> bool:
        """Whether :attr:`max_problems` were recorded (further ones are only counted)."""
        return len(self.problems) >= self.max_problems

    def add(self, keypath: tuple, message: str) -> None:
        """Record a problem at ``keypath`` (beyond :attr:`max_problems`, only count it)."""
        if self.full:
            self.suppressed += 1
            if self.problems[-1].key != "...":
                self.problems.append(Problem(self.file, None, "...", "more problems not "
                                             "shown (the first ones are listed above)"))
            return
        line = self.lines.get(keypath)
        probe = keypath
        while line is None and probe:
            probe = probe[:-1]
            line = self.lines.get(probe)
        key = ".".join(str(k) if not isinstance(k, int) else f"[{k}]" for k in keypath)
        self.problems.append(Problem(self.file, line, key.replace(".[", "["), message))

    def warn(self, keypath: tuple, message: str) -> None:
        """Record a warning at ``keypath`` (an allowed but implausible value)."""
        kept = self.problems
        self.problems = []
        self.add(keypath, message)
        self.warnings += self.problems
        self.problems = kept

    def extend(self, error: StudyError) -> None:
        """Record the problems of another file (a referenced vehicle or market file)."""
        self.problems.extend(error.problems)


def _short(value: Any, limit: int = 80) -> str:
    """``repr(value)`` cut to ``limit`` characters (a message must not echo a huge value)."""
    try:
        text = repr(value)
    except ValueError:  # an integer of more digits than Python prints
        text = f"<{type(value).__name__}>"
    return text if len(text) <= limit else text[:limit - 3] + "..."


_TYPE_NAMES = {
    "number": "a number", "integer": "an integer", "string": "a string",
    "boolean": "true or false", "path": "a file path", "list": "a list",
    "section": "a mapping", "mapping": "a mapping",
}


def _describe_bounds(f: Field) -> str:
    lo = "-inf" if f.minimum is None else f"{f.minimum:g}"
    hi = "inf" if f.maximum is None else f"{f.maximum:g}"
    units = f" {f.units}" if f.units else ""
    return f"[{lo}, {hi}]{units}"


def validate(value: Any, f: Field, ctx: Context, keypath: tuple = ()) -> Any:
    """Validate ``value`` against ``f``; return it with defaults filled and paths resolved.

    Problems are appended to ``ctx.problems``; the caller raises :class:`StudyError`.

    With ``ctx.memo`` (a dict shared by several validations, e.g. a study and each of its
    profiles merged over it), a mapping or list already validated against ``f`` at
    ``keypath`` is not validated again: its result is reused and its problems and warnings
    are recorded again. The result of a container depends on the container, its declaration
    (whose ``check`` sees only the validated value) and its key path alone, so this is the
    same as validating it again, without the cost of every profile revalidating the whole
    study (and reloading its referenced files).
    """
    container = value.__class__ is dict or value.__class__ is list
    if not container and f.check is None:
        return _validate(value, f, ctx, keypath)
    memo = ctx.memo if container else None
    if memo is not None:
        key = (id(value), id(f), keypath)
        hit = memo.get(key)
        if hit is not None and hit[0] is value and hit[1] is f:
            ctx.problems.extend(hit[3])
            ctx.warnings.extend(hit[4])
            return hit[2]
    before, warned = len(ctx.problems), len(ctx.warnings)
    out = _validate(value, f, ctx, keypath)
    if f.check is not None and len(ctx.problems) == before:
        f.check(out, ctx, keypath)
    if memo is not None:
        # the value and the declaration are kept, so their ids cannot be reused
        memo[key] = (value, f, out,
                     ctx.problems[before:] if len(ctx.problems) > before else (),
                     ctx.warnings[warned:] if len(ctx.warnings) > warned else ())
    return out


def _finite(value: int | float) -> bool:
    try:
        return math.isfinite(value)
    except OverflowError:  # an integer too large for a float
        return False


def _validate(value: Any, f: Field, ctx: Context, keypath: tuple) -> Any:
    kind = f.kind
    if kind == "any":
        return value
    if kind == "number" and value.__class__ is float and f.choices is None:
        # the common case first: a finite float within its bounds
        if (value - value == 0.0 and (f.minimum is None or value >= f.minimum)
                and (f.maximum is None or value <= f.maximum)):
            return value
    if kind in ("number", "integer"):
        ok = isinstance(value, int | float) and not isinstance(value, bool)
        if not ok or (kind == "integer" and isinstance(value, float)
                      and not (_finite(value) and value.is_integer())):
            ctx.add(keypath, f"expected {_TYPE_NAMES[kind]}, got {_short(value)}")
            return value
        if not _finite(value):
            ctx.add(keypath, f"expected a finite number, got {_short(value)}")
            return value
        if (f.minimum is not None and value < f.minimum) or (
            f.maximum is not None and value > f.maximum
        ):
            ctx.add(keypath, f"value {value!r} is outside the allowed range {_describe_bounds(f)}")
        if f.choices is not None and value not in f.choices:
            ctx.add(keypath, f"value {value!r} is not one of {list(f.choices)}")
        return int(value) if kind == "integer" else float(value)
    if kind in ("string", "path"):
        if not isinstance(value, str):
            ctx.add(keypath, f"expected {_TYPE_NAMES[kind]}, got {_short(value)}")
            return value
        if f.choices is not None and value not in f.choices:
            close = difflib.get_close_matches(value, [str(c) for c in f.choices], n=1)
            hint = f" (did you mean {close[0]!r}?)" if close else ""
            ctx.add(keypath, f"value {_short(value)} is not allowed{hint}; allowed: "
                    f"{', '.join(map(str, f.choices))}")
        if kind == "path":
            try:
                resolved = (ctx.base_dir / value).resolve()
                found = resolved.is_file()
            except (OSError, ValueError) as exc:  # e.g. an embedded NUL byte
                ctx.add(keypath, f"{_short(value)} is not a usable file path: {exc}")
                return value
            if not found:
                ctx.add(keypath, f"file {_short(value)} not found (looked for {resolved})")
            return str(resolved)
        return value
    if kind == "boolean":
        if not isinstance(value, bool):
            ctx.add(keypath, f"expected true or false, got {_short(value)}")
        return value
    if kind == "list":
        if not isinstance(value, list):
            ctx.add(keypath, f"expected a list, got {_short(value)}")
            return value
        if f.min_items is not None and len(value) < f.min_items:
            ctx.add(keypath, f"expected at least {f.min_items} item(s), got {len(value)}")
        assert f.items is not None
        return [validate(v, f.items, ctx, (*keypath, i)) for i, v in enumerate(value)]
    if kind == "mapping":
        if not isinstance(value, dict):
            ctx.add(keypath, f"expected a mapping, got {_short(value)}")
            return value
        assert f.items is not None
        return {k: validate(v, f.items, ctx, (*keypath, k)) for k, v in value.items()}
    if kind == "section":
        return _validate_section(value, f, ctx, keypath)
    raise ValueError(f"schema error: unknown field kind {kind!r}")


def _validate_section(value: Any, f: Field, ctx: Context, keypath: tuple) -> Any:
    if value is None:
        value = {}
    if not isinstance(value, dict):
        ctx.add(keypath, f"expected a mapping, got {_short(value)}")
        return value
    fields = f.fields or {}
    out: dict[str, Any] = {}
    for key, v in value.items():
        sub = fields.get(key) if key.__class__ is str else None
        if (sub is not None and v.__class__ is float and sub.kind == "number"
                and sub.check is None and sub.choices is None and v - v == 0.0
                and (sub.minimum is None or v >= sub.minimum)
                and (sub.maximum is None or v <= sub.maximum)):
            out[key] = v  # the common case inline: a finite float within its bounds
            continue
        if key not in fields:
            close = [] if ctx.full else difflib.get_close_matches(str(key), list(fields), n=1)
            hint = f"; did you mean {close[0]!r}?" if close else ""
            ctx.add((*keypath, key), f"unknown key {_short(key)}{hint} Allowed keys: "
                    f"{', '.join(fields)}")
            continue
        out[key] = validate(v, fields[key], ctx, (*keypath, key))
    for key, sub in fields.items():
        if key in out:
            continue
        if sub.required:
            ctx.add((*keypath, key) if not keypath else keypath,
                    f"missing required key {key!r} ({sub.description or _TYPE_NAMES[sub.kind]})")
        elif sub.kind == "section":
            out[key] = _validate_section(sub.default, sub, ctx, (*keypath, key))
        else:
            out[key] = sub.default
    return out


def to_json_schema(f: Field) -> dict[str, Any]:
    """Export a declaration as JSON Schema (draft 2020-12)."""
    out: dict[str, Any] = {}
    if f.description:
        out["description"] = f.description + (f" [{f.units}]" if f.units else "")
    if f.kind in ("number", "integer"):
        out["type"] = f.kind
        if f.minimum is not None:
            out["minimum"] = f.minimum
        if f.maximum is not None:
            out["maximum"] = f.maximum
    elif f.kind in ("string", "path"):
        out["type"] = "string"
    elif f.kind == "boolean":
        out["type"] = "boolean"
    elif f.kind == "list":
        out["type"] = "array"
        assert f.items is not None
        out["items"] = to_json_schema(f.items)
        if f.min_items is not None:
            out["minItems"] = f.min_items
    elif f.kind == "mapping":
        out["type"] = "object"
        assert f.items is not None
        out["additionalProperties"] = to_json_schema(f.items)
    elif f.kind == "section":
        out["type"] = "object"
        out["properties"] = {k: to_json_schema(v) for k, v in (f.fields or {}).items()}
        out["additionalProperties"] = False
        required = [k for k, v in (f.fields or {}).items() if v.required]
        if required:
            out["required"] = required
    if f.choices is not None:
        out["enum"] = list(f.choices)
    if not f.required and f.default is not None and f.kind != "section":
        out["default"] = f.default
    return out
