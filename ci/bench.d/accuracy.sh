#!/usr/bin/env bash
# ci/bench.d/accuracy.sh BUILD_DIR — renders every shipped scenario, runs `headcount eval` on it with
# shadow detection on and off, and prints one table (docs/accuracy.md explains the columns).
# Counts are shown as counted/countable(all truth crossings) per line and direction.
set -u
build=${1:-build}
hc="$build/headcount"
[ -x "$hc" ] || { echo "accuracy: $hc not built"; exit 1; }
src=$(cd "$(dirname "$0")/../.." && pwd)
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
printf '%-16s %-7s %-28s %6s %6s %7s %8s %8s %8s\n' scenario shadow "count acc (min line/dir)" MOTA IDF1 "IDSW/100" "err@5m%" "shadowF" "shdw>fg%"
status=0
for s in "$src"/board/host-sim/scenarios/*.ini; do
  name=$(basename "$s" .ini)
  frames=()
  grep -Eq '^frames *= *0' "$s" && frames=(--frames 300)
  if ! "$hc" sim --scenario "$s" --out "$tmp/$name" "${frames[@]}" >"$tmp/$name.sim.log" 2>&1; then
    echo "accuracy: sim $name failed: $(tail -1 "$tmp/$name.sim.log")"; status=1; continue
  fi
  for shadow in true false; do
    if ! "$hc" eval "$tmp/$name" --board "$src/board/host-sim" --set vision.shadow.enabled=$shadow \
         --json "$tmp/$name.$shadow.json" >"$tmp/$name.$shadow.txt" 2>&1; then
      echo "accuracy: eval $name failed: $(tail -1 "$tmp/$name.$shadow.txt")"; status=1; continue
    fi
    python3 - "$tmp/$name.$shadow.json" "$name" "$shadow" <<'PY'
import json, sys
j = json.load(open(sys.argv[1]))
lines = " ".join(f"{l['name']}:{l['in']}/{l['truth_in']}({l['all_truth_in']})in,{l['out']}/{l['truth_out']}({l['all_truth_out']})out" for l in j["lines"])
near5 = [b for b in j["pos_err"] if b["band_m"] == 5]
e5 = f"{near5[0]['pct']:.2f}" if near5 else "-"
print(f"{sys.argv[2]:<16} {sys.argv[3]:<7} {100*j['min_count_accuracy']:6.1f}%  {lines}")
print(f"{'':<16} {'':<7} {'':<28} {j['mota']:6.3f} {j['idf1']:6.3f} {j['idsw_per_100_tracks']:8.2f} {e5:>8} {j['shadow_f']:8.3f} {j.get('shadow_as_fg_pct',0):8.2f}")
PY
  done
done
exit $status
