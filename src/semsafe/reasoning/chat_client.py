"""A minimal client for OpenAI-compatible chat-completions servers, with retries and a cache.

Works with OpenAI, Ollama (``http://localhost:11434/v1``), vLLM and llama.cpp's server: one
``POST {base_url}/chat/completions`` per request, JSON answers asked for with
``response_format: {"type": "json_object"}``. Configuration by arguments or environment:
``SEMSAFE_LLM_BASE_URL`` (else ``OPENAI_BASE_URL``, else OpenAI's when an API key is given:
with neither a URL nor a key the client refuses at once), ``SEMSAFE_LLM_MODEL`` (else
``OPENAI_MODEL``), ``SEMSAFE_LLM_API_KEY`` (else ``OPENAI_API_KEY``).

Failures never raise out of ``complete``: it returns a ``ChatReply`` whose ``error`` says
what failed (``timeout``, ``http 503``, ``connection``, ``malformed response``, ``refusal``,
``empty answer``). Timeouts, connection errors, HTTP 429 and 5xx are retried ``retries``
times with exponential back-off, or after the wait a ``Retry-After`` header asks for (at most
``MAX_RETRY_AFTER``). Successful answers are cached on disk, keyed by the SHA-256
of the server URL and the request body (the sample index is part of the body, so k votes are
k distinct requests); ``cache_dir=None`` disables the cache.
"""

from __future__ import annotations

import hashlib
import json
import logging
import os
import time
import urllib.error
import urllib.request
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from semsafe.exceptions import ReasoningError

log = logging.getLogger(__name__)
DEFAULT_BASE_URL = "https://api.openai.com/v1"
DEFAULT_MODEL = "gpt-4o"
RETRIED_HTTP = frozenset({408, 409, 429, 500, 502, 503, 504})


def default_cache_dir() -> Path:
    """``$XDG_CACHE_HOME/semsafe/llm`` (``~/.cache/semsafe/llm``)."""
    return Path(os.environ.get("XDG_CACHE_HOME", Path.home() / ".cache")) / "semsafe" / "llm"


@dataclass(frozen=True)
class ChatConfig:
    """Where and how to ask. ``timeout`` [s] per attempt, ``backoff`` [s] before the first retry."""

    base_url: str = ""
    model: str = ""
    api_key: str = ""
    timeout: float = 30.0
    retries: int = 2
    backoff: float = 1.0
    temperature: float = 0.0
    cache_dir: Path | None = None

    def resolved(self) -> ChatConfig:
        """This configuration with empty fields taken from the environment (module doc).

        Neither a base URL nor an API key, from the arguments or the environment, is a
        ``ReasoningError`` at once: nobody asked for the public default endpoint."""
        env = os.environ.get
        base_url = self.base_url or env("SEMSAFE_LLM_BASE_URL") or env("OPENAI_BASE_URL") or ""
        api_key = self.api_key or env("SEMSAFE_LLM_API_KEY") or env("OPENAI_API_KEY") or ""
        if not base_url and not api_key:
            raise ReasoningError(
                "the openai backend needs a server: --base-url URL (or SEMSAFE_LLM_BASE_URL) for a local "
                f"one, or --api-key KEY (or SEMSAFE_LLM_API_KEY) for {DEFAULT_BASE_URL}"
            )
        return ChatConfig(
            base_url=base_url or DEFAULT_BASE_URL,
            model=self.model or env("SEMSAFE_LLM_MODEL") or env("OPENAI_MODEL") or DEFAULT_MODEL,
            api_key=api_key,
            timeout=self.timeout,
            retries=self.retries,
            backoff=self.backoff,
            temperature=self.temperature,
            cache_dir=self.cache_dir,
        )


@dataclass(frozen=True)
class ChatReply:
    """The assistant's text, or ``error`` (then ``text`` is empty). ``cached``: from the cache."""

    text: str = ""
    error: str = ""
    cached: bool = False


