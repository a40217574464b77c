#!/usr/bin/env bash
# Sets up (packages, configure, build) and runs the demo on the bundled data,
# writing its outputs to demo-out/.
set -euo pipefail
case "${1:-}" in -h | --help) sed -n "2,/^set -euo/{/^#/s/^# \{0,1\}//p}" "$0"; exit 0 ;; esac
here=$(cd "$(dirname "$0")/.." && pwd)
"$here/scripts/setup.sh" "$here/build"
out=$here/demo-out
mkdir -p "$out"
cafes=$here/build/cafes
echo "== cafes sag: the paper's lab rig, two CAFEs close together" >&2
"$cafes" sag "$here/data/rigs/epfl-1.5m.json" --at 0.643,0.857 -o "$out/sag-epfl.json"
echo "== cafes scale: the paper's scalability study" >&2
"$cafes" scale "$here/data/rigs/epfl-1.5m.json" -o "$out/scale.json" --svg "$out/scale.svg"
echo "== cafes plan: mixed mode on the lab rig (a cooperative pair, an independent CAFE, carry and mirror)" >&2
"$cafes" plan "$here/data/scenarios/mixed-mode-lab.json" -o "$out/plan-mixed-mode-lab.json" \
  --svg "$out/plan-mixed-mode-lab.svg"
echo "== cafes verify: the independent check of that schedule" >&2
"$cafes" verify "$here/data/scenarios/mixed-mode-lab.json" "$out/plan-mixed-mode-lab.json"
echo "== cafes plan: a 40 m greenhouse line, 12 CAFEs, 300 tasks" >&2
"$cafes" plan "$here/data/scenarios/greenhouse-40m.json" -o "$out/plan-greenhouse-40m.json" \
  --svg "$out/plan-greenhouse-40m.svg"
echo "== cafes simulate: the mixed-mode schedule on the dynamic spring-mass model" >&2
"$cafes" simulate "$here/data/scenarios/mixed-mode-lab.json" "$out/plan-mixed-mode-lab.json" \
  -o "$out/simulate-mixed-mode-lab.json" --csv "$out/simulate-mixed-mode-lab.csv" --svg "$out/simulate-mixed-mode-lab.svg"
echo "== cafes design: sizing a 50 m x 12 m Venlo greenhouse" >&2
"$cafes" design "$here/data/greenhouses/venlo-50x12.json" -o "$out/design-venlo-50x12.json" \
  --svg "$out/design-venlo-50x12.svg"
echo "== cafes plan-house: a day of 2,000 tasks on that house, every line planned in parallel" >&2
"$cafes" plan-house "$here/data/houses/venlo-50x12-day.json" -o "$out/house-venlo-50x12-day.json" \
  --svg "$out/house-venlo-50x12-day.svg"
echo "outputs in $out" >&2
