#!/usr/bin/env bash
# UI frame time with the solver running: the release editor on the built-in scene in a
# 1280×720 window under Xvfb, solving 400 iterations (and playing, with --play), quits after
# 20 s and prints UI frame CPU figures. Needs Xvfb and lavapipe (see .ci/run).
set -euo pipefail
cd "$(dirname "$0")/.."
cargo build --release --quiet
dir=$(mktemp -d)
trap 'kill $xvfb 2>/dev/null || true; rm -rf "$dir"' EXIT
printf '(solve: (iterations: 400, tolerance: 0.0))\n' > "$dir/long.ron"
display=":$((100 + $$ % 400))"
Xvfb "$display" -screen 0 1280x720x24 -nolisten tcp >/dev/null 2>&1 & xvfb=$!
sleep 1
mkdir -m 700 "$dir/xdg"
DISPLAY=$display XDG_RUNTIME_DIR=$dir/xdg TANGENT_CONFIG_DIR=$dir/config \
  target/release/tangent --settings "$dir/long.ron" --solve --quit-after 20 "$@" | grep 'ui frames'
