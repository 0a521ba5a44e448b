#!/usr/bin/env python3
"""tests/integration/test_count_errors.py — ci/bench.d/count_errors.py on a hand-made render: each cause found once.

The render has one count line (the ground line of the shipped scenarios, camera frame) and these
truth people, all walking across it toward the camera ("out") except where said:
  1  crosses at frame 20, and track 1 follows it and counts it             -> paired, no error
  2  crosses at frame 40 with no track anywhere near                       -> miss/no_track
  3  crosses at frame 60; person 4 walks 200 mm beside it the whole time   -> miss/overlap
  5  walks along the line 150 mm inside the band, then crosses at frame 140 -> miss/band
  track 9 counts an "in" at frame 80 with nobody within 1 m               -> extra/no_person
  track 6 counts an "out" at frame 100 following person 6, who does not cross -> extra/person
  7  crosses at frame 170; track 7 follows it to frame 168, is lost, and its pending crossing is
     counted at frame 205, when the person is 1.75 m on                     -> paired, no error
  8  comes into view at frame 220 and crosses at frame 222 (not countable: in view on only 2 frames
     before it, birth_hits is 3); track 8 counts it                       -> extra/uncountable
  10 the same at frame 252, and nothing counts it                         -> no error
  11 crosses at frame 290 with its centre left of the image (u < 0) all along, not counted -> no error
  12 crosses at frame 4 with FROM at 2, not counted                       -> no error
"""
import csv
import os
import subprocess
import sys
import tempfile

SRC = os.environ.get("HC_SOURCE_DIR", os.path.join(os.path.dirname(__file__), "..", ".."))
TOOL = os.path.join(SRC, "ci", "bench.d", "count_errors.py")

# The ground line: p0, p1 and in_side (camera frame); its normal n in the floor points to in_side.
P0, P1, IN_SIDE = (-1000, 2495, 10678), (5000, 2495, 10678), (2000, 1995, 11544)
N = (0.0, -0.5, 0.866)  # unit normal toward in_side (p1 - p0 is along x)


def at(x, s):
    """Camera-frame point at x along the line and signed distance s (mm) from it, 900 mm up the floor."""
    return (x, P0[1] + s * N[1] - 900 * 0.866, P0[2] + s * N[2] - 900 * 0.5)


def main():
    if not os.path.exists(TOOL):
        print(f"SKIP: {TOOL} missing")
        return 77
    with tempfile.TemporaryDirectory(prefix="hc_ce_") as d:  # removed however check() ends
        return check(d)


