#!/usr/bin/env bash
# Builds the core, the C++ tests, the Python module and the fuzz targets with Clang, AddressSanitizer
# and UndefinedBehaviorSanitizer (-O1, assertions on) in their own build folder, then runs the C++
# tests, the Python tests against the sanitized module, and each fuzz target over its corpus
# (fuzz/corpus/<target>/) for a bounded number of inputs. Any sanitizer report, fuzz crash or test
# failure fails.
# Usage: scripts/test_sanitizers.sh [build-dir] [fuzz-scale]   (default: build-sanitize, 1; a scale of 10
# runs each fuzz target on ten times as many inputs)
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
build=${1:-"$root/build-sanitize"}
fuzz_scale=${2:-1}
bash "$root/scripts/install_deps.sh"

# The module goes into a copy of the package, so the Release module in python/ stays as it is.
package="$build/python/shape_manifold"
mkdir -p "$package"
find "$package" -maxdepth 1 -type f ! -name '_native*.so' -delete
find "$root/python/shape_manifold" -maxdepth 1 -type f ! -name '_native*.so' -exec cp {} "$package/" \;
cmake -S "$root" -B "$build" -DCMAKE_BUILD_TYPE=Debug "-DCMAKE_CXX_FLAGS_DEBUG=-O1 -g" -DCMAKE_CXX_COMPILER=clang++ \
  -DSHAPE_MANIFOLD_BUILD_FUZZERS=ON -DSHAPE_MANIFOLD_BUILD_BENCHMARKS=OFF -DSHAPE_MANIFOLD_PACKAGE_DIR="$package" \
  -DPython_EXECUTABLE=/usr/bin/python3 >"$build/configure.log" 2>&1 || { cat "$build/configure.log"; exit 1; }
cmake --build "$build" -j"$(nproc)" >"$build/build.log" 2>&1 || { grep -E 'error|Error' -A5 "$build/build.log" | head -80; exit 1; }

export UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1
# Left out of both test runs: the tests on the real pose sets (../shared/datasets, 5k to 135k vertices),
# 20 minutes under ASan where the procedural meshes run the same code in seconds; the Release run
# keeps them.
echo "== C++ tests under ASan + UBSan (ctest), without the real pose sets"
(cd "$build" && ctest --output-on-failure -j"$(nproc)" -E 'SharedSets/|OnARealBlend|OfTheLion')

# Python is not built with ASan: its runtime must be loaded first, and Python's own allocations at
# exit are not leaks worth reporting. Also left out: test_import.py (it starts Blender and fresh
# interpreters without the runtime) and test_gil.py (timings of calls the other tests make).
echo "== Python tests against the sanitized module (pytest), without the real pose sets"
LD_PRELOAD=$(clang -print-file-name=libclang_rt.asan-x86_64.so) ASAN_OPTIONS=detect_leaks=0 \
  SHAPE_MANIFOLD_PYTHON_DIR="$build/python" /usr/bin/python3 -m pytest -q -p no:cacheprovider "$root/tests/python" \
  --ignore="$root/tests/python/test_import.py" --ignore="$root/tests/python/test_gil.py" -k 'not every_pose_of_every_dataset'

# Inputs per target at scale 1: about 30 s each on a 2-core machine (reconstruction is the slowest).
declare -A fuzz_runs=([read_mesh]=30000 [topology]=300000 [reconstruct]=1000 [locate]=6000)
echo "== Fuzz targets (fixed seed) over fuzz/corpus/"
failed=()
for target in read_mesh topology reconstruct locate; do
  # New inputs go to a scratch corpus in the build folder; the repository's corpus is only read.
  mkdir -p "$build/fuzz/corpus/$target" "$build/fuzz/crashes"
  start=$SECONDS
  if "$build/fuzz/${target}_fuzzer" -seed=1 -runs=$((fuzz_runs[$target] * fuzz_scale)) -timeout=20 -rss_limit_mb=2048 -print_final_stats=1 \
      -artifact_prefix="$build/fuzz/crashes/${target}-" "$build/fuzz/corpus/$target" "$root/fuzz/corpus/$target" \
      >"$build/fuzz/$target.log" 2>&1; then
    echo "$target: $(grep -oP 'number_of_executed_units: *\K[0-9]+' "$build/fuzz/$target.log") inputs, $((SECONDS - start)) s"
  else
    echo "$target: FAILED after $((SECONDS - start)) s (log: $build/fuzz/$target.log)"
    grep -E 'runtime error|ERROR:|SUMMARY|Test unit written' "$build/fuzz/$target.log" | head -5
    failed+=("$target")
  fi
done
[ ${#failed[@]} -eq 0 ] || { echo "fuzz targets that failed: ${failed[*]}"; exit 1; }
