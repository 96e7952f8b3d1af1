#!/usr/bin/env bash
# Regenerates tests/landmarks/profile_data/ (committed) with the synth CLI from the template.
# usage: tests/landmarks/profile_make_fixtures.sh BUILD_DIR
set -euo pipefail
bin="$1/api/photohead"
out="$(cd "$(dirname "$0")" && pwd)/profile_data"
tmp="$(mktemp -d)"
common=(--width 200 --height 250 --source template)
"$bin" synth --out "$tmp/plain" "${common[@]}" --seed 11 --views profile
"$bin" synth --out "$tmp/clutter" "${common[@]}" --seed 12 --views profile --background cluttered --hair 30
"$bin" synth --out "$tmp/front" "${common[@]}" --seed 13 --views front
"$bin" synth --out "$tmp/cropped" "${common[@]}" --seed 14 --views profile --offset-y -0.42
"$bin" synth --out "$tmp/empty" "${common[@]}" --seed 15 --empty --background cluttered
mkdir -p "$out"
for c in plain clutter cropped; do
  cp "$tmp/$c/profile.png" "$out/profile_$c.png"
  cp "$tmp/$c/profile_mask.png" "$out/profile_${c}_mask.png"
  cp "$tmp/$c/profile.json" "$out/profile_$c.json"
done
cp "$tmp/front/front.png" "$out/profile_front.png"
cp "$tmp/empty/empty.png" "$out/profile_empty.png"
rm -rf "$tmp"
