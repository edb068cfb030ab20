"""Other arms: an MJCF or URDF file plus a small YAML spec.

Spec fields (``?`` optional)::

    model: arm.urdf                  # or arm.xml (MJCF); relative to the spec file
    joints: [j1, j2, ...]            # controlled hinge/slide joints, in order
    tcp: {body: link7, pos?: [0, 0, 0.1], rpy?: [0, 0, 0]}   # the TCP, added as a site
    home: [...]                      # start configuration [rad]
    q_min?: [...]                    # default: the model's joint ranges
    q_max?: [...]
    v_max: [...]                     # joint velocity limits [rad/s]
    spheres:                         # collision spheres [m] in body frames
      - {body: link1, pos: [0, 0, 0.05], radius: 0.06}
    self_link_gap?: 3                # spheres this many links apart may collide
    table_exempt_bodies?: [base]     # bodies resting on the table
    reach?: 1.3                      # joint-axis-to-point distance bound [m]

The loader adds the TCP site, velocity actuators (kv = ``SERVO_KV``, at 1 kHz with the implicit-fast
integrator, as the built-in FR3) and the collision spheres (as massless geoms
``<body>_s<k>`` in group 3, shared by the simulator and the filter), disables contacts (the
filter and the ground truth handle geometry), and returns a ``RobotSpec`` whose MJCF text is
self-contained.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

import mujoco

from semsafe.exceptions import RobotModelError
from semsafe.geometry.rotations import matrix_to_quat, rpy_to_matrix
from semsafe.robots.spec import SERVO_KV, CollisionSphere, RobotSpec, self_collision_pairs
from semsafe.schema import FieldChecker
from semsafe.yaml_text import YamlFileError, read_yaml

_FIELDS = {
    "model",
    "joints",
    "tcp",
    "home",
    "q_min",
    "q_max",
    "v_max",
    "spheres",
    "self_link_gap",
    "table_exempt_bodies",
    "reach",
}
_REQUIRED = {"model", "joints", "tcp", "home", "v_max", "spheres"}


def load_robot(spec_path: str | Path) -> RobotSpec:
    """Read a robot spec YAML and its MJCF/URDF model."""
    path = Path(spec_path)
    try:
        doc: Any = read_yaml(path)
    except YamlFileError as exc:
        raise RobotModelError(f"{path}: cannot read robot spec: {exc.reason}") from exc
    check = FieldChecker(
        lambda where, message: RobotModelError(
            f"{path}: {where}: {message}" if where else f"{path}: {message}"
        )
    )
    check.mapping(doc, "", _FIELDS, _REQUIRED)
    model_path = (path.parent / doc["model"]).resolve()
    try:
        spec = mujoco.MjSpec.from_file(str(model_path))
    except Exception as exc:
        raise RobotModelError(f"{path}: cannot load model {model_path}: {exc}") from exc
    joints = tuple(str(j) for j in doc["joints"])
    tcp = doc["tcp"]
    body = spec.body(str(tcp.get("body", "")))
    if body is None:
        raise RobotModelError(f"{path}: tcp.body {tcp.get('body')!r} is not a body of the model")
    quat = matrix_to_quat(rpy_to_matrix(tcp.get("rpy", [0, 0, 0])))
    body.add_site(name="semsafe_tcp", pos=list(map(float, tcp.get("pos", [0, 0, 0]))), quat=quat)
    spec.option.disableflags |= int(mujoco.mjtDisableBit.mjDSBL_CONTACT)
    # As the built-in FR3: 1 kHz, and the velocity servos' stiff damping (kv) integrated
    # implicitly; explicit Euler rings on light links and overshoots the commanded speed.
    spec.option.timestep = 0.001
    spec.option.integrator = mujoco.mjtIntegrator.mjINT_IMPLICITFAST
    spec.compiler.discardvisual = False  # URDF import discards contact-free geoms by default
    n = len(joints)
    v_max = check.numbers(doc["v_max"], "v_max", n)
    for name, v in zip(joints, v_max, strict=True):
        if spec.joint(name) is None:
            raise RobotModelError(f"{path}: joint {name!r} is not in the model")
        spec.add_actuator(
            name=f"semsafe_{name}",
            target=name,
            trntype=mujoco.mjtTrn.mjTRN_JOINT,
            gaintype=mujoco.mjtGain.mjGAIN_FIXED,
            gainprm=[SERVO_KV] + [0.0] * 9,
            biastype=mujoco.mjtBias.mjBIAS_AFFINE,
            biasprm=[0.0, 0.0, -SERVO_KV] + [0.0] * 7,
            ctrlrange=[-v, v],
            ctrllimited=True,
        )
    for k, sphere in enumerate(doc["spheres"]):
        sphere_body = spec.body(str(sphere["body"]))
        if sphere_body is None:
            raise RobotModelError(f"{path}: sphere body {sphere['body']!r} is not in the model")
        sphere_body.add_geom(
            name=f"{sphere['body']}_s{k}",
            type=mujoco.mjtGeom.mjGEOM_SPHERE,
            size=[float(sphere["radius"]), 0, 0],
            pos=list(map(float, sphere["pos"])),
            group=3,
            contype=0,
            conaffinity=0,
            density=0.0,
            rgba=[0.9, 0.9, 0.9, 1],
        )
    model = spec.compile()
    xml = spec.to_xml()
    jids = [mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_JOINT, j) for j in joints]
    q_min = check.numbers(doc["q_min"], "q_min", n) if "q_min" in doc else model.jnt_range[jids, 0]
    q_max = check.numbers(doc["q_max"], "q_max", n) if "q_max" in doc else model.jnt_range[jids, 1]

    def depth(body_name: str) -> int:
        bid = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_BODY, body_name)
        if bid < 0:
            raise RobotModelError(f"{path}: sphere body {body_name!r} is not in the model")
        d = 0
        while bid > 0:
            bid = model.body_parentid[bid]
            d += 1
        return d

    spheres = tuple(
        CollisionSphere(
            f"{s['body']}_s{k}",
            str(s["body"]),
            tuple(map(float, s["pos"])),
            float(s["radius"]),
            depth(str(s["body"])),
        )
        for k, s in enumerate(doc["spheres"])
    )
    gap = int(doc.get("self_link_gap", 3))
    pairs = self_collision_pairs(spheres, gap)
    exempt_bodies = set(doc.get("table_exempt_bodies", []))
    return RobotSpec(
        name=path.stem,
        mjcf=xml,
        joints=joints,
        tcp_site="semsafe_tcp",
        q_min=q_min,
        q_max=q_max,
        v_max=v_max,
        q_home=check.numbers(doc["home"], "home", n),
        spheres=spheres,
        self_pairs=pairs,
        table_exempt=frozenset(s.name for s in spheres if s.body in exempt_bodies),
        reach=float(doc.get("reach", 1.3)),
        self_link_gap=gap,
    )


def resolve_robot(name: str | Path) -> RobotSpec:
    """The robot a scene, a frame folder or a command names: ``fr3`` (built in) or the path of
    a robot spec YAML (``load_robot``)."""
    from semsafe.robots.fr3 import fr3_spec

    return fr3_spec() if str(name) == "fr3" else load_robot(name)
