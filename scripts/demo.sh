#!/usr/bin/env bash
# The main job on the embedded default (README "Run the demo"): installs, builds, simulates the default
# coal-mine tunnel (the paper's field layout), runs the odometry in the paper's four configurations (full,
# w/o wheel, w/o UWB, w/o both), evaluates them at the 15 control points and writes a report with figures.
#   scripts/demo.sh [OUT_DIR=out]         (about 3.7 GB of disk for the bag; ~6 minutes on 2 cores)
set -euo pipefail
ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
OUT="$(mkdir -p "${1:-$ROOT/out}" && cd "${1:-$ROOT/out}" && pwd)"
cd "$ROOT"
SUDO=""
[ "$(id -u)" -ne 0 ] && SUDO="sudo"
$SUDO bash scripts/install-deps.sh
export PATH="/usr/bin:$PATH"
cmake -S . -B build -DCMAKE_BUILD_TYPE=Release -DPYTHON_EXECUTABLE=/usr/bin/python3 >/dev/null
cmake --build build -j"$(nproc)" --target liuw
LIUW="$ROOT/build/apps/liuw"

if [ ! -f "$OUT/sim/data.bag" ]; then
  "$LIUW" sim --out "$OUT/sim"
fi
"$LIUW" run "$OUT/sim/data.bag" --out "$OUT/full"
"$LIUW" run "$OUT/sim/data.bag" --out "$OUT/wo_wheel" --no-wheel -q
"$LIUW" run "$OUT/sim/data.bag" --out "$OUT/wo_uwb" --no-uwb -q
"$LIUW" run "$OUT/sim/data.bag" --out "$OUT/wo_both" --no-uwb --no-wheel -q
for r in full wo_wheel wo_uwb wo_both; do
  echo "== $r"
  "$LIUW" eval "$OUT/$r/trajectory.tum" --gt "$OUT/sim/groundtruth.tum" --points "$OUT/sim/control_points.csv" | tail -4
done
"$LIUW" report "$OUT/full" "$OUT/wo_wheel" "$OUT/wo_uwb" "$OUT/wo_both" --out "$OUT/report"
echo "liuw demo: report in $OUT/report/report.md (figures fig_*.png next to it)"
