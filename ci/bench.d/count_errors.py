#!/usr/bin/env python3
"""ci/bench.d/count_errors.py — which crossings a replay missed or added, and why (docs/accuracy.md).

Usage: count_errors.py RENDER_DIR EVENTS.csv TRACKS.csv [--from FRAME] [--birth-hits N] [--label NAME]

RENDER_DIR is a `headcount sim` render (its truth/, site.conf and calib.ini); EVENTS.csv and
TRACKS.csv are `headcount replay RENDER_DIR --events ... --tracks ...`. Truth crossings
(truth/events.csv) and counted ones are paired per line and direction: within 45 frames of each
other, with the counting track within 1500 mm of the person at the counted frame (a crossing counted
after its track was lost: where the track was last seen, and the person then), nearest first.
Only the crossings `headcount eval` calls countable are scored, by its rule: made at or after FROM
(eval's scored_from) by a person whose centre of gravity was in the image (calib.ini's width and
height; any position when the render has no calib.ini) on more than N (vision.track.birth_hits,
default 3) frames from FROM until the crossing, and within 2 frames of it. So the errors listed sum
to eval's |counted - countable| wherever no count pairs with the wrong crossing.
Every unpaired crossing is printed with its cause:
  miss/band        the person spent >= 20 of the 90 frames before it inside the line's band
                   (|s| < hysteresis: walking along the line or lingering on it), where the side
                   the counter keeps is decided by millimetres of depth noise
  miss/overlap     in the 30 frames before it another person's centre came within 300 mm of the
                   person's on the floor: the simulator let two bodies overlap (people walk
                   through each other unless the scenario sets personal_space_mm), which no camera
                   can split
  miss/no_track    no confirmed track within 1000 mm of the person then (hidden, merged, not found)
  miss/own_track   the person's own track (the nearest track, and the person nearest to it) was
                   there but did not count it (lag at the end, a side taken wrongly, a late birth)
  miss/merged      the nearest track is nearer to another person: merged with a neighbour, or swapped
  extra/band       a count by a track following (within 1000 mm) a person of the band case above
  extra/person     a count by a track following a person who did not cross (duplicate, swap, noise)
  extra/no_person  a count by a track with nobody within 1000 mm (a false track)
  extra/uncountable a count paired with a crossing that is not countable (made too soon after FROM,
                   or by a person barely in view): eval counts it against us as well
The last line sums them ("count errors by cause"), the event-level view of |counted - countable|.
"""
import collections
import csv
import math
import os
import sys

BAND_FRAMES, BAND_WINDOW = 20, 90
OVERLAP_MM, OVERLAP_WINDOW = 300, 30
PAIR_FRAMES, PAIR_MM, NEAR_MM = 45, 1500, 1000


def read_site(path):
    site = {}
    for line in open(path):
        if "=" in line and not line.lstrip().startswith("#"):
            k, v = (x.strip() for x in line.split("=", 1))
            site[k] = v
    return site


def line_points(site, name):
    """p0, p1 and in_side of a line (camera frame, mm)."""
    return [[float(x) for x in site[f"line.{name}.{key}"].split(",")] for key in ("p0_mm", "p1_mm", "in_side_mm")]


def line_geometry(site, name):
    p0, p1, w = line_points(site, name)
    e = [p1[i] - p0[i] for i in range(3)]
    r = [w[i] - p0[i] for i in range(3)]
    k = sum(a * b for a, b in zip(r, e)) / sum(a * a for a in e)
    n = [r[i] - k * e[i] for i in range(3)]
    nn = math.sqrt(sum(a * a for a in n))
    hyst = float(site.get(f"line.{name}.hysteresis_mm", 300))
    return p0, [a / nn for a in n], hyst


