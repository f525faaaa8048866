#!/usr/bin/env bash
# Mitsuba 3 as an outside check of proxygi's Monte Carlo reference (docs/method.md, "Outside
# check: Mitsuba 3"): the same scene exported (`proxygi export --format mitsuba`), Mitsuba's
# path tracer's irradiance at the reference's own points, direct, one bounce and all bounces,
# compared within both renderers' noise (scripts/mitsuba_check.py states the rule), an
# orientation test of the environment, and the GPU frame reported beside them.
#
# Installs, once: Mitsuba 3.9.1 and numpy in target/mitsuba-venv; Debian's libllvm19,
# unpacked into target/mitsuba-llvm (no system change), for Dr.Jit's LLVM backend, which
# crashes on Debian 12's LLVM 15 ("Cannot select ... fmaximum"). Without a working LLVM
# variant it falls back to the scalar_rgb variant (far slower: fewer points and samples) and
# says so. Builds proxygi (debug) with cargo first. Needs network access for the first run.
set -euo pipefail
cd "$(dirname "$0")/.."
. scripts/env.sh

venv=target/mitsuba-venv
if ! "$venv/bin/python" -c "import mitsuba, numpy; assert mitsuba.__version__ == '3.9.1'" >/dev/null 2>&1; then
  echo "installing Mitsuba 3.9.1 and numpy into $venv" >&2
  mkdir -p target
  /usr/bin/python3 -m venv "$venv"
  "$venv/bin/pip" install --quiet mitsuba==3.9.1 numpy==2.4.6
fi

# LLVM 19 for Dr.Jit: the Debian package and those of its dependencies this machine lacks,
# unpacked side by side.
llvm=target/mitsuba-llvm
find_libllvm() { [ -d "$llvm/root" ] && find "$llvm/root" -name 'libLLVM.so.19*' -type f | head -n 1 || true; }
libllvm="$(find_libllvm)"
if [ -z "$libllvm" ] && command -v apt-get >/dev/null 2>&1; then
  candidate() { apt-cache policy libllvm19 2>/dev/null | awk '/Candidate:/ {print $2}'; }
  if { [ -z "$(candidate)" ] || [ "$(candidate)" = "(none)" ]; } && [ "$(id -u)" -eq 0 ]; then
    apt-get update -qq
  fi
  if [ -n "$(candidate)" ] && [ "$(candidate)" != "(none)" ]; then
    echo "fetching libllvm19 $(candidate) into $llvm" >&2
    mkdir -p "$llvm/debs" "$llvm/root"
    packages=(libllvm19)
    for dep in $(apt-cache depends libllvm19 | awk '$1 == "Depends:" && $2 !~ /^</ {print $2}'); do
      dpkg-query -W -f='${Status}' "$dep" 2>/dev/null | grep -q "install ok installed" || packages+=("$dep")
    done
    if (cd "$llvm/debs" && apt-get download "${packages[@]}" >/dev/null 2>&1); then
      for deb in "$llvm"/debs/*.deb; do dpkg -x "$deb" "$llvm/root"; done
    fi
    libllvm="$(find_libllvm)"
  fi
fi

variant=scalar_rgb
if [ -n "$libllvm" ]; then
  DRJIT_LIBLLVM_PATH="$(cd "$(dirname "$libllvm")" && pwd)/$(basename "$libllvm")"
  export DRJIT_LIBLLVM_PATH
  export LD_LIBRARY_PATH="$(dirname "$DRJIT_LIBLLVM_PATH")${LD_LIBRARY_PATH:+:$LD_LIBRARY_PATH}"
  # A path traced on the LLVM backend: what crashes with the wrong LLVM.
  if "$venv/bin/python" - >/dev/null 2>&1 <<'PY'
import drjit as dr
import mitsuba as mi
mi.set_variant("llvm_ad_rgb")
scene = mi.load_dict({"type": "scene", "sky": {"type": "constant"},
                      "ball": {"type": "sphere", "bsdf": {"type": "diffuse"}}})
ray = mi.RayDifferential3f(mi.Point3f(0, 3, dr.arange(mi.Float, 64) * 1e-3), mi.Vector3f(0, -1, 0))
sampler = mi.load_dict({"type": "independent"})
sampler.seed(0, 64)
value, _, _ = mi.load_dict({"type": "path", "max_depth": 3}).sample(scene, sampler, ray)
assert 0.2 < dr.mean(value[0])[0] < 0.8
PY
  then
    variant=llvm_ad_rgb
  fi
fi
if [ "$variant" = scalar_rgb ]; then
  echo "mitsuba-check: Dr.Jit's LLVM backend does not run here (no usable libLLVM 19);" \
    "falling back to the scalar_rgb variant with fewer points and samples" >&2
fi

cargo build -p proxygi-app --locked --quiet
proxygi="${CARGO_TARGET_DIR:-target}/debug/proxygi"
echo "host: $(lscpu 2>/dev/null | sed -n 's/^Model name: *//p' | head -n 1), $(nproc) cores"
exec "$venv/bin/python" scripts/mitsuba_check.py --proxygi "$proxygi" --work target/mitsuba-check \
  --variant "$variant" "$@"
