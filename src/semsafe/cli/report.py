"""Text and JSON forms of evaluation results."""

from __future__ import annotations

from collections import Counter

import numpy as np

from semsafe.sim.scene_setup import MODES

MODE_TITLES = {"none": "No filter", "geometric": "Geometric filter", "semantic": "Semantic filter"}


def _cell(summary: object) -> str:
    d = summary.as_json()  # type: ignore[attr-defined]
    return f"{100 * d['violation_rate_mean']:6.2f}% ± {100 * d['violation_rate_std']:6.2f}%"


def format_table(results: list[dict], group_key: str = "objects") -> str:
    """Rows ``scene | held | none | geometric | semantic`` (mean ± std of violating steps)."""
    modes = [m for m in MODES if m in results[0]["results"]] if results else list(MODES)
    header = f"{'Scene':28s} {'Held object':16s} " + " ".join(f"{MODE_TITLES[m]:>18s}" for m in modes)
    lines = [header, "-" * len(header)]
    previous = None
    for r in results:
        scene = "{" + ", ".join(r["objects"]) + "}" if group_key == "objects" else r["scene"]
        shown = scene if scene != previous else ""
        previous = scene
        held = r["held"] + (" *" if r["semantic"] else "")
        cells = " ".join(f"{_cell(r['results'][m]):>18s}" for m in modes)
        lines.append(f"{shown[:28]:28s} {held[:16]:16s} {cells}")
    lines.append("* the held object carries semantic constraints in this scene")
    for m in modes:
        d = [r["results"][m].as_json() for r in results]
        lines.append(
            f"{MODE_TITLES[m]}: {sum(x['violating_steps'] for x in d)} violating steps of "
            f"{sum(x['steps'] for x in d)}, {sum(x['stops'] for x in d)} stops of "
            f"{sum(x['filter_steps'] for x in d)} filter steps; an episode takes "
            f"{np.mean([x['episode_wall_s'] for x in d]):.2f} s of wall time, "
            f"{np.mean([x['episode_filter_s'] for x in d]):.2f} s of it in the filter"
        )
        recovering = format_recovering(d)
        if recovering:
            lines.append(f"  {recovering}")
    lines += format_live(results)
    return "\n".join(lines)


def format_recovering(summaries: list[dict]) -> str:
    """One line for a mode's recovering steps over all its episodes ("" when none): what they
    are, and whether the true shapes were touched meanwhile."""
    steps = sum(x["recovering_steps"] for x in summaries)
    if steps == 0:
        return ""
    seconds = sum(x["recovering_s"] for x in summaries)
    episodes = sum(x["recovering_episodes"] for x in summaries)
    touched = sum(x["violating_steps"] for x in summaries)
    truth = (
        "the true shapes and constraints were never violated"
        if touched == 0
        else f"{touched} physics steps violated the true constraints (the table above)"
    )
    return (
        f"recovering from its own margins for {steps} filter steps ({seconds:.1f} s) in {episodes} "
        f"episode{'s' if episodes != 1 else ''}: the arm entered an envelope's margin and was "
        f"steered out; {truth}"
    )


def format_live(results: list[dict]) -> list[str]:
    """Per scene with live map updates: updates per episode, latency, stale steps and, for a
    tracked map, what moved, the pose error and the appearance/removal delays."""
    lines = []
    for r in results:
        u = r.get("map_updates")
        if u is None:
            continue
        lat = u["latency_ms"]
        line = (
            f"{r['scene']}: {u['count']:.0f} map updates per episode, latency median {lat['median']:.0f} "
            f"ms, p95 {lat['p95']:.0f} ms, max {lat['max']:.0f} ms; {u['stale_steps']} stale-map steps"
        )
        tr = r.get("tracking")
        if tr is not None:
            error = tr["pose_error_median_m"]
            events = ", ".join(_events(tr[kind], kind) for kind in ("appeared", "removed"))
            line += (
                f"; tracked: {', '.join(tr['objects_moved']) or 'nothing'} moved, pose error median "
                f"{'-' if error is None else f'{error * 100:.1f} cm'}, {events}"
            )
        lines.append(line)
    return lines


