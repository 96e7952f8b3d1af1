#!/usr/bin/env bash
# bench/run fitting [fitting_bench flags]: ICT-FaceKit oracle benchmark of the template fit.
# Last line: JSON with heads, unfitted/global/full median and mean error (mm), fit_ms (wall) and
# fit_cpu_ms (thread CPU); not in the headline: *_fitted_to_true_{p95,max}_mm_60, the distance from
# the fitted outer skin (z-buffer visible from 5 views) within 60 mm of the nose tip to the true
# head and neck, against flaps and spikes (FIT_LIST_FAR=1 lists vertices > 4 mm). Diagnostics: --regions (per-region error and signed depth error on
# stderr), --error-map PREFIX (PNG maps of the per-vertex error), --drop A-B (leave out ibug
# landmarks), --profile-midline (profile points on the midline only, as the detector gives),
# --profile-extra LIST (those plus the listed off-midline iBUG points), --profile-extra-noise F
# (Gaussian noise of F head heights on the extra points), --e2e-people (the people bench/e2e
# renders instead of this bench's own), --photos / --photo-seg / --photo-profile-points (those
# renders' true points / and the product's masks / and detectProfile's points); other flags override FitOptions (see
# fitting_bench.cpp).
set -euo pipefail
shared="${PHOTOHEAD_SHARED_DIR:-$PHOTOHEAD_ROOT/../shared}"
if [ ! -f "$shared/datasets/ict-facekit/generic_neutral_mesh.obj" ]; then
  echo "SKIP: $shared/datasets/ict-facekit not found (../shared absent)"
  echo '{"skipped": true, "reason": "ict-facekit not found"}'
  exit 0
fi
build="${PHOTOHEAD_BUILD_DIR}"
exe="$build/bench/fitting/fitting_bench"
if [ ! -x "$exe" ]; then
  cmake --build "$build" --target fitting_bench >&2
fi
PHOTOHEAD_SHARED_DIR="$shared" OMP_NUM_THREADS=1 exec "$exe" --heads 20 "$@"
