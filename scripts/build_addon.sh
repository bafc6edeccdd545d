#!/usr/bin/env bash
# Builds the Blender add-on's installable zips into dist/, with the shape_manifold package and its compiled
# module inside (addon lib/shape_manifold/):
#   dist/shape_manifold_addon.zip            Add-on zip (Preferences > Add-ons > Install, Blender 3.4 - 4.x,
#                                            or legacy install in 4.2+): one folder shape_manifold_addon/
#   dist/shape_manifold_addon-extension.zip  4.2+ extension zip (blender_manifest.toml at the top)
# Usage: scripts/build_addon.sh [--no-build] [build-dir]   (default build dir: build-addon)
#   --no-build   bundle the compiled module already in python/shape_manifold/ without running CMake
# The module is built for /usr/bin/python3 (Debian's Blender 3.4 runs it); every _native*.so found in
# python/shape_manifold/ is bundled, so modules for several Python versions can ship side by side, with
# the shared libraries they need (scripts/bundle_libraries.py).
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
build_native=1
if [[ "${1:-}" == "--no-build" ]]; then build_native=0; shift; fi
build=${1:-"$root/build-addon"}
mkdir -p "$build"

if [[ $build_native == 1 ]]; then
  cmake -S "$root" -B "$build" -DCMAKE_BUILD_TYPE=Release -DPython_EXECUTABLE=/usr/bin/python3 \
    -DSHAPE_MANIFOLD_BUILD_TESTS=OFF -DSHAPE_MANIFOLD_BUILD_BENCHMARKS=OFF >"$build/configure.log" 2>&1 \
    || { cat "$build/configure.log"; exit 1; }
  cmake --build "$build" --target _native -j"$(nproc)" >"$build/build.log" 2>&1 \
    || { grep -E 'error|Error' -A5 "$build/build.log" | head -80; exit 1; }
fi

shopt -s nullglob
modules=("$root"/python/shape_manifold/_native*.so "$root"/python/shape_manifold/_native*.pyd)
if [[ ${#modules[@]} == 0 ]]; then
  echo "build_addon.sh: no compiled module in python/shape_manifold/ (run without --no-build)" >&2
  exit 1
fi

stage="$build/addon_stage"
rm -rf "$stage"
mkdir -p "$stage/shape_manifold_addon/lib/shape_manifold"
(cd "$root/addon/shape_manifold_addon" && find . -name '__pycache__' -prune -o -type f \( -name '*.py' -o -name '*.toml' \) -print \
  | while read -r file; do mkdir -p "$stage/shape_manifold_addon/$(dirname "$file")"; cp "$file" "$stage/shape_manifold_addon/$file"; done)
rm -rf "$stage/shape_manifold_addon/lib/shape_manifold"
mkdir -p "$stage/shape_manifold_addon/lib/shape_manifold"
# The library only, never the evidence harness: the package's modules the add-on and a script may use.
library=(__init__.py __main__.py cli.py domain_picture.py domain_scene.py keyframe_names.py mesh_files.py quality.py sampling.py _native.pyi py.typed)
for file in "${library[@]/#/$root/python/shape_manifold/}" "${modules[@]}"; do
  cp "$file" "$stage/shape_manifold_addon/lib/shape_manifold/"
done
# lib/ is a package of the add-on: the bundled copy is imported as its subpackage, under no global name.
echo '"""Packages bundled with the add-on (see native.py)."""' >"$stage/shape_manifold_addon/lib/__init__.py"
# The libraries the module needs beyond the C and C++ runtime (OpenSubdiv, METIS, GMP, OpenMP) go beside
# it, found through $ORIGIN: the add-on loads on a system without the project's Debian packages.
/usr/bin/python3 "$root/scripts/bundle_libraries.py" "$stage/shape_manifold_addon/lib/shape_manifold"

mkdir -p "$root/dist"
/usr/bin/python3 - "$stage" "$root/dist" <<'EOF'
import pathlib, sys, zipfile
stage, dist = pathlib.Path(sys.argv[1]), pathlib.Path(sys.argv[2])
package = stage / "shape_manifold_addon"
files = sorted(p for p in package.rglob("*") if p.is_file())
for name, prefix in (("shape_manifold_addon.zip", "shape_manifold_addon/"), ("shape_manifold_addon-extension.zip", "")):
    target = dist / name
    with zipfile.ZipFile(target, "w", zipfile.ZIP_DEFLATED) as archive:
        for path in files:
            archive.write(path, prefix + path.relative_to(package).as_posix())
    print(f"{target}: {len(files)} files, {target.stat().st_size / 1024:.0f} KiB")
EOF
