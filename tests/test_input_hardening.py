"""Inputs that once got through the loop's guard (issue 16: items 2, 3, 4 and 8), one test each."""

from __future__ import annotations

import pickle

import numpy as np
import pytest

from semsafe.control.qp.qp_problem import QPProblem
from semsafe.control.qp.qp_solvers import installed_solvers, solve_qp
from semsafe.exceptions import (
    DatasetError,
    FrameError,
    InvalidInputError,
    PointCloudError,
    SafetyMapError,
    SceneError,
    UnknownNameError,
)

BAD_INPUTS = [
    [10**400] * 7,  # an int beyond float: OverflowError before
    np.full(7, 1 + 2j),  # complex: the imaginary part was dropped silently
    np.ma.masked_array(np.zeros(7), mask=[True] + [False] * 6),  # the mask was ignored
    ["0.1"] * 7,  # numeric strings were parsed
    np.array(["2020-01-01"] * 7, dtype="datetime64[D]"),
    [True] * 7,
    [None] * 7,
]


@pytest.mark.parametrize("bad", BAD_INPUTS, ids=lambda b: type(np.asarray(b, dtype=object).flat[0]).__name__)
def test_malformed_inputs_stop_the_loop_and_raise_at_the_boundary(small_setup, bad):
    filt = small_setup.make_filter("semantic", 45.0)
    q, u = small_setup.start_q, np.zeros(7)
    for args in ((bad, u), (q, bad)):
        result = filt.step(*args)
        assert result.status == "stop: invalid input" and np.all(result.u_cert == 0.0)
        with pytest.raises(InvalidInputError):
            filt.certify(*args)


def test_outputs_respect_the_speed_cap_outside_the_joint_limits(small_setup):
    """With q beyond a limit the position barrier asked for more than the cap (joint 4 ran at
    -2.69 rad/s, above the FR3's own limit); now every output is within v_limit."""
    filt = small_setup.make_filter("semantic", 45.0)
    spec = filt.kinematics.spec
    rng = np.random.default_rng(3)
    over = 0
    for _ in range(200):
        q = rng.uniform(spec.q_min - 0.5, spec.q_max + 0.5)
        u = rng.normal(0.0, 2.0, 7)
        result = filt.step(q, u)
        over += int(np.any(np.abs(result.u_cert) > filt.v_limit + 1e-9))
        problem, _, _ = filt.build_problem(q, u)
        assert np.all(problem.lb >= -filt.v_limit - 1e-12) and np.all(problem.ub <= filt.v_limit + 1e-12)
        assert np.all(problem.lb <= problem.ub)
    assert over == 0


@pytest.mark.parametrize("magnitude", [1e12, 1e15, 1e300, 1.7e308])
def test_huge_commands_are_certified_not_stopped(small_setup, magnitude):
    """u = 0 is feasible, so a huge command must not end as infeasible (it did from 1e15); at
    1.7e308 the sum of the command overflows, and the finiteness check falls back to checking
    every value (finite: certified)."""
    filt = small_setup.make_filter("semantic", 45.0)
    result = filt.step(small_setup.start_q, np.full(7, magnitude))
    assert result.status == "ok"
    assert np.all(np.abs(result.u_cert) <= filt.v_limit + 1e-9) and np.abs(result.u_cert).max() > 0.1


@pytest.mark.parametrize("solver", installed_solvers())
def test_infeasibility_comes_from_the_solvers_status_code(solver):
    """x >= 1 and x <= -1 on one row each: daqp (exit flag -1) and quadprog (its exception) prove
    it infeasible; proxsuite, without its infeasibility detection, stops at its iteration limit,
    a failure that is not called infeasible."""
    n = 2
    G = np.array([[1.0, 0.0], [-1.0, 0.0]])
    b = np.array([1.0, 1.0])
    problem = QPProblem(2 * np.eye(n), np.zeros(n), G, b, np.full(n, -10.0), np.full(n, 10.0))
    sol = solve_qp(problem, solver)
    assert not sol.success and sol.x is None
    assert sol.infeasible == (solver != "proxsuite")
    feasible = solve_qp(
        QPProblem(2 * np.eye(n), np.zeros(n), G[:1], b[:1], np.full(n, -10.0), np.full(n, 10.0)), solver
    )
    assert feasible.success and not feasible.infeasible


@pytest.mark.parametrize(
    "error",
    [
        SceneError("a.yaml", "objects[0]", "bad"),
        SafetyMapError("m/safety_map.yaml", "held.size", "bad"),
        UnknownNameError("relation", "over", ("above", "below")),
        PointCloudError("c.ply", "empty"),
        DatasetError("d.yaml", "dev-1", "held", "missing"),
        FrameError("000001", "no pose"),
        InvalidInputError("plain"),
    ],
    ids=lambda e: type(e).__name__,
)
def test_errors_survive_pickling(error):
    back = pickle.loads(pickle.dumps(error))
    assert type(back) is type(error) and str(back) == str(error)
    assert vars(back) == vars(error)


