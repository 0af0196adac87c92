#!/usr/bin/env bash
# Installs the dependencies, builds, and runs the main jobs on generated data:
#   1. the optimization-engine benchmark (`vitruvian bench optim --quick`),
#   2. renders sequence A of the benchmark corpus, tracks it, and prints the
#      error summary; the overlay video and the error plot are written too;
#   3. renders a robot cell seen from above by a stereo camera (chapter 4),
#      localizes and tracks the people and objects in it and prints the scores;
#      the top-view and overlay videos are written too.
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
s=vitruvian-out/scenes/industry1
$v synth scenes --only industry1 --max-frames 40 --out vitruvian-out/scenes
$v localize --stereo $s/left $s/right --calib $s/stereo.yml --config $s/localize.toml \
   --reference $s/reference/left.png $s/reference/right.png --gt $s/gt.jsonl \
   --out vitruvian-out/localize-industry1
echo "Overlay video: vitruvian-out/track-A/overlay.mp4; error over time: vitruvian-out/track-A/error.png"
echo "Localization: vitruvian-out/localize-industry1/topview.mp4 and overlay.mp4"
