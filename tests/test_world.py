"""The world model: the relation registry, unique names, and the safety map (round trip, hand
edits, bad files, the filter built from a map alone)."""

from __future__ import annotations

import dataclasses
import json

import numpy as np
import pytest
import yaml

from semsafe.cli.main import main
from semsafe.control.certifier.map_filter import filter_from_map
from semsafe.exceptions import InvalidInputError, SafetyMapError, UnknownNameError
from semsafe.geometry.rotations import matrix_to_rpy, rpy_to_matrix
from semsafe.geometry.shapes.primitives import Primitive
from semsafe.reasoning.prompts import SYSTEM
from semsafe.sim.perceived_geometry import fitted_safety_map
from semsafe.viz.safety_map_view import save_safety_map_picture
from semsafe.world.envelope_regions import envelope_region
from semsafe.world.names import unique_names
from semsafe.world.relation_regions import relation_region
from semsafe.world.relations import REGISTRY, RELATION_GROUPS, RELATIONS, RelationParameters, relation
from semsafe.world.safety_map import PICTURE_FILE, load_safety_map, safety_map_from_scene

Q = np.array([0.1, -0.4, 0.05, -2.1, 0.02, 1.8, 0.7])
U = np.array([0.3, -0.2, 0.1, 0.2, -0.1, 0.1, 0.05])


def test_relation_registry_is_complete():
    """Every relation has every field, a rule both region builders read, a prompt line, and a
    non-empty region for a part standing above the workspace bottom."""
    params = RelationParameters(z_bottom=0.0)
    assert len(RELATIONS) == 12 and set(RELATIONS) == set(REGISTRY)
    assert sorted(r for g in RELATION_GROUPS.values() for r in g) == sorted(RELATIONS)
    part = Primitive("box", (0.2, 0.1, 0.1), np.array([0.5, 0.0, 0.3]), rpy_to_matrix([0, 0, 0.3]))
    for name in RELATIONS:
        rel = relation(name)
        assert rel.name == name and rel.meaning and rel.group in RELATION_GROUPS
        assert rel.frame in ("base", "yaw", "own") and rel.rule in ("extrude", "slab", "grow")
        assert rel.parameter is None or hasattr(params, rel.parameter)
        assert rel.side in (-1, 1) and set(rel.axes) <= {0, 1, 2}
        assert f"- {name}: {rel.meaning}" in SYSTEM
        region = relation_region(part, name, params)
        assert region is not None, name
        assert envelope_region(part.envelope(0.0), name, params), name
    with pytest.raises(UnknownNameError, match="valid choices: above"):
        relation("over")


def test_unique_names_number_duplicates_and_unnamed_objects():
    names, warnings = unique_names(["balloon", "balloon", "cup", "object", "", "balloon_1"])
    assert names == ["balloon_2", "balloon_3", "cup", "object_1", "object_2", "balloon_1"]
    assert len(set(names)) == len(names)
    assert warnings == ["2 objects are called 'balloon': named balloon_2, balloon_3"]


@pytest.mark.parametrize(
    "rpy", [[0.1, -0.2, 0.3], [3.0, 1.2, -2.5], [0.0, np.pi / 2, 0.4], [0, -np.pi / 2, 1]]
)
def test_matrix_to_rpy_inverts_rpy_to_matrix(rpy):
    R = rpy_to_matrix(rpy)
    np.testing.assert_allclose(rpy_to_matrix(matrix_to_rpy(R)), R, atol=1e-12)


def _rows(safety_map):
    problem, h, _ = filter_from_map(safety_map).build_problem(Q, U)
    return problem.G, h, problem.b


@pytest.fixture(scope="module")
def fitted(small_scene):
    return fitted_safety_map(small_scene)


@pytest.mark.parametrize("kind", ["primitives", "fitted"])
def test_safety_map_round_trips_to_the_same_filter_rows(kind, small_scene, fitted, tmp_path):
    original = safety_map_from_scene(small_scene) if kind == "primitives" else fitted
    original.save(tmp_path / "map")
    save_safety_map_picture(original, tmp_path / "map" / PICTURE_FILE)
    assert (tmp_path / "map" / "safety_map.png").stat().st_size > 10_000
    back = load_safety_map(tmp_path / "map")
    assert [o.name for o in back.objects] == [o.name for o in original.objects]
    assert back.context == original.context and back.held == original.held
    for a, b in zip(_rows(original), _rows(back), strict=True):
        np.testing.assert_allclose(a, b, rtol=0, atol=1e-9)
    if kind == "fitted":
        np.testing.assert_allclose(back.objects[0].points, original.objects[0].points, atol=1e-6)


