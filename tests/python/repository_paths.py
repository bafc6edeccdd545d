"""Where the tests find the package and the shared datasets (relative to this checkout), and what the datasets hold."""

import os
import pathlib

REPOSITORY = pathlib.Path(__file__).resolve().parents[2]
# The folder holding the shape_manifold package: the checkout's, or another build's copy of it
# (scripts/test_sanitizers.sh runs the tests against its sanitized module this way).
PYTHON_PACKAGE_DIR = pathlib.Path(os.environ.get("SHAPE_MANIFOLD_PYTHON_DIR", REPOSITORY / "python")).resolve()
# Real keyframe sets, shared next to the repository and never copied into it (SHAPE_MANIFOLD_DATASETS
# names another folder; the C++ tests take the CMake cache variable of the same name).
DATASETS_DIR = pathlib.Path(os.environ.get("SHAPE_MANIFOLD_DATASETS") or REPOSITORY.parent / "shared" / "datasets")
# Folder and number of poses of each real keyframe set (see ../shared/datasets/README.md).
DATASET_POSE_COUNTS = {"lion-poses": 10, "cat-poses": 10, "horse-poses": 11, "face-poses": 10, "wolf": 3}
