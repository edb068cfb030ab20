"""YAML reading with YAML 1.2 booleans, no aliases, and one-line errors.

PyYAML follows YAML 1.1, where ``on``, ``off``, ``yes`` and ``no`` are booleans, so the
relation ``on`` in ``[stove, on]`` would arrive as ``True``. Every semsafe file is read with
``load_yaml``, which keeps those words as strings, refuses aliases (``*name``: no semsafe
file needs them, and an alias bomb expands to gigabytes) and documents nested deeper than
``MAX_DEPTH``. ``read_yaml`` reads a file as UTF-8 text and raises ``YamlFileError`` with a
one-line reason (unreadable, not text, not valid YAML at line L, column C).
"""

from __future__ import annotations

import re
from pathlib import Path
from typing import Any

import yaml

MAX_DEPTH = 64
"""Deepest nesting of lists and mappings a semsafe file may have."""


class YamlFileError(Exception):
    """A YAML file cannot be read; ``reason`` is one line."""

    def __init__(self, reason: str) -> None:
        self.reason = reason
        super().__init__(reason)


class _Loader(yaml.SafeLoader):
    def compose_node(self, parent, index):
        if self.check_event(yaml.AliasEvent):
            mark = self.peek_event().start_mark
            raise yaml.composer.ComposerError(None, None, "aliases (*name) are not allowed", mark)
        self._depth = getattr(self, "_depth", 0) + 1
        try:
            if self._depth > MAX_DEPTH:
                mark = self.peek_event().start_mark
                raise yaml.composer.ComposerError(None, None, f"nested deeper than {MAX_DEPTH} levels", mark)
            return super().compose_node(parent, index)
        finally:
            self._depth -= 1


_Loader.yaml_implicit_resolvers = {
    first: [(tag, regexp) for tag, regexp in resolvers if tag != "tag:yaml.org,2002:bool"]
    for first, resolvers in yaml.SafeLoader.yaml_implicit_resolvers.items()
}
_Loader.add_implicit_resolver(
    "tag:yaml.org,2002:bool", re.compile(r"^(?:true|True|TRUE|false|False|FALSE)$"), list("tTfF")
)


def load_yaml(text: str) -> Any:
    """Parse one YAML document (safe types; YAML 1.2 booleans). Raises ``yaml.YAMLError``."""
    return yaml.load(text, Loader=_Loader)


def yaml_problem(exc: yaml.YAMLError) -> str:
    """A one-line description of a YAML error: what, and at which line and column."""
    if isinstance(exc, yaml.MarkedYAMLError) and exc.problem_mark is not None:
        mark = exc.problem_mark
        return f"not valid YAML: {exc.problem} at line {mark.line + 1}, column {mark.column + 1}"
    return f"not valid YAML: {str(exc).splitlines()[0] if str(exc) else type(exc).__name__}"


def read_yaml(path: str | Path) -> Any:
    """The document of a UTF-8 YAML file; ``YamlFileError`` (one line) on any problem."""
    try:
        text = Path(path).read_text(encoding="utf-8")
    except UnicodeDecodeError as exc:
        raise YamlFileError(f"not UTF-8 text (byte {exc.start}: {exc.reason})") from exc
    except OSError as exc:
        raise YamlFileError(f"cannot read file: {exc.strerror or exc}") from exc
    try:
        return load_yaml(text)
    except yaml.YAMLError as exc:
        raise YamlFileError(yaml_problem(exc)) from exc


class FlowList(list):
    """A list written in YAML flow style by ``dump_yaml``: ``[laptop, above]``."""


class _Dumper(yaml.SafeDumper):
    """PyYAML's safe dumper with ``FlowList`` (a subclass: PyYAML's own stays untouched)."""


_Dumper.add_representer(
    FlowList, lambda dumper, data: dumper.represent_sequence("tag:yaml.org,2002:seq", data, flow_style=True)
)


def dump_yaml(doc: Any, width: int = 110) -> str:
    """YAML text of ``doc`` (safe types and ``FlowList``), keys in their given order."""
    return yaml.dump(doc, Dumper=_Dumper, sort_keys=False, allow_unicode=True, width=width)
