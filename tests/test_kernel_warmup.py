"""The first run's compile (issue 32): up front, in parallel, visible, once per source tree."""

from __future__ import annotations

import os
import time

from semsafe.cli import kernel_warmup


def test_kernels_compile_once_with_progress_and_a_failed_group_is_reported(tmp_path, monkeypatch, capsys):
    ran = tmp_path / "ran"
    ran.mkdir()

    def group(name, seconds=0.0, fails=False):
        def run():
            (ran / f"{name}-{os.getpid()}").write_text("")
            time.sleep(seconds)
            if fails:
                raise RuntimeError("no compiler")

        return run

    monkeypatch.setattr(kernel_warmup, "cache_folder", lambda: tmp_path / "cache")
    monkeypatch.setattr(kernel_warmup, "PROGRESS_S", 0.2)
    monkeypatch.setattr(kernel_warmup, "GROUPS", {"fit": group("fit", 0.5), "filter": group("filter", 0.5)})
    assert kernel_warmup.ensure_compiled() is True
    err = capsys.readouterr().err
    assert err.startswith("semsafe: compiling the fit's and the filter's kernels") and "  compiling: " in err
    assert "kernels compiled in" in err
    names = sorted(p.name.split("-")[0] for p in ran.iterdir())
    pids = {p.name.split("-")[1] for p in ran.iterdir()}
    assert names == ["filter", "fit"] and len(pids) == 2 and str(os.getpid()) not in pids  # side by side
    assert kernel_warmup.ensure_compiled() is False and capsys.readouterr().err == ""  # the marker holds

    monkeypatch.setattr(kernel_warmup, "cache_folder", lambda: tmp_path / "other")
    monkeypatch.setattr(kernel_warmup, "GROUPS", {"fit": group("fit"), "filter": group("filter", fails=True)})
    assert kernel_warmup.ensure_compiled() is True
    assert "compiling the filter kernels failed; they compile on first use" in capsys.readouterr().err
    assert not list((tmp_path / "other").glob("semsafe-kernels-*"))  # tried again next time
