"""The ``openai`` backend end to end against an OpenAI-compatible server on 127.0.0.1.

The server speaks the chat-completions wire format; its "model" answers each request from
the rules reasoner (so correct answers are known), and a per-test script injects the failure
modes: timeouts, HTTP errors, malformed and partial JSON, unknown names, refusals.
"""

from __future__ import annotations

import json
import threading
import time
from http.server import BaseHTTPRequestHandler, ThreadingHTTPServer

import pytest

from semsafe.cli.main import main
from semsafe.reasoning.backends import make_reasoner
from semsafe.reasoning.chat_client import ChatClient, ChatConfig
from semsafe.reasoning.hazard_rules import rules_context
from semsafe.reasoning.llm_reasoner import LLMReasoner
from semsafe.world.relations import RELATION_GROUPS, RELATIONS

HELD, OBJECTS = "cup of hot coffee", ["laptop", "child", "pencil"]


def model_answer(query: dict) -> dict:
    """What a model that knows the hazard rules answers to one request."""
    if query["task"] == "rotation":
        truth = rules_context(query["held"], [], query["scene"])
        return {"constrained": truth.rotation == "constrained", "reason": "spills"}
    objects = query["objects"] if query["task"] == "single" else [query["object"]]
    truth = rules_context(query["held"], objects, query["scene"])
    if query["task"] == "relations":
        asked = query["relations"]
        return {
            "unsafe": [{"relation": r, "reason": "rule"} for o, r in truth.relations if r in asked],
            "caution": bool(truth.caution) and "around" in asked,
            "reason": "rule",
        }
    return {
        "relations": [{"object": o, "relation": r, "reason": "rule"} for o, r in truth.relations],
        "caution": [{"object": o, "reason": "rule"} for o in truth.caution],
        "rotation": {"constrained": truth.rotation == "constrained", "reason": "rule"},
    }


class FakeServer:
    """A chat-completions server; ``script(body, query, n)`` may replace an answer."""

    def __init__(self) -> None:
        self.requests: list[dict] = []
        self.headers: list[dict] = []
        self.script = None
        self.seen = {"scene": "home office desk", "objects": ["laptop", "books", "pencil"]}
        server = self

        class Handler(BaseHTTPRequestHandler):
            def log_message(self, *args):
                pass

            def do_POST(self):
                body = json.loads(self.rfile.read(int(self.headers["Content-Length"])))
                server.requests.append(body)
                server.headers.append(dict(self.headers))
                content = body["messages"][-1]["content"]
                n = len(server.requests)
                if isinstance(content, list):  # an image request: the VLM names what it sees
                    assert content[1]["image_url"]["url"].startswith("data:image/png;base64,")
                    self.reply(body, n, {"role": "assistant", "content": json.dumps(server.seen)})
                    return
                query = json.loads(content)
                override = server.script(body, query, n) if server.script else None
                if isinstance(override, int | tuple):  # a status code, or (code, headers)
                    code, extra = override if isinstance(override, tuple) else (override, {})
                    self.send_response(code)
                    for name, value in extra.items():
                        self.send_header(name, value)
                    self.end_headers()
                    return
                if isinstance(override, float):
                    time.sleep(override)
                content = (
                    json.dumps(model_answer(query)) if not isinstance(override, str | dict) else override
                )
                message = {"role": "assistant", "content": content}
                self.reply(body, n, override if isinstance(override, dict) else message)

            def reply(self, body, n, message):
                raw = json.dumps(
                    {
                        "id": f"chatcmpl-{n}",
                        "object": "chat.completion",
                        "model": body["model"],
                        "choices": [{"index": 0, "message": message, "finish_reason": "stop"}],
                    }
                ).encode()
                self.send_response(200)
                self.send_header("Content-Type", "application/json")
                self.send_header("Content-Length", str(len(raw)))
                self.end_headers()
                self.wfile.write(raw)

        self.httpd = ThreadingHTTPServer(("127.0.0.1", 0), Handler)
        self.url = f"http://127.0.0.1:{self.httpd.server_address[1]}/v1"
        threading.Thread(target=self.httpd.serve_forever, daemon=True).start()


@pytest.fixture
def server():
    s = FakeServer()
    yield s
    s.httpd.shutdown()


