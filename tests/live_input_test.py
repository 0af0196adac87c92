#!/usr/bin/env python3
"""Live input that disappears (docs/reliability.md): `track` reads PNG frames
streamed into a FIFO (FFmpeg's png_pipe, as from a camera); the writer stops
after 40 frames. The run must say so on one line, exit non-zero (2), and keep
every frame it tracked, closed by the summary record.

usage: live_input_test.py VITRUVIAN WORKDIR FRAMES_FOLDER GT_JSONL
"""
import json
import os
import subprocess
import sys
import threading


def main():
    exe, work, frames, gt = sys.argv[1:5]
    os.makedirs(work, exist_ok=True)
    fifo = os.path.join(work, "live-camera")
    if os.path.lexists(fifo):
        os.remove(fifo)
    os.mkfifo(fifo)
    images = sorted(os.path.join(frames, f) for f in os.listdir(frames) if f.endswith(".png"))
    sent = 40

    def camera():
        with open(fifo, "wb") as out:
            for i in range(sent):
                out.write(open(images[i % len(images)], "rb").read())

    threading.Thread(target=camera, daemon=True).start()
    out = os.path.join(work, "out-live")
    p = subprocess.run([exe, "track", fifo, "--init-gt", gt, "--particles", "100", "--no-progress",
                        "--out", out], capture_output=True, timeout=600)
    stderr = p.stderr.decode().strip()
    if p.returncode != 2 or len(stderr.splitlines()) != 1 or \
            "stopped delivering frames after %d" % sent not in stderr:
        print("FAIL: exit %d, stderr: %s" % (p.returncode, stderr))
        sys.exit(1)
    records = [json.loads(line) for line in open(os.path.join(out, "poses.jsonl"))]
    frames_kept = [r for r in records if "frame" in r]
    last = records[-1]
    if len(frames_kept) != sent or last.get("type") != "summary" or not last.get("input_ended_early"):
        print("FAIL: %d frame records, last %s" % (len(frames_kept), last))
        sys.exit(1)
    if not os.path.exists(os.path.join(out, "overlay.mp4")):
        print("FAIL: no overlay.mp4")
        sys.exit(1)
    print("ok: %s; %d frames kept" % (stderr, len(frames_kept)))


if __name__ == "__main__":
    main()
