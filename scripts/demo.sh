#!/usr/bin/env bash
# Sets up (packages, configure, build) and runs the demo on the bundled data,
# writing its outputs to demo-out/.
set -euo pipefail
here=$(cd "$(dirname "$0")/.." && pwd)
"$here/scripts/setup.sh" "$here/build"
out=$here/demo-out
mkdir -p "$out"
cafes=$here/build/cafes
echo "== cafes sag: the paper's lab rig, two CAFEs close together" >&2
"$cafes" sag "$here/data/rigs/epfl-1.5m.json" --at 0.643,0.857 -o "$out/sag-epfl.json"
echo "== cafes scale: the paper's scalability study" >&2
"$cafes" scale "$here/data/rigs/epfl-1.5m.json" -o "$out/scale.json" --svg "$out/scale.svg"
echo "outputs in $out" >&2
