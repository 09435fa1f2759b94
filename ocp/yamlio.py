"""YAML reading with file/key error messages, shared by model and problem files.

:class:`Reader` gives typed access to parsed YAML (numbers with units, vectors, names,
mappings with allowed keys) and raises :class:`ocp.errors.InputError` naming the file and the
key path and saying what was expected; unknown keys get the nearest valid key suggested.
"""
from __future__ import annotations

import re
from collections import deque
from collections.abc import Hashable, Mapping
from pathlib import Path
from typing import Any

import numpy as np
import yaml

from .errors import InputError, suggest


class _UniqueKeyLoader(yaml.SafeLoader):
    """SafeLoader that rejects duplicate mapping keys instead of keeping the last one."""


def _construct_mapping(loader: _UniqueKeyLoader, node: yaml.MappingNode, deep: bool = False):
    seen: dict[Any, int] = {}
    for key_node, _ in node.value:
        key = loader.construct_object(key_node, deep=deep)
        if not isinstance(key, Hashable):
            raise yaml.constructor.ConstructorError(
                None, None, f"a mapping key must be a name or a number, not a {type(key).__name__}", key_node.start_mark)
        if key in seen:
            raise yaml.constructor.ConstructorError(
                None, None, f"duplicate key {key!r} (first at line {seen[key] + 1})", key_node.start_mark)
        seen[key] = key_node.start_mark.line
    return loader.construct_mapping(node, deep)


_UniqueKeyLoader.add_constructor(yaml.resolver.BaseResolver.DEFAULT_MAPPING_TAG, _construct_mapping)
# YAML 1.1 (PyYAML) reads 1e6 and 1.0e6 as strings; accept them as floats, as YAML 1.2 does.
_UniqueKeyLoader.yaml_implicit_resolvers = {k: list(v) for k, v in yaml.SafeLoader.yaml_implicit_resolvers.items()}
_UniqueKeyLoader.add_implicit_resolver(
    "tag:yaml.org,2002:float",
    re.compile(r"""^(?:[-+]?(?:[0-9][0-9_]*)\.[0-9_]*(?:[eE][-+]?[0-9]+)?
                    |[-+]?(?:[0-9][0-9_]*)(?:[eE][-+]?[0-9]+)
                    |\.[0-9_]+(?:[eE][-+]?[0-9]+)?
                    |[-+]?\.(?:inf|Inf|INF)
                    |\.(?:nan|NaN|NAN))$""", re.X),
    list("-+0123456789."))


#: limits on what a model or problem YAML file may hold: its size in bytes, its nesting depth,
#: and its number of values with every alias expanded (a "billion laughs" file is small but
#: expands to more values than memory holds once any code walks it)
MAX_YAML_BYTES = 64 * 2**20
MAX_YAML_DEPTH = 100
MAX_YAML_VALUES = 1_000_000


def read_yaml(path: str | Path) -> Any:
    """Parse a YAML file; syntax errors, duplicate keys, non-UTF-8 text and files beyond the
    limits above become InputError with the file (and line)."""
    path = Path(path)
    if not path.is_file():
        raise InputError(str(path), "file not found" if not path.exists() else "not a file")
    if path.stat().st_size > MAX_YAML_BYTES:
        raise InputError(str(path), f"file of {path.stat().st_size / 2**20:.0f} MiB; a model or problem YAML "
                                    f"file may hold at most {MAX_YAML_BYTES // 2**20} MiB")
    try:
        with path.open(encoding="utf-8") as fh:
            loader = _UniqueKeyLoader(fh)  # noqa: S506 - SafeLoader subclass
            try:
                node = _nesting_depth_first(loader)
                _check_expanded_size(node, path)
                return None if node is None else loader.construct_document(node)
            finally:
                loader.dispose()
    except yaml.MarkedYAMLError as exc:
        mark = exc.problem_mark or exc.context_mark
        where = f"{path}:{mark.line + 1}:{mark.column + 1}" if mark else str(path)
        raise InputError(where, f"YAML syntax error: {exc.problem or exc.context}") from None
    except yaml.YAMLError as exc:
        raise InputError(str(path), f"YAML error: {exc}") from None
    except UnicodeDecodeError as exc:
        raise InputError(str(path), f"not UTF-8 text (byte {exc.start}): YAML files are read as UTF-8") from None


def parse_value(text: str) -> Any:
    """A value typed on the command line (``--set key=value``), read as YAML files are (1e6 is a
    number, duplicate keys are errors)."""
    return yaml.load(text, Loader=_UniqueKeyLoader)  # noqa: S506 - SafeLoader subclass


def _nesting_depth_first(loader: yaml.SafeLoader):
    """The document's node graph, refused beyond :data:`MAX_YAML_DEPTH` levels before PyYAML's
    recursive composer reaches Python's recursion limit: the parser's events are counted first."""
    depth, events = 0, []
    while not loader.check_event(yaml.StreamEndEvent):
        event = loader.peek_event()
        if isinstance(event, (yaml.MappingStartEvent, yaml.SequenceStartEvent)):
            depth += 1
            if depth > MAX_YAML_DEPTH:
                m = event.start_mark
                raise InputError(f"{loader.name}:{m.line + 1}:{m.column + 1}",
                                 f"nested more than {MAX_YAML_DEPTH} levels deep")
        elif isinstance(event, (yaml.MappingEndEvent, yaml.SequenceEndEvent)):
            depth -= 1
        events.append(loader.get_event())
    events.append(loader.get_event())
    replay = _EventReplay(events)
    node = replay.get_single_node()
    replay.dispose()
    return node


