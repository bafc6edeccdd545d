#!/usr/bin/env bash
# The main job on the shipped example: installs what is missing, builds, and interpolates the
# twisted bar through its features, writing frames and a summary to results/.
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
cd "$root"
bash scripts/install_deps.sh
bash scripts/build.sh "$root/build"
PYTHONPATH="$root/python" /usr/bin/python3 examples/twisted_bar.py "$root/results"
