"""Headless tests of the Blender add-on: each launches
    blender -b --factory-startup --python-exit-code 1 --python tests/blender/scripts/<script> -- args
with the add-on installed from its zip, and checks what the script reports."""

import json
import pathlib
import shutil
import subprocess

import numpy as np
import pytest

REPOSITORY = pathlib.Path(__file__).resolve().parents[2]


@pytest.fixture(scope="module")
def baked(blender, tmp_path_factory):
    """Runs the build / bake / re-bake / undo cycle once; returns (folder, result)."""
    folder = tmp_path_factory.mktemp("baked")
    blender("bake_cycle.py", "--out", folder / "result.json", "--blend", folder / "baked.blend",
            "--frames", folder / "frames.npy")
    return folder, json.loads((folder / "result.json").read_text())


def test_build_bake_rebake_undo(baked):
    folder, result = baked
    assert result["frames"] == 10
    assert result["keys"][:5] == ["Basis", "Bend Left", "Bend Right", "Bend Forward", "S Curve"]
    assert result["keys"][5:] == [f"SM_bake_{i:04d}" for i in range(1, 11)]
    assert np.load(folder / "frames.npy").shape == (10, result["vertices"], 3)


def test_reload_then_rebake_gives_identical_frames(blender, baked):
    folder, _ = baked
    blender("reopen_rebake.py", "--out", folder / "reopen.json", "--frames", folder / "frames.npy",
            blend=folder / "baked.blend")
    assert json.loads((folder / "reopen.json").read_text())["max_difference"] == 0.0


def test_baked_file_plays_without_the_addon(blender, baked, tmp_path):
    folder, _ = baked
    # A Blender without the add-on: no user scripts folder, factory settings (no add-ons enabled).
    blender("play_without_addon.py", "--out", tmp_path / "play.json", "--frames", folder / "frames.npy",
            "--start", 5, blend=folder / "baked.blend", user_scripts=None)
    errors = json.loads((tmp_path / "play.json").read_text())["errors"]
    assert len(errors) == 2 and max(errors.values()) < 1e-5


def test_a_bake_with_a_key_deleted_by_hand_bakes_again_cleanly(blender, tmp_path):
    blender("rebake_after_edits.py", "--out", tmp_path / "rebake.json")
    result = json.loads((tmp_path / "rebake.json").read_text())
    assert result["left_by_blender"]   # the case this covers: Blender kept the deleted key's F-curve
    assert result["baked"] == 6 and max(result["shown"]) < 1e-6
    assert result["orphans"] == [] and result["points"] == [2, 3, 3, 3, 3, 2]


def test_bad_input_reports_and_changes_nothing(blender, tmp_path):
    blender("bad_input.py", "--out", tmp_path / "bad.json")
    messages = json.loads((tmp_path / "bad.json").read_text())["messages"]
    assert set(messages) == {"not a mesh", "no shape keys", "fewer than 3 keyframes", "only two shape keys",
                             "edit mode", "copies leave two shapes", "keyframes on one point", "no faces", "zero-length edge", "no path",
                             "pc2 unsaved", "one-frame scene range", "path through an unticked key",
                             "path through no shape key", "two keyframes given"}
    assert all("Traceback" not in text for text in messages.values())


def test_pc2_cache_and_mesh_cache_modifier(blender, tmp_path):
    blender("pc2_bake.py", "--out", tmp_path / "pc2.json", "--dir", tmp_path / "files")
    assert max(json.loads((tmp_path / "pc2.json").read_text())["errors"]) < 1e-5
    assert (tmp_path / "files" / "cloth.pc2").stat().st_size > 0


def test_panels_and_path_editor_logic(blender, tmp_path):
    blender("panel_draw.py", "--out", tmp_path / "panels.json")
    result = json.loads((tmp_path / "panels.json").read_text())
    assert len(result["points"]) == 3


