#!/usr/bin/env bash
# The inspector in a browser: builds crates/web for wasm32-unknown-unknown (eframe's web
# runner on WebGPU) and writes a static site to target/web/ (index.html, the JS glue from
# wasm-bindgen, the .wasm). `scripts/web.sh serve [PORT]` then serves it on
# http://127.0.0.1:PORT/ (default 8080) for a browser on this machine.
# Installs the wasm target and wasm-bindgen-cli (the version of the `wasm-bindgen` crate
# in Cargo.lock, which the JS glue must match) when missing.
set -euo pipefail
cd "$(dirname "$0")/.."
if ! command -v cargo >/dev/null 2>&1 && [ -f "$HOME/.cargo/env" ]; then
  . "$HOME/.cargo/env"
fi

if ! rustup target list --installed | grep -qx wasm32-unknown-unknown; then
  echo "installing the wasm32-unknown-unknown target" >&2
  rustup target add wasm32-unknown-unknown
fi
version=$(awk '$0 == "name = \"wasm-bindgen\"" { getline; gsub(/version = |"/, ""); print; exit }' Cargo.lock)
if [ "$(wasm-bindgen --version 2>/dev/null | cut -d' ' -f2)" != "$version" ]; then
  echo "installing wasm-bindgen-cli $version" >&2
  # Only the `wasm-bindgen` binary, without TLS (its test runner downloads; ours is
  # Playwright): 3 minutes to build instead of 6. With its own lock file first; a registry
  # mirror that lacks one of the versions locked there (seen: webpki-roots) gets a fresh
  # resolution instead.
  install=(cargo install wasm-bindgen-cli --version "$version" --no-default-features --bin wasm-bindgen)
  "${install[@]}" --locked || "${install[@]}"
fi

cargo build --release --locked --target wasm32-unknown-unknown -p proxygi-web
site=target/web
rm -rf "$site"
mkdir -p "$site"
wasm-bindgen --target web --no-typescript --out-dir "$site" \
  target/wasm32-unknown-unknown/release/proxygi_web.wasm
cp crates/web/index.html "$site/"
echo "web build: $site ($(du -sh "$site" | cut -f1))"

if [ "${1:-}" = serve ]; then
  port="${2:-8080}"
  echo "serving http://127.0.0.1:$port/ (Chromium on Linux: --enable-unsafe-webgpu --enable-features=Vulkan)"
  exec python3 -m http.server --bind 127.0.0.1 --directory "$site" "$port"
fi
