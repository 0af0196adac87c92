#!/usr/bin/env bash
# Installs the dependencies, builds, and runs the main job on generated data.
# For now the main job is the optimization-engine benchmark (`vitruvian bench
# optim`); pose tracking on a rendered sequence replaces it once it lands.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/install-deps.sh
cmake --preset release
cmake --build --preset release -j "$(nproc)" --target vitruvian
./build/release/apps/vitruvian/vitruvian bench optim --out vitruvian-out/bench-optim "$@"
