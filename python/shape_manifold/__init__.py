"""Shape Manifold: shape interpolation of meshes through edge lengths and dihedral angles.

A pose of a mesh maps to a feature vector Phi = (Theta, L): the dihedral angle and the length of every
edge. Blending the feature vectors of keyframes, sum_j c_j F_j, and reconstructing a mesh from the
blend interpolates shapes without the collapse of vertex-space blending under large rotations.

Typical use::

    import numpy as np
    import shape_manifold as sm

    positions_a, corners, sizes = sm.read_mesh("pose_a.obj")
    positions_b, _, _ = sm.read_mesh("pose_b.obj")
    topology = sm.MeshTopology.from_polygons(len(positions_a), corners, sizes)
    features = sm.pose_features(topology, np.stack([positions_a, positions_b]))
    blend = 0.5 * features[0] + 0.5 * features[1]
    reference = 0.5 * positions_a + 0.5 * positions_b      # places the result in space
    positions, report = sm.Reconstructor(topology).reconstruct(blend, reference)

Keyframes of one connectivity from mesh files (a folder's in name order)::

    topology, keyframes, corners, sizes = sm.read_keyframes(sm.keyframe_files([pathlib.Path("poses")]))
    manifold = sm.ShapeManifold(topology, keyframes)

Arrays are numpy arrays: positions (#V, 3), features (2#E,) float64 (angles, then lengths), indices
integers. Bad input raises ValueError naming the argument; a failed solve or file write raises
RuntimeError. Everything here is implemented in the compiled extension ``shape_manifold._native``,
built by ``scripts/build.sh``.
"""

import importlib.machinery
import pathlib
import re
import sys


def _python_description():
    version = ".".join(str(part) for part in sys.version_info[:3])
    return f"Python {version} ({sys.executable})"


def _built_for(library):
    """'CPython 3.11' for a file named _native.cpython-311-x86_64-linux-gnu.so."""
    match = re.search(r"\.cpython-(\d)(\d+)", library.name)
    return f"CPython {match.group(1)}.{match.group(2)}" if match else "an unknown Python"


def _build_hint(error):
    """Why _native did not import and how to get a module that does."""
    package = pathlib.Path(__file__).resolve().parent
    libraries = sorted(package.glob("_native*.so")) + sorted(package.glob("_native*.pyd"))
    accepted = ", ".join(importlib.machinery.EXTENSION_SUFFIXES)
    lines = [f"shape_manifold._native could not be imported into {_python_description()}: {error}"]
    if libraries:
        found = "; ".join(f"{library.name} (built for {_built_for(library)})" for library in libraries)
        lines.append(f"Found in {package}: {found}. This interpreter loads extensions ending in {accepted}.")
        lines.append("Run with the Python it was built for (scripts/build.sh builds for /usr/bin/python3, "
                     "the Python Blender uses), or rebuild for this one with -DPython_EXECUTABLE.")
    else:
        lines.append(f"No compiled module in {package}: build it from the repository root with "
                     "scripts/build.sh (it builds for /usr/bin/python3, the Python Blender uses).")
    return "\n".join(lines)


try:
    import numpy as _numpy  # noqa: F401  (the extension needs it at its first array: fail clearly here)
except ImportError as error:
    raise ImportError(f"shape_manifold needs numpy, which {_python_description()} does not have; "
                      "run it with /usr/bin/python3 (Debian's python3-numpy) or install numpy.") from error

try:
    from ._native import (
        Cancellation,
        Cancelled,
        EdgeKind,
        InterpolatingSpline,
        InterpolationMode,
        KeyframeSequence,
        LayoutMethod,
        LayoutOptions,
        LoopSurface,
        LoopSurfaceOptions,
        MeshTopology,
        PathSpacing,
        ReconstructionMode,
        ReconstructionOptions,
        ReconstructionReport,
        Reconstructor,
        RigidMotion,
        ShapeDomain,
        ShapeManifold,
        ShapeManifoldOptions,
        TopologyReport,
        align_pieces,
        bounding_box_diagonal,
        compute_layout,
        delaunay_triangulation,
        dihedral_angle,
        ease_path_ends,
        fit_rigid_motion,
        max_distance_after_alignment,
        mesh_features,
        pose_features,
        read_mesh,
        reconstruct_mesh,
        reconstruct_sequence,
        relax_layout,
        shell_energy,
        write_obj,
    )
except ImportError as error:
    raise ImportError(_build_hint(error)) from error

from .keyframe_names import named_keyframes  # noqa: E402
from .mesh_files import keyframe_files, read_keyframes  # noqa: E402
from .quality import reconstruction_mode  # noqa: E402
from . import domain_scene, sampling  # noqa: E402,F401  (for the add-on too: what a domain picture shows, a path's frames)

__all__ = [
    "Cancellation",
    "Cancelled",
    "EdgeKind",
    "InterpolatingSpline",
    "InterpolationMode",
    "KeyframeSequence",
    "LayoutMethod",
    "LayoutOptions",
    "LoopSurface",
    "LoopSurfaceOptions",
    "MeshTopology",
    "PathSpacing",
    "ReconstructionMode",
    "ReconstructionOptions",
    "ReconstructionReport",
    "Reconstructor",
    "RigidMotion",
    "ShapeDomain",
    "ShapeManifold",
    "ShapeManifoldOptions",
    "TopologyReport",
    "align_pieces",
    "bounding_box_diagonal",
    "compute_layout",
    "delaunay_triangulation",
    "dihedral_angle",
    "ease_path_ends",
    "fit_rigid_motion",
    "keyframe_files",
    "max_distance_after_alignment",
    "mesh_features",
    "named_keyframes",
    "pose_features",
    "read_keyframes",
    "read_mesh",
    "reconstruct_mesh",
    "reconstruct_sequence",
    "reconstruction_mode",
    "relax_layout",
    "shell_energy",
    "write_obj",
]
