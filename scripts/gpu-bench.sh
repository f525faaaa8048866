#!/usr/bin/env bash
# The benchmark on a GPU machine that reaches no package registry: runs a release binary
# built elsewhere and copied over, brings the Vulkan loader when the machine lacks one,
# checks that a GPU (not a CPU rasterizer) runs it, and writes into OUTDIR
#
#   adapter.txt         the adapter (and nvidia-smi's view of the GPU, where it exists)
#   bench.json          `proxygi bench --json` (runs, ratios, accumulation comparison, crowd)
#   bench.log           its progress (one line per run)
#   figures-report.md   `proxygi figures`' report.md (Fig. 6's timings among its numbers)
#   figures.log         its progress
#   figures.tar.gz      the figures' images
#   summary.txt         the adapter, the ratios, the time each step took
#
# in under 6 minutes (every step has a timeout; `figures` falls back to --quick when the full
# run does not fit). At most 8 files, so that all of them come back from a device machine.
#
# Usage:
#   scripts/gpu-bench.sh --bundle-loader          (here, before copying: see below)
#   scripts/gpu-bench.sh [--quick] [--allow-cpu] OUTDIR
#
#   --quick      small sizes and few frames (`bench --quick`, `figures --quick`; seconds)
#   --allow-cpu  run on a CPU adapter too (lavapipe: for testing this script)
#
# Extra arguments of `bench`: $PROXYGI_BENCH_ARGS (e.g. "--reps 5" where the default 10 do not
# fit the time). The binary: $PROXYGI_BIN, else target/release/proxygi (build it with
# `cargo build --release -p proxygi-app` on a machine of the same architecture).
#
# The Vulkan loader: when `ldconfig -p` lists no libvulkan.so.1, the script puts the folder
# $PROXYGI_VULKAN_DIR (default target/vulkan-loader) on LD_LIBRARY_PATH. `--bundle-loader`
# fills that folder on a machine that has the loader: libvulkan.so.1 from the Debian package
# libvulkan1, and libGLdispatch.so.0 (libglvnd0), which NVIDIA's Vulkan driver links against.
# Both live under target/, which git ignores; name them in what travels, e.g. for the device
# tool: carry ["target/release/proxygi", "target/vulkan-loader"]. When the driver's ICD is not
# found in the usual places, the script points VK_DRIVER_FILES at NVIDIA's
# (/usr/local/nvidia/share/vulkan/icd.d/nvidia_icd.json) where that exists.
set -euo pipefail

root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
loader_dir="${PROXYGI_VULKAN_DIR:-$root/target/vulkan-loader}"

die() {
  echo "gpu-bench: $*" >&2
  exit 1
}

# The file behind the first library `name` that ldconfig lists.
system_library() {
  ldconfig -p | awk -v n="$1" '$1 == n { print $NF; exit }'
}

bundle_loader() {
  mkdir -p "$loader_dir"
  for lib in libvulkan.so.1 libGLdispatch.so.0; do
    local path
    path="$(system_library "$lib")"
    [ -n "$path" ] || die "no $lib on this machine to bundle (install libvulkan1 and libglvnd0)"
    cp -L "$path" "$loader_dir/$lib"
    echo "bundled $path -> $loader_dir/$lib"
  done
}

quick=0
allow_cpu=0
out=""
while [ $# -gt 0 ]; do
  case "$1" in
    --bundle-loader)
      bundle_loader
      exit 0
      ;;
    --quick) quick=1 ;;
    --allow-cpu) allow_cpu=1 ;;
    -h | --help)
      sed -n '2,/^set -euo/p' "${BASH_SOURCE[0]}" | sed '$d; s/^# \{0,1\}//'
      exit 0
      ;;
    -*) die "unknown option $1 (see --help)" ;;
    *)
      [ -z "$out" ] || die "one OUTDIR only (got $out and $1)"
      out="$1"
      ;;
  esac
  shift
done
[ -n "$out" ] || die "usage: scripts/gpu-bench.sh [--quick] [--allow-cpu] OUTDIR (see --help)"

bin="${PROXYGI_BIN:-$root/target/release/proxygi}"
[ -x "$bin" ] || die "no executable proxygi at $bin: build it with 'cargo build --release -p proxygi-app' and copy it here, or set PROXYGI_BIN"
mkdir -p "$out"
out="$(cd "$out" && pwd)"

# wgpu on Vulkan, a private XDG_RUNTIME_DIR (as the other scripts).
# shellcheck source=env.sh
. "$root/scripts/env.sh"

if [ -z "$(system_library libvulkan.so.1)" ]; then
  [ -f "$loader_dir/libvulkan.so.1" ] ||
    die "this machine has no Vulkan loader and $loader_dir has none: run 'scripts/gpu-bench.sh --bundle-loader' where one is installed and copy that folder along (or set PROXYGI_VULKAN_DIR)"
  export LD_LIBRARY_PATH="$loader_dir${LD_LIBRARY_PATH:+:$LD_LIBRARY_PATH}"
  echo "gpu-bench: using the bundled Vulkan loader in $loader_dir" >&2
