"""One entry point for every reasoning backend: ``rules`` (default, offline) or ``openai``."""

from __future__ import annotations

from collections.abc import Callable, Sequence

from semsafe.exceptions import UnknownNameError
from semsafe.reasoning.chat_client import ChatClient, ChatConfig
from semsafe.reasoning.hazard_rules import rules_context
from semsafe.reasoning.llm_reasoner import STRATEGIES, LLMReasoner
from semsafe.world.semantic_context import SemanticContext

BACKENDS = ("rules", "openai")
Reasoner = Callable[[str, Sequence[str], str], SemanticContext]


def make_reasoner(
    backend: str = "rules", strategy: str = "multi", votes: int = 1, chat: ChatConfig | None = None
) -> Reasoner:
    """A function (held, objects, scene) -> SemanticContext for ``backend``.

    ``strategy``, ``votes`` and ``chat`` (server, model, key, timeouts, cache) apply to
    ``openai`` only; the ``rules`` backend is deterministic and needs none of them.
    """
    if backend not in BACKENDS:
        raise UnknownNameError("backend", backend, BACKENDS)
    if backend == "rules":
        return rules_context
    if strategy not in STRATEGIES:
        raise UnknownNameError("strategy", strategy, STRATEGIES)
    return LLMReasoner(ChatClient(chat or ChatConfig()), strategy, votes).infer
