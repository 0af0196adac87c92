#!/usr/bin/env bash
# Installs the dependencies, builds, and runs the main jobs on generated data:
#   1. the optimization-engine benchmark (`vitruvian bench optim --quick`),
#   2. renders sequence A of the benchmark corpus, tracks it, and prints the
#      error summary; the overlay video and the error plot are written too.
# Everything lands in vitruvian-out/.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/install-deps.sh
cmake --preset release
cmake --build --preset release -j "$(nproc)" --target vitruvian
v=./build/release/apps/vitruvian/vitruvian
$v bench optim --quick --out vitruvian-out/bench-optim "$@"
$v synth corpus --only A --out vitruvian-out/corpus
$v track vitruvian-out/corpus/A/frames --init-gt vitruvian-out/corpus/A/gt.jsonl \
   --model vitruvian-out/corpus/A/model.toml --out vitruvian-out/track-A
$v evaluate --gt vitruvian-out/corpus/A/gt.jsonl --poses vitruvian-out/track-A/poses.jsonl \
   --model vitruvian-out/corpus/A/model.toml --plot vitruvian-out/track-A/error.png
echo "Overlay video: vitruvian-out/track-A/overlay.mp4; error over time: vitruvian-out/track-A/error.png"
