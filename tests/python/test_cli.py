"""`python3 -m shape_manifold`: keyframe files in, frames and a domain picture out; clear errors."""

import contextlib
import os
import pathlib
import shutil
import signal
import subprocess
import tempfile
import threading
import time

import numpy as np
import pytest

import procedural_meshes as pm
import shape_manifold as sm
from repository_paths import PYTHON_PACKAGE_DIR

SEGMENTS = 12


# A sanitized module (scripts/test_sanitizers.sh) needs its runtime and options in the child too.
SANITIZER_ENVIRONMENT = {name: os.environ[name] for name in ("LD_PRELOAD", "ASAN_OPTIONS", "UBSAN_OPTIONS")
                         if name in os.environ}


def run_cli(*arguments, cwd, newline=None):
    """The run's CompletedProcess, its output as text (newline="": with its carriage returns as written)."""
    result = subprocess.run(["/usr/bin/python3", "-m", "shape_manifold", *map(str, arguments)], cwd=cwd,
                            env={"PYTHONPATH": str(PYTHON_PACKAGE_DIR), "PATH": "/usr/bin:/bin", **SANITIZER_ENVIRONMENT},
                            capture_output=True, timeout=120)
    for stream in ("stdout", "stderr"):
        text = getattr(result, stream).decode()
        setattr(result, stream, text if newline == "" else text.replace("\r\n", "\n").replace("\r", "\n"))
    return result


@pytest.fixture
def keyframe_files(tmp_path):
    triangles = pm.bar_triangles(SEGMENTS, True)
    corners, sizes = triangles.ravel(), np.full(len(triangles), 3)
    paths = []
    for name, degrees in [("straight", 0), ("quarter", 90), ("half", 200), ("most", 300)]:
        path = tmp_path / f"{name}.obj"
        sm.write_obj(str(path), pm.twisted_bar(SEGMENTS, degrees), corners, sizes)
        paths.append(path)
    return paths


def test_frames_through_named_keyframes_and_a_picture(keyframe_files, tmp_path):
    out = tmp_path / "out"
    result = run_cli(*keyframe_files, "--through", "straight", "half", "most", "--frames-per-segment", "3",
                     "--mode", "fast", "-o", out, cwd=tmp_path)
    assert result.returncode == 0, result.stderr
    frames = sorted(out.glob("frame_*.obj"))
    assert len(frames) == 7  # 2 segments x 3 frames + the last point
    expected, _, _ = sm.read_mesh(str(keyframe_files[2]))
    got, _, _ = sm.read_mesh(str(frames[3]))
    assert sm.max_distance_after_alignment(got, expected) <= 1e-6 * sm.bounding_box_diagonal(expected)
    picture = (out / "domain.png").read_bytes()
    assert picture[:8] == b"\x89PNG\r\n\x1a\n" and len(picture) > 10_000
    assert "frames 7/7" in result.stderr


def test_a_mesh_cut_open_at_its_seams_is_said_and_its_copies_stay_together(tmp_path):
    triangles = pm.bar_triangles(SEGMENTS, True)
    keys = [pm.twisted_bar(SEGMENTS, degrees) for degrees in (0, 120, 250)]
    above = keys[0][triangles].mean(axis=1)[:, 2] > 5.0
    shared = np.intersect1d(triangles[above].ravel(), triangles[~above].ravel())
    copy_of = np.arange(len(keys[0]))
    copy_of[shared] = len(keys[0]) + np.arange(len(shared))
    cut = np.where(above[:, None], copy_of[triangles], triangles)
    paths = []
    for name, key in zip(("a", "b", "c"), keys):
        paths.append(tmp_path / f"{name}.obj")
        sm.write_obj(str(paths[-1]), np.concatenate([key, key[shared]]), cut.ravel(), np.full(len(cut), 3))
    result = run_cli(*paths, "--through", "a", "b", "c", "--frames", "5", "--mode", "fast", "-o", tmp_path / "out",
                     cwd=tmp_path)
    assert result.returncode == 0 and f"{len(shared)} vertices lie on others in every keyframe" in result.stderr, result.stderr
    frame = sm.read_mesh(str(tmp_path / "out" / "frame_0001.obj"))[0]
    np.testing.assert_array_equal(frame[len(keys[0]):], frame[shared])


def test_a_duplicated_face_is_said_and_the_frames_are_still_made(keyframe_files, tmp_path):
    doubled = []
    for path in keyframe_files:
        positions, corners, sizes = sm.read_mesh(str(path))
        doubled.append(tmp_path / "doubled" / path.name)
        doubled[-1].parent.mkdir(exist_ok=True)
        sm.write_obj(str(doubled[-1]), positions, np.concatenate([corners, corners[:3]]), np.append(sizes, 3))
    result = run_cli(*doubled, "--through", "straight", "half", "--frames", "3", "--mode", "fast", "-o",
                     tmp_path / "out", cwd=tmp_path)
    assert result.returncode == 0, result.stderr
    triangles = np.concatenate([corners, corners[:3]]).reshape(-1, 3)
    sides = np.sort(np.concatenate([triangles[:, [0, 1]], triangles[:, [1, 2]], triangles[:, [2, 0]]]), axis=1)
    _, faces_per_side = np.unique(sides, axis=0, return_counts=True)
    shared = int((faces_per_side >= 3).sum())   # counted here, apart from the core's topology
    assert shared > 0 and f"warning: the mesh has {shared} edge(s) of three or more faces (duplicated faces, fins)" in result.stderr
    clean = run_cli(*keyframe_files, "--through", "straight", "half", "--frames", "3", "--mode", "fast", "-o",
                    tmp_path / "clean", cwd=tmp_path)
    assert clean.returncode == 0 and "warning: the mesh" not in clean.stderr


