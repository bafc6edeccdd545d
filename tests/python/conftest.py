"""Shared setup of the Python tests: the package on sys.path, procedural meshes and the real datasets.

Run from the repository root with the Python the module was built for:
    /usr/bin/python3 -m pytest tests/python
"""

import sys

import pytest

from repository_paths import DATASET_POSE_COUNTS, DATASETS_DIR, PYTHON_PACKAGE_DIR

# The tests import the package from the source tree, with or without PYTHONPATH set.
sys.path.insert(0, str(PYTHON_PACKAGE_DIR))

import numpy as np  # noqa: E402  (imports below need the package on sys.path)

from procedural_fixtures import (  # noqa: E402,F401  (fixtures: pytest finds them here)
    cloth, icosphere, loose_vertex_mesh, ngon_prism, non_manifold_fin, procedural_mesh, quad_torus, two_pieces)
import shape_manifold as sm  # noqa: E402


def dataset_pose_files(name):
    """The pose files of one dataset folder, sorted; skips the test when the datasets are absent."""
    folder = DATASETS_DIR / name
    if not folder.is_dir():
        pytest.skip(f"datasets not found: {folder} is absent (a clone without ../shared/datasets; SHAPE_MANIFOLD_DATASETS names another folder)")
    return sorted(list(folder.glob("*.obj")) + list(folder.glob("*.off")))


@pytest.fixture(scope="session", params=sorted(DATASET_POSE_COUNTS))
def dataset(request):
    """(name, poses (n, #V, 3), corner_vertices, polygon_sizes) of each real dataset, read with read_mesh."""
    files = dataset_pose_files(request.param)
    meshes = [sm.read_mesh(path) for path in files]
    poses = np.stack([positions for positions, _, _ in meshes])
    _, corners, sizes = meshes[0]
    return request.param, poses, corners, sizes
