"""The first run after an install or an edit: every kernel compiled up front, in parallel, with
visible progress, instead of inside the first fit and the first filter, in silence.

numba compiles semsafe's kernels (``compiled.kernel``) on first use and caches them on disk;
with an empty cache the first fit takes about 55 s and the first filter about 115 s on a quiet
2-core machine (2026-12-23), each in the middle of a command that printed nothing meanwhile.
Commands that fit or filter call ``ensure_compiled`` first: unless the marker of this exact source tree, numba
version and CPU (``compiled.package_key``) is in the cache folder, it compiles the fit's and
the filter's kernels in two processes side by side (one per group, so both cores work), says
so, prints the elapsed time every PROGRESS_S, and leaves the marker. A warm cache costs one
hash of the sources (about 20 ms). A group that fails is only reported: its kernels then
compile on first use, as without this module. ``pip install .`` runs it while it builds the
wheel (``setup.py``), so an installed semsafe starts with its kernels compiled; an editable
install, or another numba, compiles them at the first command instead.
"""

from __future__ import annotations

import multiprocessing
import sys
import time

from semsafe.compiled import cache_folder, package_key
from semsafe.worker_pool import ignore_sigint

PROGRESS_S = 5.0
"""[s] Longest silence while compiling."""


def _fit_kernels() -> None:
    """Fits of small clouds: a union, and one seen from a camera above a support (unseen space)."""
    import numpy as np

    from semsafe.geometry.fitting.cloud_envelope import fit_cloud
    from semsafe.geometry.fitting.union_fit import load_kernels

    load_kernels()
    rng = np.random.default_rng(0)
    box = rng.uniform([-0.05, -0.04, 0.0], [0.05, 0.04, 0.06], (400, 3))
    box[:, 2] = np.where(rng.random(400) < 0.5, 0.06, box[:, 2])  # a top face and a filled side
    fit_cloud(box, 2, 0, viewpoints=np.array([[0.5, 0.0, 0.5]]), support_z=0.0)


def _filter_kernels() -> None:
    """The shipped cup-and-laptop scene's filters, and a short careless episode (ground truth)."""
    from semsafe.sim.operators import careless_operator
    from semsafe.sim.rollout import Simulation
    from semsafe.sim.scene_setup import SceneSetup
    from semsafe.sim.scenes import SCENE_DIR
    from semsafe.world.scene import load_scene

    scene = load_scene(SCENE_DIR / "laptop_books_cup_of_water.yaml")
    setup = SceneSetup(scene)
    setup.make_filter("geometric", 45.0)
    Simulation(setup).run(careless_operator(scene, 0), setup.make_filter("semantic", 45.0), 45.0, 0.5)


GROUPS = {"fit": _fit_kernels, "filter": _filter_kernels}


def _compile(name: str) -> None:
    """Run one group in a child process; Ctrl+C is the parent's to handle (it terminates us)."""
    ignore_sigint()
    GROUPS[name]()


def ensure_compiled(quiet: bool = False) -> bool:
    """Compile every kernel now unless this source tree's are cached (module doc); whether it
    compiled."""
    marker = cache_folder() / f"semsafe-kernels-{package_key()[:20]}.ok"
    if marker.exists():
        return False
    say = (lambda text: None) if quiet else (lambda text: print(text, file=sys.stderr, flush=True))
    say("semsafe: compiling the fit's and the filter's kernels (first run after an install or an edit) ...")
    t0 = time.perf_counter()
    context = multiprocessing.get_context(
        "fork" if "fork" in multiprocessing.get_all_start_methods() else None
    )
    workers = {
        name: context.Process(target=_compile, args=(name,), name=f"compile-{name}") for name in GROUPS
    }
    for process in workers.values():
        process.start()
    try:
        while any(p.is_alive() for p in workers.values()):
            deadline = time.monotonic() + PROGRESS_S
            for p in workers.values():
                p.join(timeout=max(deadline - time.monotonic(), 0.0))
            done = [name for name, p in workers.items() if not p.is_alive()]
            say(
                f"  compiling: {time.perf_counter() - t0:.0f} s"
                + (f" ({', '.join(done)} done)" if done else "")
            )
    except BaseException:
        for p in workers.values():
            p.terminate()
        raise
    failed = [name for name, p in workers.items() if p.exitcode != 0]
    if failed:
        say(f"semsafe: warning: compiling the {', '.join(failed)} kernels failed; they compile on first use")
        return True
    marker.parent.mkdir(parents=True, exist_ok=True)
    marker.write_text(f"compiled in {time.perf_counter() - t0:.1f} s\n")
    say(f"semsafe: kernels compiled in {time.perf_counter() - t0:.0f} s (cached for later runs)")
    return True