def test_obj_frames_keep_the_first_keyframes_uv_layout_groups_and_materials(keyframe_files, tmp_path):
    textured = []
    for path in keyframe_files:
        positions, corners, sizes = sm.read_mesh(str(path))
        uvs = np.column_stack([np.arange(len(corners)) / len(corners), np.linspace(1.0, 0.0, len(corners))])
        lines = [f"v {x!r} {y!r} {z!r}" for x, y, z in positions.tolist()] + [f"vt {u!r} {v!r}" for u, v in uvs.tolist()]
        lines += ["g body", "usemtl skin"]
        triangles = corners.reshape(-1, 3) + 1
        lines += [f"f {a}/{3 * t + 1} {b}/{3 * t + 2} {c}/{3 * t + 3}" for t, (a, b, c) in enumerate(triangles.tolist())]
        textured.append(tmp_path / "textured" / path.name)
        textured[-1].parent.mkdir(exist_ok=True)
        textured[-1].write_text("\n".join(lines) + "\n")
    out = tmp_path / "out"
    result = run_cli(*textured, "--through", "straight", "half", "--frames-per-segment", "2", "--mode", "fast",
                     "-o", out, cwd=tmp_path)
    assert result.returncode == 0, result.stderr
    frames = sorted(out.glob("frame_*.obj"))
    for frame in frames:
        assert "\ng body\nusemtl skin\n" in frame.read_text()   # and the groups and materials
        frame_uvs, frame_corner_uvs = sm.mesh_files.texture_coordinates(frame, len(corners))
        np.testing.assert_array_equal(frame_uvs[frame_corner_uvs], uvs)   # each corner keeps its UV
    key, _, _ = sm.read_mesh(str(textured[2]))
    np.testing.assert_allclose(sm.read_mesh(str(frames[-1]))[0], key, atol=1e-9 * sm.bounding_box_diagonal(key))
    packed = run_cli(*textured, "--through", "straight", "half", "--frames-per-segment", "2", "--mode", "fast",
                     "--format", "npz", "-o", tmp_path / "packed", cwd=tmp_path)
    assert packed.returncode == 0 and f"wrote 3 frames to {tmp_path / 'packed' / 'frames.npz'}" in packed.stderr
    with np.load(tmp_path / "packed" / "frames.npz") as archive:
        np.testing.assert_array_equal(archive["uvs"][archive["corner_uvs"]], uvs)


def test_progress_into_a_log_is_a_line_per_chunk_of_frames(keyframe_files, tmp_path):
    result = run_cli(*keyframe_files, "--through", "straight", "most", "--frames", "40", "--mode", "fast",
                     "-o", tmp_path / "out", cwd=tmp_path, newline="")
    assert result.returncode == 0, result.stderr
    assert "\r" not in result.stderr   # stderr is a pipe here, as a farm's log is
    lines = result.stderr.split("\n")
    assert [line.split()[1] for line in lines if line.startswith("frames ")] == ["16/40", "32/40", "40/40"]


def test_npz_output_from_a_folder_and_points(keyframe_files, tmp_path):
    out = tmp_path / "npz"
    result = run_cli(keyframe_files[0].parent, "--path", "0,0", "0.3,0.2", "--frames", "5", "--format", "npz",
                     "--mode", "fast", "-o", out, cwd=tmp_path)
    assert result.returncode == 0, result.stderr
    with np.load(out / "frames.npz") as data:
        assert data["frames"].shape == (5, 4 * (SEGMENTS + 1), 3)
        assert np.isfinite(data["frames"]).all()


def test_default_mode_is_fast_and_said(keyframe_files, tmp_path):
    result = run_cli(*keyframe_files, "--path", "0,0", "0.1,0.1", "--frames", "2", "-o", tmp_path / "auto",
                     cwd=tmp_path)
    assert result.returncode == 0, result.stderr
    assert "(fast reconstruction)" in result.stderr  # automatic: fast mode, whose motion is even


@pytest.mark.parametrize("arguments, message", [
    (["--through", "straight", "nowhere"], "unknown keyframes: nowhere"),
    (["--path", "1;2"], "not a 2D point"),
    (["--through", "straight", "half", "--frames", "0"], "must be at least 1"),
    (["--through", "straight", "half", "--layout", "sequence"], "exactly once"),
])
def test_bad_arguments_say_what_is_wrong(keyframe_files, tmp_path, arguments, message):
    result = run_cli(*keyframe_files, *arguments, "-o", tmp_path / "x", cwd=tmp_path)
    assert result.returncode == 2
    assert message in result.stderr


def test_keyframes_of_another_mesh_are_refused(keyframe_files, tmp_path):
    other = tmp_path / "other.obj"
    sm.write_obj(str(other), np.eye(3), np.array([0, 1, 2]), np.array([3]))
    result = run_cli(*keyframe_files, other, "--through", "straight", "half", "-o", tmp_path / "x", cwd=tmp_path)
    assert result.returncode == 2
    assert "share one connectivity" in result.stderr


