#!/usr/bin/env bash
# bench/run detection [--baseline]: the front stage's face search on the annotated real photos
# of tests/landmarks/real_photos.json (Debian opencv-doc, python3-skimage,
# python-matplotlib-data, npm @vladmandic/face-api), each as shipped, greyscale, half size and
# scaled to a 3000 px longer side: recall of the main face, false positives per photo, the
# choice of the subject, the NO_FACE / MULTIPLE_FACES / FACE_TOO_SMALL outcomes and the search
# time. --baseline: the search before the landmark-net confirmation (no confirmation, no
# tiles, the largest face). Per-photo lines go to stderr; the last line is one JSON object.
set -euo pipefail
build="$PHOTOHEAD_BUILD_DIR"
bin="$build/bench/detection/detection_bench"
if [ ! -x "$bin" ]; then
  cmake --build "$build" --target detection_bench >&2
fi
exec "$bin" run "$@"
