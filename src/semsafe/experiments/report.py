"""The experiments' report: every table and figure in one Markdown file (``report.md``)."""

from __future__ import annotations

import importlib
import logging
import time
from collections.abc import Callable
from pathlib import Path

from semsafe.yaml_text import dump_yaml

EXPERIMENTS = {
    "caution": ("Caution", "semsafe.experiments.caution"),
    "rotation": ("Rotation constraint", "semsafe.experiments.rotation"),
    "clutter": ("Clutter: the 17-object desk", "semsafe.experiments.clutter"),
    "kitchen": ("Kitchen tasks with a learned policy", "semsafe.experiments.kitchen"),
    "data-collection": ("Data collection (simulated operator)", "semsafe.experiments.data_collection"),
    "dynamic": ("Dynamic scenes: a live map against the map of t = 0", "semsafe.experiments.dynamic"),
}
"""Name -> (report heading, module with ``run`` and ``markdown``)."""


def run_experiment(name: str, episodes: int | None, seed: int, out: Path) -> dict:
    """One experiment's document (its figure written into ``out``)."""
    module = importlib.import_module(EXPERIMENTS[name][1])
    kwargs = {"seed": seed, "out": out}
    if episodes is not None:
        kwargs["episodes"] = episodes
        if getattr(module, "DETERMINISTIC", False):
            logging.getLogger(__name__).warning(
                "%s runs one deterministic operator: --episodes %d changes nothing", name, episodes
            )
    t0 = time.perf_counter()
    doc = module.run(**kwargs)
    doc["seconds"] = round(time.perf_counter() - t0, 1)
    return doc


def write_report(docs: dict[str, dict], out: Path) -> Path:
    """``report.md`` in ``out``: per experiment its heading, table, figure and settings."""
    lines = ["# semsafe experiments", ""]
    for name, doc in docs.items():
        title, module = EXPERIMENTS[name]
        text = importlib.import_module(module).markdown(doc)
        lines += [f"## {title}", "", text, ""]
        if "figure" in doc:
            lines += [f"![{title}]({doc['figure']})", ""]
        lines += [f"*{doc['seconds']} s; `semsafe experiments {name}`*", ""]
    path = out / "report.md"
    path.write_text("\n".join(lines))
    (out / "experiments.yaml").write_text(dump_yaml(docs))
    return path


def run_all(
    names: list[str], episodes: int | None, seed: int, out: Path, progress: Callable[[int], None]
) -> dict:
    """Run ``names`` in turn, calling ``progress`` with the count done."""
    docs = {}
    for k, name in enumerate(names):
        docs[name] = run_experiment(name, episodes, seed, out)
        progress(k + 1)
    return docs
