#!/usr/bin/env bash
# The README's main job on embedded defaults: setup and build, then start `photohead serve` on
# localhost (SQLite store and data folder under OUT), submit the sample pair through the API,
# print the URL of its review page, and keep serving until interrupted.
#   bash deploy/main.sh [OUT] [--port PORT] [--exit-when-done]
# --exit-when-done stops the service once the head is built (CI); the exit status is 0 only
# when the head reached awaiting_review.
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
out="$root/out"
port=8080
exit_when_done=0
while [ $# -gt 0 ]; do
  case "$1" in
    --port) port="$2"; shift 2 ;;
    --exit-when-done) exit_when_done=1; shift ;;
    -*) echo "unknown option $1" >&2; exit 2 ;;
    *) out="$1"; shift ;;
  esac
done
bash "$root/deploy/build.sh"
mkdir -p "$out"
bin="${PHOTOHEAD_BUILD_DIR:-$root/build}/api/photohead"

# The sample pair: the synthetic generator's front and profile photos of a deformed template
# head (the pair `photohead demo` builds).
"$bin" synth --out "$out/sample" --seed 7 --width 960 --height 1200 --format jpg >/dev/null

"$bin" serve --port "$port" --data "$out/data" >"$out/serve.log" 2>&1 &
server=$!
trap 'kill "$server" 2>/dev/null; wait "$server" 2>/dev/null || true' EXIT INT TERM
base=""
for _ in $(seq 1 600); do
  base="$(grep -o 'http://127.0.0.1:[0-9]*' "$out/serve.log" | head -n 1 || true)"
  [ -n "$base" ] && break
  kill -0 "$server" 2>/dev/null || { cat "$out/serve.log" >&2; exit 1; }
  sleep 0.1
done
[ -n "$base" ] || { echo "photohead serve did not start" >&2; exit 1; }
echo "service: $base/ (log $out/serve.log, data $out/data)"

# Submit through the API; the idempotency key makes a rerun find the same head.
created="$(curl -sS -X POST "$base/v1/heads" -H "Idempotency-Key: main-sample-$(sha256sum "$out/sample/front.jpg" | cut -c1-16)" \
  -F "front=@$out/sample/front.jpg;type=image/jpeg" -F "profile=@$out/sample/profile.jpg;type=image/jpeg")"
id="$(python3 -c 'import json,sys; print(json.loads(sys.argv[1])["id"])' "$created")"
echo "submitted the sample pair: head $id"
state=""
for _ in $(seq 1 1800); do
  state="$(curl -sS "$base/v1/heads/$id" | python3 -c 'import json,sys; h=json.load(sys.stdin); print(h["state"] + (":" + h["error"]["code"] if "error" in h else ""))')"
  case "$state" in queued|processing) sleep 0.5 ;; *) break ;; esac
done
echo "head $id: $state"
echo "review page: $base/review.html?id=$id"
echo "upload page: $base/"
if [ "$exit_when_done" = 1 ]; then
  [ "$state" = "awaiting_review" ] || [ "$state" = "approved" ]
  exit $?
fi
echo "serving until interrupted (Ctrl-C)"
wait "$server"