def test_hand_edits_drop_and_add_regions_and_the_filter_follows(fitted, tmp_path):
    fitted.save(tmp_path / "map")
    path = tmp_path / "map" / "safety_map.yaml"
    doc = yaml.safe_load(path.read_text())
    sem = doc["context"]["semantic"]
    assert ["balloon", "below"] in sem["relations"]
    sem["relations"] = [["laptop", "above"], ["cup", "around"]]  # delete one, add one
    sem["caution"] = []
    path.write_text(yaml.safe_dump(doc))
    edited = load_safety_map(tmp_path / "map")
    assert [(r.obj, r.relation) for r in edited.regions] == [("laptop", "above"), ("cup", "around")]
    assert edited.context.reasons["cup around"] == "added by hand"
    assert edited.provenance["regions_computed_on_loading"] == [["cup", "around"]]
    names = filter_from_map(edited).barrier_names
    assert any(n.startswith("semantic/cup/around/") for n in names)
    assert not any(n.startswith("semantic/balloon/") for n in names)
    # the added region encloses the cup grown by the around margin
    cup = edited.object("cup").parts
    around = edited.regions[1].parts
    rng = np.random.default_rng(0)
    from semsafe.geometry.shapes.surface_sampling import sample_superquadric

    pts, normals = sample_superquadric(cup[0].envelope(0.0), 500, rng)
    probe = pts + normals * 0.09
    assert np.any([p.envelope(0.0).gauge(probe)[0] <= 1.0 for p in around], axis=0).all()


BAD_EDITS = [
    (lambda d: d.update(safety_map=7), "safety_map: unsupported format version 7"),
    (lambda d: d["objects"][0].update(envelopes=[{"shape": "cone"}]), "objects[0].envelopes[0].shape"),
    (lambda d: d["objects"][0]["envelopes"][0].update(scale=[1, 2]), "objects[0].envelopes[0].scale"),
    (lambda d: d["objects"][1].update(name=d["objects"][0]["name"]), "objects[1].name: duplicate"),
    (lambda d: d["context"]["semantic"].update(relations=[["ghost", "above"]]), "unknown object 'ghost'"),
    (lambda d: d["context"]["semantic"].update(relations=[["cup", "over"]]), "unknown relation 'over'"),
    (lambda d: d.update(held={"name": "cup", "shape": "cone", "size": [1]}), "held.shape"),
    (lambda d: d.update(extra=1), "extra: unknown field"),
    (lambda d: d["workspace"].update(z_top="1.2"), "workspace.z_top"),
]


@pytest.mark.parametrize(("edit", "message"), BAD_EDITS)
def test_bad_map_files_are_one_line_errors_naming_file_and_field(edit, message, fitted, tmp_path, capsys):
    fitted.save(tmp_path / "map")
    path = tmp_path / "map" / "safety_map.yaml"
    doc = yaml.safe_load(path.read_text())
    edit(doc)
    path.write_text(yaml.safe_dump(doc))
    with pytest.raises(SafetyMapError, match=message.replace("[", r"\[").replace("]", r"\]")):
        load_safety_map(tmp_path / "map")
    assert main(["fit", str(tmp_path / "map")]) == 2
    err = capsys.readouterr().err.strip()
    assert len(err.splitlines()) == 1 and str(path) in err and message in err


def test_unreadable_map_files_are_one_line_errors(tmp_path, capsys):
    (tmp_path / "m").mkdir()
    (tmp_path / "m" / "safety_map.yaml").write_bytes(b"\xff\xfe\x00binary")
    assert main(["reason", "--held", "cup of water", "--map", str(tmp_path / "m")]) == 2
    err = capsys.readouterr().err.strip()
    assert len(err.splitlines()) == 1 and "safety_map.yaml" in err
    (tmp_path / "m" / "safety_map.yaml").write_text("objects: [unclosed")
    with pytest.raises(SafetyMapError, match="not valid YAML"):
        load_safety_map(tmp_path / "m")


def test_a_filter_from_a_map_alone_matches_the_scene_filter(small_setup):
    """The README's path: a map and a robot, no scene file; same rows as the scene's filter."""
    from semsafe.robots.fr3 import fr3_spec

    safety_map = safety_map_from_scene(small_setup.scene)
    alone = filter_from_map(safety_map, fr3_spec(), "semantic", 45.0)
    scene_filter = small_setup.make_filter("semantic", 45.0)
    assert alone.barrier_names == scene_filter.barrier_names
    result = alone.step(Q, U)
    np.testing.assert_allclose(result.u_cert, scene_filter.step(Q, U).u_cert, atol=1e-12)
    geometric = filter_from_map(safety_map, mode="geometric")
    assert not any(n.startswith("semantic/") for n in geometric.barrier_names)
    with pytest.raises(InvalidInputError, match="no filter: send the nominal command"):
        filter_from_map(safety_map, mode="none")
    assert small_setup.make_filter("none", 45.0) is None
    no_held = dataclasses.replace(safety_map, held=None)
    assert not any(n.startswith("semantic/") for n in filter_from_map(no_held).barrier_names)


def test_reason_and_fit_accept_a_map_folder(fitted, tmp_path, capsys):
    fitted.save(tmp_path / "map")
    assert main(["reason", "--held", "knife", "--map", str(tmp_path / "map"), "--json"]) == 0
    doc = json.loads(capsys.readouterr().out)
    assert doc["objects"] == ["laptop", "balloon", "cup"]
    assert ["balloon", "around"] in doc["semantic"]["relations"]
    assert main(["fit", str(tmp_path / "map"), "--max-parts", "2", "--json"]) == 0
    fits = json.loads(capsys.readouterr().out)["objects"]
    assert set(fits) == {"laptop", "balloon", "cup"}
    assert all(f["superquadrics"] and f["coverage"] > 0.95 for f in fits.values())
