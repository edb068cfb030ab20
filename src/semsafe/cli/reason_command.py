"""``semsafe reason`` (one context) and ``semsafe bench-reasoner`` (score a dataset)."""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

from semsafe.cli.arg_types import renamed
from semsafe.cli.output_paths import output_file
from semsafe.cli.report import print_json
from semsafe.exceptions import ReasoningError
from semsafe.reasoning.backends import BACKENDS, make_reasoner
from semsafe.reasoning.benchmark import load_dataset, score
from semsafe.reasoning.chat_client import ChatClient, ChatConfig, default_cache_dir
from semsafe.reasoning.llm_reasoner import STRATEGIES
from semsafe.reasoning.scene_description import describe_scene
from semsafe.world.names import unique_names
from semsafe.world.semantic_context import SemanticContext


def add_backend_args(p: argparse.ArgumentParser) -> None:
    """The backend flags shared by both commands."""
    p.add_argument("--reasoner", choices=BACKENDS, default="rules", help="rules (offline) or openai")
    p.add_argument("--backend", action=renamed("--reasoner", "rules or openai"), help=argparse.SUPPRESS)
    p.add_argument("--strategy", choices=STRATEGIES, default="multi", help="openai: one prompt or many")
    p.add_argument("--votes", type=int, default=1, help="openai: samples for majority voting")
    p.add_argument("--base-url", default="", help="openai: server URL (env SEMSAFE_LLM_BASE_URL)")
    p.add_argument("--model", default="", help="openai: model name (env SEMSAFE_LLM_MODEL)")
    p.add_argument("--api-key", default="", help="openai: API key (env SEMSAFE_LLM_API_KEY)")
    p.add_argument("--timeout", type=float, default=30.0, help="openai: seconds per request attempt")
    p.add_argument("--retries", type=int, default=2, help="openai: retries after a timeout or HTTP 5xx")
    p.add_argument("--no-cache", action="store_true", help="openai: do not use the on-disk answer cache")
    p.add_argument("--json", action="store_true", help="print one JSON document")


def _chat(args: argparse.Namespace) -> ChatConfig:
    return ChatConfig(
        base_url=args.base_url,
        model=args.model,
        api_key=args.api_key,
        timeout=args.timeout,
        retries=args.retries,
        cache_dir=None if args.no_cache else default_cache_dir(),
    )


def _reasoner(args: argparse.Namespace):
    if args.votes < 1:
        raise ReasoningError("--votes must be a positive integer")
    return make_reasoner(args.reasoner, args.strategy, args.votes, _chat(args))


def _print_context(context: SemanticContext) -> None:
    print(f"held: {context.held or 'nothing'}   backend: {context.backend}   status: {context.status}")
    if not context.relations and not context.caution:
        print("  no unsafe relation, no caution")
    for obj, rel in context.relations:
        print(f"  never {rel:12s} {obj:24s} {context.reasons.get(f'{obj} {rel}', '')}")
    for obj in context.caution:
        print(f"  caution near {obj:22s} {context.reasons.get(f'caution {obj}', '')}")
    print(f"  rotation {context.rotation}  {context.reasons.get('rotation', '')}")


def map_object_names(folder: str) -> list[str]:
    """The object names of a safety map folder or of an object map (``semsafe map``)."""
    from semsafe.world.safety_map import is_safety_map, load_safety_map

    if is_safety_map(folder):
        return [o.name for o in load_safety_map(folder).objects]
    from semsafe.perception.object_map import load_map

    return [o.name for o in load_map(folder).objects]


def warn(message: str) -> None:
    print(f"semsafe: warning: {message}", file=sys.stderr)


def run_reason(args: argparse.Namespace) -> int:
    """Infer and print (or save) the semantic context of one held object."""
    objects, scene = args.objects, args.scene
    if args.output:
        output_file(args.output, "-o")
    if not args.held.strip():
        raise ReasoningError('--held must name the held object (or say "nothing")')
    if args.map:
        objects = (objects or []) + map_object_names(args.map)
    if args.images:
        if args.reasoner != "openai":
            raise ReasoningError("--images needs --reasoner openai (a vision-language model)")
        described, seen = describe_scene(args.images, ChatClient(_chat(args)))
        objects, scene = objects or seen, scene or described
    if not objects:
        raise ReasoningError(
            "name the scene objects with --objects or --map (or --images with --reasoner openai)"
        )
    objects, duplicates = unique_names(objects)
    for message in duplicates:
        warn(message)
    context = _reasoner(args)(args.held, objects, scene)
    for name in context.unknown:
        warn(f"unknown object {name!r}: constrained conservatively")
    if args.output:
        context.save(args.output)
    if args.json:
        print_json(context.to_document())
    else:
        _print_context(context)
        if args.output:
            print(f"wrote {Path(args.output)}")
    return 0


def run_bench_reasoner(args: argparse.Namespace) -> int:
    """Score a dataset; prints precision, recall, per kind and every error."""
    cases = load_dataset(args.dataset)
    reason = _reasoner(args)
    result = score(cases, lambda c: reason(c.held, c.objects, c.scene))
    if args.json:
        print_json(result.to_json())
        return 0
    print(f"{args.dataset}: {result.cases} cases, {result.items} expected items, reasoner {args.reasoner}")
    print(f"{'kind':10s} {'precision':>9s} {'recall':>7s} {'items':>6s}")
    for kind, k in result.per_kind.items():
        print(f"{kind:10s} {k['precision']:9.3f} {k['recall']:7.3f} {k['items']:6d}")
    print(f"{'overall':10s} {result.precision:9.3f} {result.recall:7.3f} {result.items:6d}")
    print(f"{result.ms_per_case:.3f} ms per case; statuses: {result.statuses}")
    print("predicted items by deciding source: " + ", ".join(f"{k} {v}" for k, v in result.sources.items()))
    for e in result.errors:
        print(f"  {e['case']}: {e['error'].replace('_', ' ')}: {' '.join(e['item'])}")
    return 0
