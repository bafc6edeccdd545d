"""mesh_files: the keyframe files of a set or a folder, and their poses with one shared connectivity."""

import numpy as np
import pytest

import procedural_meshes as pm
import shape_manifold as sm

LIFTS = {"b": 1.0, "a": 0.0, "c": 2.0}


@pytest.fixture
def pose_folder(tmp_path, quad_torus):
    for name, lift in LIFTS.items():
        sm.write_obj(str(tmp_path / f"{name}.obj"), quad_torus.positions + [0.0, 0.0, lift],
                     quad_torus.corner_vertices, quad_torus.polygon_sizes)
    (tmp_path / "notes.txt").write_text("not a mesh")
    return tmp_path


def test_a_folder_gives_its_mesh_files_in_name_order(pose_folder):
    assert [path.name for path in sm.keyframe_files([pose_folder])] == ["a.obj", "b.obj", "c.obj"]


def test_keyframes_keep_the_files_order_and_their_polygons(pose_folder, quad_torus):
    files = [pose_folder / "c.obj", pose_folder / "a.obj"]
    topology, keyframes, corners, sizes = sm.read_keyframes(files)
    assert keyframes.shape == (2, len(quad_torus.positions), 3)
    np.testing.assert_allclose(keyframes[0] - keyframes[1], np.broadcast_to([0.0, 0.0, 2.0], keyframes[0].shape),
                               atol=1e-6)
    np.testing.assert_array_equal(sizes, quad_torus.polygon_sizes)
    np.testing.assert_array_equal(corners, quad_torus.corner_vertices)
    assert topology.vertex_count == len(quad_torus.positions)


def test_files_of_another_connectivity_are_refused_by_name(pose_folder):
    cloth = pm.cloth()
    other = pose_folder / "other.obj"
    sm.write_obj(str(other), cloth.positions, cloth.corner_vertices, cloth.polygon_sizes)
    with pytest.raises(ValueError, match="other.obj.*share one connectivity"):
        sm.read_keyframes([pose_folder / "a.obj", other])


@pytest.mark.parametrize("names, message", [(["missing.obj"], "no such file"), (["a.obj", "sub/a.obj"], "unique")])
def test_bad_file_lists_say_what_is_wrong(pose_folder, names, message):
    (pose_folder / "sub").mkdir()
    (pose_folder / "sub" / "a.obj").write_text((pose_folder / "a.obj").read_text())
    with pytest.raises(ValueError, match=message):
        sm.keyframe_files([pose_folder / name for name in names])


def test_an_empty_folder_is_refused(tmp_path):
    with pytest.raises(ValueError, match="no .obj"):
        sm.keyframe_files([tmp_path])


def test_hidden_files_of_a_folder_are_no_keyframes(pose_folder):
    (pose_folder / ".a_copy.obj").write_text((pose_folder / "a.obj").read_text())
    (pose_folder / "._b.obj").write_bytes(b"\x00\x05\x16\x07")   # a macOS AppleDouble file
    assert [path.name for path in sm.keyframe_files([pose_folder])] == ["a.obj", "b.obj", "c.obj"]


def test_a_folder_or_files_may_be_given_as_strings(pose_folder):
    expected = sm.keyframe_files([pose_folder])
    assert sm.keyframe_files(str(pose_folder)) == expected
    assert sm.keyframe_files(pose_folder) == expected
    assert sm.keyframe_files([str(path) for path in expected]) == expected


@pytest.mark.parametrize("paths, message", [([], "no keyframe files"), ("FOLDERS", "is a folder")])
def test_no_files_or_two_folders_are_refused(pose_folder, paths, message):
    if paths == "FOLDERS":
        (pose_folder / "sub").mkdir()
        paths = [pose_folder, pose_folder / "sub"]
    with pytest.raises(ValueError, match=message):
        sm.keyframe_files(paths)
