#!/usr/bin/env bash
# The main job: the inspector on the embedded default scene. Without a display (no
# DISPLAY or WAYLAND_DISPLAY), proxygi renders the default scene headless to
# proxygi-default.png instead. Extra arguments go to proxygi (see README).
set -euo pipefail
cd "$(dirname "$0")/.."
scripts/setup.sh
. scripts/env.sh
cargo build --release --locked -p proxygi-app
exec target/release/proxygi "$@"
