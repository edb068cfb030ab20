"""LiveView: the browser's 3-D view of a certified run, and its teleoperation controls (viser).

viser is in the default install. A viser server (http://HOST:PORT) shows the table, every
object's envelopes (a toggle adds the scene's true shapes beside them), the held object's
forbidden regions, coloured by how close the held object is (green: safe, h >= ``NEAR``;
orange: near; red: a row of the region is active in the filter's QP or violated), the FR3's
meshes at the measured joint positions (``arm_meshes``, with franky-sim installed; the robot's
collision spheres behind a toggle) and the held object's spheres (magenta), updated
``VIEW_HZ`` times a second from the latest loop step; a live map's updates (``show_map``)
redraw the envelopes and regions. A panel shows the filter's status (ok, recovering, stopped
and why), its step time, the nominal against the certified TCP speed and the active
constraints with their barrier values. With ``teleop``, a gizmo is the TCP's target pose (drag
it, or call ``set_target``), jog buttons move it by ``JOG`` m, and a dropdown picks the filter
mode.
"""

from __future__ import annotations

import contextlib
import sys
import threading
import time
from collections.abc import Callable

import numpy as np
from scipy.spatial.transform import Rotation

from semsafe.control.certifier.safety_filter import SafetyFilter
from semsafe.control.runtime.certified_loop import LoopStep
from semsafe.exceptions import SemsafeError
from semsafe.robots.kinematics import Kinematics, KinematicsState
from semsafe.viz.arm_meshes import arm_meshes
from semsafe.viz.superquadric_mesh import merged, superquadric_mesh
from semsafe.viz.twist_shaping import TwistShaper
from semsafe.world.safety_map import SafetyMap
from semsafe.world.scene import Scene

VIEW_HZ = 20.0
"""Updates pushed to the browser per second."""
NEAR = 0.25
"""A region is near when its smallest barrier value (gauge units) is below this."""
JOG = 0.03
"""[m] How far a jog button moves the target."""
REGION_CLIP_Z = 0.6
"""[m] Regions reaching the workspace top are drawn up to this height."""
CAMERA, LOOK_AT = (1.7, -1.1, 1.0), (0.45, 0.0, 0.2)
"""[m] Where the browser's camera starts, and what it looks at."""
SAFE, NEAR_COLOUR, ACTIVE = (60, 180, 90), (240, 160, 40), (220, 40, 40)
ROBOT, HELD, OBJECT = (70, 110, 230), (220, 60, 220), (170, 170, 180)


def _viser():
    try:
        import viser
    except ImportError as exc:
        raise SemsafeError("the web viewer needs viser: pip install viser") from exc
    return viser


def _wxyz(R: np.ndarray) -> np.ndarray:
    x, y, z, w = Rotation.from_matrix(R).as_quat()
    return np.array([w, x, y, z])


