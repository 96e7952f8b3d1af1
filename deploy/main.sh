#!/usr/bin/env bash
# The README's main job on embedded defaults: setup, build, then run photohead's demo.
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
bash "$root/deploy/build.sh"
out="${1:-$root/out}"
mkdir -p "$out"
"${PHOTOHEAD_BUILD_DIR:-$root/build}/api/photohead" export-template -o "$out/template.glb"
echo "wrote $out/template.glb"
