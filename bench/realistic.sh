#!/usr/bin/env bash
# bench/run realistic [--pairs N] [--seed S] [--keep DIR] [--jobs J] [--options JSON]
# [--expression-scale S] [--oracle front]: the whole pipeline on realistic photo pairs of out-of-model people
# (issue 19), against the truth. --expression-scale scales every pair's expression weights
# (0: neutral photos), to tell what the photos' expressions cost; --oracle front feeds the true
# front iBUG points as a reviewer's corrections (what the front landmarks cost).
# --options: JSON over the product's default options (services/options_json.h), inline or a
# file, e.g. {"model_fit": {"focal": {"enabled": false}}}.
#
# Each pair (bench/realistic/realistic_bench.cpp, synth/realistic.h; all drawn from the seed):
#  - the person: an ICT-FaceKit head with all 100 identity modes (beyond the 50 the product
#    ships), a random expression in both photos (jaw open, smiles, brows up, funnel), skin tones
#    from very light to very dark, brows in the hair colour; procedural hair (an offset shell over
#    the scalp above a random hairline: fringes, hidden ears, long hair on the neck; ~8% bald), a
#    beard (stubble or full, with or without moustache; ~40%), shoulders and clothes (plain or
#    striped, ~20% with a thick collar);
#  - the photos: pinhole phone cameras, 22-52 mm equivalent lenses 0.35-1.5 m away (half the
#    photos also cropped by 1-2.5x; the head's near side at least 120 px tall and within 70% of
#    the height and 80% of the width, the whole head inside the frame), front
#    yaw within +-8 degrees, profile 60-100 degrees, pitch and roll within +-12, the head off
#    centre; per photo light direction, ambient, colour, exposure and white balance; backgrounds
#    from Plasma's photographic wallpapers (plasma-workspace-wallpapers, ~50%), procedural clutter
#    (~30%) or a plain wall; 0.3-12 MP in portrait, square or landscape aspects, JPEG quality
#    60-95, ~10% greyscale (one-channel JPEGs).
#  - the build: Pipeline::build from the two JPEG files with the product's default options (one
#    thread, no thumbnails), as `photohead build` does.
#  - the score (as bench/e2e): after a similarity on the iBUG points 17..67, the median distance
#    from the true neutral face's points within 100 mm of the nose tip to the head's skin. The
#    same for the product's unfitted template (similarity-aligned on the true landmarks) and for
#    ICT's unfitted generic neutral, on the same person.
#  - implausible head (ground truth, explicit): the fitted head's 95th-percentile error within
#    60 mm of the nose tip over 20 mm; or its width, height or depth above the true menton (skin
#    vertices, after the alignment) off the truth's by more than 25%; or an eyeball centre (sphere
#    fit of the eye part) more than 12 mm from the truth's. Each bound is well past the unfitted
#    template's own figures on these people (p95 9-13 mm, sizes within ~20%, eyes within ~7 mm;
#    the per-pair JSONL has them under "template"). A gross failure is a built head with a median
#    over 3 mm or an implausible head.
# Last line: JSON with pairs, built, build_rate, gross_failures (and gross_rate), median_mm (the
# median over built pairs of the per-pair median), template_median_mm and ict_neutral_median_mm
# (the same over the same built pairs), model_neutral_median_mm (the shipped shape model's
# neutral, unfitted: the fit's own start), fit_beats_model_neutral (built pairs whose head beats
# it), median_over_model_neutral, template_median_mm_all (over all pairs),
# quality_error_spearman (Spearman of the QA quality against minus the per-pair median error,
# built pairs), identity_recovery_r and identity_recovery_slope (stage 1's identity coefficients
# against the person's, modes 1..19: the mean Pearson r, and the mean slope of the true
# coefficient on the fitted one, under 1 when the fit moves further than its photos justify),
# failures_by_code and implausible_by_reason. Per-factor build rates and medians go
# to stderr. --keep DIR keeps every pair's photos (JPEG, truth JSON, mask, label raster), GLB and
# report, and pairs.jsonl (one line per pair: seed, scenario factors, status, error code,
# quality, fitted/template scores, implausible reasons).
set -euo pipefail
pairs=200
seed=1
keep=""
jobs=2
options=""
expression_scale=1
oracle=none
while [ $# -gt 0 ]; do
  case "$1" in
    --pairs) pairs="$2"; shift 2 ;;
    --seed) seed="$2"; shift 2 ;;
    --keep) keep="$2"; shift 2 ;;
    --jobs) jobs="$2"; shift 2 ;;
    --expression-scale) expression_scale="$2"; shift 2 ;;
    --oracle) oracle="$2"; shift 2 ;;
    --options) case "$2" in "{"*) options="$2" ;; *) options="$(realpath "$2")" ;; esac; shift 2 ;;
    *) echo "unknown option $1" >&2; exit 2 ;;
  esac
done
build="$PHOTOHEAD_BUILD_DIR"
shared="${PHOTOHEAD_SHARED_DIR:-$PHOTOHEAD_ROOT/../shared}"
if [ ! -f "$shared/datasets/ict-facekit/generic_neutral_mesh.obj" ]; then
  echo "realistic: needs ICT-FaceKit at $shared/datasets/ict-facekit (set PHOTOHEAD_SHARED_DIR)" >&2
  echo '{"skipped": true, "reason": "ICT-FaceKit not found"}'
  exit 3
fi
if [ ! -d /usr/share/wallpapers ]; then
  echo "realistic: /usr/share/wallpapers missing (deploy/apt-packages.txt's plasma-workspace-wallpapers);" \
    "photo backgrounds fall back to procedural clutter" >&2
fi
exe="$build/bench/realistic/realistic_bench"
cmake --build "$build" --target realistic_bench >&2
work="$(mktemp -d /tmp/photohead-realistic.XXXXXX)"
trap 'rm -rf "$work"' EXIT
start=$(date +%s)
pids=()
for k in $(seq 0 $((jobs - 1))); do
  extra=(--expression-scale "$expression_scale" --oracle "$oracle")
  [ -n "$keep" ] && extra+=(--keep "$keep")
  [ -n "$options" ] && extra+=(--options "$options")
  PHOTOHEAD_SHARED_DIR="$shared" "$exe" --pairs "$pairs" --seed "$seed" --shard "$k" --shards "$jobs" \
    --jsonl "$work/shard_$k.jsonl" "${extra[@]}" 2>"$work/shard_$k.log" &
  pids+=($!)
done
status=0
for p in "${pids[@]}"; do wait "$p" || status=$?; done
cat "$work"/shard_*.log >&2
[ "$status" -eq 0 ] || { echo "realistic_bench failed ($status)" >&2; exit "$status"; }
cat "$work"/shard_*.jsonl >"$work/pairs.jsonl"
[ -n "$keep" ] && cp "$work/pairs.jsonl" "$keep/pairs.jsonl"
mkdir -p "$build/bench/realistic" && cp "$work/pairs.jsonl" "$build/bench/realistic/last_pairs.jsonl"
python3 "$PHOTOHEAD_ROOT/bench/realistic/summarise.py" "$work/pairs.jsonl" "$(($(date +%s) - start))"
