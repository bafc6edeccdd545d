#!/usr/bin/env bash
# The Blender main job: installs what is missing (Debian packages), builds the add-on zip with its compiled
# module (scripts/build_addon.sh), installs it into Blender as a user would (Preferences > Add-ons > Install
# into a user scripts folder under build-addon/, then enable), and bakes the default example
# (blend_examples/twisted_bar.blend) headlessly. Writes to results/ (or the folder given):
#   blender_twisted_bar.blend   the baked animation (plays without the add-on)
#   blender_twisted_bar.png    the domain with the path, and a strip of rendered frames
#   blender_twisted_bar.txt   what was done and measured
# Usage: scripts/run_blender_example.sh [results-dir]
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
cd "$root"
results=$(realpath -m "${1:-"$root/results"}")
mkdir -p "$results"
bash scripts/install_deps.sh
bash scripts/build_addon.sh "$root/build-addon"
export BLENDER_USER_SCRIPTS="$root/build-addon/blender_user/scripts"
rm -rf "$BLENDER_USER_SCRIPTS"
mkdir -p "$BLENDER_USER_SCRIPTS"
echo "== installing the add-on into $BLENDER_USER_SCRIPTS"
blender -b --factory-startup --python-exit-code 1 --python scripts/blender_install_addon.py \
  -- dist/shape_manifold_addon.zip 2>&1 | grep -E '^(SHAPE_MANIFOLD_|Error|Traceback)' || true
test -d "$BLENDER_USER_SCRIPTS/addons/shape_manifold_addon" || { echo "the add-on was not installed" >&2; exit 1; }
echo "== baking blend_examples/twisted_bar.blend"
blender -b --factory-startup blend_examples/twisted_bar.blend --python-exit-code 1 \
  --python scripts/blender_bake_example.py -- "$results" > "$results/blender_twisted_bar.log" 2>&1 \
  || { grep -v '^EGL' "$results/blender_twisted_bar.log" | tail -40; exit 1; }
grep -v -E '^(EGL|Fra:|Read blend|Blender [0-9.]+$|Blender quit|Managed to|Info:| Time:|Saved:|$)' "$results/blender_twisted_bar.log" | tail -20
