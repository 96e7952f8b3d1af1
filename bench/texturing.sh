#!/usr/bin/env bash
# bench/run texturing [--size N] [--docs DIR]: rebuilds a known procedural texture on the
# template head from a front and a profile render (different lights), compares renders of the
# result with the truth at 0/45/90 degrees (PSNR, SSIM over the face), reports seam CIEDE2000
# before/after the Poisson levelling and the time of one 2048^2 texture on one thread (thread
# CPU time, best of 3; wall time too). Last line: one JSON object.
set -euo pipefail
bin="$PHOTOHEAD_BUILD_DIR/bench/texturing/texturing_bench"
if [ ! -x "$bin" ]; then
  echo "build it first: cmake --build $PHOTOHEAD_BUILD_DIR --target texturing_bench" >&2
  exit 1
fi
exec "$bin" "$@"
