#!/usr/bin/env bash
# bench/run profile_rejects: what `photohead build` does with a profile photo that shows no head.
# The front photo is a synthetic pair's (photohead synth --seed 5); each profile is a photo
# without a face from Debian packages: scikit-image's sample data (python3-skimage; the two
# with a person, astronaut and camera, left out) and the first image of each of Plasma's
# wallpapers (plasma-workspace-wallpapers). Each run is classed as rejected (an error code),
# front_only (built from the front photo alone, with the warning: the front-only fallback took
# it for an unreadable profile) or read (built with the photo read as a profile: a false read
# of the profile stage itself). The same images again with --require-profile.
# Last line: JSON with images, rejected, front_only (by the reason the report gives), read,
# and require_profile_rejected.
set -euo pipefail
build="${PHOTOHEAD_BUILD_DIR:-$PHOTOHEAD_ROOT/build}"
exe="$build/api/photohead"
[ -x "$exe" ] || cmake --build "$build" --target photohead >&2
export PHOTOHEAD_ASSET_DIR="${PHOTOHEAD_ASSET_DIR:-$PHOTOHEAD_ROOT/.cache/assets}"
skimage=""
for py in /usr/bin/python3 python3; do  # Debian's python3-skimage, not a virtualenv's python
  skimage="$("$py" -c 'import os, skimage; print(os.path.join(os.path.dirname(skimage.__file__), "data"))' 2>/dev/null || true)"
  [ -n "$skimage" ] && break
done
images=()
if [ -n "$skimage" ] && [ -d "$skimage" ]; then
  for f in chelsea.png coffee.png color.png grass.png gravel.png brick.png moon.png page.png \
    horse.png coins.png logo.png cell.png retina.jpg rocket.jpg hubble_deep_field.jpg ihc.png \
    motorcycle_left.png; do
    [ -f "$skimage/$f" ] && images+=("$skimage/$f")
  done
fi
for d in /usr/share/wallpapers/*/contents/images; do
  [ -d "$d" ] || continue
  first="$(ls "$d" | grep -E '\.(jpg|png)$' | sort -V | head -1)"
  [ -n "$first" ] && images+=("$d/$first")
done
if [ "${#images[@]}" -eq 0 ]; then
  echo "SKIP: neither python3-skimage's data nor /usr/share/wallpapers is installed"
  echo '{"skipped": true, "reason": "no images without a face installed"}'
  exit 0
fi
work="$(mktemp -d)"
trap 'rm -rf "$work"' EXIT
"$exe" synth --out "$work/pair" --seed 5 >/dev/null
rows="$work/rows.txt"
: >"$rows"
for img in "${images[@]}"; do
  for mode in default strict; do
    extra=()
    [ "$mode" = strict ] && extra=(--require-profile)
    set +e
    out="$("$exe" build --front "$work/pair/front.png" --profile "$img" -o "$work/h.glb" \
      --texture-size 1024 --no-thumbnails --threads 1 "${extra[@]}" 2>&1)"
    code=$?
    set -e
    if [ $code -ne 0 ]; then
      class="rejected:$(echo "$out" | grep -oE 'photohead: [A-Z_]+' | head -1 | cut -d' ' -f2)"
    elif echo "$out" | grep -q "warning: the profile photo could not be read"; then
      if echo "$out" | grep -q "a greyscale photo"; then class="front_only:greyscale"
      elif echo "$out" | grep -q "no face seen in the photo either"; then class="front_only:unread"
      else class="front_only:turned_face"; fi
    else
      class="read"
    fi
    echo "$mode $class $img" >>"$rows"
    echo "$mode $class $(basename "$(dirname "$(dirname "$(dirname "$img")")")")/$(basename "$img")" >&2
  done
done
python3 - "$rows" <<'EOF'
import collections, json, sys
rows = [l.split(" ", 2) for l in open(sys.argv[1]).read().splitlines()]
d = [c for m, c, _ in rows if m == "default"]
s = [c for m, c, _ in rows if m == "strict"]
out = {
    "images": len(d),
    "rejected": sum(c.startswith("rejected") for c in d),
    "rejected_by_code": dict(collections.Counter(c.split(":")[1] for c in d if c.startswith("rejected"))),
    "front_only": sum(c.startswith("front_only") for c in d),
    "front_only_by_reason": dict(collections.Counter(c.split(":")[1] for c in d if c.startswith("front_only"))),
    "read": sum(c == "read" for c in d),
    "require_profile_rejected": sum(c.startswith("rejected") for c in s),
    "require_profile_read": sum(c == "read" for c in s),
}
print(json.dumps(out))
EOF