def main(argv):
    if len(argv) < 4:
        print(__doc__.strip().splitlines()[2], file=sys.stderr)
        return 2
    rd, ev_path, tr_path = argv[1:4]
    opts = dict(zip(argv[4::2], argv[5::2]))
    first = int(opts.get("--from", 0))
    birth_hits = int(opts.get("--birth-hits", 3))
    label = opts.get("--label", rd.rstrip("/").split("/")[-1])
    size = None  # image width, height
    if os.path.exists(f"{rd}/calib.ini"):
        calib = read_site(f"{rd}/calib.ini")
        size = (float(calib["width"]), float(calib["height"]))
    truth = collections.defaultdict(dict)  # frame -> person -> xyz
    seen = collections.defaultdict(list)  # person -> frames from `first` on with the centre in the image
    for r in csv.DictReader(open(f"{rd}/truth/tracks.csv")):
        f, pid = int(r["frame"]), int(r["id"])
        truth[f][pid] = (float(r["x_mm"]), float(r["y_mm"]), float(r["z_mm"]))
        u, v = float(r["u"]), float(r["v"])
        if (f >= first and int(r["bbox_w"]) > 0 and int(r["bbox_h"]) > 0 and
                (size is None or (0 <= u < size[0] and 0 <= v < size[1]))):
            seen[pid].append(f)
    n_frames = max(truth) + 1 if truth else 0

    def countable(e):  # `headcount eval`'s rule (cmd_eval.cpp, countable)
        frames = seen.get(e[1], [])
        return (first <= e[0] < n_frames and sum(g < e[0] for g in frames) > birth_hits and
                any(abs(g - e[0]) <= 2 for g in frames))
    ours = collections.defaultdict(dict)
    for r in csv.DictReader(open(tr_path)):
        ours[int(r["frame"])][int(r["id"])] = (float(r["x_mm"]), float(r["y_mm"]), float(r["z_mm"]))
    t_ev = [(int(r["frame"]), int(r["id"]), r["line"], r["direction"]) for r in csv.DictReader(open(f"{rd}/truth/events.csv"))]
    o_ev = [(int(r["frame"]), int(r["id"]), r["line"], r["direction"]) for r in csv.DictReader(open(ev_path))]
    # Pair with every truth crossing, so that a count of an uncountable one is named as such.
    countable_t = [countable(e) for e in t_ev]
    site = read_site(f"{rd}/site.conf")
    geo = {}

    def last_seen(table, who, f):  # (frame, where) `who` was at f, or last seen up to 40 frames before
        for g in range(f, f - 40, -1):
            if who in table.get(g, {}):
                return g, table[g][who]
        return None, None

    def last_pos(table, who, f):
        return last_seen(table, who, f)[1]

    def band_frames(pid, line, f):
        if line not in geo:
            geo[line] = line_geometry(site, line)
        p0, n, hyst = geo[line]
        c = 0
        for g in range(f - BAND_WINDOW, f + 1):
            p = truth.get(g, {}).get(pid)
            if p and abs(sum(n[i] * (p[i] - p0[i]) for i in range(3))) < hyst:
                c += 1
        return c

    def floor_normal():  # unit normal of the first line's floor plane (every floor is level)
        name = next(k[5:-6] for k in site if k.startswith("line.") and k.endswith(".p0_mm"))
        p0, p1, w = line_points(site, name)
        a = [p1[i] - p0[i] for i in range(3)]
        b = [w[i] - p0[i] for i in range(3)]
        n = [a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]]
        nn = math.sqrt(sum(x * x for x in n))
        return [x / nn for x in n]
    up = floor_normal()

    def overlapped(pid, f):  # another person's centre within OVERLAP_MM on the floor, same floor
        for g in range(f - OVERLAP_WINDOW, f + 1):
            people = truth.get(g, {})
            p = people.get(pid)
            if not p:
                continue
            for other, q in people.items():
                if other == pid:
                    continue
                d = [q[i] - p[i] for i in range(3)]
                h = sum(d[i] * up[i] for i in range(3))
                if abs(h) < 600 and math.sqrt(max(0.0, sum(x * x for x in d) - h * h)) < OVERLAP_MM:
                    return True
        return False

    pairs = []
    for i, (tf, pid, tl, td) in enumerate(t_ev):
        for j, (of, tid, ol, od) in enumerate(o_ev):
            if tl != ol or td != od or abs(of - tf) > PAIR_FRAMES:
                continue
            # A crossing counted after its track was lost (pending, docs/counting) is compared where
            # the track was last seen, with the person as they were then.
            qf, q = last_seen(ours, tid, of)
            p = (last_pos(truth, pid, qf) if qf is not None else None) or last_pos(truth, pid, of) or last_pos(truth, pid, tf)
            if p and q and math.dist(p, q) < PAIR_MM:
                pairs.append((math.dist(p, q) + 20 * abs(of - tf), i, j))
    pairs.sort()
    free_t, free_o = set(range(len(t_ev))), set(range(len(o_ev)))
    uncountable_o = []  # (count, truth crossing) pairs whose crossing is not countable
    for _, i, j in pairs:
        if i in free_t and j in free_o:
            free_t.discard(i)
            free_o.discard(j)
            if not countable_t[i]:
                uncountable_o.append((j, i))
    causes = collections.Counter()
    for i in sorted(free_t):
        if not countable_t[i]:
            continue
        tf, pid, line, d = t_ev[i]
        p = last_pos(truth, pid, tf)
        tracks = sorted((math.dist(p, q), tid) for tid, q in ours.get(tf, {}).items()) if p else []
        near = tracks[0][0] if tracks else 1e9
        if band_frames(pid, line, tf) >= BAND_FRAMES:
            cause = "band"
        elif overlapped(pid, tf):
            cause = "overlap"
        elif near >= NEAR_MM:
            cause = "no_track"
        else:
            q = ours[tf][tracks[0][1]]
            owner = min((math.dist(q, o), other) for other, o in truth[tf].items())[1]
            cause = "own_track" if owner == pid else "merged"

        causes["miss/" + cause] += 1
        where = f"{near:.0f} mm" if near < 1e9 else "none"
        print(f"{label} miss/{cause:<10} frame {tf:4d} person {pid:3d} {line}:{d}  nearest track {where}")
    for j in sorted(free_o):
        of, tid, line, d = o_ev[j]
        qf, q = last_seen(ours, tid, of)
        near = sorted((math.dist(q, p), pid) for pid, p in truth.get(qf, {}).items()) if q else []
        if near and near[0][0] < NEAR_MM:
            cause = "band" if band_frames(near[0][1], line, of) >= BAND_FRAMES else "person"
        else:
            cause = "no_person"
        causes["extra/" + cause] += 1
        who = f"person {near[0][1]} at {near[0][0]:.0f} mm" if near else "nobody"
        print(f"{label} extra/{cause:<9} frame {of:4d} track {tid:3d} {line}:{d}  nearest {who}")
    for j, i in sorted(uncountable_o):
        of, tid, line, d = o_ev[j]
        causes["extra/uncountable"] += 1
        print(f"{label} extra/uncountable frame {of:4d} track {tid:3d} {line}:{d}  person {t_ev[i][1]} crossed at frame {t_ev[i][0]}")
    order = ["miss/band", "miss/overlap", "miss/no_track", "miss/own_track", "miss/merged", "extra/band", "extra/person",
             "extra/no_person", "extra/uncountable"]
    print(f"{label} count errors by cause: " + ", ".join(f"{k} {causes[k]}" for k in order) +
          f" (countable {sum(countable_t)} of {len(t_ev)} truth crossings, counted {len(o_ev)})")
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
