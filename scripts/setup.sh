#!/usr/bin/env bash
# Installs the Debian packages shadercheck needs, only those that are missing:
#   mesa-vulkan-drivers libvulkan1  lavapipe, Mesa's conformant Vulkan on the CPU
#   glslang-tools                   glslangValidator, the reference GLSL compiler (oracle in tests, benchmark)
#   spirv-tools                     spirv-val, to validate emitted SPIR-V
#   libegl1 libegl-mesa0            EGL's surfaceless platform, for the OpenGL oracle
#   libgl1-mesa-dri                 llvmpipe, Mesa's OpenGL 4.5 on the CPU
# and any package named as an argument (the test script adds chromium, for
# the browser test of the check report).
set -euo pipefail
need=()
for pkg in mesa-vulkan-drivers libvulkan1 glslang-tools spirv-tools \
  libegl1 libegl-mesa0 libgl1-mesa-dri "$@"; do
  dpkg-query -W -f='${Status}' "$pkg" 2>/dev/null | grep -q 'install ok installed' || need+=("$pkg")
done
if ((${#need[@]})); then
  sudo=""
  [ "$(id -u)" -ne 0 ] && sudo=sudo
  echo "setup: installing ${need[*]}" >&2
  $sudo apt-get update -qq
  DEBIAN_FRONTEND=noninteractive $sudo apt-get install -y -qq --no-install-recommends "${need[@]}" >&2
fi
command -v cargo >/dev/null || { echo "setup: cargo not found: install Rust (rustup) first" >&2; exit 2; }
