#!/usr/bin/env bash
# tests/integration/test_replay_counts.sh — sims a short shipped scenario (320x240), replays it through the whole
# pipeline, and checks tracks.csv / counts.json against truth/events.csv within a stated tolerance; then
# `headcount eval` on the same render: its truth and counted columns against the files themselves.
. "$(dirname "$0")/lib.sh"
[ -x "$HEADCOUNT" ] || skip "headcount binary not built"
command -v python3 >/dev/null || skip "python3 not available"
scen="$HC_SOURCE_DIR/board/host-sim/scenarios/sparse.ini"
[ -f "$scen" ] || skip "scenario $scen not shipped"
"$HEADCOUNT" sim --scenario "$scen" --out "$TMP/r" >"$TMP/sim.log" 2>&1 || fail "sim: $(cat "$TMP/sim.log")"
"$HEADCOUNT" replay "$TMP/r" --board "$HC_SOURCE_DIR/board/host-sim" --tracks "$TMP/tracks.csv" \
  --counts "$TMP/counts.json" --events "$TMP/events.csv" 2>"$TMP/replay.log" || fail "replay: $(cat "$TMP/replay.log")"
# A bad option is a usage error (2), a missing directory a read error (1).
"$HEADCOUNT" replay "$TMP/r" --bogus >/dev/null 2>&1; [ $? -eq 2 ] || fail "unknown option not a usage error"
"$HEADCOUNT" replay "$TMP/nonexistent" --counts "$TMP/x.json" >/dev/null 2>&1; [ $? -eq 1 ] || fail "missing dir not an error"
# Tolerance: over the whole replay, for every line and direction, |counted - true| <= 1 (the sparse
# scenario has a handful of crossings; the first seconds are background learning, so a crossing
# there cannot be seen), and the total over all lines within 1 + 25% of the true total.
python3 - "$TMP" <<'PY' || exit 1
import csv, json, sys, collections
d = sys.argv[1]
c = json.load(open(f"{d}/counts.json"))
assert c["frames"] == 150, f"frames {c['frames']} != 150"
assert set(c.keys()) == {"frames", "lines", "zones"}, c.keys()
names = [l["name"] for l in c["lines"]]
assert names == ["ground", "gallery"], names
assert [z["name"] for z in c["zones"]] == ["ground_near", "gallery"], c["zones"]
truth = collections.Counter()
for r in csv.DictReader(open(f"{d}/r/truth/events.csv")):
    truth[(r["line"], r["direction"])] += 1
ours = collections.Counter()
for r in csv.DictReader(open(f"{d}/events.csv")):
    ours[(r["line"], r["direction"])] += 1
for l in c["lines"]:
    assert l["in"] == ours[(l["name"], "in")] and l["out"] == ours[(l["name"], "out")], "counts.json != events.csv"
tracks = list(csv.DictReader(open(f"{d}/tracks.csv")))
assert tracks and list(tracks[0].keys()) == ["frame", "id", "x_mm", "y_mm", "z_mm", "u", "v", "d"], "tracks.csv header"
assert all(2000 < int(t["z_mm"]) < 30000 for t in tracks), "a track outside the atrium"
bad = []
for l in names:
    for dirn in ("in", "out"):
        t, o = truth[(l, dirn)], ours[(l, dirn)]
        print(f"{l} {dirn}: truth {t} counted {o}")
        if abs(t - o) > 1:
            bad.append(f"{l} {dirn}: truth {t} counted {o}")
tt, to = sum(truth.values()), sum(ours.values())
print(f"total: truth {tt} counted {to}")
if abs(tt - to) > 1 + 0.25 * tt:
    bad.append(f"total: truth {tt} counted {to}")
if bad:
    print("FAIL: " + "; ".join(bad), file=sys.stderr)
    sys.exit(1)
PY
# eval: the same pipeline, settled at the end (= replay --settle); its table and JSON.
"$HEADCOUNT" replay "$TMP/r" --board "$HC_SOURCE_DIR/board/host-sim" --settle --counts "$TMP/settled.json" \
  2>"$TMP/settle.log" || fail "replay --settle: $(cat "$TMP/settle.log")"
"$HEADCOUNT" eval "$TMP/r" --board "$HC_SOURCE_DIR/board/host-sim" --json "$TMP/eval.json" >"$TMP/eval.txt" 2>&1 ||
  fail "eval: $(cat "$TMP/eval.txt")"
grep -q '^MOTA ' "$TMP/eval.txt" || fail "eval printed no MOTA line"
grep -q '^z band' "$TMP/eval.txt" || fail "eval printed no position error table"
python3 - "$TMP" <<'PY' || exit 1
import csv, json, sys, collections
d = sys.argv[1]
e = json.load(open(f"{d}/eval.json"))
s = json.load(open(f"{d}/settled.json"))
truth = collections.Counter((r["line"], r["direction"]) for r in csv.DictReader(open(f"{d}/r/truth/events.csv")))
for l in e["lines"]:
    assert l["all_truth_in"] == truth[(l["name"], "in")] and l["all_truth_out"] == truth[(l["name"], "out")], l
    assert l["truth_in"] <= l["all_truth_in"] and l["truth_out"] <= l["all_truth_out"], "countable > all"
    ours = next(x for x in s["lines"] if x["name"] == l["name"])
    assert (l["in"], l["out"]) == (ours["in"], ours["out"]), f"eval counted {l} but replay --settle {ours}"
assert -1.0 <= e["mota"] <= 1.0 and 0.0 <= e["idf1"] <= 1.0, (e["mota"], e["idf1"])
assert e["gt"] > 0 and e["fn"] + e["fp"] >= 0, e
assert e["pos_err"], "no position error bands"
for b in e["pos_err"]:
    assert 0 <= b["pairs_whole"] <= b["pairs"] and b["mean_mm"] <= 500, b
print(f"eval: MOTA {e['mota']:.3f} IDF1 {e['idf1']:.3f}, counts match replay --settle")
PY
# sim --set: a scenario key overridden after the file. --set seed=N renders what --seed N renders,
# another seed renders something else; a bad key or value is a scenario error (1) naming --set, a
# --set without '=' a usage error (2).
for a in "--seed 77" "--set seed=77" "--seed 78"; do
  # shellcheck disable=SC2086
  "$HEADCOUNT" sim --scenario "$scen" --out "$TMP/s_${a##*[ =]}_${a%% *}" --frames 12 $a >/dev/null 2>&1 || fail "sim $a"
done
cmp -s "$TMP/s_77_--seed/truth/tracks.csv" "$TMP/s_77_--set/truth/tracks.csv" || fail "--set seed=77 differs from --seed 77"
cmp -s "$TMP/s_77_--seed/left/000011.png" "$TMP/s_77_--set/left/000011.png" || fail "--set seed=77 frame differs"
cmp -s "$TMP/s_77_--seed/left/000011.png" "$TMP/s_78_--seed/left/000011.png" && fail "seeds 77 and 78 render the same"
"$HEADCOUNT" sim --scenario "$scen" --out "$TMP/s_bad" --frames 1 --set no_such_key=1 >/dev/null 2>"$TMP/s_bad.log"
[ $? -eq 1 ] && grep -q -- '--set:1' "$TMP/s_bad.log" || fail "unknown --set key: $(cat "$TMP/s_bad.log")"
"$HEADCOUNT" sim --scenario "$scen" --out "$TMP/s_bad" --frames 1 --set personal_space_mm >/dev/null 2>&1
[ $? -eq 2 ] || fail "--set without = not a usage error"
echo "PASS"