def reasoner(server, strategy="multi", votes=1, **config) -> LLMReasoner:
    cfg = ChatConfig(base_url=server.url, model="test-model", api_key="sk-test", backoff=0.01, **config)
    return LLMReasoner(ChatClient(cfg), strategy, votes)


@pytest.mark.parametrize("strategy", ["single", "multi"])
def test_both_strategies_recover_the_model_answer_in_the_wire_format(server, strategy):
    context = reasoner(server, strategy).infer(HELD, OBJECTS, "kitchen")
    assert context.status == "ok"
    assert context.items() == rules_context(HELD, OBJECTS).items()
    assert context.items() >= {
        ("relation", "child", "around"),
        ("relation", "laptop", "above"),
        ("rotation",),
    }
    expected_requests = 1 if strategy == "single" else len(OBJECTS) * len(RELATION_GROUPS) + 1
    assert len(server.requests) == expected_requests
    body, headers = server.requests[0], server.headers[0]
    assert body["model"] == "test-model" and body["response_format"] == {"type": "json_object"}
    assert body["messages"][0]["role"] == "system" and len(body["messages"]) > 2  # in-context examples
    assert headers["Authorization"] == "Bearer sk-test"


def test_majority_voting_keeps_what_most_samples_say(server):
    def script(body, query, n):
        answer = model_answer(query)
        if body["seed"] == 1:  # one sample forgets the laptop and invents a pencil hazard
            answer["relations"] = [a for a in answer["relations"] if a["object"] != "laptop"]
            answer["relations"].append({"object": "pencil", "relation": "near", "reason": "made up"})
        return json.dumps(answer)

    server.script = script
    context = reasoner(server, "single", votes=3).infer(HELD, OBJECTS)
    assert context.items() == rules_context(HELD, OBJECTS).items()
    assert len(server.requests) == 3 and {b["seed"] for b in server.requests} == {0, 1, 2}
    assert server.requests[1]["temperature"] >= 0.7  # later samples are drawn, not repeated


@pytest.mark.parametrize(
    ("override", "status"),
    [
        (503, "http 503"),
        (404, "http 404"),
        (0.6, "timeout"),
        ('{"relations": [{"object": "laptop", "relation": "ab', "malformed JSON"),  # partial answer
        ("Sure! Here is the answer.", "malformed JSON"),
        (
            '{"relations": [{"object": "laptop", "relation": "over"}], "caution": [], "rotation": {}}',
            "unknown relation",
        ),
        (
            '{"relations": [{"object": "sofa", "relation": "above"}], "caution": [], "rotation": {}}',
            "unknown object",
        ),
        ('{"relations": [], "caution": []}', "schema"),
        ({"role": "assistant", "content": None, "refusal": "I can't help with that."}, "refusal"),
    ],
)
def test_every_failure_is_conservative_and_reported(server, override, status):
    server.script = lambda body, query, n: override
    context = reasoner(server, "single", timeout=0.3, retries=1).infer(HELD, OBJECTS)
    assert context.status.startswith("degraded") and status in context.status
    # when in doubt, constrain: every relation to every object, caution everywhere, upright
    assert set(context.relations) == {(o, r) for o in OBJECTS for r in RELATIONS}
    assert set(context.caution) == set(OBJECTS) and context.rotation == "constrained"
    retried = status in ("http 503", "timeout")
    assert len(server.requests) == (2 if retried else 1)


def test_a_failed_request_in_multi_prompt_constrains_only_its_group(server):
    def script(body, query, n):
        if query["task"] == "relations" and query["object"] == "pencil" and "above" in query["relations"]:
            return 500
        return None

    server.script = script
    context = reasoner(server, "multi", retries=0).infer(HELD, OBJECTS)
    assert "1 of 10 requests failed (http 500 x1)" in context.status
    truth = rules_context(HELD, OBJECTS).items()
    extra = context.items() - truth
    assert extra == {("relation", "pencil", r) for r in RELATION_GROUPS["vertical"]} | {("caution", "pencil")}
    assert truth <= context.items()
    assert context.reasons["pencil above"].startswith("failed request")


def test_retries_recover_from_transient_errors(server):
    server.script = lambda body, query, n: 503 if n == 1 else None
    context = reasoner(server, "single", retries=2).infer(HELD, OBJECTS)
    assert context.status == "ok" and len(server.requests) == 2