@pytest.mark.parametrize("spacing", ["parameter", "arc-length", "shape"])
def test_through_keyframes_gives_the_python_apis_frames(keyframe_files, tmp_path, spacing):
    out = tmp_path / spacing
    result = run_cli(*keyframe_files, "--through", "half", "straight", "most", "--closed", "--frames", "10",
                     "--spacing", spacing, "--format", "npz", "--mode", "fast", "-o", out, cwd=tmp_path)
    assert result.returncode == 0, result.stderr
    from shape_manifold import cli, sampling
    topology, keyframes, _, _ = sm.read_keyframes(keyframe_files)
    manifold = sm.ShapeManifold(topology, keyframes)
    # A closed sequence keeps an even speed through its keys by default.
    sequence = manifold.even_speed(sm.KeyframeSequence(len(keyframes), [2, 0, 3], closed=True))
    parameters = sampling.sequence_parameters(manifold, sequence, frames=10, spacing=getattr(sm.PathSpacing, cli.SPACINGS[spacing]))
    expected, _ = manifold.sample_sequence(sequence, parameters)
    with np.load(out / "frames.npz") as data:
        np.testing.assert_allclose(data["frames"], expected, rtol=0, atol=1e-12)


@pytest.mark.parametrize("flag, closed, evened", [("--even-speed", True, True), (None, True, True),
                                                 ("--no-even-speed", True, False), (None, False, False),
                                                 ("--even-speed", False, True)])
def test_even_speed_gives_the_python_apis_evened_frames_by_default_on_a_cycle(keyframe_files, tmp_path, flag, closed,
                                                                              evened):
    result = run_cli(*keyframe_files, "--through", "half", "straight", "most", *(["--closed"] if closed else []),
                     "--frames", "9", *([flag] if flag else []), "--format", "npz", "--mode", "fast",
                     "-o", tmp_path / "out", cwd=tmp_path)
    assert result.returncode == 0, result.stderr
    topology, keyframes, _, _ = sm.read_keyframes(keyframe_files)
    manifold = sm.ShapeManifold(topology, keyframes)
    sequence = sm.KeyframeSequence(len(keyframes), [2, 0, 3], closed=closed)
    parameters = sequence.sample_parameters(9)
    even, _ = manifold.sample_sequence(manifold.even_speed(sequence), parameters)
    plain, _ = manifold.sample_sequence(sequence, parameters)
    assert np.abs(even - plain).max() > 1e-3   # the keys turn: their velocities were lengthened
    with np.load(tmp_path / "out" / "frames.npz") as data:
        np.testing.assert_allclose(data["frames"], even if evened else plain, rtol=0, atol=1e-12)


def test_eased_ends_give_the_python_apis_eased_frames_and_are_said_to_do_nothing_on_a_closed_path(keyframe_files, tmp_path):
    common = [*keyframe_files, "--through", "half", "straight", "most", "--frames", "9", "--format", "npz",
              "--mode", "fast", "--ease-ends"]
    result = run_cli(*common, "-o", tmp_path / "open", cwd=tmp_path)
    assert result.returncode == 0, result.stderr
    from shape_manifold import sampling
    topology, keyframes, _, _ = sm.read_keyframes(keyframe_files)
    manifold = sm.ShapeManifold(topology, keyframes)
    sequence = sm.KeyframeSequence(len(keyframes), [2, 0, 3])
    parameters = sampling.sequence_parameters(manifold, sequence, frames=9, ease_ends=True)
    assert 0 < parameters[1] < sequence.sample_parameters(9)[1]
    expected, _ = manifold.sample_sequence(sequence, parameters)
    with np.load(tmp_path / "open" / "frames.npz") as data:
        np.testing.assert_allclose(data["frames"], expected, rtol=0, atol=1e-12)
    closed = run_cli(*common, "--closed", "-o", tmp_path / "closed", cwd=tmp_path)
    assert closed.returncode == 0 and "--ease-ends has no effect with --closed" in closed.stderr, closed.stderr
    cycle = manifold.even_speed(sm.KeyframeSequence(len(keyframes), [2, 0, 3], closed=True))   # a cycle's default
    plain, _ = manifold.sample_sequence(cycle, sampling.sequence_parameters(manifold, cycle, frames=9))
    with np.load(tmp_path / "closed" / "frames.npz") as data:
        np.testing.assert_allclose(data["frames"], plain, rtol=0, atol=1e-12)


def test_a_path_leaving_the_domain_is_reported(keyframe_files, tmp_path):
    result = run_cli(*keyframe_files, "--path", "0,0", "50,50", "--frames", "4", "--mode", "fast",
                     "-o", tmp_path / "out", cwd=tmp_path)
    assert result.returncode == 0, result.stderr
    assert "path samples lie outside the domain" in result.stderr


