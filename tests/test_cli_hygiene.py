"""The command line a user meets first (issue 17): no import side effects, a light --help."""

from __future__ import annotations

import json
import os
import re
import subprocess
import sys

from semsafe.cli.main import COMMANDS, main

CHECK_IMPORT = """
import os, sys, json, yaml
env = dict(os.environ)
dumpers = {c.__name__: dict(c.yaml_representers) for c in (yaml.SafeDumper, yaml.Dumper)}
import semsafe
from semsafe import SafetyMap, load_scene, SemanticContext, filter_from_map
ctx = SemanticContext(held="cup", objects=("laptop",), relations=(("laptop", "above"),))
text = ctx.to_yaml() if hasattr(ctx, "to_yaml") else ""
after = {c.__name__: dict(c.yaml_representers) for c in (yaml.SafeDumper, yaml.Dumper)}
same_env = env == dict(os.environ)
print(json.dumps({"env": same_env, "dumpers": dumpers == after, "gl": "MUJOCO_GL" in os.environ}))
"""


def run_python(code: str, env: dict) -> str:
    return subprocess.run(
        [sys.executable, "-c", code], env=env, capture_output=True, text=True, check=True
    ).stdout


def test_importing_semsafe_changes_neither_the_environment_nor_pyyaml():
    env = {k: v for k, v in os.environ.items() if k != "MUJOCO_GL"}
    out = json.loads(run_python(CHECK_IMPORT, env))
    assert out == {"env": True, "dumpers": True, "gl": False}


def test_help_imports_no_heavy_library():
    code = (
        "import sys, contextlib, io\nfrom semsafe.cli.main import main\n"
        "with contextlib.redirect_stdout(io.StringIO()):\n"
        "    try: main(['--help'])\n"
        "    except SystemExit: pass\n"
        "print(sorted(m for m in ('mujoco', 'numba', 'scipy', 'numpy', 'matplotlib') if m in sys.modules))"
    )
    assert run_python(code, dict(os.environ)).strip() == "[]"


def test_version_and_every_flag_has_help_with_its_default_once(capsys):
    from semsafe.cli.main import build_parser

    try:
        main(["--version"])
    except SystemExit as exc:
        assert exc.code == 0
    assert capsys.readouterr().out.startswith("semsafe ")
    for name in COMMANDS:
        sub = next(a for a in build_parser(name)._actions if a.dest == "command").choices[name]
        silent = [a.option_strings or a.dest for a in sub._actions if a.dest != "help" and not a.help]
        assert silent == [], name
        text = " ".join(sub.format_help().split())
        assert all(
            f"(default: {a.default})" in text or "(default" in a.help
            for a in sub._actions
            if a.default not in (None, False, "==SUPPRESS==") and a.dest != "help" and a.option_strings
        ), name
        assert "(default: None)" not in text, name
        assert not re.search(r"\(default[^)]*\) \(default", text), name  # each default once


def test_flags_are_spelled_one_way():
    seen: dict[str, set[str]] = {}
    from semsafe.cli.main import build_parser

    for name in COMMANDS:
        parser = build_parser(name)
        sub = next(a for a in parser._actions if a.dest == "command").choices[name]
        for action in sub._actions:
            if action.option_strings and action.dest != "help":
                seen.setdefault(action.dest, set()).add(tuple(action.option_strings))
    several = {dest: spellings for dest, spellings in seen.items() if len(spellings) > 1}
    assert several == {}, several
