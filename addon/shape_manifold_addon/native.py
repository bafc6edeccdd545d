"""Finds the shape_manifold package: the copy bundled inside the add-on first (lib/shape_manifold, put
there by scripts/build_addon.sh), imported as a subpackage of the add-on (shape_manifold_addon.lib.
shape_manifold, or bl_ext.<repository>.shape_manifold_addon.lib.shape_manifold as a 4.2+ extension), so
that it takes no global name another add-on could use; then one on sys.path. The import is attempted
once, at the first need (a panel drawing or an operator running), never at registration, and a failure
becomes a message for the panel instead of a traceback.
"""

import importlib
import pathlib
import sys

from .session import session

BUNDLED_DIR = pathlib.Path(__file__).resolve().parent / "lib"
# Names the add-on calls; a package without them is too old for this add-on.
REQUIRED_NAMES = ("MeshTopology", "ShapeManifold", "ShapeManifoldOptions", "LayoutOptions", "LayoutMethod",
                  "LoopSurfaceOptions", "InterpolationMode", "ReconstructionOptions", "ReconstructionMode",
                  "InterpolatingSpline", "PathSpacing", "KeyframeSequence", "reconstruction_mode")

class NativeModuleError(RuntimeError):
    """The shape_manifold package or its compiled module could not be loaded (message for the user)."""


def _check(module):
    missing = [name for name in REQUIRED_NAMES if not hasattr(module, name)]
    if missing:
        raise ImportError(f"the shape_manifold package at {pathlib.Path(module.__file__).parent} lacks "
                          f"{', '.join(missing)}: it is older than this add-on; rebuild it (scripts/build.sh) "
                          "or reinstall the add-on zip")
    return module


def _import_bundled():
    """lib/shape_manifold as this add-on's own subpackage (it imports its own _native)."""
    return _check(importlib.import_module(f"{__package__}.lib.shape_manifold"))


def _import_from_sys_path():
    return _check(importlib.import_module("shape_manifold"))


def _load():
    """(module, None, where it was loaded from) or (None, why it could not be loaded, None)."""
    errors = []
    if (BUNDLED_DIR / "shape_manifold" / "__init__.py").is_file():
        try:
            return _import_bundled(), None, str(BUNDLED_DIR / "shape_manifold")
        except Exception as error:  # ImportError normally; anything else must not become a traceback either
            errors.append(f"Bundled copy in {BUNDLED_DIR}: {error}")
    try:
        module = _import_from_sys_path()
        return module, None, str(pathlib.Path(module.__file__).parent)
    except Exception as error:
        if not errors or "No module named 'shape_manifold'" not in str(error):
            errors.append(f"On sys.path: {error}")
    if not errors:
        errors.append("No shape_manifold package found.")
    python = ".".join(str(part) for part in sys.version_info[:3])
    errors.append(f"This Blender runs Python {python}. Install the add-on zip built by scripts/build_addon.sh "
                  "for this Python, or put the package on sys.path.")
    return None, "\n".join(errors), None


def module():
    """The shape_manifold package; raises NativeModuleError with a readable message when it cannot load."""
    if session.native_import is None:
        session.native_import = _load()
    loaded, error, _ = session.native_import
    if loaded is None:
        raise NativeModuleError(error)
    return loaded


def status():
    """(True, where it was loaded from) or (False, why it could not be loaded)."""
    try:
        module()
    except NativeModuleError as error:
        return False, str(error)
    return True, session.native_import[2]


def reset():
    """Forgets the outcome of the last attempt (the next call tries again)."""
    session.native_import = None
