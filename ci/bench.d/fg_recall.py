#!/usr/bin/env python3
"""ci/bench.d/fg_recall.py — how much of each person `headcount segment` marks foreground, frame by frame.

Usage: fg_recall.py RENDER_DIR SEGMENT_DIR [--every N]

RENDER_DIR is a simulator render (`headcount sim ... --out RENDER_DIR`, with truth/ids/NNNNNN.pgm,
the person id per pixel); SEGMENT_DIR is `headcount segment --frames RENDER_DIR/left --out
SEGMENT_DIR`. Per sampled frame: recall (the people's pixels marked foreground, 255), precision (the
foreground pixels that are people; cast shadows marked foreground count against it), the number of
people over 100 px, how many of them are under half foreground, and the median per-person recall.
Needs numpy (Debian's python3-numpy); used for docs/vision.md §1 and docs/accuracy.md, not by CI.
"""
import sys

import numpy as np


def pgm(path):
    data = open(path, "rb").read()
    magic, size, maxval, rest = data.split(b"\n", 3)
    w, h = map(int, size.split())
    wide = int(maxval) > 255
    return np.frombuffer(rest[: w * h * (2 if wide else 1)], ">u2" if wide else np.uint8).reshape(h, w)


def main(argv):
    if len(argv) < 3:
        sys.exit(__doc__)
    render, seg = argv[1], argv[2]
    every = int(argv[argv.index("--every") + 1]) if "--every" in argv else 10
    frame = 0
    while True:
        try:
            ids = pgm(f"{render}/truth/ids/{frame:06d}.pgm")
            mask = pgm(f"{seg}/{frame:06d}.pgm")
        except FileNotFoundError:
            break
        person, fg = ids > 0, mask == 255
        if person.any():
            per = [(fg & (ids == i)).sum() / (ids == i).sum() for i in np.unique(ids[person]) if (ids == i).sum() >= 100]
            per = np.array(per) if per else np.zeros(1)
            print(f"frame {frame:4d} recall {(fg & person).sum() / person.sum():.2f} precision "
                  f"{(fg & person).sum() / max(1, fg.sum()):.2f} people {len(per)} under-half {int((per < 0.5).sum())} "
                  f"median {np.median(per):.2f}")
        frame += every


if __name__ == "__main__":
    main(sys.argv)