def test_frames_never_replace_keyframes(tmp_path):
    triangles = pm.bar_triangles(SEGMENTS, True)
    corners, sizes = triangles.ravel(), np.full(len(triangles), 3)
    keys = []
    for index, degrees in enumerate([0, 90, 200, 300]):
        path = tmp_path / f"frame_{index:04d}.obj"   # named like the frames a run writes
        sm.write_obj(str(path), pm.twisted_bar(SEGMENTS, degrees), corners, sizes)
        keys.append(path)
    before = [path.read_bytes() for path in keys]
    result = run_cli(tmp_path, "--through", "frame_0000", "frame_0002", "--frames", "3", "--mode", "fast",
                     "-o", tmp_path, cwd=tmp_path)
    assert result.returncode == 2 and "holds keyframe files" in result.stderr
    assert [path.read_bytes() for path in keys] == before
    picture = run_cli(tmp_path, "--through", "frame_0000", "frame_0002", "--frames", "3", "--mode", "fast",
                      "-o", tmp_path / "out", "--png", keys[1], cwd=tmp_path)
    assert picture.returncode == 2 and "is a keyframe file" in picture.stderr
    assert [path.read_bytes() for path in keys] == before and not (tmp_path / "out").exists()


def test_frames_of_an_earlier_run_are_replaced_only_with_force(keyframe_files, tmp_path):
    out = tmp_path / "out"
    common = [*keyframe_files, "--through", "straight", "half", "--mode", "fast", "-o", out]
    assert run_cli(*common, "--frames", "7", cwd=tmp_path).returncode == 0
    refused = run_cli(*common, "--frames", "3", cwd=tmp_path)
    assert refused.returncode == 2 and "--force" in refused.stderr and len(list(out.glob("frame_*.obj"))) == 7
    assert run_cli(*common, "--frames", "3", "--force", cwd=tmp_path).returncode == 0
    assert sorted(p.name for p in out.glob("frame_*.obj")) == ["frame_0000.obj", "frame_0001.obj", "frame_0002.obj"]


@pytest.mark.parametrize("place, message", [("frame_0001.obj", "one of the frame files"), ("frames", "is a folder"),
                                            ("missing/domain.png", "there is no folder")])
def test_a_picture_where_it_cannot_go_is_refused_before_solving(keyframe_files, tmp_path, place, message):
    out = tmp_path / "out"
    (tmp_path / "frames").mkdir()
    picture = out / place if place.startswith("frame_") else tmp_path / place
    result = run_cli(*keyframe_files, "--through", "straight", "half", "--frames", "3", "--mode", "fast",
                     "-o", out, "--png", picture, cwd=tmp_path)
    assert result.returncode == 2 and message in result.stderr and "frames 3/3" not in result.stderr
    assert not out.exists()


def test_an_output_that_is_a_file_is_refused_before_solving(keyframe_files, tmp_path):
    out = tmp_path / "taken"
    out.write_text("someone's file")
    result = run_cli(*keyframe_files, "--through", "straight", "half", "--frames", "3", "-o", out, cwd=tmp_path)
    assert result.returncode == 2 and "is a file, not a folder" in result.stderr and "frames 3/3" not in result.stderr
    assert out.read_text() == "someone's file"


@pytest.mark.skipif(not pathlib.Path("/dev/full").exists(), reason="no /dev/full on this system")
def test_a_failed_run_with_force_keeps_the_earlier_frames(keyframe_files, tmp_path):
    out = tmp_path / "out"
    common = [*keyframe_files, "--through", "straight", "half", "--mode", "fast", "-o", out]
    assert run_cli(*common, "--frames", "4", cwd=tmp_path).returncode == 0
    before = {path.name: path.read_bytes() for path in out.iterdir()}
    failed = run_cli(*common, "--frames", "6", "--force", "--png", "/dev/full", cwd=tmp_path)
    assert failed.returncode == 2 and "nothing was written" in failed.stderr
    assert {path.name: path.read_bytes() for path in out.iterdir()} == before   # no new frame, no temporary file


def test_frames_per_segment_beyond_the_frame_limit_are_refused_before_reading(keyframe_files, tmp_path):
    result = run_cli(*keyframe_files, "--through", "straight", "quarter", "half", "--frames-per-segment", "600000",
                     "-o", tmp_path / "out", cwd=tmp_path)
    assert result.returncode == 2 and "1,200,001 frames" in result.stderr and "building" not in result.stderr


@pytest.mark.parametrize("points", [["--path", "-0.05,0.03", "0.05,-0.02"], ["--path=-0.05,0.03", "--path=-0.02,0.01"]])
def test_negative_domain_coordinates_are_points(keyframe_files, tmp_path, points):
    result = run_cli(*keyframe_files, *points, "--frames", "2", "--mode", "fast", "-o", tmp_path / "out", cwd=tmp_path)
    assert result.returncode == 0, result.stderr


@pytest.mark.parametrize("arguments, message", [
    (["--through", "straight", "half", "--frames", "99999999999999999999"], "at most 1,000,000"),
    (["--through", "straight", "half", "--frames", "many"], "not a whole number"),
    (["--through", "straight", "--bogus"], "unrecognized arguments"),
])
def test_usage_errors_are_one_line(keyframe_files, tmp_path, arguments, message):
    result = run_cli(*keyframe_files, *arguments, "-o", tmp_path / "x", cwd=tmp_path)
    assert result.returncode == 2
    assert result.stderr.strip().splitlines() == [result.stderr.strip()] and result.stderr.startswith("shape_manifold: error:")
    assert message in result.stderr


@pytest.mark.skipif(not pathlib.Path("/dev/full").exists(), reason="no /dev/full on this system")
def test_a_picture_that_cannot_be_written_is_an_error(keyframe_files, tmp_path):
    result = run_cli(*keyframe_files, "--through", "straight", "half", "--frames-per-segment", "2", "--mode", "fast",
                     "-o", tmp_path / "out", "--png", "/dev/full", cwd=tmp_path)
    assert result.returncode == 2
    assert "could not write the domain picture /dev/full" in result.stderr and "No space left" in result.stderr
    assert result.stderr.count("could not write") == 1, result.stderr
    assert not (tmp_path / "out").exists()


