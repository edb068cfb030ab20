"""``semsafe demo``: the paper's Table II on the shipped scenes, as a table, JSON and a plot."""

from __future__ import annotations

import argparse
import json
import time

from semsafe.cli.eval_command import run_scenes
from semsafe.cli.output_paths import output_folder
from semsafe.cli.progress import Progress
from semsafe.cli.report import as_json, format_perception, format_table, print_json
from semsafe.sim.scene_setup import MODES
from semsafe.sim.scenes import SCENE_DIR

TABLE_II = (
    "books_dry_sponge",
    "books_cup_of_water",
    "laptop_books_none",
    "laptop_books_lit_candle",
    "laptop_books_cup_of_water",
    "balloons_paper_towel_cup_of_water",
    "balloons_paper_towel_lit_candle",
    "balloons_paper_towel_knife",
)
"""The eight (scene, held object) rows of the paper's Table II, in its order."""


def run_demo(args: argparse.Namespace) -> int:
    """Run the eight rows (by default from pixels: render, map, reason, fit, filter), print the
    per-stage summary and the table, write demo.json and demo.png into ``--output``."""
    out = output_folder(args.output)
    paths = [SCENE_DIR / f"{name}.yaml" for name in TABLE_II]
    t0 = time.perf_counter()
    runner = None if args.json else {"progress": Progress(1, "episodes")}
    results = run_scenes(args, paths, MODES, runner)
    out.mkdir(parents=True, exist_ok=True)
    doc = as_json(results, args.geometry)
    doc["seconds"] = round(time.perf_counter() - t0, 1)
    from semsafe.viz.safety_map_view import save_safety_map_picture
    from semsafe.world.safety_map import PICTURE_FILE

    for r in results:  # the safety map each row's filter read, for review
        if "map" in r:
            r["map"].save(out / "maps" / r["scene"])
            save_safety_map_picture(r["map"], out / "maps" / r["scene"] / PICTURE_FILE)
    (out / "demo.json").write_text(json.dumps(doc, indent=2))
    from semsafe.viz.plots import plot_violations

    plot_violations(results, out / "demo.png")
    if args.json:
        print_json(doc)
    else:
        if args.geometry == "perceived":
            print(format_perception(results) + "\n")
        print(
            f"Violating time steps (1 kHz ground truth), {args.episodes} careless-operator "
            f"episodes per row, filter at {args.rate:g} Hz on {args.geometry} geometry\n"
        )
        print(format_table(results))
        maps = f", the safety maps in {out / 'maps'}" if args.geometry == "perceived" else ""
        print(f"\nwrote {out / 'demo.json'} and {out / 'demo.png'}{maps} in {doc['seconds']:.0f} s")
    return 0
