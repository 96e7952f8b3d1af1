#!/usr/bin/env bash
# bench/run landmarks [SYNTHETIC_COUNT]: the front landmark stage.
#  - equivalence: photohead's FaceLandmark68Net vs @vladmandic/face-api in Node on the same
#    112x112 face crops (face-api's demo photos and the committed synthetic renders);
#  - synthetic: NME (inter-ocular outer-corner normalisation) per refinement on renders with
#    known landmarks (ICT-FaceKit from ../shared and deformed template heads), by region, the
#    jaw's distance to the true outline, and head-pose errors against the render camera;
#  - timing: ms per face on one thread on a 12-megapixel JPEG (best of 3), decoding separate.
# Last line: one JSON object.
set -euo pipefail
root="$PHOTOHEAD_ROOT"
build="$PHOTOHEAD_BUILD_DIR"
shared="${PHOTOHEAD_SHARED_DIR:-$root/../shared}"
count="${1:-20}"
bin="$build/bench/landmarks/landmarks_bench"
if [ ! -x "$bin" ]; then
  cmake --build "$build" --target landmarks_bench >&2
fi
demo="$root/.cache/npm/node_modules/@vladmandic/face-api/demo"
data="$root/tests/landmarks/data"
tmp="$(mktemp -d)"
trap 'rm -rf "$tmp"' EXIT

echo "== equivalence (C++ vs face-api in Node, px at 112x112)" >&2
"$bin" equivalence "$demo"/sample*.jpg "$data/front.jpg" "$data/two_faces.jpg" "$data/turned.jpg" | tee "$tmp/eq.json"

echo "== synthetic renders ($count)" >&2
if [ -f "$shared/datasets/ict-facekit/generic_neutral_mesh.obj" ] && "$bin" synthetic 1 "$shared" > /dev/null 2>&1; then
  "$bin" synthetic "$count" "$shared" | tee "$tmp/syn.json"
else
  echo "SKIP: synthetic renders need ../shared/datasets/ict-facekit and the synth library" >&2
  echo '{"skipped": true}' > "$tmp/syn.json"
fi

echo "== timing on a 12-megapixel photo (one thread)" >&2
"$bin" make-12mp "$demo/sample3.jpg" "$tmp/12mp.jpg"
"$bin" timing "$tmp/12mp.jpg" 3 | tee "$tmp/time.json"

python3 - "$tmp" <<'PY'
import json, sys, os
d = sys.argv[1]
eq = json.load(open(os.path.join(d, "eq.json")))
syn = json.load(open(os.path.join(d, "syn.json")))
t = json.load(open(os.path.join(d, "time.json")))
out = {"equivalence_mean_px": eq["mean_px"], "equivalence_crops": eq["crops"],
       "equivalence_worst_crop_px": eq["worst_crop_mean_px"]}
if "configs" in syn:
    c = syn["configs"]
    out["synthetic_nme"] = c["default"]["nme"]
    out["synthetic_photos"] = syn["photos"]
    for k in ("nme_jaw", "nme_jaw_outline", "nme_eyes", "nme_mouth", "yaw_abs_err_deg",
              "pitch_abs_err_deg", "pitch_bias_deg", "roll_abs_err_deg"):
        out["synthetic_" + k] = round(c["default"][k], 5)
    out["synthetic_nme_by_config"] = {k: round(v["nme"], 5) for k, v in c.items()}
    out["synthetic_nme_jaw_by_config"] = {k: round(v["nme_jaw"], 5) for k, v in c.items()}
    # Jaw points' distance to the true jaw polyline: what the snap changes, free of the
    # renderer's along-the-outline jaw convention.
    out["synthetic_nme_jaw_outline_by_config"] = {k: round(v["nme_jaw_outline"], 5)
                                                  for k, v in c.items()}
    out["synthetic_landmarks_ms_by_config"] = {k: round(v["landmarks_ms"], 1) for k, v in c.items()}
else:
    out["synthetic_nme"] = None
out["decode_ms"] = t["decode_ms"]
out["detect_ms"] = t["detect_ms"]
out["landmarks_ms"] = t["landmarks_ms"]
out["photo_pixels"] = t["width"] * t["height"]
out["net_ms"] = t["net_ms"]            # one 112x112 forward pass, wall
out["net_cpu_ms"] = t["net_cpu_ms"]    # the same, CPU time (steadier on a shared machine)
out["detect_plus_landmarks_cpu_ms"] = t["run_cpu_ms"]
print(json.dumps(out))
PY