class LiveView:
    """The web view of one run (module doc).

    Args:
        safety_map: What the filters see: envelopes and regions.
        kinematics: The arm's kinematics (with the held object's spheres).
        held: Sphere indices of the held object.
        semantic: The semantic filter: its region rows colour the regions in every mode.
        scene: The scene file's true shapes, for the toggle (None: envelopes only).
        host, port: Where to serve.
        modes: Filter per mode name, for the teleop dropdown (None: no dropdown).
        on_mode: Called with the mode picked in the dropdown.
    """

    def __init__(
        self,
        safety_map: SafetyMap,
        kinematics: Kinematics,
        held: list[int],
        semantic: SafetyFilter | None,
        scene: Scene | None = None,
        host: str = "127.0.0.1",
        port: int = 8080,
        modes: tuple[str, ...] = (),
        mode: str = "semantic",
        on_mode: Callable[[str], None] | None = None,
    ) -> None:
        viser = _viser()
        with contextlib.redirect_stdout(sys.stderr):  # viser's banner: keep stdout for --json
            self.server = viser.ViserServer(host=host, port=port, verbose=False)
        self.server.initial_camera.position = CAMERA
        self.server.initial_camera.look_at = LOOK_AT
        self.url = f"http://{host}:{self.server.get_port()}"
        self.kinematics, self.semantic = kinematics, semantic
        self.shaper = TwistShaper()
        self.frames = 0
        """Updates pushed to the browser so far."""
        self._latest: LoopStep | None = None
        self._target: tuple[np.ndarray, np.ndarray] | None = None
        self._lock = threading.Lock()
        scn = self.server.scene
        scn.set_up_direction("+z")
        scn.add_box("/table", color=(150, 120, 90), dimensions=(1.4, 1.6, 0.04), position=(0.35, 0.0, -0.02))
        self._true = self._add_true_shapes(scene) if scene is not None else []
        self._map_handles: list = []
        self._regions = {}  # key -> (mesh handle, its semantic rows, their names)
        self._colours = {}
        self._names: tuple[str, ...] = ()
        self._pending_map: SafetyMap | None = None
        self.maps_shown = 0
        """Maps drawn so far (1 + the live map's updates)."""
        self._show_map(safety_map)
        self._arm = arm_meshes(kinematics.spec.name)
        self._links = [
            scn.add_mesh_simple(f"/arm/{k} {m.body}", m.vertices, m.faces, color=m.colour)
            for k, m in enumerate(self._arm.meshes if self._arm else [])
        ]
        radii = np.asarray(kinematics.radii, float)
        self._held = np.array([i in held for i in range(len(radii))])
        self._spheres = {
            part: self._add_spheres(f"/{part}", radii[mask], colour)
            for part, mask, colour in (("held", self._held, HELD), ("spheres", ~self._held, ROBOT))
            if mask.any()
        }
        gui = self.server.gui
        self._panel = gui.add_markdown("waiting for the first step")
        show_true = gui.add_checkbox("true shapes", False, disabled=scene is None)
        show_true.on_update(lambda _: self._show_true(show_true.value))
        if "spheres" in self._spheres:  # without meshes the spheres are the arm: always shown
            show_spheres = gui.add_checkbox(
                "collision spheres", self._arm is None, disabled=self._arm is None
            )
            show_spheres.on_update(lambda _: setattr(self._spheres["spheres"], "visible", show_spheres.value))
            self._spheres["spheres"].visible = show_spheres.value
        self._gizmo = None
        if modes:
            pick = gui.add_dropdown("filter", modes, initial_value=mode)
            if on_mode is not None:
                pick.on_update(lambda _: on_mode(pick.value))
            self._gizmo = scn.add_transform_controls("/target", scale=0.15)
            for axis, label in enumerate("xyz"):
                for sign in (1, -1):
                    button = gui.add_button(f"{'+' if sign > 0 else '-'}{label}")
                    button.on_click(lambda _, a=axis, s=sign: self.jog(a, s * JOG))
        self._running = True
        self._thread = threading.Thread(target=self._push, name="semsafe-view", daemon=True)
        self._thread.start()

    def _show_map(self, safety_map: SafetyMap) -> None:
        """Draw the map's envelopes and regions, replacing the last map's."""
        for handle in self._map_handles:
            handle.remove()
        scn, self._map_handles, self._regions = self.server.scene, [], {}
        for obj in safety_map.objects:
            v, f = merged([superquadric_mesh(p.envelope(0.0)) for p in obj.parts])
            self._map_handles.append(
                scn.add_mesh_simple(f"/envelopes/{obj.name}", v, f, color=OBJECT, opacity=0.6)
            )
        for reg in safety_map.regions:
            v, f = merged([superquadric_mesh(p.envelope(0.0)) for p in reg.parts])
            v[:, 2] = np.minimum(v[:, 2], REGION_CLIP_Z)
            key = f"semantic/{reg.obj}/{reg.relation}/"
            handle = scn.add_mesh_simple(f"/regions/{reg.obj} {reg.relation}", v, f, color=SAFE, opacity=0.45)
            self._map_handles.append(handle)
            self._regions[key] = (handle, np.zeros(0, int), set())
            self._colours[key] = SAFE
        self._names = ()
        self.maps_shown += 1

    def _match_rows(self) -> None:
        """Each region's semantic rows, by name, when the filter's rows changed (a live map)."""
        names = self.semantic.barrier_names
        if names == self._names:
            return
        self._names = names
        for key, (handle, _, _) in self._regions.items():
            rows = np.array([i for i, n in enumerate(names) if n.startswith(key)], int)
            self._regions[key] = (handle, rows, {names[i] for i in rows})

    def show_map(self, safety_map: SafetyMap) -> None:
        """A live map's update: drawn by the view's thread at its next push (thread-safe)."""
        self._pending_map = safety_map

    def _add_true_shapes(self, scene: Scene) -> list:
        import trimesh

        handles = []
        for obj in scene.objects:
            for k, part in enumerate(obj.parts):
                name, wxyz = f"/true/{obj.name}/{k}", _wxyz(part.rotation)
                if part.shape == "box":
                    mesh = trimesh.creation.box(extents=part.size)
                elif part.shape == "cylinder":
                    mesh = trimesh.creation.cylinder(radius=part.size[0], height=part.size[1])
                else:
                    mesh = trimesh.creation.icosphere(radius=part.size[0])
                handles.append(
                    self.server.scene.add_mesh_simple(
                        name,
                        mesh.vertices,
                        mesh.faces,
                        color=(230, 200, 120),
                        wxyz=wxyz,
                        position=part.position,
                        visible=False,
                    )
                )
        return handles

    def _add_spheres(self, name: str, radii: np.ndarray, colour: tuple[int, int, int]):
        """Spheres of ``radii`` (S,) [m] in one batched mesh, placed by ``_draw``."""
        unit = _icosphere()
        return self.server.scene.add_batched_meshes_simple(
            name,
            unit[0],
            unit[1],
            batched_wxyzs=np.tile([1.0, 0.0, 0.0, 0.0], (len(radii), 1)),
            batched_positions=np.zeros((len(radii), 3)),
            batched_scales=radii,
            batched_colors=np.tile(np.array(colour, np.uint8), (len(radii), 1)),
        )

    def _show_true(self, visible: bool) -> None:
        for handle in self._true:
            handle.visible = visible

    # ------------------------------------------------------------------ the loop's side
    def on_step(self, step: LoopStep) -> None:
        """The loop's callback: keep the latest step (pushed by the view's own thread)."""
        self._latest = step

    def source(self, t: float, state: KinematicsState) -> np.ndarray:
        """The teleoperation command: the twist that follows the target (``TwistShaper``)."""
        with self._lock:
            if self._target is None:
                self._target = (state.p_tcp.copy(), state.R_tcp.copy())
                if self._gizmo is not None:
                    self._gizmo.position, self._gizmo.wxyz = state.p_tcp, _wxyz(state.R_tcp)
            elif self._gizmo is not None:
                R = Rotation.from_quat(np.roll(np.asarray(self._gizmo.wxyz, float), -1)).as_matrix()
                self._target = (np.asarray(self._gizmo.position, float), R)
            p_target, R_target = self._target
        return self.shaper.follow(t, state.p_tcp, state.R_tcp, p_target, R_target)

    def set_target(self, p: np.ndarray, R: np.ndarray | None = None) -> None:
        """Move the TCP's target to position ``p`` (3,) [m] (and orientation ``R``, else kept)."""
        with self._lock:
            R = R if R is not None else (self._target[1] if self._target else np.eye(3))
            self._target = (np.asarray(p, float), np.asarray(R, float))
            if self._gizmo is not None:
                self._gizmo.position, self._gizmo.wxyz = self._target[0], _wxyz(self._target[1])

    def jog(self, axis: int, distance: float) -> None:
        """Move the target ``distance`` [m] along world axis ``axis``."""
        if self._target is not None:
            p = self._target[0].copy()
            p[axis] += distance
            self.set_target(p)

    # ------------------------------------------------------------------ the browser's side
    def _push(self) -> None:
        while self._running:
            pending, self._pending_map = self._pending_map, None
            if pending is not None:
                self._show_map(pending)
            step = self._latest
            if step is not None:
                self._draw(step)
                self.frames += 1
            time.sleep(1.0 / VIEW_HZ)

    def _draw(self, step: LoopStep) -> None:
        state = step.state
        for part, handle in self._spheres.items():
            handle.batched_positions = state.p_spheres[self._held if part == "held" else ~self._held]
        if self._arm is not None:
            for handle, p, wxyz in zip(self._links, *self._arm.poses(step.reading.q), strict=True):
                handle.position, handle.wxyz = p, wxyz
        result = step.result
        h = np.zeros(0)
        if self.semantic is not None:
            self._match_rows()
            h, _ = self.semantic.constraints.evaluate(state)
            active = set(result.active) if result is not None else set()
            for key, (handle, rows, names) in self._regions.items():
                if not rows.size:
                    continue
                hot = h[rows].min() < 0.0 or bool(names & active)
                new = ACTIVE if hot else NEAR_COLOUR if h[rows].min() < NEAR else SAFE
                if new != self._colours[key]:
                    handle.color = self._colours[key] = new
        J = state.J_tcp[:3]
        lines = [
            f"**status** {result.status.value if result else 'no filter'}"
            + (f": {result.detail}" if result is not None and result.status.value != "ok" else ""),
            f"**watchdog** {step.event}" if step.event else "",
            f"**filter step** {1e3 * result.step_time:.2f} ms" if result else "",
            f"**TCP speed** nominal {np.linalg.norm(J @ step.u_nominal):.3f} m/s, "
            f"certified {np.linalg.norm(J @ step.u_sent):.3f} m/s",
        ]
        if result is not None and result.active:
            names = list(self.semantic.barrier_names) if self.semantic is not None else []
            lines.append("**active constraints**")
            for name in result.active[:12]:  # h from the semantic rows, a superset of the others
                i = names.index(name) if name in names else -1
                lines.append(f"- {name}" + (f" (h = {h[i]:.3f})" if 0 <= i < h.size else ""))
        self._panel.content = "\n\n".join(line for line in lines if line)

    def close(self) -> None:
        """Stop pushing updates and the server."""
        self._running = False
        self._thread.join(timeout=1.0)
        with contextlib.redirect_stdout(sys.stderr):
            self.server.stop()


def _icosphere() -> tuple[np.ndarray, np.ndarray]:
    """A unit icosphere (vertices (V, 3), faces (F, 3))."""
    import trimesh

    mesh = trimesh.creation.icosphere(subdivisions=2, radius=1.0)
    return np.asarray(mesh.vertices, np.float32), np.asarray(mesh.faces, np.uint32)
