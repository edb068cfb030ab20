"""YAML reading with YAML 1.2 booleans: only true/false are booleans.

PyYAML follows YAML 1.1, where ``on``, ``off``, ``yes`` and ``no`` are booleans, so the
relation ``on`` in ``[stove, on]`` would arrive as ``True``. Every semsafe file is read with
``load_yaml``, which keeps those words as strings.
"""

from __future__ import annotations

import re
from typing import Any

import yaml


class _Loader(yaml.SafeLoader):
    pass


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
