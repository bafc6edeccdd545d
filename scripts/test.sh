#!/usr/bin/env bash
# Installs what is missing, builds in Release, and runs every test: C++ through ctest, Python, the
# evidence harness (and Blender) through pytest; then the sanitizer job and the fuzz targets
# (scripts/test_sanitizers.sh). Usage: scripts/test.sh
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
cd "$root"
bash scripts/install_deps.sh
bash scripts/build.sh "$root/build"
echo "== C++ tests (ctest)"
(cd build && ctest --output-on-failure -j"$(nproc)")
echo "== Python tests (pytest, /usr/bin/python3: the interpreter Blender runs)"
PYTHONPATH="$root/python" /usr/bin/python3 -m pytest -q -p no:cacheprovider tests/python
echo "== Evidence harness tests (pytest, evidence/ beside the library)"
PYTHONPATH="$root:$root/python" /usr/bin/python3 -m pytest -q -p no:cacheprovider tests/evidence
echo "== Blender add-on tests (pytest driving blender -b, and the real UI under Xvfb)"
SHAPE_MANIFOLD_ADDON_BUILD=0 /usr/bin/python3 -m pytest -q -p no:cacheprovider tests/blender
echo "== Sanitizers (ASan + UBSan, Clang): C++ and Python tests, fuzz targets"
bash scripts/test_sanitizers.sh "$root/build-sanitize"
