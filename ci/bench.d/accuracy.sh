#!/usr/bin/env bash
# ci/bench.d/accuracy.sh BUILD_DIR — renders every shipped scenario, runs `headcount eval` on it with
# shadow detection on and off, and prints one table (docs/accuracy.md explains the columns).
# Counts are shown as counted/countable(all truth crossings) per line and direction. The last column,
# "MOTA<=2px", is MOTA (shadow detection on) within the rated range: people whose disparity is at least
# 2 px (z <= b*f/2; `headcount eval --max-range-mm`). "5m,whole" is err@5m% over the people wholly in
# view only (their visible box clear of the image border, and of the left image's strip u < d + r that
# the right camera cannot see). After the table, every scenario is rendered again with two held-out
# seeds and scored the same way (shadow detection on), and once more with the shipped seeds and people
# who keep out of each other's way (`headcount sim --set personal_space_mm=300`; docs/sim.md).
set -u
build=${1:-build}
hc="$build/headcount"
[ -x "$hc" ] || { echo "accuracy: $hc not built"; exit 1; }
src=$(cd "$(dirname "$0")/../.." && pwd)
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
# Event-level count errors of one render (shadow detection on), by cause (count_errors.py; docs/accuracy.md).
count_causes() {  # RENDER_DIR EVAL_JSON OUT_TXT
  local from
  from=$(python3 -c 'import json,sys; print(json.load(open(sys.argv[1]))["scored_from"])' "$2") &&
    "$hc" replay "$1" --board "$src/board/host-sim" --events "$3.ev.csv" --tracks "$3.tr.csv" >/dev/null 2>&1 &&
    python3 "$src/ci/bench.d/count_errors.py" "$1" "$3.ev.csv" "$3.tr.csv" --from "$from" >"$3" ||
    { echo "accuracy: count causes of $1 failed"; status=1; }
}
sum_causes() {  # WHAT FILES...: the "count errors by cause" lines summed
  local what=$1; shift
  python3 - "$what" "$@" <<'PY'
import re, sys, collections
tot = collections.Counter()
for f in sys.argv[2:]:
    for line in open(f):
        if "count errors by cause:" in line:
            for k, v in re.findall(r"(\w+/\w+) (\d+)", line):
                tot[k] += int(v)
print(f"{sys.argv[1]}: count errors by cause, summed over {len(sys.argv) - 2} renders: " +
      ", ".join(f"{k} {v}" for k, v in tot.items()))
PY
}
render_row() {  # EVAL_JSON NAME [SEED]: one row of the held-out and physical-crowd tables
  python3 - "$@" <<'PY'
import json, sys
j = json.load(open(sys.argv[1]))
err = sum(abs(l["in"] - l["truth_in"]) + abs(l["out"] - l["truth_out"]) for l in j["lines"])
n = sum(l["truth_in"] + l["truth_out"] for l in j["lines"])
seed = f" {sys.argv[3]:>6}" if len(sys.argv) > 3 else ""
print(f"{sys.argv[2]:<16}{seed} {f'{err}/{n}':<22} {j['mota']:6.3f} {j['idf1']:6.3f} {j['idsw_per_100_tracks']:8.2f}")
PY
}
renders_total() {  # WHAT EVAL_JSON...: count error, mean MOTA and ID switches over the renders
  python3 - "$@" <<'PY'
import json, sys
err = n = sw = 0; m = []
for f in sys.argv[2:]:
    j = json.load(open(f)); m.append(j["mota"]); sw += j["id_switches"]
    for l in j["lines"]:
        err += abs(l["in"] - l["truth_in"]) + abs(l["out"] - l["truth_out"])
        n += l["truth_in"] + l["truth_out"]
if m:
    print(f"{sys.argv[1]}: {len(m)} renders, |counted - countable| = {err} of {n} countable crossings, "
          f"mean MOTA {sum(m)/len(m):.4f}, ID switches {sw}")
PY
}
printf '%-16s %-7s %-28s %6s %6s %7s %8s %8s %8s %9s %9s\n' scenario shadow "count acc (min line/dir)" MOTA IDF1 "IDSW/100" "err@5m%" "shadowF" "shdw>fg%" "MOTA<=2px" "5m,whole"
status=0
for s in "$src"/board/host-sim/scenarios/*.ini; do
  name=$(basename "$s" .ini)
  frames=()
  grep -Eq '^frames *= *0' "$s" && frames=(--frames 300)
  if ! "$hc" sim --scenario "$s" --out "$tmp/$name" "${frames[@]}" >"$tmp/$name.sim.log" 2>&1; then
    echo "accuracy: sim $name failed: $(tail -1 "$tmp/$name.sim.log")"; status=1; continue
  fi
  range=$(awk -F' *= *' '$1=="focal_px"{f=$2} $1=="baseline_mm"{b=$2} END{printf "%d", f*b/2}' "$tmp/$name/calib.ini")
  "$hc" eval "$tmp/$name" --board "$src/board/host-sim" --max-range-mm "$range" --json "$tmp/$name.rated.json" \
    >/dev/null 2>&1 || { echo "accuracy: eval $name --max-range-mm failed"; status=1; }
  # The tracker and counter alone (eval --oracle): the truth people as candidates, exact and with
  # the measured noise of real candidates (0.06 px of disparity, 0.5 px of image position).
  for o in 0 0.06,0.5; do
    "$hc" eval "$tmp/$name" --board "$src/board/host-sim" --oracle "$o" --json "$tmp/$name.oracle_$o.json" \
      >/dev/null 2>&1 || { echo "accuracy: eval $name --oracle $o failed"; status=1; }
  done
  for shadow in true false; do
    if ! "$hc" eval "$tmp/$name" --board "$src/board/host-sim" --set vision.shadow.enabled=$shadow \
         --json "$tmp/$name.$shadow.json" >"$tmp/$name.$shadow.txt" 2>&1; then
      echo "accuracy: eval $name failed: $(tail -1 "$tmp/$name.$shadow.txt")"; status=1; continue
    fi
    rated="$tmp/$name.rated.json"; [ "$shadow" = true ] || rated=""
    [ "$shadow" = true ] && count_causes "$tmp/$name" "$tmp/$name.true.json" "$tmp/$name.causes.txt"
    python3 - "$tmp/$name.$shadow.json" "$name" "$shadow" "$rated" "$range" <<'PY'
import json, os, sys
j = json.load(open(sys.argv[1]))
r = json.load(open(sys.argv[4])) if sys.argv[4] and os.path.exists(sys.argv[4]) else None
rated = f"{r['mota']:6.3f}@{int(sys.argv[5])//1000}m" if r else ""

lines = " ".join(f"{l['name']}:{l['in']}/{l['truth_in']}({l['all_truth_in']})in,{l['out']}/{l['truth_out']}({l['all_truth_out']})out" for l in j["lines"])
near5 = [b for b in j["pos_err"] if b["band_m"] == 5]
e5 = f"{near5[0]['pct']:.2f}" if near5 else "-"
e5w = f"{near5[0]['pct_whole']:.2f}" if near5 and near5[0].get('pairs_whole', 0) > 0 else "-"
print(f"{sys.argv[2]:<16} {sys.argv[3]:<7} {100*j['min_count_accuracy']:6.1f}%  {lines}")
print(f"{'':<16} {'':<7} {'':<28} {j['mota']:6.3f} {j['idf1']:6.3f} {j['idsw_per_100_tracks']:8.2f} {e5:>8} {j['shadow_f']:8.3f} {j.get('shadow_as_fg_pct',0):8.2f} {rated:>9} {e5w:>9}")
PY
  done
done
python3 - "$tmp" <<'PY'
import glob, json, os, sys
for shadow in ("true", "false"):
    err = n = 0
    for f in sorted(glob.glob(os.path.join(sys.argv[1], f"*.{shadow}.json"))):
        for l in json.load(open(f))["lines"]:
            err += abs(l["in"] - l["truth_in"]) + abs(l["out"] - l["truth_out"])
            n += l["truth_in"] + l["truth_out"]
    print(f"shadow {shadow}: sum over scenarios, lines and directions of |counted - countable| = {err} of {n} countable crossings")
# Where MOTA is lost (shadow detection on; `headcount eval` prints the same per scenario; docs/accuracy.md).
gt = 0
why = {}
for f in sorted(glob.glob(os.path.join(sys.argv[1], "*.true.json"))):
    j = json.load(open(f))
    gt += j["gt"]
    for k, v in j.get("why", {}).items():
        why[k] = why.get(k, 0) + v
if gt and why:
    print(f"MOTA losses, shadow true, share of {gt} truth person-frames: " +
          ", ".join(f"{k} {100 * v / gt:.1f}%" for k, v in why.items()))# The same scenarios with the tracker and counter fed the truth people (eval --oracle): how much of
# the error above is theirs, and how much the vision front end's.
for o, what in (("0", "exact"), ("0.06,0.5", "with noise 0.06 px disparity, 0.5 px position")):
    err = n = 0; m = []; sw = 0
    for f in sorted(glob.glob(os.path.join(sys.argv[1], f"*.oracle_{o}.json"))):
        j = json.load(open(f)); m.append(j["mota"]); sw += j["id_switches"]
        for l in j["lines"]:
            err += abs(l["in"] - l["truth_in"]) + abs(l["out"] - l["truth_out"])
            n += l["truth_in"] + l["truth_out"]
    if m:
        print(f"tracker and counter alone on the truth people ({what}): |counted - countable| = {err} of {n}, "
              f"mean MOTA {sum(m)/len(m):.3f}, ID switches {sw}")
PY
grep -h -v 'by cause' "$tmp"/*.causes.txt 2>/dev/null
sum_causes "shipped seeds" "$tmp"/*.causes.txt

# Held out: every scenario rendered again with two other seeds (the scenario's seed + 1000 and + 2000):
# the same crowd, routes and lighting, other people and timings. No setting was chosen on these
# renders (the development renders used + 100 and + 200), so they show how far the figures above
# carry to scenes the defaults were not chosen on.
echo
echo "held out (seed + 1000, + 2000; shadow detection on):"
printf '%-16s %6s %-22s %6s %6s %8s\n' scenario seed "count error/countable" MOTA IDF1 "IDSW/100"
for s in "$src"/board/host-sim/scenarios/*.ini; do
  name=$(basename "$s" .ini)
  frames=()
  grep -Eq '^frames *= *0' "$s" && frames=(--frames 300)
  seed0=$(awk -F' *= *' '$1=="seed"{print $2}' "$s")
  for k in 1 2; do
    seed=$((seed0 + 1000 * k))
    out="$tmp/held_${name}_$seed"
    if ! "$hc" sim --scenario "$s" --seed "$seed" --out "$out" "${frames[@]}" >"$out.sim.log" 2>&1 ||
       ! "$hc" eval "$out" --board "$src/board/host-sim" --json "$out.held.json" >"$out.txt" 2>&1; then
      echo "accuracy: held-out $name seed $seed failed"; status=1; continue
    fi
    render_row "$out.held.json" "$name" "$seed"
    count_causes "$out" "$out.held.json" "$out.causes.txt"
    rm -rf "$out"
  done
done
renders_total "held out" "$tmp"/held_*.held.json
sum_causes "held out" "$tmp"/held_*.causes.txt

# Physical crowds: the shipped scenarios and seeds with personal space on (docs/sim.md). In the
# renders above people walk through each other (in dense.ini 14 % of person-frames overlap someone
# closer than 300 mm), which no crowd does; here they follow at 600 mm or more, step aside from
# 900 mm, and give way where paths cross. The scenes differ (queues form), so the countable
# crossings differ too. Nothing was chosen on these renders.
echo
echo "physical crowds (shipped seeds, personal_space_mm = 300; shadow detection on):"
printf '%-16s %-22s %6s %6s %8s\n' scenario "count error/countable" MOTA IDF1 "IDSW/100"
for s in "$src"/board/host-sim/scenarios/*.ini; do
  name=$(basename "$s" .ini)
  frames=()
  grep -Eq '^frames *= *0' "$s" && frames=(--frames 300)
  out="$tmp/phys_${name}"
  if ! "$hc" sim --scenario "$s" --set personal_space_mm=300 --out "$out" "${frames[@]}" >"$out.sim.log" 2>&1 ||
     ! "$hc" eval "$out" --board "$src/board/host-sim" --json "$out.phys.json" >"$out.txt" 2>&1; then
    echo "accuracy: physical-crowd $name failed"; status=1; continue
  fi
  render_row "$out.phys.json" "$name"
  count_causes "$out" "$out.phys.json" "$out.causes.txt"
  rm -rf "$out"
done
renders_total "physical crowds" "$tmp"/phys_*.phys.json
sum_causes "physical crowds" "$tmp"/phys_*.causes.txt
exit $status