@pytest.mark.parametrize("breakage", ["missing", "other_python"])
def test_missing_native_module_shows_a_message(blender, user_scripts, tmp_path, breakage):
    """The installed add-on with its compiled module removed, or replaced by one for another Python."""
    broken = tmp_path / "scripts"
    shutil.copytree(user_scripts, broken)
    library = broken / "addons" / "shape_manifold_addon" / "lib" / "shape_manifold"
    modules = sorted(library.glob("_native*.so"))
    assert modules
    for module in modules:
        if breakage == "missing":
            module.unlink()
        else:
            module.rename(library / "_native.cpython-39-x86_64-linux-gnu.so")
    blender("panel_draw.py", "--out", tmp_path / "missing.json", "--expect-missing", user_scripts=broken)
    result = json.loads((tmp_path / "missing.json").read_text())
    assert "The native module could not be loaded" in result["labels"]
    expected = "No compiled module" if breakage == "missing" else "CPython 3.9"
    assert expected in result["message"], result["message"]
    assert "Traceback" not in result["message"]


def test_live_preview_on_the_horse_shows_the_solver_shape(blender, tmp_path):
    """Live preview on the 8.4k-vertex horse (../shared/datasets/horse-poses; skipped without it): every
    update writes the fast solve's shape into the preview key. The script also measures the update rate
    (target 20 per second on an idle machine); the figures are printed, not asserted, since a timed test
    fails on a loaded machine."""
    from conftest import REPOSITORY
    poses = REPOSITORY.parent / "shared" / "datasets" / "horse-poses"
    if not poses.is_dir():
        pytest.skip(f"{poses} is absent")
    blender("preview_speed.py", "--out", tmp_path / "speed.json", "--poses", poses, "--updates", 40)
    result = json.loads((tmp_path / "speed.json").read_text())
    print(f"horse live preview: {result}")
    assert result["vertices"] == 8431 and result["keyframes"] == 11 and result["updates"] == 40
    assert result["preview_error"] < 1e-6, result  # float32 storage of the key


def test_addon_and_command_line_bake_the_same_frames(blender, tmp_path):
    """Through Keyframes in the add-on and --through on the command line, same keys, order, count and spacing,
    closed, open with eased ends, and at the keys' own frames (At Key Frames, --key-frames)."""
    blender("addon_matches_cli.py", "--out", tmp_path / "match.json", "--dir", tmp_path)
    result = json.loads((tmp_path / "match.json").read_text())
    keys = [tmp_path / f"{name}.obj" for name in result["keys"]]

    def command_line_frames(out, *options):
        count = () if "--key-frames" in options else ("--frames", str(result["count"]))
        process = subprocess.run(["/usr/bin/python3", "-m", "shape_manifold", *map(str, keys), "--through", *result["order"],
                                  *count, *options, "--mode", "fast", "--format", "npz", "-o", str(out)],
                                 env={"PYTHONPATH": str(REPOSITORY / "python"), "PATH": "/usr/bin:/bin"},
                                 capture_output=True, text=True, timeout=300)
        assert process.returncode == 0, process.stderr
        with np.load(out / "frames.npz") as data:
            return data["frames"]

    assert result["closed_eased_unchanged"] and any("no effect on a closed path" in w for w in result["warned"]), result
    assert any("'ARC_LENGTH' has no effect with frame_mode 'PER_SEGMENT'" in w for w in result["warned"]), result
    assert any("key_speed 'EVEN' has no effect on a free path" in w for w in result["warned"]), result
    key_frames = result["key_frames"]
    assert result["timed"] == [key_frames[-1] - key_frames[0] + 1, key_frames[0]], result["timed"]
    refused = result["refused"]
    assert "must increase" in refused["unordered"] and result["kept_frames"] == key_frames, result
    assert "must be whole frames" in refused["fractional"] and "2.5" in refused["fractional"], refused
    assert "must be whole frames" in refused["not a number"], refused
    assert "Back at First Key (frame 10) must come after the last key's frame (14)" in refused["return before the last key"]
    assert np.abs(np.load(tmp_path / "addon_frames.npy") - np.load(tmp_path / "addon_slow_frames.npy")).max() > 1e-3
    for addon_file, options, count in [("addon_frames.npy", ("--closed", "--spacing", "shape"), 20),
                                       ("addon_slow_frames.npy", ("--closed", "--spacing", "shape", "--no-even-speed"), 20),
                                       ("addon_eased_frames.npy", ("--ease-ends",), 20),
                                       ("addon_timed_frames.npy", ("--key-frames", *map(str, key_frames)), result["timed"][0])]:
        addon = np.load(tmp_path / addon_file)
        cli = command_line_frames(tmp_path / addon_file.replace(".npy", ""), *options)
        assert addon.shape == cli.shape == (count, addon.shape[1], 3), addon_file
        assert np.abs(addon - cli).max() < 1e-5 * np.ptp(cli.reshape(-1, 3), axis=0).max(), addon_file  # float32 keys


