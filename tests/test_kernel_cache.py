"""No stale kernel can run (issue 29): an edit to a kernel's source, in any file, is compiled.

Each check runs fresh Python processes on a temporary copy of the package, so the disk cache
is the only thing that carries compiled code from one run to the next.
"""

from __future__ import annotations

import json
import os
import shutil
import subprocess
import sys
import textwrap
from pathlib import Path

import semsafe
from semsafe.compiled import source_closure

PACKAGE = Path(semsafe.__file__).parent

BARRIER_ROW = textwrap.dedent(
    """
    import json
    import numpy as np
    from semsafe.control.barriers.envelope import EnvelopeBarriers
    from semsafe.control.barriers.barrier import Barrier
    from semsafe.control.barriers.class_k import ClassK
    from semsafe.control.barriers.row_pass import all_rows as rows
    from semsafe.geometry.shapes.superquadric import Superquadric

    unit = Superquadric(np.zeros(3), np.eye(3), np.ones(3), np.ones(2))
    kind = EnvelopeBarriers([0], [unit], [Barrier("environment", "unit")], [ClassK(1.0)])
    one = np.ones(1)
    h, _, _ = rows((kind.table,), np.array([[2.0, 0.0, 0.0]]), np.zeros((1, 3, 7)), one, one, 1.0)
    stats = rows.stats
    print(json.dumps({"h": h[0], "hits": sum(stats.cache_hits.values()),
                      "misses": sum(stats.cache_misses.values())}))
    """
)


def run(script: str, path: Path) -> dict:
    env = {k: v for k, v in os.environ.items() if not k.startswith("NUMBA_")}
    env["PYTHONPATH"] = str(path)
    out = subprocess.run([sys.executable, "-c", script], env=env, capture_output=True, text=True, check=True)
    return json.loads(out.stdout.strip().splitlines()[-1])


def edit(file: Path, old: str, new: str) -> None:
    text = file.read_text()
    assert text.count(old) == 1
    file.write_text(text.replace(old, new))


def test_plain_numba_caching_runs_a_stale_callee_from_another_file(tmp_path):
    """The hazard the design removes: ``njit(cache=True)`` keys on the caller's file only."""
    probe = tmp_path / "probe"
    probe.mkdir()
    (probe / "__init__.py").write_text("")
    (probe / "inner.py").write_text(
        "from numba import njit\n\n@njit(cache=True, inline='always')\ndef inner():\n    return 1.0\n"
    )
    (probe / "outer.py").write_text(
        "from numba import njit\nfrom probe.inner import inner\n\n"
        "@njit(cache=True)\ndef outer():\n    return inner()\n"
    )
    script = "import json; from probe.outer import outer; print(json.dumps({'value': outer()}))"
    assert run(script, tmp_path)["value"] == 1.0
    edit(probe / "inner.py", "return 1.0", "return 2.0")
    assert run(script, tmp_path)["value"] == 1.0  # stale: the old inner() ran


def test_an_edited_gauge_is_compiled_into_the_barrier_rows_that_inline_it(tmp_path):
    """The row pass (one file) inlines the envelope's row (another), which inlines
    ``gauge_point`` (a third): after an edit of the gauge, the pass is compiled anew and gives
    the new value; unedited, it loads."""
    shutil.copytree(PACKAGE, tmp_path / "semsafe", ignore=shutil.ignore_patterns("__pycache__"))
    first = run(BARRIER_ROW, tmp_path)
    assert (first["h"], first["misses"]) == (1.0, 1)  # F = 2 at x = 2 on the unit sphere
    again = run(BARRIER_ROW, tmp_path)
    assert (again["h"], again["hits"], again["misses"]) == (1.0, 1, 0)  # loaded from the cache
    gauge = tmp_path / "semsafe" / "geometry" / "shapes" / "superquadric.py"
    edit(gauge, "    return f_value, gx, gy, gz\n", "    return 3.0 * f_value, gx, gy, gz\n")
    edited = run(BARRIER_ROW, tmp_path)
    assert (edited["h"], edited["misses"]) == (5.0, 1)  # 3 F - 1: the new gauge ran


def test_the_source_closure_follows_imports_through_other_modules():
    """A kernel's key covers what it imports, directly or not, and nothing above it."""
    envelope = PACKAGE / "control" / "barriers" / "envelope.py"
    closure = {p.relative_to(PACKAGE).as_posix() for p in source_closure(str(envelope))}
    assert {"geometry/shapes/superquadric.py", "exceptions.py", "compiled.py", "__init__.py"} <= closure
    assert not any(name.startswith(("cli/", "viz/", "sim/")) for name in closure)


FOREIGN_KIND = textwrap.dedent(
    """
    import json
    from typing import NamedTuple
    import numpy as np
    from semsafe.compiled import kernel
    from semsafe.control.barriers.kind import barrier_table, register_rows
    from semsafe.control.barriers.row_pass import all_rows

    class ProbeRows(NamedTuple):
        pass

    @kernel(inline="always")
    def row(params, i, xa, ya, za, xb, yb, zb):
        return xa, 1.0, 0.0, 0.0, 0.0

    @kernel(inline="always")
    def bound(params, i, xa, ya, za, xb, yb, zb):
        return xa, 1.0, 0.0, True

    register_rows(ProbeRows, row, bound)
    table = barrier_table(ProbeRows(), [0], [-1], np.zeros((1, 0)))
    h, _, _ = all_rows((table,), np.full((1, 3), 0.25), np.zeros((1, 3, 7)), np.ones(1), np.ones(1), 1.0)
    print(json.dumps({"h": h[0]}))
    """
)
PLANE_ROWS = textwrap.dedent(
    """
    import json
    import numpy as np
    from semsafe.control.barriers.kind import barrier_table
    from semsafe.control.barriers.row_pass import all_rows
    from semsafe.control.barriers.table_plane import TablePlaneRows

    table = barrier_table(TablePlaneRows(), [0], [-1], [[0.5]])
    h, _, _ = all_rows((table,), np.full((1, 3), 2.0), np.zeros((1, 3, 7)), np.ones(1), np.ones(1), 1.0)
    stats = all_rows.stats
    print(json.dumps({"h": h[0], "hits": sum(stats.cache_hits.values())}))
    """
)


def test_a_kind_from_outside_the_package_leaves_the_shared_cache_readable(tmp_path):
    """A kind defined in a script compiles the pass for its table there, but never enters the
    pass's disk cache: a process without that script still loads and uses the cache."""
    shutil.copytree(PACKAGE, tmp_path / "semsafe", ignore=shutil.ignore_patterns("__pycache__"))
    assert run(PLANE_ROWS, tmp_path)["h"] == 1.5  # compiles and saves the plane's pass
    assert run(FOREIGN_KIND, tmp_path)["h"] == 0.25  # the script's kind: compiled, not saved
    again = run(PLANE_ROWS, tmp_path)  # no script module here: the index must still load
    assert (again["h"], again["hits"]) == (1.5, 1)


def test_import_statements_are_read_across_lines_and_comments(tmp_path):
    """Every name an import statement gives counts, also after a comment inside parentheses."""
    from semsafe.compiled import imported_names

    module = tmp_path / "m.py"
    module.write_text(
        "def f():\n    from semsafe.a import (x,  # why x\n        y)\n"
        "import semsafe.b as c, semsafe.d  # tail\nimport numpy\n"
    )
    assert imported_names(module) == {"semsafe.a", "semsafe.a.x", "semsafe.a.y", "semsafe.b", "semsafe.d"}
