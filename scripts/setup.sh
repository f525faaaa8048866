#!/usr/bin/env bash
# Installs what proxygi needs at run time on Debian 12: Mesa's software Vulkan driver
# (lavapipe) so wgpu has an adapter without a GPU, and an X server for the window under
# Xvfb. Nothing is linked at build time (wgpu and winit load these libraries at run time),
# so no -dev packages are needed. For the browser tests (scripts/web_test.py): Chromium
# and, in target/browser-venv, Playwright (which drives Debian's Chromium, no browser
# download) and Pillow. Safe to run repeatedly; needs root for apt-get.
set -euo pipefail
cd "$(dirname "$0")/.."

packages=(mesa-vulkan-drivers libvulkan1 xvfb xauth libxkbcommon-x11-0 libxcursor1 libxrandr2 libxi6 libx11-xcb1
  chromium python3-venv)
missing=()
for p in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if [ ${#missing[@]} -gt 0 ]; then
  if [ "$(id -u)" -ne 0 ]; then
    echo "proxygi needs these Debian packages: ${missing[*]}" >&2
    echo "run as root: apt-get install -y ${missing[*]}" >&2
    exit 1
  fi
  export DEBIAN_FRONTEND=noninteractive
  apt-get update -qq
  apt-get install -y -qq --no-install-recommends "${missing[@]}"
fi

if ! command -v cargo >/dev/null 2>&1; then
  [ -f "$HOME/.cargo/env" ] && . "$HOME/.cargo/env"
fi
if ! command -v cargo >/dev/null 2>&1; then
  echo "installing Rust with rustup" >&2
  curl --proto '=https' --tlsv1.2 -sSf https://sh.rustup.rs | sh -s -- -y --profile minimal --default-toolchain 1.95.0
  . "$HOME/.cargo/env"
fi

# scripts/test.sh's gates need rustfmt and clippy, which rustup's minimal profile leaves out.
for component in rustfmt clippy; do
  tool="cargo-${component/rustfmt/fmt}"
  command -v "$tool" >/dev/null 2>&1 && "$tool" --version >/dev/null 2>&1 && continue
  if ! command -v rustup >/dev/null 2>&1; then
    echo "proxygi's checks need $component; install it with your Rust toolchain" >&2
    exit 1
  fi
  echo "installing the $component component" >&2
  rustup component add "$component"
done

# scripts/test.sh's wasm32 clippy gate and scripts/web.sh build for the browser.
if command -v rustup >/dev/null 2>&1 && ! rustup target list --installed | grep -qx wasm32-unknown-unknown; then
  echo "installing the wasm32-unknown-unknown target" >&2
  rustup target add wasm32-unknown-unknown
fi

# Playwright and Pillow for the browser tests, pinned, in a virtual environment of their own
# (Debian's Python refuses `pip install` outside one).
venv=target/browser-venv
if ! "$venv/bin/python" -c "import playwright, PIL" >/dev/null 2>&1; then
  echo "installing Playwright and Pillow into $venv" >&2
  mkdir -p target
  /usr/bin/python3 -m venv "$venv"
  "$venv/bin/pip" install --quiet playwright==1.66.0 pillow==13.0.0
fi