def test_keyframes_are_the_shapes_their_keys_show(blender, tmp_path):
    """A key relative to another key and one limited by a vertex group are baked as Blender shows them
    alone at value 1, not as their stored coordinates; a muted key as if it were not muted. A bake says
    which other keys add to its frames, and which keys fall between its frames. Renaming or adding keys
    leaves the keyframes as they were, and a path through keyframes follows the renames; a path through a key
    that is no longer a keyframe asks to be made again."""
    blender("key_semantics.py", "--out", tmp_path / "keys.json")
    result = json.loads((tmp_path / "keys.json").read_text())
    assert result["frames"] == 13
    assert max(result["errors"].values()) < 1e-5, result["errors"]
    assert result["stored_gaps"]["Push"] > 0.1 and result["stored_gaps"]["S Curve"] > 0.05, result["stored_gaps"]
    assert max(result["stored_gaps"]["Basis"], result["stored_gaps"]["Bend Forward"]) < 1e-6   # float32 rounding
    assert result["quiet"] == [] and len(result["loud"]) == 1, result
    assert "'Bend Right' (value 0.40)" in result["loud"][0] and "'Push' (driven)" in result["loud"][0]
    assert """'Brow "Up"' (animated)""" in result["loud"][0] and "'Strip Key' (animated)" in result["loud"][0]
    assert "'Later'" not in result["loud"][0]   # animated only outside the baked frames
    assert result["few_frames"] == ["'Push', 'S Curve' fall between frames (the path visits 4 keys): bake at least "
                                    "4 frames to show every key"], result["few_frames"]
    assert result["after_renames"] == ["Basis", "Bend Forward", "S Curve", "Pushed"], result["after_renames"]   # key order
    assert result["renamed_visits"] == ["Basis", "Pushed", "S Curve", "Bend Forward"], result["renamed_visits"]
    assert result["renamed_bake"] == 7
    assert "no longer keyframes: 'Pushed' (tick it in the keyframe list" in result["unticked_path"], result["unticked_path"]
    assert result["visits_after"] == result["renamed_visits"]


def test_a_mesh_through_gltf_bakes_as_before_with_its_seams_closed(blender, tmp_path):
    """Blender's glTF import cuts a mesh open along its UV seams and hard edges (a vertex per UV and normal,
    the copies together in every shape key), as game and web characters' face rigs arrive: its bake keeps
    every copy with the others and is the bake of the mesh before the round trip (float32 keys)."""
    blender("gltf_seams.py", "--out", tmp_path / "seams.json", "--glb", tmp_path / "bar.glb")
    result = json.loads((tmp_path / "seams.json").read_text())
    assert result["imported_vertices"] > result["vertices"] and result["placement"] == 0.0, result
    assert result["frames"] == result["expected_frames"] == 25, result
    assert result["largest_gap"] < 1e-6 and result["largest_distance"] < 1e-5, result