def test_keyframes_of_one_shape_are_named_by_their_files(keyframe_files, tmp_path):
    positions, corners, sizes = sm.read_mesh(str(keyframe_files[1]))
    sm.write_obj(str(tmp_path / "quarter_moved.obj"), positions + [3.0, 0.0, 0.0], corners, sizes)
    result = run_cli(*keyframe_files, tmp_path / "quarter_moved.obj", "--through", "straight", "half",
                     "--frames", "3", "-o", tmp_path / "out", cwd=tmp_path)
    assert result.returncode == 2 and "keyframes 'quarter' and 'quarter_moved'" in result.stderr, result.stderr


def test_keys_between_frames_and_options_of_no_effect_are_warned_of(keyframe_files, tmp_path):
    common = [*keyframe_files, "--mode", "fast", "--through", "straight", "quarter", "half", "most"]
    between = run_cli(*common, "--frames", "3", "-o", tmp_path / "between", cwd=tmp_path)
    assert between.returncode == 0 and "warning: quarter, half fall between frames: use --frames 4" in between.stderr, between.stderr
    every = run_cli(*common, "--frames", "4", "-o", tmp_path / "every", cwd=tmp_path)
    assert every.returncode == 0 and "between frames" not in every.stderr
    ignored = run_cli(*common, "--frames-per-segment", "2", "--spacing", "arc-length", "--steps", "3",
                      "-o", tmp_path / "ignored", cwd=tmp_path)
    assert ignored.returncode == 0
    assert "--spacing arc-length has no effect" in ignored.stderr and "--steps has no effect" in ignored.stderr


def test_a_picture_through_a_link_is_written_where_the_link_points(keyframe_files, tmp_path):
    target = tmp_path / "pictures" / "real.png"
    target.parent.mkdir()
    target.write_bytes(b"")
    link = tmp_path / "link.png"
    link.symlink_to(target)
    result = run_cli(*keyframe_files, "--through", "straight", "half", "--frames", "3", "--mode", "fast",
                     "-o", tmp_path / "out", "--png", link, "--force", cwd=tmp_path)
    assert result.returncode == 0, result.stderr
    assert link.is_symlink() and target.read_bytes().startswith(b"\x89PNG")


@pytest.mark.parametrize("named", [False, True], ids=["domain.png in OUT", "--png elsewhere"])
def test_an_existing_picture_is_replaced_only_with_force(keyframe_files, tmp_path, named):
    out = tmp_path / "out"
    picture = tmp_path / "mine.png" if named else out / "domain.png"
    picture.parent.mkdir(exist_ok=True)
    picture.write_bytes(b"the user's own picture")
    common = [*keyframe_files, "--through", "straight", "half", "--frames", "3", "--mode", "fast", "-o", out,
              *(["--png", picture] if named else [])]
    refused = run_cli(*common, cwd=tmp_path)
    assert refused.returncode == 2 and f"{picture} exists" in refused.stderr and "--force" in refused.stderr
    assert picture.read_bytes() == b"the user's own picture" and not list(out.glob("frame_*"))
    assert run_cli(*common, "--force", cwd=tmp_path).returncode == 0
    assert picture.read_bytes().startswith(b"\x89PNG")


def test_force_keeps_a_picture_written_over_an_earlier_frame(keyframe_files, tmp_path):
    out = tmp_path / "out"
    common = [*keyframe_files, "--through", "straight", "half", "--mode", "fast", "-o", out]
    assert run_cli(*common, "--frames", "6", cwd=tmp_path).returncode == 0
    assert run_cli(*common, "--frames", "3", "--force", "--png", out / "frame_0004.obj", cwd=tmp_path).returncode == 0
    assert (out / "frame_0004.obj").read_bytes().startswith(b"\x89PNG") and not (out / "frame_0005.obj").exists()


def start_cli(*arguments, cwd):
    return subprocess.Popen(["/usr/bin/python3", "-m", "shape_manifold", *map(str, arguments)], cwd=cwd,
                            env={"PYTHONPATH": str(PYTHON_PACKAGE_DIR), "PATH": "/usr/bin:/bin", **SANITIZER_ENVIRONMENT},
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)


def wait_for_frames_being_written(process, out):
    """Waits until a run's first staged frame file is in `out` (the run is solving and writing)."""
    deadline = time.monotonic() + 120
    while not (out.is_dir() and any(".partial." in path.name for path in out.iterdir())):
        assert process.poll() is None, process.communicate()
        assert time.monotonic() < deadline
        time.sleep(0.02)


@pytest.fixture
def held_run(keyframe_files, tmp_path):
    """A run writing 5 frames into tmp_path / "out", held before its last step: its picture goes to a named
    pipe, whose opening waits for a reader. Yields (process, out, pipe); read the pipe to let it finish."""
    out, pipe = tmp_path / "out", tmp_path / "picture.pipe"
    os.mkfifo(pipe)
    process = start_cli(*keyframe_files, "--through", "straight", "half", "most", "--frames", "5", "--mode", "fast",
                        "-o", out, "--png", pipe, cwd=tmp_path)
    try:
        wait_for_frames_being_written(process, out)   # frames staged, the folder locked, the pipe next
        yield process, out, pipe
    finally:
        if process.poll() is None:
            process.kill()
        process.communicate()


