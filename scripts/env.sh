# Sourced by the scripts: the run-time environment for wgpu on lavapipe.
[ -f "$HOME/.cargo/env" ] && . "$HOME/.cargo/env"
# Pin Vulkan: the GL fallback lacks float32 blending and filtering.
export WGPU_BACKEND="${WGPU_BACKEND:-vulkan}"
if [ -z "${XDG_RUNTIME_DIR:-}" ]; then
  XDG_RUNTIME_DIR="$(mktemp -d /tmp/proxygi-xdg.XXXXXX)"
  chmod 700 "$XDG_RUNTIME_DIR"
  export XDG_RUNTIME_DIR
fi
