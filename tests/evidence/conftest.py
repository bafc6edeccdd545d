"""Shared setup of the evidence harness's tests: the repository root (the evidence package), python/ (the
library) and tests/python (the procedural meshes and their fixtures) on sys.path.

Run from the repository root with the Python the module was built for:
    /usr/bin/python3 -m pytest tests/evidence
"""

import pathlib
import sys

REPOSITORY = pathlib.Path(__file__).resolve().parents[2]
# The tests import the harness and the library from the source tree, with or without PYTHONPATH set.
sys.path[:0] = [str(REPOSITORY), str(REPOSITORY / "python"), str(REPOSITORY / "tests" / "python")]

from procedural_fixtures import (  # noqa: E402,F401  (fixtures: pytest finds them here)
    cloth, icosphere, non_manifold_fin, procedural_mesh, two_pieces)
