"""The project's JSON schemas (config and sheets): loading, defaults, and messages that name the key.

A problem is reported as the dotted key, the value found and what the schema allows, so a user can fix the
file without reading the schema. ``elbowsim.config`` checks the configuration with it; ``io/sheets.py`` the
sheets; the stages' settings read their defaults from it.
"""

from __future__ import annotations

import copy
import difflib
import functools
from collections.abc import Mapping
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import yaml

from elbowsim.io.packaged import SCHEMA_DIR

SCHEMA_PATH = SCHEMA_DIR / "config.schema.yaml"

@dataclass(frozen=True)
class Problem:
    """One bad value: where (key path), and a message saying what was found and what is allowed."""

    path: tuple[str | int, ...]
    message: str


# --- the schema ---------------------------------------------------------------------------------------------

# PyYAML's C parser where it was built with libyaml (the wheels are): it reads the schema in about 0.03 s
# instead of 0.2 s, in every job that imports a module with schema defaults.
_SAFE_LOADER = getattr(yaml, "CSafeLoader", yaml.SafeLoader)


@functools.cache
def _load(path: Path) -> dict[str, Any]:
    with open(path) as fh:
        return yaml.load(fh, Loader=_SAFE_LOADER)


def load_schema(path: Path = SCHEMA_PATH) -> dict[str, Any]:
    """The schema as a dictionary (a private copy: the cached one stays untouched)."""
    return copy.deepcopy(_load(Path(path)))


def _resolve(node: Any, root: Mapping[str, Any]) -> Any:
    while isinstance(node, Mapping) and "$ref" in node:
        target: Any = root
        for part in node["$ref"].removeprefix("#/").split("/"):
            target = target[part]
        node = target
    return node


def schema_node(dotted: str, path: Path = SCHEMA_PATH) -> dict[str, Any]:
    """The schema of a configuration key, e.g. ``"emg.bandpass"`` or ``"cohorts.*.gain"`` (``*``: any name)."""
    root = _load(Path(path))
    node: Any = root
    for part in dotted.split(".") if dotted else []:
        node = _resolve(node, root)
        props = node.get("properties", {})
        node = props[part] if part in props else node.get("additionalProperties")
        if not isinstance(node, Mapping):
            raise KeyError(f"{dotted}: not a key of {path}")
    return _resolve(node, root)


def schema_default(dotted: str) -> Any:
    """The schema's default of one key (the single source of every default)."""
    node = schema_node(dotted)
    if "default" not in node:
        raise KeyError(f"{dotted}: the schema gives no default")
    return copy.deepcopy(node["default"])


def fill_defaults(instance: Any, schema: Mapping[str, Any], root: Mapping[str, Any] | None = None) -> Any:
    """``instance`` with every missing key that has a schema default added, at any depth (in place)."""
    root = schema if root is None else root
    schema = _resolve(schema, root)
    if not isinstance(instance, dict):
        return instance
    props = schema.get("properties", {})
    for name, sub in props.items():
        sub = _resolve(sub, root)
        if name not in instance and "default" in sub:
            instance[name] = copy.deepcopy(sub["default"])
        if name in instance:
            fill_defaults(instance[name], sub, root)
    extra = schema.get("additionalProperties")
    if isinstance(extra, Mapping):
        for name, value in instance.items():
            if name not in props:
                fill_defaults(value, extra, root)
    return instance


def with_defaults(section: Mapping[str, Any] | None, dotted: str) -> dict[str, Any]:
    """A copy of one configuration section with the schema's defaults filled (for ``from_config``
    callers that pass a section straight from a YAML file)."""
    return fill_defaults(copy.deepcopy(dict(section or {})), schema_node(dotted), _load(SCHEMA_PATH))


# --- messages -----------------------------------------------------------------------------------------------

_TYPE_WORDS = {"number": "a number", "integer": "an integer", "string": "a string", "boolean": "true or false",
               "array": "a list", "object": "a mapping", "null": "null"}
_BOUNDS = (("exclusiveMinimum", ">"), ("minimum", ">="), ("exclusiveMaximum", "<"), ("maximum", "<="))


