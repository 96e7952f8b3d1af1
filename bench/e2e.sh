#!/usr/bin/env bash
# bench/run e2e [--runs N] [--batch-heads N]: end-to-end speed, memory and batch throughput.
#  - speed: median wall time of `photohead build` on a pair of 12-megapixel JPEGs (3000x4000,
#    rendered by `photohead synth`), 2048^2 texture, full rig, --threads 1; peak RSS from
#    /usr/bin/time; each stage's share from the report's timings.
#  - throughput: `photohead batch --jobs 2 --texture-size 1024` over distinct synthetic pairs.
#  - accuracy (when ../shared is present): e2e_bench on ICT-FaceKit renders with detected
#    landmarks (bench/e2e/e2e_bench.cpp).
# Last line: JSON with wall_s_median, peak_rss_mb, batch_heads_per_min, stage shares and, when
# ../shared is present, e2e_median_mm and prior_only_median_mm (the shape prior's stage 1 alone on
# the same in-model people, e2e_bench --prior model).
set -euo pipefail
runs=5
batch_heads=40
while [ $# -gt 0 ]; do
  case "$1" in
    --runs) runs="$2"; shift 2 ;;
    --batch-heads) batch_heads="$2"; shift 2 ;;
    *) echo "unknown option $1" >&2; exit 2 ;;
  esac
done
build="$PHOTOHEAD_BUILD_DIR"
exe="$build/api/photohead"
[ -x "$exe" ] || cmake --build "$build" --target photohead >&2
work="$(mktemp -d /tmp/photohead-e2e.XXXXXX)"
trap 'rm -rf "$work"' EXIT

echo "== speed: 12-megapixel pair, 2048^2 texture, one thread" >&2
"$exe" synth --out "$work/big" --seed 11 --width 3000 --height 4000 --format jpg >/dev/null
ls -la "$work/big"/front.jpg "$work/big"/profile.jpg >&2
for i in $(seq 1 "$runs"); do
  /usr/bin/time -f '%e %M' -o "$work/time_$i" "$exe" build --front "$work/big/front.jpg" \
    --profile "$work/big/profile.jpg" -o "$work/big/head_$i.glb" --report "$work/big/report_$i.json" \
    --texture-size 2048 --threads 1 --no-thumbnails >&2
done
speed_json="$(python3 - "$work" "$runs" <<'PY'
import json, statistics, sys
work, runs = sys.argv[1], int(sys.argv[2])
walls, rss, stages, setup = [], [], {}, {}
for i in range(1, runs + 1):
    w, m = open(f"{work}/time_{i}").read().split()
    walls.append(float(w)); rss.append(int(m) / 1024.0)
    rep = json.load(open(f"{work}/big/report_{i}.json"))
    for k, v in rep["timings_ms"].items():
        stages.setdefault(k, []).append(v)
    for k, v in rep.get("setup_ms", {}).items():
        setup.setdefault(k, []).append(v)
total = statistics.median(stages["total"])
share = {k: round(statistics.median(v) / total, 3) for k, v in stages.items() if k != "total"}
import os
print(json.dumps({"wall_s_median": round(statistics.median(walls), 3), "peak_rss_mb": round(max(rss), 1),
                  "pipeline_ms_median": round(total, 1), "stage_share": share,
                  "stage_ms_median": {k: round(statistics.median(v), 1) for k, v in stages.items()},
                  "setup_ms_median": {k: round(statistics.median(v), 1) for k, v in setup.items()},
                  "glb_bytes": os.path.getsize(f"{work}/big/head_1.glb")}))
PY
)"
echo "$speed_json" >&2

echo "== throughput: batch --jobs 2, 1024^2 textures, $batch_heads heads" >&2
mkdir -p "$work/batch"
echo "id,front,profile" >"$work/batch/manifest.csv"
for i in $(seq 1 "$batch_heads"); do
  "$exe" synth --out "$work/batch/p$i" --seed "$((100 + i))" --width 1200 --height 1600 --format jpg >/dev/null
  echo "h$i,p$i/front.jpg,p$i/profile.jpg" >>"$work/batch/manifest.csv"
done
start=$(date +%s.%N)
"$exe" batch "$work/batch/manifest.csv" --out "$work/batch/out" --jobs 2 --texture-size 1024 \
  --no-thumbnails --no-progress >&2 || true
end=$(date +%s.%N)
batch_json="$(python3 - "$work/batch/out/summary.json" "$start" "$end" <<'PY'
import json, sys
s = json.load(open(sys.argv[1]))
wall = float(sys.argv[3]) - float(sys.argv[2])
print(json.dumps({"batch_heads": s["total"], "batch_built": s["built"], "batch_failed": s["failed"],
                  "batch_failed_by_code": s["failed_by_code"], "batch_wall_s": round(wall, 2),
                  "batch_heads_per_min": round(s["built"] * 60.0 / wall, 1)}))
PY
)"
echo "$batch_json" >&2

acc_json='{}'
shared="${PHOTOHEAD_SHARED_DIR:-$PHOTOHEAD_ROOT/../shared}"
if [ -f "$shared/datasets/ict-facekit/generic_neutral_mesh.obj" ] && [ -x "$build/bench/e2e/e2e_bench" ]; then
  echo "== accuracy: ICT-FaceKit renders with detected landmarks" >&2
  acc_json="$(PHOTOHEAD_SHARED_DIR="$shared" "$build/bench/e2e/e2e_bench" | tail -n 1)"
  echo "== accuracy: the same people, shape prior's stage 1 alone (--prior model)" >&2
  prior_json="$(PHOTOHEAD_SHARED_DIR="$shared" "$build/bench/e2e/e2e_bench" --prior model | tail -n 1)"
  acc_json="$(python3 - "$acc_json" "$prior_json" <<'PY'
import json, sys
a, p = json.loads(sys.argv[1]), json.loads(sys.argv[2])
a["prior_only_median_mm"] = p.get("e2e_median_mm")
print(json.dumps(a))
PY
)"
else
  echo "accuracy: skipped (../shared or e2e_bench absent)" >&2
fi
python3 - "$speed_json" "$batch_json" "$acc_json" <<'PY'
import json, sys
out = {}
for a in sys.argv[1:]:
    out.update(json.loads(a))
print(json.dumps(out))
PY
