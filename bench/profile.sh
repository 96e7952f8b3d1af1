#!/usr/bin/env bash
# bench/run profile: detectProfile on 90-degree synthetic renders (deformed template and, when
# ../shared is present, ICT-FaceKit identities) over plain and cluttered backgrounds, some with
# hair strands, half mirrored. Last line: JSON with median_err_pct_head_height, silhouette_iou,
# ms_per_photo (one thread).
#   env: PROFILE_BENCH_TEMPLATE (heads, default 8), PROFILE_BENCH_ICT (heads, default 8)
set -euo pipefail
build="${PHOTOHEAD_BUILD_DIR:-$PHOTOHEAD_ROOT/build}"
if [ ! -f "$build/build.ninja" ] || ! grep -q "PHOTOHEAD_BUILD_BENCH:BOOL=ON" "$build/CMakeCache.txt" 2>/dev/null; then
  cmake -S "$PHOTOHEAD_ROOT" -B "$build" -G Ninja -DPHOTOHEAD_BUILD_BENCH=ON >/dev/null
fi
cmake --build "$build" --target profile_bench >&2
args=(--template "${PROFILE_BENCH_TEMPLATE:-8}" --ict "${PROFILE_BENCH_ICT:-8}")
ict="$PHOTOHEAD_SHARED_DIR/datasets/ict-facekit"
if [ -d "$ict" ]; then args+=(--ict-dir "$ict"); else echo "no $ict: ICT renders skipped" >&2; fi
OMP_NUM_THREADS=1 PHOTOHEAD_ASSET_DIR="${PHOTOHEAD_ASSET_DIR:-$PHOTOHEAD_ROOT/.cache/assets}" \
  "$build/bench/profile_bench" "${args[@]}"
