#!/usr/bin/env bash
# The main job on the embedded default (README "Run the demo"): installs, builds, simulates the default
# coal-mine tunnel (the paper's field layout), runs the odometry in the paper's four configurations (full,
# w/o wheel, w/o UWB, w/o both), evaluates them at the 15 control points and writes a report with figures.
#   scripts/demo.sh [OUT_DIR=out]         (about 3.7 GB of disk for the bag; ~6 minutes on 2 cores)
# The log reads well in a file (`scripts/demo.sh 2>&1 | tee demo.log`): one line per step, the build's output in
# OUT_DIR/build.log (its tail is printed if it fails), progress lines every 10 % instead of a bar.
set -euo pipefail
ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
OUT="$(mkdir -p "${1:-$ROOT/out}" && cd "${1:-$ROOT/out}" && pwd)"
cd "$ROOT"
SUDO=""
[ "$(id -u)" -ne 0 ] && SUDO="sudo"
step() { echo "== liuw demo: $*"; }
step "installing the Debian packages (scripts/install-deps.sh)"
$SUDO bash scripts/install-deps.sh
export PATH="/usr/bin:$PATH"
step "building liuw in build/ (log: $OUT/build.log)"
if ! { cmake -S . -B build -DCMAKE_BUILD_TYPE=Release -DPYTHON_EXECUTABLE=/usr/bin/python3 &&
       cmake --build build -j"$(nproc)" --target liuw; } >"$OUT/build.log" 2>&1; then
  tail -n 40 "$OUT/build.log"
  echo "liuw demo: error: the build failed, see $OUT/build.log" >&2
  exit 1
fi
LIUW="$ROOT/build/apps/liuw"

if [ ! -f "$OUT/sim/data.bag" ]; then
  step "simulating the default coal-mine tunnel into $OUT/sim"
  "$LIUW" sim --out "$OUT/sim"
else
  step "using the simulated drive in $OUT/sim"
fi
step "full system"
"$LIUW" run "$OUT/sim/data.bag" --out "$OUT/full"
step "w/o wheel, w/o UWB, w/o both (quiet)"
"$LIUW" run "$OUT/sim/data.bag" --out "$OUT/wo_wheel" --no-wheel -q
"$LIUW" run "$OUT/sim/data.bag" --out "$OUT/wo_uwb" --no-uwb -q
"$LIUW" run "$OUT/sim/data.bag" --out "$OUT/wo_both" --no-uwb --no-wheel -q
for r in full wo_wheel wo_uwb wo_both; do
  step "evaluation of $r"
  "$LIUW" eval "$OUT/$r/trajectory.tum" --gt "$OUT/sim/groundtruth.tum" --points "$OUT/sim/control_points.csv" | tail -4
done
step "report"
"$LIUW" report "$OUT/full" "$OUT/wo_wheel" "$OUT/wo_uwb" "$OUT/wo_both" --out "$OUT/report"
echo "liuw demo: report in $OUT/report/report.md (figures fig_*.png next to it, the map in fig_map_0.png)"