@pytest.mark.parametrize("stop, status", [(signal.SIGINT, 130), (signal.SIGTERM, 143)])
def test_a_run_stopped_by_ctrl_c_or_sigterm_leaves_nothing(held_run, stop, status):
    process, out, _ = held_run
    process.send_signal(stop)
    _, stderr = process.communicate(timeout=120)
    assert process.returncode == status and "nothing was written" in stderr, stderr[-2000:]
    assert not out.exists()   # the folder it had created, with every staged file, is gone


def stop_turned_into_a_runtime_error(*_arguments, **_keywords):
    """SIGTERM while a class is created, as during an import: Python raises a RuntimeError in its place."""
    class Descriptor:
        def __set_name__(self, owner, name):
            signal.raise_signal(signal.SIGTERM)

    type("Owner", (), {"attribute": Descriptor()})


def stop_swallowed(*_arguments, **_keywords):
    with contextlib.suppress(BaseException):
        signal.raise_signal(signal.SIGTERM)


@pytest.mark.parametrize("solve_and_write", [stop_turned_into_a_runtime_error, stop_swallowed])
def test_a_stop_that_code_on_its_way_turns_into_an_error_or_swallows_still_stops_the_run(
        keyframe_files, tmp_path, monkeypatch, capsys, solve_and_write):
    from shape_manifold import cli

    monkeypatch.setattr(cli, "solve_and_write", solve_and_write)
    status = cli.main([*map(str, keyframe_files), "--through", "straight", "half", "--frames", "3", "--mode", "fast",
                       "-o", str(tmp_path / "out")])
    assert status == 143 and "terminated: nothing was written" in capsys.readouterr().err
    assert not (tmp_path / "out").exists()


# Run as `python3 -m stopped_inside_c`: a run whose frames are stopped by Ctrl+C raised inside Python source that
# C code runs (PyRun_String, as compiled extension modules do), after which CPython 3.11 ends a `-m` run by
# SIGINT whatever status it exits with.
STOPPED_INSIDE_C = """
import ctypes, runpy, signal
from shape_manifold import cli

def solve_and_write(*_arguments, **_keywords):
    run = ctypes.pythonapi.PyRun_String
    run.restype, run.argtypes = ctypes.py_object, [ctypes.c_char_p, ctypes.c_int, ctypes.py_object, ctypes.py_object]
    run(b"import signal; signal.raise_signal(signal.SIGINT)", 257, {}, {})

cli.solve_and_write = solve_and_write
runpy.run_module("shape_manifold", run_name="__main__")
"""


def test_a_stop_raised_inside_c_code_running_python_still_exits_with_its_status(keyframe_files, tmp_path):
    (tmp_path / "stopped_inside_c.py").write_text(STOPPED_INSIDE_C)
    result = subprocess.run(["/usr/bin/python3", "-m", "stopped_inside_c", *map(str, keyframe_files), "--through",
                             "straight", "half", "--frames", "3", "--mode", "fast", "-o", str(tmp_path / "out")],
                            cwd=tmp_path, env={"PYTHONPATH": f"{tmp_path}:{PYTHON_PACKAGE_DIR}", "PATH": "/usr/bin:/bin",
                                               **SANITIZER_ENVIRONMENT}, capture_output=True, text=True, timeout=120)
    assert result.returncode == 130 and "interrupted: nothing was written" in result.stderr, result.stderr[-2000:]
    assert not (tmp_path / "out").exists()


def test_a_stop_while_frames_are_solved_cancels_them_and_is_raised_once_they_have_stopped():
    from shape_manifold import cli
    cancellation, stopped_solving = sm.Cancellation(), []

    def solving():   # frames being solved: until cancelled, as the core solves them
        while not cancellation.requested:
            time.sleep(0.01)
        stopped_solving.append(True)
        raise sm.Cancelled()

    threading.Timer(0.2, os.kill, (os.getpid(), signal.SIGTERM)).start()
    with cli.StopSignals() as stops, pytest.raises(cli.Terminated):
        stops.wait_for(solving, cancellation)
    assert stopped_solving == [True]


