#!/usr/bin/env python3
"""Interruptions (docs/reliability.md): a signal in the middle of `track` or
`localize` ends the run after the frame in hand with every result closed.

usage: interrupt_test.py VITRUVIAN WORKDIR {track|localize} {INT|TERM|KILL} ARGS...

ARGS are the command's arguments after the subcommand, with the input folder
given as LOOP:FOLDER[,FOLDER2]: each such folder is replaced by one of 2000
symlinks to its images in turn, so that the run is still going when the
signal comes (it is sent once the second frame record is in the file).
Checks: SIGINT/SIGTERM exit with 130/143, the JSON Lines file ends with the
summary record, the videos are in place, no hidden .partial file is left;
SIGKILL leaves a valid prefix of records under the final name.
"""
import json
import os
import signal
import subprocess
import sys
import time


def looped(src, dst, n=2000):
    os.makedirs(dst, exist_ok=True)
    images = sorted(f for f in os.listdir(src) if f.lower().endswith(".png"))
    for i in range(n):
        link = os.path.join(dst, "%06d.png" % i)
        if not os.path.lexists(link):
            os.symlink(os.path.abspath(os.path.join(src, images[i % len(images)])), link)
    return dst


def fail(why):
    print("FAIL: " + why)
    sys.exit(1)


def main():
    exe, work, command, sig = sys.argv[1:5]
    args = sys.argv[5:]
    out = os.path.join(work, "out-%s-%s" % (command, sig))
    for i, a in enumerate(args):
        if a.startswith("LOOP:"):
            args[i] = looped(a[5:], os.path.join(work, "loop", os.path.basename(a[5:].rstrip("/"))))
    if os.path.isdir(out):
        for f in os.listdir(out):
            os.remove(os.path.join(out, f))
    results = os.path.join(out, "poses.jsonl" if command == "track" else "objects.jsonl")
    p = subprocess.Popen([exe, command] + args + ["--no-progress", "--out", out],
                         stdout=subprocess.PIPE, stderr=subprocess.PIPE)
    deadline = time.time() + 300
    while time.time() < deadline and p.poll() is None:
        if os.path.exists(results):
            with open(results) as f:
                if sum(1 for line in f if '"frame"' in line) >= 2:
                    break
        time.sleep(0.02)
    if p.poll() is not None:
        fail("the run ended before the signal: %d\n%s" % (p.returncode, p.stderr.read().decode()))
    p.send_signal({"INT": signal.SIGINT, "TERM": signal.SIGTERM, "KILL": signal.SIGKILL}[sig])
    stdout, stderr = p.communicate(timeout=300)
    lines = open(results).read().splitlines()
    records = [json.loads(line) for line in lines]  # every line valid JSON
    frames = [r for r in records if "frame" in r]
    if len(frames) < 2:
        fail("%d frame records kept" % len(frames))
    if sig == "KILL":
        if p.returncode != -signal.SIGKILL:
            fail("expected death by SIGKILL, got %d" % p.returncode)
        if records[-1].get("type") == "summary":
            fail("a killed run cannot have written its summary")
        print("ok: SIGKILL kept %d frame records, a valid prefix" % len(frames))
        return
    expected = 130 if sig == "INT" else 143
    if p.returncode != expected:
        fail("exit %d, expected %d\n%s" % (p.returncode, expected, stderr.decode()))
    last = records[-1]
    if last.get("type") != "summary" or last.get("complete") is not True:
        fail("the last record is not the summary: %s" % lines[-1])
    if last.get("interrupted") != "SIG" + sig or last.get("frames") != len(frames):
        fail("summary %s for %d frame records" % (lines[-1], len(frames)))
    left = os.listdir(out)
    hidden = [f for f in left if f.startswith(".")]
    if hidden:
        fail("hidden files left behind: %s" % hidden)
    videos = [f for f in left if f.endswith(".mp4")]
    if not videos:
        fail("no video in place: %s" % left)
    if b"interrupted by SIG" + sig.encode() not in stderr:
        fail("no line on stderr saying so: %s" % stderr.decode())
    print("ok: SIG%s after %d frames, exit %d, %s" % (sig, len(frames), p.returncode, sorted(left)))


if __name__ == "__main__":
    main()
