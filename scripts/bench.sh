#!/usr/bin/env bash
# Builds Release and measures the odometry: `liuw bench` on a bag with 1 and 2 threads (each in a fresh
# process), then the Google Benchmark micro-benchmarks. Prints everything and keeps it in OUT.
#   scripts/bench.sh [BAG]          default: simulate the default scenario into $LIUW_BENCH_SIM (~45 s, 3.7 GB)
# Environment: LIUW_BENCH_BUILD (build folder, default ROOT/build-bench), LIUW_BENCH_OUT (results, default
# BUILD/bench-results), LIUW_BENCH_SIM (simulation folder, default BUILD/sim-default), LIUW_BENCH_THREADS
# (default 1,2), LIUW_BENCH_FILTER (a --benchmark_filter regex for the micro-benchmarks, default all).
# docs/benchmarks.md explains every figure. Timing is only meaningful on an otherwise idle machine.
set -euo pipefail
ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
BUILD="${LIUW_BENCH_BUILD:-$ROOT/build-bench}"
OUT="${LIUW_BENCH_OUT:-$BUILD/bench-results}"
SIM="${LIUW_BENCH_SIM:-$BUILD/sim-default}"
THREADS="${LIUW_BENCH_THREADS:-1,2}"
FILTER="${LIUW_BENCH_FILTER:-.}"
BAG="${1:-}"

# Debian's python3 for the ROS CMake helpers, not a pyenv/venv one.
export PATH="/usr/bin:$PATH"
echo "== build (Release) in $BUILD"
cmake -S "$ROOT" -B "$BUILD" -DCMAKE_BUILD_TYPE=Release -DLIUW_BUILD_BENCH=ON -DLIUW_BUILD_TESTS=OFF \
  -DLIUW_BUILD_ROS=OFF >/dev/null
cmake --build "$BUILD" -j"$(nproc)" --target liuw liuw_bench_core

if [ -z "$BAG" ]; then
  BAG="$SIM/data.bag"
  if [ ! -f "$BAG" ] || [ ! -f "$SIM/config.yaml" ]; then
    echo "== simulating the default scenario into $SIM"
    "$BUILD/apps/liuw" sim --out "$SIM"
  fi
fi
[ -f "$BAG" ] || { echo "bench.sh: no bag at $BAG" >&2; exit 1; }

mkdir -p "$OUT"
echo "== machine: $(nproc) cores, $(lscpu | grep 'Model name' | sed 's/Model name:[[:space:]]*//')"
uptime
echo "== liuw bench $BAG --threads $THREADS"
"$BUILD/apps/liuw" bench "$BAG" --threads "$THREADS" --out "$OUT"

echo "== micro-benchmarks (bench/bench_core.cpp, bench/bench_voxel_map.cpp)"
"$BUILD/bench/liuw_bench_core" --benchmark_filter="$FILTER" --benchmark_out="$OUT/micro.json" \
  --benchmark_out_format=json --benchmark_counters_tabular=true
echo "== results in $OUT (bench.json, bench.txt, micro.json)"
