#!/usr/bin/env bash
# bench/rig.sh: rig the template head, export the GLB with its 2048^2-class skin, play the
# paper's example sentence as a talking-head animation, and validate both files.
# Needs a build (PHOTOHEAD_BUILD_DIR, default build/) with the photohead CLI; node + the npm
# gltf-validator for validation. Last line: one JSON object.
set -euo pipefail
root="${PHOTOHEAD_ROOT:-$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)}"
build="${PHOTOHEAD_BUILD_DIR:-$root/build}"
bin="$build/api/photohead"
[ -x "$bin" ] || { echo "bench/rig.sh: $bin missing; build target photohead first" >&2; exit 2; }
out="$(mktemp -d)"
trap 'rm -rf "$out"' EXIT

# A one-frame neutral stream, so the rigged head is exported with a trivial animation.
{
  echo "2.1 neutral 25 1"
  printf '0 0 1'; for i in $(seq 4 68); do printf ' 0'; done; echo
  echo "0 0"
} > "$out/neutral.fap"

t0=$(date +%s.%N)
"$bin" animate --template "$out/neutral.fap" -o "$out/rigged.glb" > /dev/null
t1=$(date +%s.%N)
"$bin" animate "$out/rigged.glb" --text "你好，<joy=50>欢迎您！" --write-stream "$out/talk.fap" -o "$out/talk.glb"
t2=$(date +%s.%N)

validate() {
  if command -v node > /dev/null && [ -f "$root/.cache/npm/node_modules/gltf-validator/package.json" ]; then
    node "$root/tests/gltf/validate_glb.js" "$root/.cache/npm/node_modules" "$1" |
      python3 -c 'import json,sys; r=json.load(sys.stdin); print(r["errors"], r["warnings"])'
  else
    echo "-1 -1"
  fi
}
read -r e1 w1 < <(validate "$out/rigged.glb")
read -r e2 w2 < <(validate "$out/talk.glb")
frames=$(head -1 "$out/talk.fap" | awk '{print $4}')
size1=$(stat -c %s "$out/rigged.glb")
size2=$(stat -c %s "$out/talk.glb")
echo "rigged template GLB: $size1 bytes, validator $e1 errors / $w1 warnings"
echo "talking head GLB: $size2 bytes, $frames frames at 25 fps, validator $e2 errors / $w2 warnings"
python3 - "$size1" "$size2" "$frames" "$e1" "$w1" "$e2" "$w2" "$t0" "$t1" "$t2" <<'PY'
import json, sys
a = sys.argv[1:]
print(json.dumps({"rigged_glb_bytes": int(a[0]), "talk_glb_bytes": int(a[1]), "talk_frames": int(a[2]),
                  "validator_errors": int(a[3]) + int(a[5]), "validator_warnings": int(a[4]) + int(a[6]),
                  "rig_and_export_seconds": round(float(a[8]) - float(a[7]), 3),
                  "talk_seconds": round(float(a[9]) - float(a[8]), 3)}))
PY
