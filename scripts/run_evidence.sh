#!/usr/bin/env bash
# Installs what is missing (Debian packages), builds, then measures quality and speed against Blender's own
# shape-key interpolation on every case and writes results/evidence/ (evidence.json, summary.md, PNG plots).
# Usage: scripts/run_evidence.sh [--quick] [...]   (further arguments go to python3 -m evidence,
#   the harness in evidence/, e.g. --datasets PATH; default ../shared/datasets beside the checkout)
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
cd "$root"
bash scripts/install_deps.sh
bash scripts/build.sh "$root/build"
PYTHONPATH="$root:$root/python" /usr/bin/python3 -m evidence --out "$root/results/evidence" "$@"
