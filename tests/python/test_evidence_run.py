"""The evidence runner end to end on the procedural cases only (no datasets, no timing), small frame counts."""

import json
import shutil

import pytest

from shape_manifold import evidence, evidence_methods


@pytest.fixture(scope="module")
def report(tmp_path_factory):
    if shutil.which("blender") is None:
        pytest.skip("blender is not installed: the baselines run inside Blender")
    out = tmp_path_factory.mktemp("evidence")
    no_datasets = tmp_path_factory.mktemp("no_datasets")
    assert evidence.main(["--out", str(out), "--datasets", str(no_datasets), "--frames-per-segment", "2",
                          "--capture-step", "2", "--no-timing", "--strip", "bar_twist"]) == 0
    return out, json.loads((out / "evidence.json").read_text())


def test_every_case_has_every_method_measured(report):
    _, data = report
    assert set(data["cases"]) == {"column", "twisted_bar", "column_swing", "bar_twist"}
    for name, case in data["cases"].items():
        assert set(case["methods"]) == set(evidence_methods.METHODS), name
        for method, result in case["methods"].items():
            assert "error" not in result, (name, method, result.get("error"))
            assert len(result["per_frame"]["length_deviation_max"]) == case["frames"]


def test_ours_hits_the_keyframes(report):
    _, data = report
    for name, case in data["cases"].items():
        assert case["methods"]["ours_exact"]["summary"]["keyframe_error"] <= 1e-6, name
        assert case["methods"]["piecewise_linear"]["summary"]["keyframe_error"] <= 1e-6, name


def test_captured_cases_are_scored_against_their_truth(report):
    _, data = report
    for name in ("column_swing", "bar_twist"):
        summary = data["cases"][name]["methods"]["ours_exact"]["summary"]
        assert summary["truth_distance_max"] >= summary["truth_distance_mean"] >= 0.0


def test_pictures_and_summary_are_written(report):
    out, data = report
    for name in data["cases"]:
        assert (out / f"curves_{name}.png").stat().st_size > 0
    assert (out / "strip_bar_twist.png").stat().st_size > 0
    assert "| bar_twist | ours_exact |" in (out / "summary.md").read_text()
