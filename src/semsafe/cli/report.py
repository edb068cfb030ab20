"""Text and JSON forms of evaluation results."""

from __future__ import annotations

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
    return "\n".join(lines)


def as_json(results: list[dict]) -> dict:
    """The document of ``semsafe eval --json``."""
    return {
        "scenes": [
            {
                "scene": r["scene"],
                "held": r["held"],
                "episodes": r["episodes"],
                "results": {m: s.as_json() for m, s in r["results"].items()},
            }
            for r in results
        ]
    }
