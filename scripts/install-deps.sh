#!/usr/bin/env bash
# Installs every Debian package that Vitruvian's build, tests and benchmarks need.
# Idempotent and non-interactive: packages already present are left alone.
# Usage: scripts/install-deps.sh        (as root, or with sudo available)
set -euo pipefail

packages=(
  build-essential cmake ninja-build pkg-config git
  libeigen3-dev            # optim: linear algebra
  libnlopt-cxx-dev         # optim: Nelder-Mead (3.2.1)
  libopencv-dev            # imaging, io: images, video, drawing, plots
  opencv-data              # pose: the face and eye cascades of the automatic start (5.5.2)
  libosmesa6-dev           # synth: off-screen OpenGL rendering on the CPU (llvmpipe)
  nlohmann-json3-dev       # results as JSON / JSON Lines
  libtomlplusplus-dev      # configuration files
  libcli11-dev             # command line
  libspdlog-dev            # logging
  libgtest-dev libgmock-dev googletest   # tests
  libbenchmark-dev         # micro-benchmarks (VITRUVIAN_BUILD_BENCHMARKS)
  clang-format
  clang libclang-rt-14-dev # scripts/fuzz.sh: the libFuzzer targets (preset fuzz)
  python3                  # scripts/results.py: docs/results.md from the benchmarks' JSON
)

missing=()
for p in "${packages[@]}"; do
  if ! dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed"; then
    missing+=("$p")
  fi
done

if [ "${#missing[@]}" -eq 0 ]; then
  echo "install-deps: all ${#packages[@]} packages already installed"
  exit 0
fi

SUDO=""
if [ "$(id -u)" -ne 0 ]; then
  if command -v sudo >/dev/null 2>&1; then SUDO="sudo"; else
    echo "install-deps: need root (or sudo) to install: ${missing[*]}" >&2; exit 1
  fi
fi

echo "install-deps: installing ${missing[*]}"
export DEBIAN_FRONTEND=noninteractive
$SUDO apt-get update -qq
$SUDO apt-get install -y -qq --no-install-recommends "${missing[@]}"
echo "install-deps: done"