def _events(e: dict, kind: str) -> str:
    """``3 appeared (<= 0.30 s)``: a tracker's events of one kind and their largest delay."""
    return f"{e['count']} {kind}" + (f" (<= {e['max_delay_s']:.2f} s)" if e["count"] else "")


def format_perception(results: list[dict]) -> str:
    """Per scene: objects matched / missed / merged / spurious, the reasoner's precision and
    recall against the scene's block, the worst envelope coverage and the time per stage."""
    header = (
        f"{'Scene':34s} {'objects':>7s} {'match':>5s} {'miss':>4s} {'merge':>5s} {'spur':>4s} "
        f"{'prec':>5s} {'recall':>6s} {'cover':>6s} {'unknown':>7s}  seconds (map fit reason regions)"
    )
    lines = [header, "-" * len(header)]
    notes = []
    for r in results:
        sc, m = r["score"], r["map"]
        t = m.provenance.get("seconds", {})
        times = " ".join(f"{t.get(k, 0.0):.1f}" for k in ("map", "fit", "reason", "regions"))
        lines.append(
            f"{r['scene'][:34]:34s} {len(r['objects']):7d} {sc.matched:5d} {sc.missed:4d} {sc.merged:5d} "
            f"{sc.spurious:4d} {sc.precision:5.2f} {sc.recall:6.2f} {sc.coverage:6.3f} "
            f"{len(m.context.unknown):7d}  {times}"
        )
        if sc.missed_objects:
            notes.append(
                f"{r['scene']}: missed {', '.join(sc.missed_objects)}: a missed object is not guarded"
            )
        if sc.merged_objects:
            notes.append(
                f"{r['scene']}: merged {', '.join(sc.merged_objects)} into another object's envelopes"
            )
        if m.context.unknown:
            notes.append(
                f"{r['scene']}: unknown objects constrained conservatively: {', '.join(m.context.unknown)}"
            )
    return "\n".join(lines + notes)


def as_json(results: list[dict], geometry: str = "primitives", failed: list[dict] = ()) -> dict:
    """The document of ``semsafe eval --json``; ``perceived`` scenes add ``perception``,
    ``reasoning`` and ``geometry`` (``PerceptionScore.as_json``), the map's constraints and
    the time per stage. ``totals``: over every scene and mode, the frozen episodes, the stops
    by reason and the scenes with errors in their map (``scene_errors``), and the scenes whose
    perception failed (``failed_scenes``: scene, path, reason)."""
    scenes = []
    stops: Counter[str] = Counter()
    for r in results:
        entry = {
            "scene": r["scene"],
            "held": r["held"],
            "episodes": r["episodes"],
            "map_updates_source": r.get("map_updates_source", "once"),
            "results": {m: s.as_json() for m, s in r["results"].items()},
            "scene_errors": r.get("scene_errors", []),
        }
        for summary in r["results"].values():
            stops.update(summary.stops_by_reason)
        entry |= {k: r[k] for k in ("map_updates", "tracking") if k in r}
        if "score" in r:
            m = r["map"]
            entry |= r["score"].as_json()
            entry["map"] = {
                "objects": [o.name for o in m.objects],
                "relations": [list(p) for p in m.context.relations],
                "caution": list(m.context.caution),
                "rotation": m.context.rotation,
                "unknown": list(m.context.unknown),
                "seconds": m.provenance.get("seconds", {}),
            }
        scenes.append(entry)
    totals = {
        "episodes": sum(r["episodes"] * len(r["results"]) for r in results),
        "frozen_episodes": sum(s.frozen_episodes for r in results for s in r["results"].values()),
        "stops_by_reason": dict(stops),
        "scene_errors": sum(bool(r.get("scene_errors")) for r in results),
        "failed_scenes": list(failed),
    }
    return {"geometry": geometry, "totals": totals, "scenes": scenes}


def print_json(doc) -> None:
    """Print one JSON document the way every command does: indented by two, numbers as they are,
    anything else (paths) as text."""
    import json

    print(json.dumps(doc, indent=2, default=str))