def check(d):
    os.makedirs(f"{d}/r/truth")
    with open(f"{d}/r/site.conf", "w") as f:
        f.write("# test\n")
        f.write(f"line.ground.p0_mm = {','.join(map(str, P0))}\n")
        f.write(f"line.ground.p1_mm = {','.join(map(str, P1))}\n")
        f.write(f"line.ground.in_side_mm = {','.join(map(str, IN_SIDE))}\n")
        f.write("line.ground.hysteresis_mm = 300\n")
    with open(f"{d}/r/calib.ini", "w") as f:
        f.write("width = 640\nheight = 480\n")
    truth, ours = [], []  # (frame, id, xyz)

    def walk(rows, who, x, s_of_frame, frames):
        for fr in frames:
            rows.append((fr, who, at(x, s_of_frame(fr))))

    # person 1 and its track 1: cross (s = 0) at frame 20, 50 mm per frame toward the camera
    walk(truth, 1, 0, lambda fr: 1000 - 50 * fr, range(0, 41))
    walk(ours, 1, 30, lambda fr: 1000 - 50 * fr, range(5, 41))
    walk(truth, 2, 2000, lambda fr: 1000 - 50 * (fr - 20), range(20, 61))
    walk(truth, 3, 1000, lambda fr: 1000 - 50 * (fr - 40), range(40, 81))
    walk(truth, 4, 1200, lambda fr: 1200 - 50 * (fr - 40), range(40, 81))  # 200 mm beside person 3
    walk(truth, 5, 3000, lambda fr: 150 if fr < 130 else 150 - 50 * (fr - 130), range(60, 160))
    walk(ours, 9, 4500, lambda fr: 2000, range(70, 90))
    walk(truth, 6, -500, lambda fr: -1500, range(90, 110))
    walk(ours, 6, -480, lambda fr: -1500, range(90, 110))
    walk(truth, 7, -2000, lambda fr: 1000 - 50 * (fr - 150), range(150, 211))
    walk(ours, 7, -1980, lambda fr: 1000 - 50 * (fr - 150), range(152, 169))
    walk(truth, 8, 500, lambda fr: 1000 - 50 * (fr - 202), range(220, 240))
    walk(ours, 8, 520, lambda fr: 1000 - 50 * (fr - 202), range(221, 240))
    walk(truth, 10, 1500, lambda fr: 1000 - 50 * (fr - 232), range(250, 270))
    walk(truth, 11, -3000, lambda fr: 1000 - 50 * (fr - 270), range(260, 300))
    walk(truth, 12, 3500, lambda fr: 1000 - 50 * (fr + 16), range(0, 20))
    t_events = [(4, 12, "out"), (20, 1, "out"), (40, 2, "out"), (60, 3, "out"), (140, 5, "out"), (170, 7, "out"),
                (222, 8, "out"), (252, 10, "out"), (290, 11, "out")]
    o_events = [(21, 1, "out"), (80, 9, "in"), (100, 6, "out"), (205, 7, "out"), (223, 8, "out")]

    def write_tracks(path, rows, truth_cols):
        with open(path, "w", newline="") as f:
            w = csv.writer(f)
            w.writerow(["frame", "id", "x_mm", "y_mm", "z_mm", "u", "v"] + (["bbox_x", "bbox_y", "bbox_w", "bbox_h"] if truth_cols else ["d"]))
            for fr, who, (x, y, z) in sorted(rows):
                u = -5 if who == 11 else 100  # person 11's centre is left of the image
                w.writerow([fr, who, x, y, z, u, 100] + ([0, 0, 10, 10] if truth_cols else [5.0]))

    def write_events(path, rows):
        with open(path, "w", newline="") as f:
            w = csv.writer(f)
            w.writerow(["frame", "id", "line", "direction"])
            for fr, who, dr in rows:
                w.writerow([fr, who, "ground", dr])

    write_tracks(f"{d}/r/truth/tracks.csv", truth, True)
    write_tracks(f"{d}/tracks.csv", ours, False)
    write_events(f"{d}/r/truth/events.csv", t_events)
    write_events(f"{d}/events.csv", o_events)
    out = subprocess.run([sys.executable, TOOL, f"{d}/r", f"{d}/events.csv", f"{d}/tracks.csv", "--from", "2", "--label", "t"],
                         capture_output=True, text=True)
    print(out.stdout, out.stderr)
    if out.returncode != 0:
        print("FAIL: count_errors.py exited", out.returncode)
        return 1
    last = out.stdout.strip().splitlines()[-1]
    want = ("t count errors by cause: miss/band 1, miss/overlap 1, miss/no_track 1, miss/own_track 0, miss/merged 0, "
            "extra/band 0, extra/person 1, extra/no_person 1, extra/uncountable 1 "
            "(countable 5 of 9 truth crossings, counted 5)")
    if last != want:
        print(f"FAIL: summary\n  got  {last}\n  want {want}")
        return 1
    for line in ("miss/no_track  frame   40 person   2", "miss/overlap   frame   60 person   3",
                 "miss/band      frame  140 person   5", "extra/no_person frame   80 track   9",
                 "extra/person    frame  100 track   6", "extra/uncountable frame  223 track   8"):
        if " ".join(f"t {line}".split()) not in " ".join(out.stdout.split()):
            print(f"FAIL: missing line '{line}'")
            return 1
    print("PASS")
    return 0


if __name__ == "__main__":
    sys.exit(main())
