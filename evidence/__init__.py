"""The evidence harness: quality and speed of the shape manifold against Blender's own shape-key
interpolation, measured on the pose sets, the examples and captured motions. It runs from the checkout,
beside the library it measures (python/shape_manifold), and is never part of the add-on:

    PYTHONPATH=.:python python3 -m evidence --out results/evidence [--datasets PATH] [--quick]

run.py is the command line; cases.py, methods.py, measures.py, timing.py and plots.py are its parts,
blender_baselines.py the script it runs inside Blender.
"""

import pathlib

REPOSITORY = pathlib.Path(__file__).resolve().parents[1]
"""The checkout the harness runs from: its examples (blend_examples/) and, beside it, the shared datasets."""
