"""Build hook: a wheel built here ships semsafe's kernels compiled for this machine (issue 32).

``pip install .`` builds a wheel on the machine it installs on. After the sources are copied
into the build folder, the kernels are compiled there (``cli.kernel_warmup``), and numba's
caches land beside the copied sources, in ``__pycache__``, which the wheel carries. Each cache
is keyed on its sources' contents, numba's version and the CPU (``compiled``), so a cache that
does not match the installed numba or machine is simply not used, and the kernels then compile
on first use, as they would without this hook. ``SEMSAFE_NO_PRECOMPILE=1`` skips it.
"""

import os
import subprocess
import sys

from setuptools import setup
from setuptools.command.build_py import build_py

COMPILE = "from semsafe.cli.kernel_warmup import ensure_compiled; ensure_compiled()"


class BuildPyWithKernels(build_py):
    """``build_py``, then the kernels compiled into the build folder's caches."""

    def run(self) -> None:
        super().run()
        if os.environ.get("SEMSAFE_NO_PRECOMPILE") or getattr(self, "editable_mode", False):
            return  # an editable install runs the sources in place: their caches fill on first use
        env = {k: v for k, v in os.environ.items() if k != "NUMBA_CACHE_DIR"}
        # pip's isolated build environment is reached through PYTHONPATH too: keep it, after ours
        paths = [os.path.abspath(self.build_lib), env.get("PYTHONPATH")]
        env["PYTHONPATH"] = os.pathsep.join(p for p in paths if p)
        if subprocess.run([sys.executable, "-c", COMPILE], env=env, check=False).returncode != 0:
            print("semsafe: kernels not compiled at install; they compile on first use", file=sys.stderr)


setup(cmdclass={"build_py": BuildPyWithKernels})
