#!/usr/bin/env bash
# The test suite, as CI runs it: rustfmt and clippy, unit and GPU tests on lavapipe, then
# the inspector in a real window under Xvfb (it draws frames, saves the whole window and
# exits 0), then the web build in headless Chromium (scripts/web_test.py), whose render of
# the default scene on Dawn (SwiftShader) must match lavapipe's.
set -euo pipefail
cd "$(dirname "$0")/.."
# Each step's wall time is printed when it ends, and all of them at the end (CI allows 90
# minutes on 2 cores; the closing notes of the issues quote these lines).
steps=()
step_start=$SECONDS
step_name=setup
step() {
  steps+=("$(printf '%5d s  %s' $((SECONDS - step_start)) "$step_name")")
  echo "== ${steps[-1]}"
  step_name=$1
  step_start=$SECONDS
}
trap 'step done; printf "%s\n" "step times:" "${steps[@]}"' EXIT
scripts/setup.sh
. scripts/env.sh
step "rustfmt and clippy"

# The gates: formatting, then clippy with warnings denied (the lint set is the root
# Cargo.toml's [workspace.lints]).
cargo fmt --all -- --check
cargo clippy --workspace --all-targets --locked -- -D warnings
# The crates the web build compiles, for wasm32 (their browser-only code and cfgs).
cargo clippy --locked --target wasm32-unknown-unknown --lib \
  -p proxygi-web -p proxygi-inspector -p proxygi-passes -p proxygi-scene -- -D warnings
# fuzz/ is a workspace of its own (cargo-fuzz) and carries a copy of the lint set.
lints() { awk '/^\[/ { inside = /^\[workspace\.lints/ } inside' "$1"; }
diff <(lints Cargo.toml) <(lints fuzz/Cargo.toml) >/dev/null \
  || { echo "fuzz/Cargo.toml's [workspace.lints] differs from Cargo.toml's" >&2; exit 1; }

# Property tests draw their cases from a fixed seed, so a run is reproducible; set
# PROPTEST_RNG_SEED to explore other cases.
export PROPTEST_RNG_SEED="${PROPTEST_RNG_SEED:-2007}"
step "cargo test"
cargo test --workspace --locked
step "the inspector under Xvfb"

shot=target/ci/inspector.png
mkdir -p target/ci
rm -f "$shot"
xvfb-run -a -s "-screen 0 1600x1000x24" \
  target/debug/proxygi --screenshot "$shot" --quit-after-frames 30
test -s "$shot" || { echo "the inspector wrote no screenshot" >&2; exit 1; }
echo "inspector screenshot: $shot"

# The browser: the inspector draws frames on Dawn's WebGPU (SwiftShader) without an error
# and its screenshot is not blank; then the default scene's final image, rendered by the
# page offscreen and by `proxygi render` on lavapipe, compared with FLIP. The two WebGPU
# implementations compile the same WGSL, so a construct only one accepts fails here.
step "the web build"
scripts/web.sh
step "the browser checks"
size=256
rm -f target/ci/web.png target/ci/web-render.png target/ci/native-render.png
target/browser-venv/bin/python scripts/web_test.py target/web target/ci/web.png \
  target/ci/web-render.png "${size}x${size}"
target/debug/proxygi render --width "$size" --height "$size" --receiver-scale 4 \
  --out target/ci/native-render.png
target/debug/proxygi compare target/ci/web-render.png target/ci/native-render.png \
  --max-mean-flip 0.02 --error-map target/ci/web-flip.png
