#!/usr/bin/env bash
# bench/run convention: where the front landmark net puts each iBUG point on real faces, against
# dlib's 68-point shape predictor (Debian libdlib-data), and the front anchor offsets this
# gives (ModelFitOptions::front_anchor_offset_m). Faces: tests/landmarks/real_photos.json.
# Per-point lines go to stderr; the last line is one JSON object.
set -euo pipefail
build="$PHOTOHEAD_BUILD_DIR"
bin="$build/bench/convention/convention_bench"
if [ ! -x "$bin" ]; then
  cmake --build "$build" --target convention_bench >&2
fi
exec "$bin" "$@"
