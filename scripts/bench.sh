#!/usr/bin/env bash
# The headline speed and memory figures in one command (docs/benchmarks.md explains every one):
#   1. `liuw bench BAG --threads 1,2`: ms per scan (median, p99, per stage), each thread count in a fresh process;
#   2. `liuw run BAG` offline with its defaults (read-ahead) and with --no-read-ahead: wall time, real-time
#      factor and peak RSS (/usr/bin/time), and that both runs wrote the same trajectory and map;
#   3. the Google Benchmark micro-benchmarks of the hot stages (preprocess, k-NN, one LiDAR linearisation, ...).
# Usage: scripts/bench.sh [BAG]     default: simulate the default scenario into $LIUW_BENCH_SIM (~2 min, 3.7 GB)
# Environment: LIUW_BENCH_BUILD (build folder, default ROOT/build-bench), LIUW_BENCH_OUT (results, default
# BUILD/bench-results), LIUW_BENCH_SIM (simulation folder, default BUILD/sim-default), LIUW_BENCH_THREADS
# (default 1,2), LIUW_BENCH_FILTER (a --benchmark_filter regex, default all), LIUW_BENCH_BEFORE (another liuw
# binary, e.g. an older build: its `liuw bench` and `liuw run` are measured too, alternating with this one),
# LIUW_BENCH_REPEAT (alternating repetitions, default 1), LIUW_BENCH_MEMORY=1 (also simulate long_tunnel, 1 km
# and its first 100 m, and compare liuw run's peak RSS on both: ~10 min and 3.6 GB more).
# Timing is only meaningful on an otherwise idle machine: the load average is printed before and after.
set -euo pipefail
ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
BUILD="${LIUW_BENCH_BUILD:-$ROOT/build-bench}"
OUT="${LIUW_BENCH_OUT:-$BUILD/bench-results}"
SIM="${LIUW_BENCH_SIM:-$BUILD/sim-default}"
THREADS="${LIUW_BENCH_THREADS:-1,2}"
FILTER="${LIUW_BENCH_FILTER:-.}"
BEFORE="${LIUW_BENCH_BEFORE:-}"
REPEAT="${LIUW_BENCH_REPEAT:-1}"
BAG="${1:-}"

# Debian's python3 for the ROS CMake helpers, not a pyenv/venv one.
export PATH="/usr/bin:$PATH"
echo "== build (Release) in $BUILD"
# With ROS1 (only the liuw and benchmark targets are built, not the node): the headline figures are for the ROS1 bag
# `liuw sim` writes by default, read through the ROS1 reader users run on; a ROS-free build would write MCAP.
cmake -S "$ROOT" -B "$BUILD" -DCMAKE_BUILD_TYPE=Release -DLIUW_BUILD_BENCH=ON -DLIUW_BUILD_TESTS=OFF \
  -DLIUW_BUILD_ROS=ON -DPYTHON_EXECUTABLE=/usr/bin/python3 >/dev/null
cmake --build "$BUILD" -j"$(nproc)" --target liuw liuw_bench_core
LIUW="$BUILD/apps/liuw"

if [ -z "$BAG" ]; then
  BAG="$SIM/data.bag"
  if [ ! -f "$BAG" ] || [ ! -f "$SIM/config.yaml" ]; then
    echo "== simulating the default scenario into $SIM"
    "$LIUW" sim --out "$SIM" --format ros1 --quiet
  fi
fi
[ -f "$BAG" ] || { echo "bench.sh: no bag at $BAG" >&2; exit 1; }

mkdir -p "$OUT"
echo "== machine: $(nproc) cores, $(lscpu | grep 'Model name' | sed 's/Model name:[[:space:]]*//')"
echo "== load before: $(uptime)"

# One `liuw run BAG` with its peak RSS: prints wall time, real-time factor, ms per scan and peak RSS.
run_once() {
  local bin=$1 label=$2 dir=$3 bag=$4
  shift 4
  /usr/bin/time -f "%M" -o "$dir.rss" "$bin" run "$bag" --out "$dir" --quiet "$@" 2> "$dir.log"
  python3 - "$label" "$dir" <<'EOF'
import json, sys
label, d = sys.argv[1], sys.argv[2]
info = json.load(open(d + "/run_info.json"))
rss = int(open(d + ".rss").read().split()[-1]) / 1024.0
print(f"{label:32s} wall {info['wall_s']:7.2f} s   real-time factor {info['realtime_factor']:6.1f}x   "
      f"median {info['median_ms']:.2f} ms   p99 {info['p99_ms']:.2f} ms   peak RSS {rss:6.1f} MiB")
EOF
}

for rep in $(seq "$REPEAT"); do
  echo "== [$rep/$REPEAT] liuw bench $BAG --threads $THREADS"
  "$LIUW" bench "$BAG" --threads "$THREADS" --out "$OUT/bench-$rep"
  if [ -n "$BEFORE" ]; then
    echo "== [$rep/$REPEAT] the same with $BEFORE"
    "$BEFORE" bench "$BAG" --threads "$THREADS" --out "$OUT/bench-before-$rep"
  fi
  echo "== [$rep/$REPEAT] liuw run (offline, defaults) with and without read-ahead"
  run_once "$LIUW" "run (read-ahead)" "$OUT/run-$rep" "$BAG"
  run_once "$LIUW" "run --no-read-ahead" "$OUT/run-seq-$rep" "$BAG" --no-read-ahead
  for f in trajectory.tum map.pcd; do
    cmp -s "$OUT/run-$rep/$f" "$OUT/run-seq-$rep/$f" && echo "   $f: identical with and without read-ahead" ||
      { echo "bench.sh: $f differs between read-ahead and sequential runs" >&2; exit 1; }
  done
  if [ -n "$BEFORE" ]; then run_once "$BEFORE" "run (before)" "$OUT/run-before-$rep" "$BAG"; fi
done

if [ "${LIUW_BENCH_MEMORY:-0}" = "1" ]; then
  LONG="$BUILD/sim-long"
  [ -f "$LONG/1km/data.bag" ] || "$LIUW" sim long_tunnel --out "$LONG/1km" --quiet
  [ -f "$LONG/100m/data.bag" ] || "$LIUW" sim long_tunnel --duration 90 --out "$LONG/100m" --quiet
  echo "== peak RSS of liuw run on long_tunnel: its first 100 m (90 s) and the whole 1,050 m"
  for part in 100m 1km; do
    run_once "$LIUW" "long_tunnel $part" "$OUT/long-$part" "$LONG/$part/data.bag"
  done
fi

echo "== micro-benchmarks (bench/bench_core.cpp, bench/bench_voxel_map.cpp)"
"$BUILD/bench/liuw_bench_core" --benchmark_filter="$FILTER" --benchmark_out="$OUT/micro.json" \
  --benchmark_out_format=json --benchmark_counters_tabular=true
echo "== load after: $(uptime)"
echo "== results in $OUT"
