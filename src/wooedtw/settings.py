"""Settings dataclasses built from config mappings: one place that checks every setting's
type, finiteness and range, and writes each class's JSON schema.

A settings class is a frozen dataclass deriving from `Settings`; its fields are the keys
of one config section (`section`, e.g. ``sessions.monitor``), each documented by a ``#:``
comment or in the numpydoc ``Attributes`` of the class docstring. `Settings.from_dict`
checks a mapping (unknown keys, types, NaN and inf, then the class's `check`) and names
the real key path in every error; `Settings.schema` is the JSON schema of the section,
which ``workflow/schemas/config.schema.yaml`` holds (``tests/test_config.py`` checks that
they agree; ``python -m wooedtw.study.config`` prints them).
"""

from __future__ import annotations

import inspect
import math
import re
import types
import typing
from collections.abc import Mapping
from dataclasses import MISSING, asdict, fields


def _type_name(hint) -> str:
    names = {int: "a whole number", float: "a number", bool: "true or false", str: "a string"}
    return names.get(hint, str(hint))


def _coerce(key: str, value, hint):
    """`value` as the field type `hint` wants it; ValueError naming `key` otherwise."""
    origin = typing.get_origin(hint)
    if origin in (typing.Union, types.UnionType):
        args = typing.get_args(hint)
        if value is None and type(None) in args:
            return None
        (inner,) = [a for a in args if a is not type(None)]
        return _coerce(key, value, inner)
    if origin is tuple:
        args = typing.get_args(hint)
        if not isinstance(value, list | tuple):
            raise ValueError(f"{key}: expected a list, got {value!r}")
        if len(args) == 2 and args[1] is Ellipsis:
            return tuple(_coerce(f"{key}[{i}]", v, args[0]) for i, v in enumerate(value))
        if len(value) != len(args):
            raise ValueError(f"{key}: expected {len(args)} values, got {len(value)}")
        return tuple(_coerce(f"{key}[{i}]", v, a) for i, (v, a) in enumerate(
            zip(value, args, strict=True)))
    if hint is bool:
        if not isinstance(value, bool):
            raise ValueError(f"{key}: expected true or false, got {value!r}")
        return value
    if hint is int:
        if isinstance(value, float) and math.isfinite(value) and value.is_integer():
            value = int(value)
        if isinstance(value, bool) or not isinstance(value, int):
            raise ValueError(f"{key}: expected a whole number, got {value!r}")
        if abs(value) > 2**53:  # a count of frames, seeds, iterations: never this large
            raise ValueError(f"{key}: out of range, got a number of {len(str(abs(value)))} "
                             "digits")
        return value
    if hint is float:
        if isinstance(value, bool) or not isinstance(value, int | float):
            raise ValueError(f"{key}: expected a number, got {value!r}")
        try:
            value = float(value)
        except OverflowError:  # an integer of hundreds of digits
            raise ValueError(f"{key}: must be finite, got a number of {len(str(value))} "
                             "digits") from None
        if not math.isfinite(value):
            raise ValueError(f"{key}: must be finite, got {value}")
        return value
    if hint is str:
        if not isinstance(value, str):
            raise ValueError(f"{key}: expected a string, got {value!r}")
        return value
    return value


def _descriptions(cls) -> dict[str, str]:
    """Each field's description: its ``#:`` comment, or its entry under ``Attributes`` in
    the class docstring (``name : type`` then indented lines; ``a, b : type`` shares one)."""
    out = {}
    try:
        source = inspect.getsource(cls)
    except (OSError, TypeError):
        source = ""
    for m in re.finditer(r"^\s+(\w+)\s*:[^=\n]*=.*#:\s*(.+)$", source, flags=re.M):
        out[m.group(1)] = m.group(2).strip()
    doc = inspect.getdoc(cls) or ""
    if "Attributes" in doc:
        block = doc.split("Attributes", 1)[1].split("\n", 2)[-1]
        names, text = [], []
        for line in block.splitlines() + [""]:
            head = re.match(r"^(\w+(?:\s*,\s*\w+)*)\s*:", line)
            if head or not line.strip():
                for n in names:
                    out.setdefault(n, " ".join(text))
                names, text = ([n.strip() for n in head.group(1).split(",")], []) if head \
                    else ([], [])
                if not head and not line.strip() and not names:
                    continue
            elif line.startswith((" ", "\t")):
                text.append(line.strip())
            else:
                break
    return out


def _schema_of(hint, default) -> dict:
    origin = typing.get_origin(hint)
    if origin in (typing.Union, types.UnionType):
        (inner,) = [a for a in typing.get_args(hint) if a is not type(None)]
        s = _schema_of(inner, default)
        s["type"] = [s["type"], "null"] if isinstance(s.get("type"), str) else s.get("type")
        return s
    if origin is tuple:
        args = typing.get_args(hint)
        item = args[0]
        s = {"type": "array", "items": _schema_of(item, None)}
        if not (len(args) == 2 and args[1] is Ellipsis):
            s["minItems"] = s["maxItems"] = len(args)
        return s
    return {"type": {bool: "boolean", int: "integer", float: "number", str: "string"}.get(
        hint, "string")}


class Settings:
    """Mixin for frozen dataclasses of settings (see the module docstring)."""

    #: the config section's key path, named in error messages, e.g. "sessions.monitor"
    section = "settings"

    @classmethod
    def _hints(cls) -> dict:
        return typing.get_type_hints(cls)

    @classmethod
    def from_dict(cls, values: Mapping | None, where: str | None = None):
        """Build from a config mapping (None: the defaults): ValueError naming the key
        path (`where`, default `section`) of an unknown key, a value of the wrong type,
        NaN or inf, or one out of range."""
        where = where or cls.section
        if values is None:
            values = {}
        if not isinstance(values, Mapping):
            raise ValueError(f"{where}: expected a mapping of settings, got {values!r}")
        known = {f.name for f in fields(cls)}
        hints = cls._hints()
        args = {}
        for key, value in values.items():
            if key not in known:
                raise ValueError(f"{where}.{key}: unknown setting (known: {sorted(known)})")
            args[key] = _coerce(f"{where}.{key}", value, hints[key])
        return cls(**args).validated(where)

    def validated(self, where: str | None = None):
        """Run `check`; its error named under `where` (default `section`). Returns self."""
        try:
            self.check()
        except ValueError as exc:
            raise ValueError(f"{where or self.section}.{exc}") from None
        return self

    def check(self) -> None:
        """Raise ValueError ``"<key>: <problem>"`` for a setting out of range."""

    def as_dict(self) -> dict:
        return {k: list(v) if isinstance(v, tuple) else v for k, v in asdict(self).items()}

    @classmethod
    def schema(cls) -> dict:
        """The JSON schema (draft 2020-12) of the section: every field with its type,
        default and description; no other key."""
        hints, docs = cls._hints(), _descriptions(cls)
        props = {}
        for f in fields(cls):
            default = f.default if f.default is not MISSING else f.default_factory()
            s = _schema_of(hints[f.name], default)
            s["default"] = list(default) if isinstance(default, tuple) else default
            s["description"] = docs.get(f.name, "")
            props[f.name] = s
        return {"type": "object", "additionalProperties": False, "default": {},
                "description": (inspect.getdoc(cls) or "").split("\n")[0],
                "properties": props}
