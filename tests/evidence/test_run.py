"""run.py: the evidence run end to end on three procedural cases (an example and a captured motion, both
turning by more than 180 degrees, and a closed captured cycle), no datasets, no timing, two frames a step:
seconds."""

import json
import shutil

import pytest

from evidence import methods, run


@pytest.fixture(scope="module")
def report(tmp_path_factory):
    if shutil.which("blender") is None:
        pytest.skip("blender is not installed: the baselines run inside Blender")
    out = tmp_path_factory.mktemp("evidence")
    no_datasets = tmp_path_factory.mktemp("no_datasets")
    assert run.main(["--out", str(out), "--datasets", str(no_datasets), "--frames-per-segment", "2",
                          "--capture-step", "2", "--no-timing", "--cases", "twisted_bar", "bar_twist", "column_loop",
                          "--strip", "twisted_bar"]) == 0
    return out, json.loads((out / "evidence.json").read_text())


def test_every_case_has_every_method_measured(report):
    _, data = report
    assert set(data["cases"]) == {"twisted_bar", "bar_twist", "column_loop"}
    for name, case in data["cases"].items():
        assert set(case["methods"]) == set(methods.METHODS), name
        for method, result in case["methods"].items():
            assert "error" not in result, (name, method, result.get("error"))
            assert len(result["per_frame"]["length_deviation_max"]) == case["frames"]


def test_captured_cases_measure_their_true_frames_alike(report):
    # The keys are frames of the truth, so measured as a method it hits them and is at distance 0.
    out, data = report
    captured = [name for name, case in data["cases"].items() if "truth" in case]
    assert set(captured) == {"bar_twist", "column_loop"}
    for name in captured:
        truth = data["cases"][name]["truth"]
        assert truth["summary"]["keyframe_error"] == 0.0, name
        assert truth["summary"]["truth_distance_rms"] == 0.0, name
        assert len(truth["per_frame"]["smoothness_max"]) == data["cases"][name]["frames"], name
    assert (out / "summary.md").read_text().count(f"| {run.TRUTH_ROW} |") == len(captured)


def test_ours_hits_the_keyframes(report):
    _, data = report
    for name, case in data["cases"].items():
        for method in ("ours_sequence", "ours_exact", "piecewise_linear"):
            assert case["methods"][method]["summary"]["keyframe_error"] <= 1e-6, (name, method)


def test_a_closed_case_loops(report):
    _, data = report
    case = data["cases"]["column_loop"]
    assert case["closed"] and case["frames"] == 4 * 2 and case["key_frames"] == [0, 2, 4, 6]
    for method, result in case["methods"].items():
        assert None not in result["per_frame"]["smoothness_max"], method    # the seam's frames have neighbours
        assert result["summary"]["keyframe_jump_max"] >= result["per_frame"]["smoothness_max"][0], method
    linear = case["methods"]["piecewise_linear"]["per_frame"]["length_deviation_max"]
    assert max(linear) <= 0.05                    # the last step blends the last key into the first, not away


def test_captured_cases_are_scored_against_their_truth(report):
    _, data = report
    case = data["cases"]["bar_twist"]
    distance = case["methods"]["ours_exact"]["per_frame"]["truth_distance_max"]
    assert len(distance) == case["frames"]
    assert max(distance[k] for k in case["key_frames"]) <= 1e-6      # the keyframes are true frames
    assert max(distance) > 1e-6                                      # the in-betweens are measured
    assert "truth_distance_max" not in data["cases"]["twisted_bar"]["methods"]["ours_exact"]["per_frame"]


def test_targets_cover_the_sets_and_the_large_turns(report):
    _, data = report
    assert {row["case"] for row in data["targets"]} == {"twisted_bar", "bar_twist"}   # no datasets, no gallop here
    assert all(isinstance(row["met"], bool) for row in data["targets"])
    assert {row["target"] for row in data["targets"]} == {"> 180 deg: max length deviation (ours_sequence)",
                                                          "> 180 deg: Blender linear volume loss (collapse)"}


def test_captured_cases_have_an_rms_distance_to_their_truth(report):
    _, data = report
    for name in ("bar_twist", "column_loop"):
        for method, result in data["cases"][name]["methods"].items():
            summary = result["summary"]
            assert summary["truth_distance_mean"] <= summary["truth_distance_rms"] <= summary["truth_distance_max"], \
                (name, method)


def test_pictures_and_summary_are_written(report):
    out, data = report
    for name in data["cases"]:
        assert (out / f"curves_{name}.png").stat().st_size > 0
    assert (out / "strip_twisted_bar.png").stat().st_size > 0
    assert not (out / "strip_bar_twist.png").exists()            # only the strips asked for
    assert "| bar_twist | ours_exact |" in (out / "summary.md").read_text()


def test_an_unknown_case_is_an_error_naming_it(tmp_path, capsys):
    assert run.main(["--out", str(tmp_path), "--datasets", str(tmp_path), "--cases", "no_such_case"]) == 2
    assert "no_such_case" in capsys.readouterr().err
