"""Where the tests find the package and the shared datasets (relative to this checkout), and what the datasets hold."""

import os
import pathlib

REPOSITORY = pathlib.Path(__file__).resolve().parents[2]
PYTHON_PACKAGE_DIR = REPOSITORY / "python"
# Real keyframe sets, shared next to the repository and never copied into it (SHAPE_MANIFOLD_DATASETS
# names another folder; the C++ tests take the CMake cache variable of the same name).
DATASETS_DIR = pathlib.Path(os.environ.get("SHAPE_MANIFOLD_DATASETS") or REPOSITORY.parent / "shared" / "datasets")
# Folder and number of poses of each real keyframe set (see ../shared/datasets/README.md).
DATASET_POSE_COUNTS = {"lion-poses": 10, "cat-poses": 10, "horse-poses": 11, "face-poses": 10, "wolf": 3}
