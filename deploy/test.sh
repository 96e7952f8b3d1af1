#!/usr/bin/env bash
# The README's test command: setup, build, then every test under ctest.
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
bash "$root/deploy/build.sh"
cd "${PHOTOHEAD_BUILD_DIR:-$root/build}"
ctest --output-on-failure -j2 --timeout 900
