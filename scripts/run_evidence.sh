#!/usr/bin/env bash
# Installs what is missing (Debian packages), builds, then measures quality and speed against Blender's own
# shape-key interpolation on every case and writes results/evidence/ (evidence.json, summary.md, PNG plots).
# Usage: scripts/run_evidence.sh [--quick] [...]   (further arguments go to python3 -m shape_manifold.evidence)
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
cd "$root"
bash scripts/install_deps.sh
bash scripts/build.sh "$root/build"
PYTHONPATH="$root/python" /usr/bin/python3 -m shape_manifold.evidence --out "$root/results/evidence" "$@"
