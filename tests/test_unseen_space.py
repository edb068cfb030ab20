"""Envelopes from one camera hold what it cannot see: the unseen space behind the visible
surface (bounded by the table, free space other cameras saw through and the depth prior), on
seeded single-view clouds of resting objects; without viewpoints the fit says so."""

from __future__ import annotations

import numpy as np
import pytest

from semsafe.geometry.fitting.cloud_envelope import fit_cloud
from semsafe.geometry.fitting.union_fit import inside_union
from semsafe.geometry.fitting.unseen_space import unseen_ends
from semsafe.geometry.shapes.primitives import Primitive
from semsafe.geometry.shapes.single_view import KINDS, single_view_case
from semsafe.geometry.shapes.surface_sampling import camera_facing, sample_surface
from semsafe.perception.rgbd_frame import RGBDFrame


@pytest.mark.parametrize("kind", KINDS)
@pytest.mark.parametrize("noise", [0.001, 0.003])
def test_a_one_camera_envelope_holds_the_whole_object(kind, noise):
    """The envelope holds >= 99.9 % of the true surface above the table, the unseen side too."""
    case = single_view_case(kind, noise, seed=11)
    fit = fit_cloud(case.cloud, 4, 0, viewpoints=case.camera, support_z=0.0)
    assert fit.unseen > 0
    assert inside_union(list(fit.envelopes), case.truth).mean() >= 0.999


def test_the_unseen_space_ends_at_the_table_and_where_another_camera_sees_through():
    """A 10 cm box seen from the front only: its rays run on behind it, down to the table and
    never below it. Add a camera behind it: it sees the back face and, around the box, the space
    beyond it, so every ray of either camera ends within 3 cm (a ray sample, an eighth of its
    reach, and the tolerance) of the face it runs into."""
    rng = np.random.default_rng(0)
    box = Primitive("box", (0.1, 0.1, 0.1), np.array([0.0, 0.0, 0.05]), np.eye(3))
    front, back = np.array([[0.6, 0.0, 0.5]]), np.array([[-0.6, 0.0, 0.5]])
    surface, normals = sample_surface(box, 20_000, rng)
    above = surface[:, 2] > 1e-3
    seen_front = surface[above & camera_facing(surface, normals, front)]
    seen_back = surface[above & camera_facing(surface, normals, back)]
    alone, _ = unseen_ends(seen_front, front, support_z=0.0)
    assert alone[:, 2].min() >= -1e-9 and alone[:, 0].min() < -0.05 - 0.1  # far beyond the back face
    both = np.vstack([seen_front, seen_back])
    ends, source = unseen_ends(both, np.vstack([front, back]), support_z=0.0)
    from_front = np.linalg.norm(both[source] - front, axis=1) < np.linalg.norm(both[source] - back, axis=1)
    assert from_front.any() and (~from_front).any()
    assert ends[from_front, 0].min() > -0.05 - 0.03 and ends[~from_front, 0].max() < 0.05 + 0.03


def _looking_at(eye: np.ndarray, target: np.ndarray) -> np.ndarray:
    """T_world_camera (4, 4) of a level camera at ``eye`` looking at ``target`` (x right, y down)."""
    z = (target - eye) / np.linalg.norm(target - eye)
    x = np.cross(z, [0.0, 0.0, 1.0])
    x /= np.linalg.norm(x)
    T = np.eye(4)
    T[:3, :3] = np.column_stack([x, np.cross(z, x), z])
    T[:3, 3] = eye
    return T


@pytest.mark.parametrize("seed", [0, 1, 2])
def test_a_camera_whose_image_does_not_show_the_object_carves_none_of_it(seed):
    """A 10 cm balloon in the air seen by a camera in front of it; a second frame of the sweep,
    from behind it, looked elsewhere. Told only the two positions, the second camera is taken to
    have seen past the balloon and frees the space behind its front (the envelope missed 4-14 %
    of it on these seeds). Told the frames' image bounds, it carves nothing there, and the
    envelope holds the whole balloon."""
    from semsafe.geometry.fitting.viewpoint import Viewpoint

    rng = np.random.default_rng(seed)
    centre = np.array([0.5, 0.0, 0.4])
    balloon = Primitive("sphere", (0.05,), centre, np.eye(3))
    surface, normals = sample_surface(balloon, 20_000, rng)
    K = np.array([[600.0, 0.0, 320.0], [0.0, 600.0, 240.0], [0.0, 0.0, 1.0]])
    front, back = centre + np.array([0.7, 0.0, 0.4]), centre + np.array([-0.7, 0.0, 0.4])
    views = [
        Viewpoint.of_frame(_frame(_looking_at(front, centre), K)),
        Viewpoint.of_frame(_frame(_looking_at(back, back + np.array([-1.0, 0.0, -0.4])), K)),
    ]
    assert views[0].shows(surface).all() and not views[1].shows(surface).any()
    seen = camera_facing(surface, normals, front[None])
    cloud = surface[seen][rng.choice(seen.sum(), 3000, replace=False)] + rng.normal(0.0, 0.001, (3000, 3))
    fit = fit_cloud(cloud, 4, 0, viewpoints=views, support_z=0.0)
    assert inside_union(list(fit.envelopes), surface).mean() >= 0.999


def _frame(T_world_camera: np.ndarray, intrinsics: np.ndarray):
    """An empty 640 x 480 ``RGBDFrame`` taken from ``T_world_camera`` with ``intrinsics``."""
    colour, depth = np.zeros((480, 640, 3), np.uint8), np.zeros((480, 640))
    return RGBDFrame("view", colour, depth, intrinsics, T_world_camera)


def test_without_viewpoints_the_unseen_side_is_reported_unknown(tmp_path, caplog):
    """No viewpoints: the fit holds only the cloud (``unseen`` is -1) and ``semsafe fit`` warns."""
    from semsafe.cli.main import main

    case = single_view_case("box", 0.001, seed=3)
    assert fit_cloud(case.cloud, 1, 0).unseen == -1
    path = tmp_path / "box.npy"
    np.save(path, case.cloud)
    with caplog.at_level("WARNING"):
        assert main(["fit", str(path), "--max-parts", "1"]) == 0
    assert any("no --viewpoint" in r.getMessage() for r in caplog.records)


def test_the_hull_enclosure_holds_every_vertex_in_less_than_its_bounding_box():
    """Random convex point sets (a wedge behind a box, a sphere's cap with a tail): the
    enclosure holds every point, and is no larger than the upright bounding box's enclosure."""
    from semsafe.geometry.fitting.hull_enclosure import enclosing_superquadric
    from semsafe.geometry.shapes.superquadric import Superquadric

    rng = np.random.default_rng(4)
    for _ in range(5):
        points = rng.uniform(-1, 1, (300, 3)) * rng.uniform(0.02, 0.2, 3)
        points = points[points[:, 0] + points[:, 2] < 0.1]  # cut: not a box
        guess = Superquadric(points.mean(axis=0), np.eye(3), np.full(3, 0.05), np.array([1.0, 1.0]))
        sq = enclosing_superquadric(points, guess)
        assert np.all(sq.gauge(points)[0] <= 1.0)
        lo, hi = points.min(axis=0), points.max(axis=0)
        box = Superquadric.enclosing_box((lo + hi) / 2, np.eye(3), (hi - lo) / 2, 0.02)
        assert sq.volume() <= box.volume() * 1.001
