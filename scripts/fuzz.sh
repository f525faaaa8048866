#!/usr/bin/env bash
# Runs every cargo-fuzz target in fuzz/ for a bounded effort. Installs cargo-fuzz (pinned)
# and the nightly toolchain when missing.
#
#   scripts/fuzz.sh [seconds]          explore: each target for [seconds] (default 30), with a
#                                      fresh random seed each time
#   scripts/fuzz.sh --runs N [--seed S]  reproduce: each target for exactly N inputs from seed
#                                      S (default 1), so two runs on one build fuzz the same
#                                      inputs; CI uses this, so a red CI replays on any
#                                      machine with the same sources and toolchain (only the
#                                      5-minute cap per target, -max_total_time, could cut a
#                                      slow machine's run short)
#
# Fails on any crash (a panic, caught by the loaders or not, or a sanitizer report), hang
# (an input running longer than -timeout) or out-of-memory (-rss_limit_mb). Each failing
# input is saved under fuzz/artifacts/<target>/ and the command that replays it is printed.
# The checked-in corpus fuzz/corpus/<target>/ seeds each run and is left unchanged (the
# replay test crates/scene/tests/fuzz_corpus.rs keeps those inputs fixed); what the fuzzer
# adds goes to a scratch folder under fuzz/target/, emptied first in --runs mode.
set -euo pipefail
cd "$(dirname "$0")/.."
[ -f "$HOME/.cargo/env" ] && . "$HOME/.cargo/env"

usage() { echo "usage: scripts/fuzz.sh [seconds] | --runs N [--seed S]" >&2; exit 2; }
number() { case "$1" in '' | *[!0-9]*) usage ;; esac; }
seconds=30
runs=""
seed=1
while [ $# -gt 0 ]; do
  case "$1" in
    --runs) [ $# -ge 2 ] || usage; number "$2"; runs="$2"; shift 2 ;;
    --seed) [ $# -ge 2 ] || usage; number "$2"; seed="$2"; shift 2 ;;
    *) number "$1"; seconds="$1"; shift ;;
  esac
done
if [ -n "$runs" ]; then
  budget=(-runs="$runs" -seed="$seed" -max_total_time=300)
  effort="$runs inputs from seed $seed"
else
  budget=(-max_total_time="$seconds")
  effort="${seconds}s"
fi
CARGO_FUZZ_VERSION=0.13.2
TIMEOUT_S=10      # one input running longer than this is a hang
RSS_LIMIT_MB=2048 # the fuzzer's memory above this (or one allocation above it) is an OOM

# libfuzzer-sys compiles libFuzzer (C++).
if ! command -v c++ >/dev/null 2>&1; then
  if [ "$(id -u)" -ne 0 ]; then
    echo "fuzz: a C++ compiler is needed to build libFuzzer: run as root apt-get install -y g++" >&2
    exit 1
  fi
  echo "fuzz: installing g++ (libFuzzer is C++)"
  DEBIAN_FRONTEND=noninteractive apt-get install -y -qq --no-install-recommends g++ \
    || { apt-get update -qq && DEBIAN_FRONTEND=noninteractive apt-get install -y -qq --no-install-recommends g++; }
fi
if [ "$(cargo fuzz --version 2>/dev/null)" != "cargo-fuzz $CARGO_FUZZ_VERSION" ]; then
  echo "fuzz: installing cargo-fuzz $CARGO_FUZZ_VERSION"
  cargo install cargo-fuzz --version "$CARGO_FUZZ_VERSION" --locked
fi
# cargo-fuzz passes -Z flags (the sanitizer, coverage instrumentation): nightly, or stable
# with RUSTC_BOOTSTRAP=1 where no nightly can be downloaded (stable ships the sanitizer
# runtimes too).
if rustup run nightly rustc --version >/dev/null 2>&1 \
  || { echo "fuzz: installing the nightly toolchain" && rustup toolchain install nightly --profile minimal; }; then
  fuzz=(cargo +nightly fuzz)
else
  echo "fuzz: no nightly toolchain could be installed; using stable with RUSTC_BOOTSTRAP=1" >&2
  export RUSTC_BOOTSTRAP=1
  fuzz=(cargo fuzz)
fi

targets=$("${fuzz[@]}" list)
echo "fuzz: building $(echo "$targets" | wc -w) targets (release, AddressSanitizer)"
"${fuzz[@]}" build -O

scratch=fuzz/target/scratch-corpus
failed=()
summary=()
for target in $targets; do
  artifacts="fuzz/artifacts/$target"
  # A reproducible run starts from the checked-in corpus alone.
  if [ -n "$runs" ]; then rm -rf "${scratch:?}/$target"; fi
  mkdir -p "$scratch/$target" "$artifacts"
  log="fuzz/target/fuzz-$target.log"
  before=$(ls "$artifacts")
  echo "fuzz: $target, $effort"
  # libFuzzer writes new inputs to the first corpus folder (the scratch one) and only reads
  # the others; cargo fuzz saves failing inputs under fuzz/artifacts/<target>/.
  set +e
  "${fuzz[@]}" run -O "$target" "$scratch/$target" "fuzz/corpus/$target" -- \
    "${budget[@]}" -timeout="$TIMEOUT_S" -rss_limit_mb="$RSS_LIMIT_MB" \
    -print_final_stats=1 >"$log" 2>&1
  rc=$?
  set -e
  executed=$(sed -n 's/^stat::number_of_executed_units: *//p' "$log" | tail -n 1)
  summary+=("$target: ${executed:-?} inputs, exit $rc")
  if [ "$rc" -ne 0 ]; then
    failed+=("$target")
    echo "fuzz: $target FAILED (exit $rc); the fuzzer's report:" >&2
    # The sanitizer's or libFuzzer's verdict (crash, timeout, out-of-memory), and each
    # panic with its message on the next line.
    report=$(awk '/^==[0-9]+==|^SUMMARY:/ { print } /panicked at/ { print; getline; print }' "$log" | head -n 20)
    if [ -n "$report" ]; then echo "$report" >&2; else tail -n 40 "$log" >&2; fi
    for input in $(ls "$artifacts"); do
      if ! grep -qxF "$input" <<<"$before"; then
        echo "  saved $artifacts/$input; replay: cargo +nightly fuzz run -O $target $artifacts/$input" >&2
      fi
    done
    echo "  full log: $log" >&2
  fi
done

echo "fuzz summary:"
printf '  %s\n' "${summary[@]}"
if [ "${#failed[@]}" -ne 0 ]; then
  echo "fuzz: failing targets: ${failed[*]}" >&2
  exit 1
fi
echo "fuzz: no crash, hang or out-of-memory in $(echo "$targets" | wc -w) targets"