def describe(node: Mapping[str, Any], root: Mapping[str, Any] | None = None) -> str:
    """What a schema node allows, in words: 'a number > 0 and <= 0.3 (electromechanical delay (s))'."""
    node = _resolve(node, root or {})
    if not isinstance(node, Mapping):
        return "any value" if node else "nothing (remove it)"
    types = node.get("type", [])
    types = [types] if isinstance(types, str) else list(types)
    limited = "null" in types and len(types) > 1 and any(key in node for key, _ in (*_BOUNDS, ("pattern", "")))
    if "enum" in node:
        text = f"one of {node['enum']}"
    elif "const" in node:
        text = f"exactly {node['const']!r}"
    elif types == ["string"] and node.get("minLength"):
        text = "a non-empty string"
    else:
        # "or null" goes after the limits, which bound the other types: "a number >= 20, or null".
        text = " or ".join(_TYPE_WORDS[t] for t in types if t != "null" or not limited) or "a value"
    limits = [f"{word} {node[key]}" for key, word in _BOUNDS if key in node]
    if "pattern" in node:
        limits.append(f"matching the pattern {node['pattern']}")
    if "minItems" in node and node.get("minItems") == node.get("maxItems"):
        limits.append(f"with exactly {node['minItems']} items")
    elif "minItems" in node:
        limits.append(f"with at least {node['minItems']} item(s)")
    if node.get("uniqueItems"):
        limits.append("without repeats")
    if isinstance(node.get("contains"), Mapping) and "const" in node["contains"]:
        limits.append(f"containing {node['contains']['const']!r}")
    if isinstance(node.get("items"), Mapping) and "array" in types:
        limits.append(f"each {describe(node['items'], root)}")
    if limits:
        text += " " + " and ".join(limits) + (", or null" if limited else "")
    if "description" in node:
        text += f" ({node['description']})"
    return text


def dotted_key(path: tuple[str | int, ...] | list[str | int]) -> str:
    parts: list[str] = []
    for p in path:
        parts.append(f"[{p}]" if isinstance(p, int) else ("." if parts else "") + str(p))
    return "".join(parts) or "(top level)"


def _shown(value: Any) -> str:
    text = repr(value)
    return text if len(text) < 80 else f"a {type(value).__name__} ({text[:60]}...)"


def _error_problems(error: Any, root: Mapping[str, Any]) -> list[Problem]:
    path = tuple(error.absolute_path)
    node = error.schema if isinstance(error.schema, Mapping) else {}
    if error.validator == "required":
        # A conditional rule (an if/then branch, which has no 'type') says in its description when the key
        # is needed; an ordinary node's description is about the node itself.
        why = node.get("description", "required") if "type" not in node else "required"
        out = []
        for name in (n for n in error.validator_value if n not in error.instance):
            sub = node.get("properties", {}).get(name, {})
            what = f"; give {describe(sub, root)}" if isinstance(sub, Mapping) and sub else ""
            out.append(Problem((*path, name), f"missing ({why}){what}"))
        return out
    if error.validator == "additionalProperties" and isinstance(error.instance, Mapping):
        allowed = sorted(node.get("properties", {}))
        out = []
        for name in sorted(set(error.instance) - set(allowed), key=str):
            close = difflib.get_close_matches(str(name), allowed, n=1)
            hint = f"; did you mean {close[0]!r}?" if close else ""
            out.append(Problem((*path, name), f"unknown key; the keys allowed under {dotted_key(path)} are "
                                              f"{allowed}{hint}"))
        return out
    if "propertyNames" in error.schema_path:
        return [Problem((*path, str(error.instance)), f"{error.instance!r} is not a valid name; allowed: "
                                                       f"{describe(node, root)}")]
    return [Problem(path, f"got {_shown(error.instance)}; allowed: {describe(node, root)}")]


def schema_problems(instance: Any, schema: Mapping[str, Any]) -> list[Problem]:
    """Every place where ``instance`` breaks ``schema``: one Problem per key, however many keywords fail
    there (a string where a number in a range is expected fails 'type' and 'minimum' but is one mistake)."""
    import jsonschema  # 0.1 s: only when something is validated

    validator = jsonschema.Draft202012Validator(schema)
    seen: dict[tuple[str | int, ...], Problem] = {}
    for error in validator.iter_errors(instance):
        for problem in _error_problems(error, schema):
            seen.setdefault(problem.path, problem)
    # A bad mapping gives one message: its own, not one more per key below it.
    paths = sorted(seen, key=lambda p: [str(x) for x in p])
    kept = [p for p in paths if not any(q != p and p[:len(q)] == q for q in paths)]
    return [seen[p] for p in kept]


# --- the configuration --------------------------------------------------------------------------------------
