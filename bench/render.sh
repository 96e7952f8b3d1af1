#!/usr/bin/env bash
# bench/run render [SIZE] [TRIANGLES]: renderMesh timings on a head-sized ~20k-triangle sphere
# (orthographic, fills ~65% of the frame), one thread. CPU time is the stable figure on a
# shared machine; wall time is reported too. Last line: one JSON object.
set -euo pipefail
bin="$PHOTOHEAD_BUILD_DIR/bench/render/render_bench"
if [ ! -x "$bin" ]; then
  echo "build it first: cmake --build $PHOTOHEAD_BUILD_DIR --target render_bench" >&2
  exit 1
fi
size="${1:-1024}"
tris="${2:-20000}"
lines=()
for spec in "1 visibility" "1 flat" "1 textured" "2 textured" "3 textured"; do
  set -- $spec
  line="$("$bin" "$size" "$tris" 10 "$1" "$2")"
  echo "$line"
  lines+=("$line")
done
# One JSON object keyed by "<mode>_ss<k>".
printf '%s\n' "${lines[@]}" | python3 -c '
import json, sys
out = {}
for l in sys.stdin:
    d = json.loads(l)
    out["%s_ss%d_median_cpu_ms" % (d["mode"], d["supersample"])] = d["median_cpu_ms"]
    out["%s_ss%d_median_wall_ms" % (d["mode"], d["supersample"])] = d["median_wall_ms"]
    out["size"] = d["size"]; out["triangles"] = d["triangles"]
print(json.dumps(out))'
