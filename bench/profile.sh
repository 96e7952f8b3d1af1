#!/usr/bin/env bash
# bench/run profile: detectProfile on 90-degree synthetic renders (deformed template and, when
# ../shared is present, ICT-FaceKit identities) over plain and cluttered backgrounds, some with
# hair strands, half mirrored. Last line: JSON with median_err_pct_head_height, silhouette_iou,
# median_err_pct_side_points (the visible eye and brow: ibug 26, 44, 45, 46; not in the headline),
# ms_per_photo (one thread) at 600 rows, and median_err_pct_head_height_800 /
# silhouette_iou_800 from a second run at the pipeline's segmentation size (640 x 800), and
# realistic_* from a third (with ../shared only): 16 ICT people at 900 x 1200 through a pinhole
# camera (26 and 50 mm), over clutter, with 200 hair strands, the profile turned 60-100 degrees
# (success rate, outline error, IoU, yaw error, hair label accuracy).
#   env: PROFILE_BENCH_TEMPLATE (heads, default 8), PROFILE_BENCH_ICT (heads, default 8),
#        PROFILE_BENCH_REALISTIC (photos, default 16; 0 skips the section)
set -euo pipefail
build="${PHOTOHEAD_BUILD_DIR:-$PHOTOHEAD_ROOT/build}"
if [ ! -f "$build/build.ninja" ] || ! grep -q "PHOTOHEAD_BUILD_BENCH:BOOL=ON" "$build/CMakeCache.txt" 2>/dev/null; then
  cmake -S "$PHOTOHEAD_ROOT" -B "$build" -G Ninja -DPHOTOHEAD_BUILD_BENCH=ON >/dev/null
fi
cmake --build "$build" --target profile_bench >&2
args=(--template "${PROFILE_BENCH_TEMPLATE:-8}" --ict "${PROFILE_BENCH_ICT:-8}")
ict="$PHOTOHEAD_SHARED_DIR/datasets/ict-facekit"
if [ -d "$ict" ]; then args+=(--ict-dir "$ict"); else echo "no $ict: ICT renders skipped" >&2; fi
export OMP_NUM_THREADS=1 PHOTOHEAD_ASSET_DIR="${PHOTOHEAD_ASSET_DIR:-$PHOTOHEAD_ROOT/.cache/assets}"
# The 800-row run's table goes to stderr; its JSON figures join the headline line.
json800="$("$build/bench/profile/profile_bench" "${args[@]}" --width 640 --height 800 2>/dev/null | tail -1)"
echo "800 rows: $json800" >&2
jsonreal="{}"
if [ -d "$ict" ] && [ "${PROFILE_BENCH_REALISTIC:-16}" -gt 0 ]; then
  jsonreal="$("$build/bench/profile/profile_bench" --ict-dir "$ict" --width 900 --height 1200 \
    --realistic "${PROFILE_BENCH_REALISTIC:-16}" 2>/dev/null | tail -1)"
  echo "realistic: $jsonreal" >&2
fi
out="$("$build/bench/profile/profile_bench" "${args[@]}")"
head -n -1 <<<"$out"
python3 - "$(tail -1 <<<"$out")" "$json800" "$jsonreal" <<'PY'
import json, sys
a, b = json.loads(sys.argv[1]), json.loads(sys.argv[2])
a.update(json.loads(sys.argv[3]))
a["median_err_pct_head_height_800"] = b["median_err_pct_head_height"]
a["median_err_pct_outline_points_800"] = b["median_err_pct_outline_points"]
a["silhouette_iou_800"] = b["silhouette_iou"]
a["failed_photos_800"] = b["failed_photos"]
a["facing_errors_800"] = b["facing_errors"]
print(json.dumps(a))
PY