# ---------------------------------------------------------------- the command line (item 6)
SCENE_HEAD = (
    "name: x\nobjects:\n"
    "  - {name: laptop, parts: [{shape: box, size: [0.2, 0.2, 0.02], position: [0.5, 0, 0.01]}]}\n"
)
BAD_FILES = [
    ("latin-1", "name: caf\xe9\nobjects: []\n".encode("latin-1"), "not UTF-8 text"),
    ("binary", b"\x00\x01\x02\xff\xfe", "not UTF-8 text"),
    ("caution list", (SCENE_HEAD + "semantic: {caution: [[laptop]]}\n").encode(), "semantic.caution[0]"),
    ("nested", ("a: " + "[" * 20000 + "]" * 20000 + "\n").encode(), "nested deeper than"),
    ("alias bomb", b"a: &a [x, x]\nb: &b [*a, *a]\nc: [*b, *b]\nname: x\nobjects: []\n", "aliases"),
    ("syntax", b"name: x\nobjects: [unclosed\n", "not valid YAML"),
    ("huge workspace", (SCENE_HEAD + "workspace: {z_top: 1e400}\n").encode(), "workspace.z_top"),
    ("string workspace", (SCENE_HEAD + "workspace: {z_top: '1.0'}\n").encode(), "workspace.z_top"),
    ("start_q outside", (SCENE_HEAD + "start_q: [0, 0, 0, 0.5, 0, 1.5, 0]\n").encode(), "start_q[3]"),
]


@pytest.mark.parametrize(("kind", "content", "message"), BAD_FILES, ids=[b[0] for b in BAD_FILES])
def test_bad_scene_files_are_one_line_errors(kind, content, message, tmp_path, capsys):
    from semsafe.cli.main import main

    path = tmp_path / "scene.yaml"
    path.write_bytes(content)
    assert main(["eval", str(path), "--episodes", "1", "--duration", "0.1", "--workers", "1"]) == 2
    err = capsys.readouterr().err.strip()
    assert len(err.splitlines()) == 1 and str(path) in err and message in err, err


@pytest.mark.parametrize("duration", ["nan", "-5", "0", "inf"])
def test_eval_refuses_durations_that_are_not_positive(duration, capsys):
    from semsafe.cli.main import main

    with pytest.raises(SystemExit) as exc:
        main(["eval", "x.yaml", "--duration", duration])
    assert exc.value.code == 2 and "positive number of seconds" in capsys.readouterr().err


def test_bad_point_clouds_are_one_line_errors(tmp_path, capsys):
    from semsafe.cli.main import main

    (tmp_path / "empty.npy").write_bytes(b"")
    np.save(tmp_path / "far.npy", np.random.default_rng(0).random((50, 3)) * 1e300)
    header = (
        "ply\nformat ascii 1.0\nelement vertex 1\nproperty float128 x\nproperty float y\nproperty float z\n"
    )
    (tmp_path / "odd.ply").write_text(header + "end_header\n1 2 3\n")
    for name, message in (
        ("empty.npy", "EOFError"),
        ("far.npy", "coordinates reach"),
        ("odd.ply", "float128"),
    ):
        assert main(["fit", str(tmp_path / name)]) == 2
        err = capsys.readouterr().err.strip()
        assert len(err.splitlines()) == 1 and message in err, err


def test_bad_frame_folders_are_one_line_errors(tmp_path, capsys):
    from PIL import Image

    from semsafe.cli.main import main
    from semsafe.perception.frame_folder import save_frames
    from semsafe.perception.rgbd_frame import RGBDFrame

    frames = [
        RGBDFrame(
            f"{k:06d}",
            np.zeros((20, 30, 3), np.uint8),
            np.ones((20, 30), np.float32),
            np.diag([30.0, 30, 1]),
            np.eye(4),
        )
        for k in range(2)
    ]
    root = tmp_path / "frames"
    save_frames(root, frames)
    for scale, message in (
        ("abc", "must hold one number"),
        ("0", "positive number"),
        ("nan", "positive number"),
    ):
        (root / "depth_scale.txt").write_text(scale)
        assert main(["map", str(root), "-o", str(tmp_path / "m")]) == 2
        assert message in capsys.readouterr().err
    (root / "depth_scale.txt").write_text("1000")
    (root / "color" / "000001.png").unlink()  # depth without colour: an error, not a dropped frame
    assert main(["map", str(root), "-o", str(tmp_path / "m")]) == 2
    assert "missing colour image" in capsys.readouterr().err
    Image.MAX_IMAGE_PIXELS, limit = 100, Image.MAX_IMAGE_PIXELS  # a stand-in for a 14000 x 14000 PNG
    try:
        assert main(["map", str(root), "-o", str(tmp_path / "m")]) == 2
        assert "too large an image" in capsys.readouterr().err
    finally:
        Image.MAX_IMAGE_PIXELS = limit


def test_map_writes_under_a_missing_folder(tmp_path):
    from semsafe.perception.object_map import MapObject, ObjectMap

    m = ObjectMap([MapObject("cup", np.zeros((5, 3)), np.zeros((5, 3), np.uint8), np.ones(3))], 1)
    m.save(tmp_path / "new" / "deeper" / "map.npz")
    assert (tmp_path / "new" / "deeper" / "map.npz").is_file()


def test_reasoning_inputs_that_said_nothing_now_say_why(tmp_path, capsys):
    from semsafe.cli.main import main

    assert main(["reason", "--held", " ", "--objects", "laptop"]) == 2
    assert "--held must name" in capsys.readouterr().err
    (tmp_path / "d.yaml").write_text("cases: []\n")
    assert main(["bench-reasoner", str(tmp_path / "d.yaml")]) == 2
    assert "no cases" in capsys.readouterr().err


def test_the_first_step_of_a_stop_is_logged_once(small_setup, caplog):
    import logging

    filt = small_setup.make_filter("semantic", 45.0)
    q, u = small_setup.start_q, np.zeros(7)
    with caplog.at_level(logging.WARNING, logger="semsafe.control.certifier"):
        for _ in range(5):
            filt.step(np.full(7, np.nan), u)
        assert filt.step(q, u).status == "ok"
        filt.step([np.inf] * 7, u)
    stops = [r for r in caplog.records if "stop: invalid input" in r.message]
    assert len(stops) == 2  # one per stop episode, not one per step