class _EventReplay(yaml.composer.Composer, yaml.resolver.Resolver):
    """PyYAML's composer over a list of already parsed events."""

    def __init__(self, events: list):
        self._events = deque(events)
        yaml.composer.Composer.__init__(self)
        yaml.resolver.Resolver.__init__(self)
        self.yaml_implicit_resolvers = _UniqueKeyLoader.yaml_implicit_resolvers

    def check_event(self, *choices):
        return bool(self._events) and (not choices or isinstance(self._events[0], choices))

    def peek_event(self):
        return self._events[0]

    def get_event(self):
        return self._events.popleft()

    def dispose(self):
        self._events = deque()


def _check_expanded_size(node, path: Path) -> None:
    """Refuse a node graph with more than :data:`MAX_YAML_VALUES` values once aliases are
    expanded (each alias counts its anchor's whole size), or with an alias inside itself."""
    if node is None:
        return
    size: dict[int, int] = {}
    stack = [(node, False)]
    open_: set[int] = set()
    while stack:
        n, done = stack.pop()
        if id(n) in size:
            continue
        children = ([c for kv in n.value for c in kv] if isinstance(n, yaml.MappingNode)
                    else list(n.value) if isinstance(n, yaml.SequenceNode) else [])
        if done:
            open_.discard(id(n))
            size[id(n)] = 1 + sum(size[id(c)] for c in children)
            if size[id(n)] > MAX_YAML_VALUES:
                m = n.start_mark
                raise InputError(f"{path}:{m.line + 1}:{m.column + 1}",
                                 f"expands to more than {MAX_YAML_VALUES} values (aliases of aliases?)")
            continue
        if id(n) in open_:
            m = n.start_mark
            raise InputError(f"{path}:{m.line + 1}:{m.column + 1}", "an alias refers to a value that contains it")
        open_.add(id(n))
        stack.append((n, True))
        stack.extend((c, False) for c in children if id(c) not in size)


def beside(file: str | Path, value: str | Path) -> Path:
    """``value`` as a path: absolute as given, relative to the folder of the YAML ``file``."""
    value = Path(value)
    return value if value.is_absolute() else Path(file).parent / value


class Reader:
    """Typed access to a parsed YAML mapping with key-path error messages."""

    def __init__(self, file: str, prefix: str = ""):
        self.file = file
        self.prefix = prefix  # key path of the mapping being read (e.g. phases.push_off)

    def where(self, key: str) -> str:
        key = join_key(self.prefix, key) if self.prefix and key else (key or self.prefix)
        return f"{self.file}: {key}" if key else self.file

    def fail(self, key: str, message: str):
        raise InputError(self.where(key), message)

    def mapping(self, value: Any, key: str, allowed: tuple[str, ...], required: tuple[str, ...] = ()):
        if not isinstance(value, Mapping):
            self.fail(key, f"expected a mapping with keys {', '.join(allowed)}, got {describe(value)}")
        for k in value:
            if k not in allowed:
                self.fail(join_key(key, k), f"unknown key '{k}'" + suggest(str(k), allowed, "valid keys"))
        for k in required:
            if k not in value:
                self.fail(join_key(key, k), "missing required key")
        return value

    def number(self, value: Any, key: str, unit: str, *, minimum: float | None = None,
               positive: bool = False) -> float:
        if isinstance(value, bool) or not isinstance(value, (int, float)):
            self.fail(key, f"expected a number in {unit} (SI units, no unit strings), got {describe(value)}")
        x = float(value)
        if not np.isfinite(x):
            self.fail(key, f"expected a finite number in {unit}, got {value}")
        if positive and x <= 0:
            self.fail(key, f"expected a positive number in {unit}, got {value}")
        if minimum is not None and x < minimum:
            self.fail(key, f"expected a number >= {minimum} {unit}, got {value}")
        return x

    def vector(self, value: Any, key: str, unit: str, n: int | tuple[int, ...] = 3) -> tuple[float, ...]:
        sizes = (n,) if isinstance(n, int) else n
        if not isinstance(value, (list, tuple)) or len(value) not in sizes:
            self.fail(key, f"expected a list of {' or '.join(map(str, sizes))} numbers in {unit}, "
                           f"got {describe(value)}")
        return tuple(self.number(v, f"{key}[{i}]", unit) for i, v in enumerate(value))

    def name(self, value: Any, key: str) -> str:
        if not isinstance(value, str) or not value.strip():
            self.fail(key, f"expected a non-empty name, got {describe(value)}")
        return value

    def boolean(self, value: Any, key: str) -> bool:
        if not isinstance(value, bool):
            self.fail(key, f"expected true or false, got {describe(value)}")
        return value


def join_key(key: str, sub: Any) -> str:
    return f"{key}.{sub}" if key else str(sub)


def describe(value: Any) -> str:
    if isinstance(value, str):
        return f"the string {value!r}" if len(value) <= 80 else f"the string {value[:60]!r}... ({len(value)} characters)"
    if value is None:
        return "nothing (null)"
    return f"{type(value).__name__} {value!r}" if not isinstance(value, (dict, list)) else type(value).__name__


def unknown_name(r: Reader, key: str, value: str, what: str, valid) -> None:
    r.fail(key, f"unknown {what} '{value}'" + suggest(value, valid, "known"))