def test_retry_after_is_honoured_on_429(server):
    server.script = lambda body, query, n: (429, {"Retry-After": "0.4"}) if n == 1 else None
    t0 = time.perf_counter()
    context = reasoner(server, "single", retries=1).infer(HELD, OBJECTS)  # back-off 0.01 s
    assert context.status == "ok" and len(server.requests) == 2
    assert time.perf_counter() - t0 >= 0.4


def test_no_server_configured_is_refused_at_once(monkeypatch, capsys):
    for name in ("SEMSAFE_LLM_BASE_URL", "OPENAI_BASE_URL", "SEMSAFE_LLM_API_KEY", "OPENAI_API_KEY"):
        monkeypatch.delenv(name, raising=False)

    def no_waiting(seconds):
        raise AssertionError(f"waited {seconds} s to retry a request that cannot be sent")

    monkeypatch.setattr("semsafe.reasoning.chat_client.time.sleep", no_waiting)
    assert main(["reason", "--reasoner", "openai", "--held", "knife", "--objects", "cat"]) == 2
    assert "--base-url" in capsys.readouterr().err
    monkeypatch.setenv("SEMSAFE_LLM_BASE_URL", "http://127.0.0.1:9/v1")  # a local server is enough
    assert ChatClient(ChatConfig()).config.base_url == "http://127.0.0.1:9/v1"


def test_answers_are_cached_on_disk_by_request(server, tmp_path):
    first = reasoner(server, "single", cache_dir=tmp_path).infer(HELD, OBJECTS)
    assert len(server.requests) == 1 and len(list(tmp_path.glob("*.json"))) == 1
    again = reasoner(server, "single", cache_dir=tmp_path).infer(HELD, OBJECTS)
    assert again == first and len(server.requests) == 1  # served from the cache
    reasoner(server, "single", cache_dir=tmp_path).infer(HELD, [*OBJECTS, "cat"])
    assert len(server.requests) == 2  # a different request is asked
    server.script = lambda body, query, n: 500
    reasoner(server, "single", cache_dir=tmp_path, retries=0).infer("knife", ["cat"])
    assert len(list(tmp_path.glob("*.json"))) == 2  # failures are not cached


def test_connection_refused_is_conservative(tmp_path):
    cfg = ChatConfig(base_url="http://127.0.0.1:9/v1", model="m", timeout=0.5, retries=0)
    context = make_reasoner("openai", "single", 1, cfg)("knife", ["cat"], "")
    assert "connection" in context.status and context.rotation == "constrained"


def test_reason_and_bench_reasoner_cli_on_the_openai_backend(server, tmp_path, capsys):
    common = ["--reasoner", "openai", "--base-url", server.url, "--model", "m", "--no-cache"]
    argv = ["reason", "--held", HELD, "--objects", *OBJECTS, "--strategy", "single", "--json", *common]
    assert main(argv) == 0
    doc = json.loads(capsys.readouterr().out)
    assert doc["status"] == "ok" and ["child", "around"] in doc["semantic"]["relations"]
    dataset = tmp_path / "d.yaml"
    dataset.write_text(
        "cases:\n"
        "  - {id: a, held: knife, objects: [balloons, plate], expected: "
        "{relations: [[balloons, around]], caution: [balloons], rotation: free}}\n"
    )
    assert (
        main(["bench-reasoner", str(dataset), "--strategy", "multi", "--votes", "3", "--json", *common]) == 0
    )
    doc = json.loads(capsys.readouterr().out)
    assert doc["precision"] == 1.0 and doc["recall"] == 1.0 and doc["errors"] == []


def test_objects_from_images_through_a_vision_language_model(server, tmp_path, capsys):
    image = tmp_path / "view.png"
    image.write_bytes(b"\x89PNG\r\n\x1a\n fake pixels")
    common = ["--reasoner", "openai", "--base-url", server.url, "--model", "m", "--no-cache"]
    assert main(["reason", "--held", "cup of water", "--images", str(image), "--json", *common]) == 0
    doc = json.loads(capsys.readouterr().out)
    assert doc["objects"] == ["laptop", "books", "pencil"] and doc["scene"] == "home office desk"
    assert ["laptop", "above"] in doc["semantic"]["relations"]
    server.seen = {"objects": []}
    assert main(["reason", "--held", "cup of water", "--images", str(image), *common]) == 2
    assert "named no objects" in capsys.readouterr().err
    assert main(["reason", "--held", "cup of water"]) == 2
    assert "--objects" in capsys.readouterr().err
