"""Installs the add-on zip as a user would (Preferences > Add-ons > Install, then enable), into the
user scripts folder that BLENDER_USER_SCRIPTS names:

    BLENDER_USER_SCRIPTS=DIR blender -b --factory-startup --python-exit-code 1 \
        --python scripts/blender_install_addon.py -- dist/shape_manifold_addon.zip

Prints SHAPE_MANIFOLD_INSTALLED <folder> and the native module's status.
"""

import os
import sys

import addon_utils
import bpy

zip_path = os.path.abspath(sys.argv[sys.argv.index("--") + 1])
if not os.environ.get("BLENDER_USER_SCRIPTS"):
    raise SystemExit("install_addon.py: set BLENDER_USER_SCRIPTS to the folder to install into")
result = bpy.ops.preferences.addon_install(filepath=zip_path, overwrite=True)
if result != {'FINISHED'}:
    raise SystemExit(f"addon_install returned {result}")
addon_utils.enable("shape_manifold_addon", default_set=True, handle_error=None)
import shape_manifold_addon  # noqa: E402
from shape_manifold_addon import native  # noqa: E402

folder = os.path.dirname(shape_manifold_addon.__file__)
expected = os.path.join(os.environ["BLENDER_USER_SCRIPTS"], "addons")
if not os.path.realpath(folder).startswith(os.path.realpath(expected)):
    raise SystemExit(f"the add-on loaded from {folder}, not from {expected}")
ok, message = native.status()
print(f"SHAPE_MANIFOLD_INSTALLED {folder}")
print(f"SHAPE_MANIFOLD_NATIVE ok={ok} {message}")
