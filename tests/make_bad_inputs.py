#!/usr/bin/env python3
"""Bad inputs for the reliability tests (apps/vitruvian/reliability_tests.cmake).

usage: make_bad_inputs.py VIDEO_MP4 FIRST_FRAME_PNG OUT_DIR

Writes OUT_DIR/damaged.mp4 (VIDEO_MP4 with the middle of its media data
zeroed, its index intact: a file damaged in the middle) and OUT_DIR/resized/
(FIRST_FRAME_PNG, then a 1x1 frame: a frame size that changes mid-sequence).
"""
import os
import shutil
import struct
import sys
import zlib


def png(width, height):
    raw = b"".join(b"\x00" + b"\x00\x00\x00" * width for _ in range(height))

    def chunk(kind, data):
        return struct.pack(">I", len(data)) + kind + data + struct.pack(">I", zlib.crc32(kind + data))

    return (b"\x89PNG\r\n\x1a\n" + chunk(b"IHDR", struct.pack(">IIBBBBB", width, height, 8, 2, 0, 0, 0))
            + chunk(b"IDAT", zlib.compress(raw)) + chunk(b"IEND", b""))


def main():
    video, first, out = sys.argv[1:4]
    os.makedirs(os.path.join(out, "resized"), exist_ok=True)
    data = bytearray(open(video, "rb").read())
    moov = data.find(b"moov")
    lo, hi = int(len(data) * 0.4), int(len(data) * 0.6)
    if 0 < moov < hi + 8:
        hi = moov - 8
    data[lo:hi] = bytes(hi - lo)
    open(os.path.join(out, "damaged.mp4"), "wb").write(data)
    shutil.copy(first, os.path.join(out, "resized", "000000.png"))
    open(os.path.join(out, "resized", "000001.png"), "wb").write(png(1, 1))


if __name__ == "__main__":
    main()