def test_a_path_through_keyframes_follows_renamed_keys(blender, tmp_path):
    """A Keyframe Order layout is built in the path's order under the keys' new names (the cached manifold
    is the one built afresh), a point placed by hand keeps its place, and the path bakes; a key removed
    while another is added is not taken for a rename, and the bake names the key the path lost."""
    blender("path_renames.py", "--out", tmp_path / "renames.json")
    result = json.loads((tmp_path / "renames.json").read_text())
    assert result["visits"] == ["Basis", "Bend Forward", "Lean Left", "Snake", "Bend Right"], result["visits"]
    renamed = {name.replace("Lean Left", "Bend Left").replace("Snake", "S Curve"): point
               for name, point in result["renamed"].items()}
    assert renamed == result["before"], (result["renamed"], result["before"])
    assert result["rebuilt"] == result["renamed"]
    assert result["renamed"]["Lean Left"] == pytest.approx([0.3, 0.4], abs=1e-6)   # float32 settings
    assert result["frames"] == 9
    assert "no longer keyframes: 'Snake' (no shape key of 'Column' has this name)" in result["lost"], result["lost"]
    assert result["path_kept"]


def test_a_preview_never_spoils_a_bake(blender, tmp_path):
    """A preview shows alone, over a bake or the artist's keys, until the timeline moves, which removes its key;
    a saved file holds no preview key (the open one keeps showing it) and shows the artist's keys or the bake;
    Clear Bake removes it; a mesh shared by two objects gets no preview."""
    blender("preview_over_bake.py", "--out", tmp_path / "preview.json", "--dir", tmp_path / "files")
    result = json.loads((tmp_path / "preview.json").read_text())
    assert result["preview_moves"] > 0.01, "the preview must differ from the frames for this test to see it"
    assert result["preview_value"] == 0.0 and result["preview_shown_alone"] < 1e-6
    assert result["failed_save"] and result["pinned_after_saving"] and result["shown_after_saving"] < 1e-6
    assert result["playback_error"] < 1e-5 and result["released"] and not result["preview_after_timeline"]
    assert result["preview_during_export"] and result["removal_pending"] and result["preview_in_fbx"] == 0
    assert result["saved_keys"] == ["Basis", "Bend Left", "Bend Right", "Bend Forward", "S Curve"]
    assert not result["saved_pinned"] and result["saved_active"] == "Bend Left"
    assert result["saved_shows_frame_3"] < 1e-5 and result["saved_playback_error"] < 1e-5
    assert result["over_keys_shown_alone"] < 1e-6 and result["unbaked_file_shows_own_keys"] < 1e-6 and result["legacy_value_played"] < 1e-6
    assert result["editing_active_key"] == "Bend Left" and result["preview_kept"] == 0.0
    assert result["edit_went_to_bend_left"] < 1e-6
    assert not result["preview_after_clear"] and result["rest_error"] < 1e-6
    assert not result["action_after_clear"] and not result["action_left"] and result["users_action_kept"]
    assert "shares its mesh" in result["shared_mesh"] and "a preview" in result["shared_mesh"]
    assert "Shape Manifold Preview" not in result["keys_after_shared"]


def test_nothing_of_the_artists_is_lost(blender, tmp_path):
    blender("data_loss.py", "--out", tmp_path / "loss.json", "--dir", tmp_path / "files")
    cases = json.loads((tmp_path / "loss.json").read_text())["cases"]
    assert set(cases) == {"user keys named like the add-on's", "bad enum value", "bad number", "bad flag", "nan path position",
                          "pc2 write fails", "pc2 path is a folder", "shared mesh", "linked object",
                          "linked object preview", "linked object clear"}


