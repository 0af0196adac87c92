#!/usr/bin/env bash
# Soak (docs/reliability.md, "Soak"): `track` on the rendered corpus looped and
# `localize` on a rendered depth scene looped, each for a fixed time under
# nice -n 19, stopped by SIGINT; RSS sampled from /proc/PID/status. Then a
# live input that disappears: frames streamed into a FIFO whose writer stops.
#
#   scripts/soak.sh [BUILD_DIR] [TRACK_SECONDS] [LOCALIZE_SECONDS]
#
# Defaults: build/release, 1800 s, 600 s; VITRUVIAN names another binary,
# SOAK_FRAMES the length of each looped input (30000 frames).
# Writes SOAK_DIR (default
# BUILD_DIR/soak): the outputs, track-rss.csv and localize-rss.csv (seconds,
# VmRSS kB, frames done), and prints one summary line per run.
set -euo pipefail
build=${1:-build/release}
track_s=${2:-1800}
localize_s=${3:-600}
exe=$(realpath "${VITRUVIAN:-$build/apps/vitruvian/vitruvian}")
work=${SOAK_DIR:-$build/soak}
mkdir -p "$work"
work=$(realpath "$work")

# loop SRC DST N: DST holds N symlinks to SRC's PNG images in turn.
loop() {
  python3 - "$1" "$2" "$3" <<'PY'
import os, sys
src, dst, n = sys.argv[1], sys.argv[2], int(sys.argv[3])
os.makedirs(dst, exist_ok=True)
images = sorted(f for f in os.listdir(src) if f.endswith(".png"))
for i in range(n):
    link = os.path.join(dst, "%06d.png" % i)
    if not os.path.lexists(link):
        os.symlink(os.path.abspath(os.path.join(src, images[i % len(images)])), link)
PY
}

# soak NAME SECONDS RESULTS CMD...: runs CMD under nice -n 19 for SECONDS,
# sampling its RSS every 5 s, then sends SIGINT and waits.
soak() {
  local name=$1 seconds=$2 results=$3
  shift 3
  nice -n 19 "$@" > "$work/$name.log" 2>&1 &
  local pid=$! t0=$SECONDS
  echo "seconds,vmrss_kb,frames" > "$work/$name-rss.csv"
  while kill -0 "$pid" 2> /dev/null && (( SECONDS - t0 < seconds )); do
    local rss frames
    rss=$(awk '/^VmRSS/ {print $2}' "/proc/$pid/status" 2> /dev/null || echo 0)
    frames=$(grep -c '"frame"' "$results" 2> /dev/null || true)
    echo "$((SECONDS - t0)),${rss:-0},${frames:-0}" >> "$work/$name-rss.csv"
    sleep 5
  done
  kill -INT "$pid" 2> /dev/null || true
  local rc=0
  wait "$pid" || rc=$?
  python3 - "$work/$name-rss.csv" "$name" "$rc" "$results" <<'PY'
import csv, json, sys
rows = [r for r in csv.DictReader(open(sys.argv[1])) if int(r["vmrss_kb"]) > 0]
last = json.loads(open(sys.argv[4]).read().splitlines()[-1])
# The start: the first sample a minute after the first frame (the first
# frames' allocations, the encoder's, done).
first = next((int(r["seconds"]) for r in rows if int(r["frames"]) > 0), 0)
start = next((r for r in rows if int(r["seconds"]) >= first + 60), rows[0])
end = rows[-1]
print("%s: %d s, %d frames, exit %s, RSS %.1f MB at %s s -> %.1f MB at %s s (peak %.1f MB), "
      "summary record: %s" % (sys.argv[2], int(end["seconds"]), last.get("frames", -1), sys.argv[3],
      int(start["vmrss_kb"]) / 1024, start["seconds"], int(end["vmrss_kb"]) / 1024, end["seconds"],
      max(int(r["vmrss_kb"]) for r in rows) / 1024, last.get("type") == "summary"))
PY
}

[ -d "$work/corpus/A/frames" ] ||
  "$exe" synth corpus --only A --max-frames 100 --no-progress --out "$work/corpus" > /dev/null
[ -d "$work/scenes/crossing/depth" ] ||
  "$exe" synth scenes --only crossing --max-frames 50 --no-progress --out "$work/scenes" > /dev/null
loop "$work/corpus/A/frames" "$work/loop-track" "${SOAK_FRAMES:-30000}"
loop "$work/scenes/crossing/depth" "$work/loop-depth" "${SOAK_FRAMES:-30000}"

soak track "$track_s" "$work/track/poses.jsonl" \
  "$exe" track "$work/loop-track" --init-gt "$work/corpus/A/gt.jsonl" --no-progress --out "$work/track"
soak localize "$localize_s" "$work/localize/objects.jsonl" \
  "$exe" localize --depth "$work/loop-depth" --camera "$work/scenes/crossing/tof.yml" \
  --config "$work/scenes/crossing/localize.toml" --no-progress --out "$work/localize"

# Live input that disappears: PNG frames streamed into a FIFO whose writer
# stops after 40 frames, as a camera unplugged (tests/live_input_test.py).
python3 "$(dirname "$0")/../tests/live_input_test.py" "$exe" "$work" "$work/corpus/A/frames" \
  "$work/corpus/A/gt.jsonl"
