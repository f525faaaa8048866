#!/usr/bin/env bash
# The test suite, as CI runs it: rustfmt and clippy, unit and GPU tests on lavapipe, then
# the inspector in a real window under Xvfb (it draws frames, saves the whole window and
# exits 0).
set -euo pipefail
cd "$(dirname "$0")/.."
scripts/setup.sh
. scripts/env.sh

# The gates: formatting, then clippy with warnings denied (the lint set is the root
# Cargo.toml's [workspace.lints]).
cargo fmt --all -- --check
cargo clippy --workspace --all-targets --locked -- -D warnings
# fuzz/ is a workspace of its own (cargo-fuzz) and carries a copy of the lint set.
lints() { awk '/^\[/ { inside = /^\[workspace\.lints/ } inside' "$1"; }
diff <(lints Cargo.toml) <(lints fuzz/Cargo.toml) >/dev/null \
  || { echo "fuzz/Cargo.toml's [workspace.lints] differs from Cargo.toml's" >&2; exit 1; }

# Property tests draw their cases from a fixed seed, so a run is reproducible; set
# PROPTEST_RNG_SEED to explore other cases.
export PROPTEST_RNG_SEED="${PROPTEST_RNG_SEED:-2007}"
cargo test --workspace --locked

shot=target/ci/inspector.png
mkdir -p target/ci
rm -f "$shot"
xvfb-run -a -s "-screen 0 1600x1000x24" \
  target/debug/proxygi --screenshot "$shot" --quit-after-frames 30
test -s "$shot" || { echo "the inspector wrote no screenshot" >&2; exit 1; }
echo "inspector screenshot: $shot"
