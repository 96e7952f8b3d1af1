#!/usr/bin/env bash
# The README's main job on embedded defaults: setup, build, then run photohead's demo.
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
bash "$root/deploy/build.sh"
out="${1:-$root/out}"
mkdir -p "$out"
bin="${PHOTOHEAD_BUILD_DIR:-$root/build}/api/photohead"
"$bin" export-template -o "$out/template.glb"
echo "wrote $out/template.glb"
# A sample front/profile pair made by the synthetic generator, built end to end.
"$bin" demo -o "$out"
