"""The add-on as a 4.2+ extension installs it: a package under bl_ext.<repository>, here
bl_ext.user_default.shape_manifold_addon, copied from the installed add-on's folder. Registers it, reaches
api with the README's line, builds and bakes the column example, and checks that nothing was imported
under the global names shape_manifold_addon or shape_manifold (which another add-on could hold).

    blender -b --factory-startup blend_examples/column.blend --python extension_import.py -- \
        --out R.json --addon DIR --packages TMPDIR
"""

import importlib
import pathlib
import shutil
import sys

import bpy

sys.path.insert(0, str(pathlib.Path(__file__).resolve().parent))
import common  # noqa: E402

args = common.arguments(("--addon", {"required": True}), ("--packages", {"required": True}))
repository = "user_default"
root = f"{args.packages}/bl_ext/{repository}"
shutil.copytree(args.addon, f"{root}/shape_manifold_addon")
sys.path.insert(0, args.packages)
addon = importlib.import_module(f"bl_ext.{repository}.shape_manifold_addon")
addon.register()
api = importlib.import_module(f"bl_ext.{repository}.shape_manifold_addon.api")   # the README's line

obj = bpy.data.objects["Column"]
api.build(obj)
api.path_through_keyframes(obj, ["Basis", "Bend Left", "Bend Right"])
api.bake(obj, start_frame=1, frame_count=6)
baked = len(obj.shape_manifold.bake_keys)
clashes = sorted(name for name in sys.modules if name.split(".")[0] in ("shape_manifold_addon", "shape_manifold"))
native = sys.modules[f"bl_ext.{repository}.shape_manifold_addon.native"].status()
addon.unregister()
common.write_result(args.out, baked=baked, clashes=clashes, native_ok=native[0])
assert baked == 6, baked
assert not clashes, clashes