class ChatClient:
    """Sends chat-completion requests to one server (module doc)."""

    def __init__(self, config: ChatConfig) -> None:
        self.config = config.resolved()

    def _cache_path(self, body: dict[str, Any]) -> Path | None:
        if self.config.cache_dir is None:
            return None
        key = json.dumps({"url": self.config.base_url, "body": body}, sort_keys=True)
        return Path(self.config.cache_dir) / f"{hashlib.sha256(key.encode()).hexdigest()}.json"

    def complete(self, messages: list[dict[str, Any]], sample: int = 0) -> ChatReply:
        """The answer to ``messages``; ``sample`` distinguishes repeated draws for voting."""
        body = {
            "model": self.config.model,
            "messages": messages,
            "temperature": self.config.temperature if sample == 0 else max(self.config.temperature, 0.7),
            "response_format": {"type": "json_object"},
            "seed": sample,
        }
        cache = self._cache_path(body)
        if cache is not None and cache.exists():
            try:
                return ChatReply(json.loads(cache.read_text())["text"], cached=True)
            except (OSError, ValueError, KeyError):
                pass  # a damaged entry is asked again and overwritten
        reply = self._send(body)
        if cache is not None and not reply.error:
            cache.parent.mkdir(parents=True, exist_ok=True)
            tmp = cache.with_suffix(".tmp")
            tmp.write_text(json.dumps({"text": reply.text}))
            tmp.replace(cache)
        return reply

    def _send(self, body: dict[str, Any]) -> ChatReply:
        url = self.config.base_url.rstrip("/") + "/chat/completions"
        headers = {"Content-Type": "application/json"}
        if self.config.api_key:
            headers["Authorization"] = f"Bearer {self.config.api_key}"
        data = json.dumps(body).encode()
        error, wait = "", None
        for attempt in range(self.config.retries + 1):
            if attempt:
                time.sleep(wait if wait is not None else self.config.backoff * 2 ** (attempt - 1))
                wait = None
            request = urllib.request.Request(url, data=data, headers=headers, method="POST")
            try:
                with urllib.request.urlopen(request, timeout=self.config.timeout) as response:
                    raw = response.read()
            except urllib.error.HTTPError as exc:
                error = f"http {exc.code}"
                if exc.code in RETRIED_HTTP:
                    wait = _retry_after(exc.headers.get("Retry-After") if exc.headers else None)
                    log.info(
                        "LLM server answered %s; retrying (%d left)", error, self.config.retries - attempt
                    )
                    continue
                return ChatReply(error=error)
            except TimeoutError:
                error = "timeout"
                continue
            except urllib.error.URLError as exc:
                error = "timeout" if isinstance(exc.reason, TimeoutError) else "connection"
                continue
            except OSError:
                error = "connection"
                continue
            return _parse_reply(raw)
        return ChatReply(error=error)


MAX_RETRY_AFTER = 60.0
"""[s] The longest wait a server's Retry-After may ask for."""


def _retry_after(value: str | None) -> float | None:
    """Seconds a ``Retry-After`` header asks to wait (delta-seconds or an HTTP date), capped at
    ``MAX_RETRY_AFTER``; None when absent or unreadable."""
    if not value:
        return None
    try:
        seconds = float(value)
    except ValueError:
        try:
            from email.utils import parsedate_to_datetime

            seconds = parsedate_to_datetime(value).timestamp() - time.time()
        except (TypeError, ValueError):
            return None
    return min(max(seconds, 0.0), MAX_RETRY_AFTER) if seconds == seconds else None


def _parse_reply(raw: bytes) -> ChatReply:
    """The assistant text of a chat-completion response body, or what is wrong with it."""
    try:
        doc = json.loads(raw)
        choice = doc["choices"][0]
        message = choice["message"]
    except (ValueError, KeyError, IndexError, TypeError):
        return ChatReply(error="malformed response")
    if message.get("refusal") or choice.get("finish_reason") == "content_filter":
        return ChatReply(error="refusal")
    text = message.get("content")
    if not isinstance(text, str) or not text.strip():
        return ChatReply(error="empty answer")
    return ChatReply(text)
