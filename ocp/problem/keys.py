"""Declared YAML keys and type registries (no CasADi).

A goal, constraint or component type declares its keys once, as :class:`Key` objects (kind,
unit, default, allowed values); :func:`read_keys` validates a YAML mapping against them (unknown
keys get the nearest valid one suggested, missing required keys and wrong types name the key)
and fills the defaults. A :class:`Registry` maps ``type:`` names to classes, so the valid
types and "did you mean" hints come from what is registered.
"""
from __future__ import annotations

import difflib
from collections.abc import Mapping
from dataclasses import dataclass
from typing import Any

from ..yamlio import Reader, describe

#: Key kinds: a number (SI units), an integer, a name/regex string, true/false, an interval
#: ``[lower, upper]`` (or one number for lower = upper), one of ``choices``, a list, a mapping,
#: or anything (checked by the type that uses it)
KINDS = ("number", "integer", "string", "boolean", "interval", "choice", "list", "mapping", "any")


@dataclass(frozen=True)
class Key:
    """One YAML key: ``kind`` (:data:`KINDS`), ``unit`` (SI), ``default`` (None: absent when not
    given), ``required``, ``choices`` for kind ``choice``, ``minimum`` for numbers, and a line
    of ``doc``."""

    kind: str
    unit: str = "(-)"
    default: Any = None
    required: bool = False
    choices: tuple = ()
    minimum: float | None = None
    doc: str = ""

    def read(self, r: Reader, value: Any, key: str) -> Any:
        if self.kind == "number":
            return r.number(value, key, self.unit, minimum=self.minimum)
        if self.kind == "integer":
            if isinstance(value, bool) or not isinstance(value, int) or (self.minimum is not None and value < self.minimum):
                r.fail(key, f"expected an integer{'' if self.minimum is None else f' >= {self.minimum:g}'}, "
                            f"got {describe(value)}")
            return value
        if self.kind == "string":
            return r.name(value, key)
        if self.kind == "boolean":
            return r.boolean(value, key)
        if self.kind == "interval":
            if isinstance(value, (list, tuple)):
                lo, hi = r.vector(value, key, self.unit, 2)
                if lo > hi:
                    r.fail(key, f"lower bound {lo} exceeds upper bound {hi} {self.unit}")
                return lo, hi
            x = r.number(value, key, self.unit)
            return x, x
        if self.kind == "choice":
            if value not in self.choices:
                r.fail(key, f"expected {' or '.join(map(str, self.choices))}, got {describe(value)}")
            return value
        if self.kind == "list" and not isinstance(value, (list, tuple)):
            r.fail(key, f"expected a list, got {describe(value)}")
        if self.kind == "mapping" and not isinstance(value, Mapping):
            r.fail(key, f"expected a mapping, got {describe(value)}")
        return value


def read_keys(r: Reader, value: Any, key: str, keys: Mapping[str, Key], fixed: tuple[str, ...] = ("type",)) -> dict:
    """`value` (a YAML mapping at `key`) checked against the declared `keys` (plus the `fixed`
    ones, read by the caller): the read values, with defaults for keys not given."""
    r.mapping(value, key, (*fixed, *keys), required=tuple(k for k, d in keys.items() if d.required))
    out = {}
    for name, decl in keys.items():
        if name in value:
            out[name] = decl.read(r, value[name], f"{key}.{name}")
        elif decl.default is not None:
            out[name] = decl.default
    return out


class Registry:
    """``type:`` name → class, for one family (goal, constraint, component)."""

    def __init__(self, what: str):
        self.what = what
        self.types: dict[str, type] = {}

    def register(self, name: str):
        """Class decorator: register the class under `name` (also set as its ``type_name``)."""
        def deco(cls):
            cls.type_name = name
            self.types[name] = cls
            return cls
        return deco

    def lookup(self, r: Reader, value: Any, key: str) -> type:
        """The class named by ``value["type"]``; an input error at ``key`` listing the valid types."""
        if not isinstance(value, Mapping) or "type" not in value:
            r.fail(key, f"expected a mapping with a 'type' ({', '.join(self.types)})")
        t = value["type"]
        if not isinstance(t, str) or t not in self.types:
            near = difflib.get_close_matches(str(t), list(self.types), n=1)
            hint = f"did you mean '{near[0]}'? " if near else ""
            r.fail(f"{key}.type", f"unknown {self.what} type {t!r}; {hint}valid types: {', '.join(self.types)}")
        return self.types[t]