def test_loads_and_bakes_as_a_4_2_extension_package(blender, user_scripts, tmp_path):
    """Installed as an extension the add-on is bl_ext.<repository>.shape_manifold_addon: it must import its
    bundled core under that name, and api must be reachable by the README's import line."""
    blender("extension_import.py", "--out", tmp_path / "r.json", "--addon", user_scripts / "addons" / "shape_manifold_addon",
            "--packages", tmp_path / "packages", blend=REPOSITORY / "blend_examples" / "column.blend", user_scripts=None)
    result = json.loads((tmp_path / "r.json").read_text())
    assert result["baked"] == 6 and result["native_ok"] and result["clashes"] == []


def test_a_quality_change_keeps_the_manifold(blender, tmp_path):
    """Build, preview, a fast bake and an accurate bake construct one manifold; the accurate bake's frames
    are those of a manifold built accurate anew."""
    blender("build_counts.py", "--out", tmp_path / "counts.json")
    result = json.loads((tmp_path / "counts.json").read_text())
    assert result["steps"]["bake accurate"] == {"reads": 1, "constructions": 1}
    assert result["accurate_vs_fresh"] < 1e-5 < result["accurate_vs_fast"]


def test_the_main_job_bakes_the_example_and_keeps_its_cross_section(blender, tmp_path):
    """scripts/blender_bake_example.py, the Blender half of the README's main job: the baked file, the
    picture, and a report in which our frames keep the bar's end cross-section where Blender's per-vertex
    blend of the same weights shrinks it."""
    blender(REPOSITORY / "scripts" / "blender_bake_example.py", tmp_path, blend=REPOSITORY / "blend_examples" /
            "twisted_bar.blend", timeout=600)
    assert (tmp_path / "blender_twisted_bar.blend").stat().st_size > 0
    assert (tmp_path / "blender_twisted_bar.png").read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    rows = [line.split() for line in (tmp_path / "blender_twisted_bar.txt").read_text().splitlines()
            if line.split() and line.split()[0].isdigit()]
    ours, blended = np.array([[float(row[1]), float(row[2])] for row in rows]).T
    assert len(rows) >= 4 and np.all(np.abs(ours - 1.0) < 0.01) and blended.min() < 0.9


def test_a_bake_is_written_only_onto_what_it_was_solved_for(blender, tmp_path):
    """An undo or an edit of the keyframes, the path or the frame settings while a bake solves in the
    background, or the object in Edit Mode when it is done: the bake is refused with a message and the
    object is left as it is."""
    blender("stale_bake.py", "--out", tmp_path / "stale.json")
    result = json.loads((tmp_path / "stale.json").read_text())
    cases = result["cases"]
    assert cases["unchanged"] is None and result["baked_count"] == 6
    assert "is running in the panel" in cases["script during panel bake"]
    for case in ("frame count", "keyframe moved", "path shortened"):
        assert cases[case] is not None and "changed while the bake was solving" in cases[case], case
    assert cases["edit mode"] is not None and "Edit Mode" in cases["edit mode"]


def test_a_copy_of_a_key_is_the_same_keyframe_and_ends_a_path_at_rest(blender, tmp_path):
    blender("key_copies.py", "--out", tmp_path / "copies.json")
    result = json.loads((tmp_path / "copies.json").read_text())
    assert result["visits"] == result["list_order"] and result["visits"][-1] == "Rest"
    assert "'Rest' copies 'Basis'" in result["summary"] and "Basis = Rest" in result["labels"]
    assert result["unchanged"] and result["frame_count"] == 13
    # The same frames as the path named with the Basis again at its end, to float32.
    assert result["largest_difference"] is not None and result["largest_difference"] < 1e-5
    assert result["first_from_basis"] < 1e-5 and result["last_from_basis"] < 1e-5
    assert "'Rest' copies 'Basis', the first key" in result["closed_message"]
    assert "untick 'Rest', or untick Closed Path" in result["closed_message"]
    assert "'Rest' copies 'Basis'" in result["move_message"] and result["kept_while_a_copy"] and result["placed_again"]