fi
nvidia_icd=/usr/local/nvidia/share/vulkan/icd.d/nvidia_icd.json
if [ -z "${VK_DRIVER_FILES:-}${VK_ICD_FILENAMES:-}" ] && [ -f "$nvidia_icd" ] &&
  ! ls /usr/share/vulkan/icd.d/nvidia* /etc/vulkan/icd.d/nvidia* >/dev/null 2>&1; then
  export VK_DRIVER_FILES="$nvidia_icd"
  echo "gpu-bench: using NVIDIA's Vulkan driver manifest $nvidia_icd" >&2
fi

# Every step gets at most its own limit and what is left of the whole budget.
budget=330
step_times=()
run_step() { # name limit outfile errfile command...
  local name="$1" limit="$2" stdout="$3" stderr="$4"
  shift 4
  local left=$((budget - SECONDS))
  [ "$limit" -le "$left" ] || limit="$left"
  if [ "$limit" -lt 5 ]; then
    echo "gpu-bench: no time left for $name" >&2
    step_times+=("$name: skipped (no time left)")
    return 124
  fi
  local start=$SECONDS status=0
  echo "gpu-bench: $name (at most ${limit} s)" >&2
  timeout --kill-after=5 "$limit" "$@" >"$stdout" 2>"$stderr" || status=$?
  step_times+=("$name: $((SECONDS - start)) s, exit $status")
  return "$status"
}

# 1. The adapter: one small frame names it.
check_png="$(mktemp --suffix=.png)"
if ! run_step "adapter check" 60 /dev/null "$out/adapter.txt" \
  "$bin" render --width 64 --height 64 --out "$check_png"; then
  cat "$out/adapter.txt" >&2
  die "rendering a test frame failed (no usable Vulkan adapter?): see $out/adapter.txt"
fi
rm -f "$check_png"
adapter="$(sed -n 's/^wrote .* s) on \(.*\)$/\1/p' "$out/adapter.txt" | head -n 1)"
[ -n "$adapter" ] || die "the test frame names no adapter: see $out/adapter.txt"
echo "gpu-bench: adapter: $adapter" >&2
if command -v nvidia-smi >/dev/null 2>&1; then
  nvidia-smi --query-gpu=name,driver_version,memory.total --format=csv >>"$out/adapter.txt" 2>&1 || true
fi
if echo "$adapter" | grep -qiE 'llvmpipe|lavapipe|swiftshader|softpipe'; then
  [ "$allow_cpu" = 1 ] || die "the adapter is a CPU rasterizer ($adapter): the GPU's Vulkan driver was not found (pass --allow-cpu to run anyway)"
  echo "gpu-bench: warning: CPU adapter, timings are not a GPU's" >&2
fi

# 2. The benchmark.
bench_args=(bench --json)
[ "$quick" = 1 ] && bench_args+=(--quick)
# shellcheck disable=SC2206 # word splitting is the point
bench_args+=(${PROXYGI_BENCH_ARGS:-})
bench_status=0
run_step "bench" 170 "$out/bench.json" "$out/bench.log" "$bin" "${bench_args[@]}" || bench_status=$?
if [ "$bench_status" = 0 ] && grep -q '"adapter_type": "Cpu"' "$out/bench.json" && [ "$allow_cpu" = 0 ]; then
  die "bench ran on a CPU adapter (see $out/bench.json)"
fi

# 3. The figures (report.md holds their timings): the full run where it fits, else --quick.
figures_dir="$(mktemp -d)"
figures_status=0
if [ "$quick" = 1 ]; then
  run_step "figures --quick" 120 /dev/null "$out/figures.log" \
    "$bin" figures --quick --out "$figures_dir" || figures_status=$?
else
  run_step "figures" 150 /dev/null "$out/figures.log" "$bin" figures --out "$figures_dir" || figures_status=$?
  if [ "$figures_status" != 0 ]; then
    echo "gpu-bench: the full figures did not finish (exit $figures_status); trying --quick" >&2
    rm -rf "$figures_dir" && figures_dir="$(mktemp -d)"
    figures_status=0
    run_step "figures --quick" 60 /dev/null "$out/figures.log" \
      "$bin" figures --quick --out "$figures_dir" || figures_status=$?
  fi
fi
if [ -f "$figures_dir/report.md" ]; then
  cp "$figures_dir/report.md" "$out/figures-report.md"
  tar -czf "$out/figures.tar.gz" -C "$figures_dir" .
fi
rm -rf "$figures_dir"

{
  echo "adapter: $adapter"
  [ "$quick" = 1 ] && echo "configuration: --quick"
  printf '%s\n' "${step_times[@]}"
  if [ "$bench_status" = 0 ]; then
    echo "ratios (bench.json):"
    sed -n '/^  "ratios": {/,/^  }/p' "$out/bench.json"
    sed -n '/^  "accumulation_comparison": {/,/^  }/p' "$out/bench.json" | grep -E '_ms_median|speedup'
  fi
} >"$out/summary.txt"
cat "$out/summary.txt"
echo "gpu-bench: wrote $out in $SECONDS s" >&2
[ "$bench_status" = 0 ] || die "bench failed (exit $bench_status): see $out/bench.log"
[ "$figures_status" = 0 ] || die "figures failed (exit $figures_status): see $out/figures.log"