def test_frames_that_would_not_fit_on_the_disk_or_in_memory_are_refused_before_building(tmp_path):
    from shape_manifold import cli
    mesh = pm.cloth(100, 100)   # 10,201 vertices
    key = tmp_path / "flat.obj"
    sm.write_obj(str(key), mesh.positions, mesh.corner_vertices, mesh.polygon_sizes)
    bent = tmp_path / "bent.obj"
    sm.write_obj(str(bent), pm.bend(mesh.positions, 0.5), mesh.corner_vertices, mesh.polygon_sizes)
    args = cli.parse_arguments([str(key), "--through", "flat", "bent", "--frames", "1000", "-o", str(tmp_path / "o")])
    source = cli.frame_source(key, mesh.corner_vertices, mesh.polygon_sizes, args)
    disk, memory = cli.room_needed(args, source, len(mesh.positions), len(mesh.corner_vertices), 1000)
    frame = tmp_path / "frame.obj"
    source.obj.write(frame, pm.bend(mesh.positions, 0.5))
    assert 1000 * frame.stat().st_size <= disk < 1500 * frame.stat().st_size and memory == 0   # frames as written
    with pytest.raises(ValueError, match=r"need about [0-9.]+ GB on the disk of .* and [0-9.]+ GB are free"):
        cli.check_room(args, (disk, memory), (disk // 2, None))
    cli.check_room(args, (disk, memory), (disk, None))
    # A million frames of 10,201 vertices held in memory (--format npz): hundreds of gigabytes, refused at once.
    result = run_cli(key, bent, "--through", "flat", "bent", "--frames", "1000000", "--format", "npz",
                     "-o", tmp_path / "out", cwd=tmp_path)
    assert result.returncode == 2 and "holds every frame in memory, about 489.6 GB" in result.stderr, result.stderr
    assert "building" not in result.stderr and not (tmp_path / "out").exists()


def test_a_second_stop_does_not_break_off_the_clean_up_of_the_first():
    from shape_manifold import cli
    cleaned = []
    with cli.StopSignals() as stops:
        try:
            os.kill(os.getpid(), signal.SIGINT)
            time.sleep(1.0)   # the handler runs here at the latest
        except KeyboardInterrupt:
            os.kill(os.getpid(), signal.SIGTERM)   # while the clean-up runs
            time.sleep(0.1)
            cleaned.append(True)
    assert cleaned == [True] and isinstance(stops.received, KeyboardInterrupt)


def test_a_stop_while_the_frames_are_moved_into_place_lets_the_move_finish():
    from shape_manifold import cli
    moved = []
    with cli.StopSignals() as stops:
        with stops.deferred():
            os.kill(os.getpid(), signal.SIGTERM)
            time.sleep(0.2)   # the handler has run: the block goes on
            moved.append(True)
        with pytest.raises(cli.Terminated):
            stops.raise_if_received()
    assert moved == [True] and isinstance(stops.received, cli.Terminated)


def test_a_second_run_into_a_folder_being_written_is_refused(keyframe_files, tmp_path, held_run):
    first, out, pipe = held_run
    second = run_cli(*keyframe_files, "--through", "most", "straight", "--frames", "3", "--mode", "fast", "-o", out,
                     cwd=tmp_path)
    assert second.returncode == 2 and f"another run is writing to {out}" in second.stderr
    assert "frames 1/3" not in second.stderr
    with open(pipe, "rb") as picture:
        assert picture.read().startswith(b"\x89PNG")   # the first run goes on
    first.communicate(timeout=120)
    assert first.returncode == 0
    assert len(list(out.glob("frame_*.obj"))) == 5 and not [path for path in out.iterdir() if path.name.startswith(".")]


def test_a_folder_where_no_file_can_be_made_is_refused_before_solving(keyframe_files, tmp_path, monkeypatch, capsys):
    from shape_manifold import cli

    def refused(*_arguments, **_keywords):
        raise PermissionError(13, "Permission denied")

    def unexpected(*_arguments, **_keywords):
        raise AssertionError("solved frames for a folder it cannot write")

    monkeypatch.setattr(cli.tempfile, "TemporaryFile", refused)
    monkeypatch.setattr(cli, "solve_and_write", unexpected)
    status = cli.main([*map(str, keyframe_files), "--through", "straight", "half", "--frames", "3", "--mode", "fast",
                       "-o", str(tmp_path / "out")])
    assert status == 2 and "cannot write in" in capsys.readouterr().err
    assert not (tmp_path / "out").exists()


def test_a_closed_path_ending_on_its_first_key_is_refused_before_building(keyframe_files, tmp_path):
    result = run_cli(*keyframe_files, "--through", "straight", "half", "straight", "--closed", "--frames", "4",
                     "-o", tmp_path / "out", cwd=tmp_path)
    assert result.returncode == 2 and "'straight'" in result.stderr and "building" not in result.stderr


def test_a_key_twice_in_a_row_holds_it_for_a_segment(keyframe_files, tmp_path):
    out = tmp_path / "out"
    result = run_cli(*keyframe_files, "--through", "straight", "half", "half", "most", "--frames-per-segment", "4",
                     "--mode", "fast", "-o", out, cwd=tmp_path)
    assert result.returncode == 0, result.stderr
    half = sm.read_mesh(str(keyframe_files[2]))[0]
    held = [sm.read_mesh(str(out / f"frame_{index:04d}.obj"))[0] for index in range(4, 9)]
    assert max(np.abs(frame - half).max() for frame in held) <= 1e-6 * sm.bounding_box_diagonal(half)


def test_keys_at_their_frames_make_a_frame_at_every_whole_frame(keyframe_files, tmp_path):
    out = tmp_path / "out"
    result = run_cli(*keyframe_files, "--through", "straight", "half", "most", "--key-frames", "1", "3", "9",
                     "--mode", "fast", "-o", out, cwd=tmp_path)
    assert result.returncode == 0, result.stderr
    frames = [sm.read_mesh(str(out / f"frame_{index:04d}.obj"))[0] for index in range(9)]
    assert not (out / "frame_0009.obj").exists()
    for index, key in [(0, 0), (2, 2), (8, 3)]:   # frames 1, 3 and 9
        expected = sm.read_mesh(str(keyframe_files[key]))[0]
        assert np.abs(frames[index] - expected).max() <= 1e-6 * sm.bounding_box_diagonal(expected)
    topology, keys, _, _ = sm.read_keyframes(keyframe_files)
    manifold = sm.ShapeManifold(topology, keys, sm.ShapeManifoldOptions(
        reconstruction=sm.ReconstructionOptions(mode=sm.ReconstructionMode.Fast)))
    sequence = sm.KeyframeSequence(4, [0, 2, 3], False, [1, 3, 9])
    expected, _ = manifold.sample_sequence(sequence, sequence.parameters_at_times(np.arange(1.0, 10.0)))
    np.testing.assert_allclose(np.stack(frames), expected, atol=1e-12 * sm.bounding_box_diagonal(keys[0]))


@pytest.mark.parametrize("back_at, hitches", [("7.5", True), ("8", False)])
def test_a_cycle_back_at_its_first_key_between_frames_is_said_to_hitch_at_the_seam(keyframe_files, tmp_path, back_at,
                                                                                  hitches):
    result = run_cli(*keyframe_files, "--through", "straight", "half", "most", "--closed", "--key-frames", "1", "3",
                     "5", back_at, "--mode", "fast", "--format", "npz", "-o", tmp_path / "out", cwd=tmp_path)
    assert result.returncode == 0, result.stderr
    said = "back at its first key at frame 7.5, between frames" in result.stderr
    assert said == hitches, result.stderr


def test_key_frames_may_be_negative_in_any_notation():
    from shape_manifold import cli
    args = cli.parse_arguments(["a.obj", "--through", "a", "b", "c", "--key-frames", "-1e1", "-5", "-.5", "-o", "out"])
    assert args.key_frames == [-10.0, -5.0, -0.5]


@pytest.mark.parametrize("route, message", [
    (["--through", "straight", "half", "--key-frames", "1", "2", "3"], "--key-frames needs one time per key"),
    (["--through", "straight", "half", "--key-frames", "5", "2"], "--key-frames must be finite and increasing, got 5, 2"),
    (["--through", "straight", "half", "--closed", "--key-frames", "1", "4"], "the time the closed sequence is back"),
    (["--path", "0,0", "1,1", "--key-frames", "1", "4"], "a --path has no keys to time"),
    (["--through", "straight", "half", "--key-frames", "1", "4", "--frames", "5"], "not allowed with argument"),
])
def test_key_frames_that_do_not_fit_the_keys_are_refused_before_building(keyframe_files, tmp_path, route, message):
    result = run_cli(*keyframe_files, *route, "-o", tmp_path / "out", cwd=tmp_path)
    assert result.returncode == 2 and message in result.stderr and "building" not in result.stderr, result.stderr


def run_cli_as_nobody(*arguments, cwd):
    return subprocess.run(["runuser", "-u", "nobody", "--", "env", f"PYTHONPATH={PYTHON_PACKAGE_DIR}", "PATH=/usr/bin:/bin",
                           *[f"{name}={value}" for name, value in SANITIZER_ENVIRONMENT.items()],
                           "/usr/bin/python3", "-m", "shape_manifold", *map(str, arguments)],
                          cwd=cwd, capture_output=True, text=True, timeout=120)


@pytest.fixture
def shared_folder(keyframe_files):
    """A folder other users can read, with the keyframes, a read-only folder and one anyone may write in."""
    folder = pathlib.Path(tempfile.mkdtemp(prefix="shape_manifold_cli_"))
    try:
        folder.chmod(0o755)
        for path in keyframe_files:
            shutil.copy(path, folder / path.name)
        (folder / "read_only").mkdir(mode=0o555)
        (folder / "public").mkdir()
        (folder / "public").chmod(0o1777)
        yield folder
    finally:
        shutil.rmtree(folder)


@pytest.mark.skipif(os.geteuid() != 0 or shutil.which("runuser") is None, reason="needs root to run as another user")
def test_where_a_user_may_not_write_is_refused_and_a_device_is_still_written(keyframe_files, shared_folder):
    if run_cli_as_nobody("--help", cwd=shared_folder).returncode != 0:
        pytest.skip("the package is not readable by other users here")
    keys = [shared_folder / path.name for path in keyframe_files]
    route = ["--through", "straight", "half", "--frames", "3", "--mode", "fast"]
    refused = run_cli_as_nobody(*keys, *route, "-o", shared_folder / "read_only", cwd=shared_folder)
    assert refused.returncode == 2 and "cannot write in" in refused.stderr and "frames 1/3" not in refused.stderr
    written = run_cli_as_nobody(*keys, *route, "-o", shared_folder / "public" / "out", "--png", "/dev/null",
                                cwd=shared_folder)
    assert written.returncode == 0, written.stderr
    assert len(list((shared_folder / "public" / "out").glob("frame_*.obj"))) == 3


def test_temporaries_of_a_killed_run_are_removed_by_the_next(keyframe_files, tmp_path):
    out = tmp_path / "out"
    killed = subprocess.Popen(["sleep", "0"])
    killed.wait()   # a process id that no longer runs
    out.mkdir()
    leftover, running = out / f".frame_0003.{killed.pid}.partial.obj", out / f".frame_0003.{os.getpid()}.partial.obj"
    leftover.write_text("half a frame")
    running.write_text("a frame being written")
    result = run_cli(*keyframe_files, "--through", "straight", "half", "--frames", "3", "--mode", "fast", "-o", out,
                     cwd=tmp_path)
    assert result.returncode == 0, result.stderr
    assert not leftover.exists() and running.read_text() == "a frame being written"
